//! Shared by the unit tests: the example designs' axes and a seeded
//! pseudo-random source.

use crate::geometry::{Axis, Design};

/// The axes of four examples: arcs and lines (family tube, speed slide), a
/// spline (helix points) and an open section (half-pipe).
pub(crate) fn example_axes() -> [Axis; 4] {
    [
        include_str!("../examples/designs/family-tube.json"),
        include_str!("../examples/designs/speed-slide.json"),
        include_str!("../examples/designs/helix-points.json"),
        include_str!("../examples/designs/half-pipe.json"),
    ]
    .map(|json| Design::from_json_str(json).expect("example is valid").axis)
}

/// Deterministic pseudo-random numbers in [0, 1).
pub(crate) fn lcg(state: &mut u64) -> f64 {
    *state = state
        .wrapping_mul(6_364_136_223_846_793_005)
        .wrapping_add(1_442_695_040_888_963_407);
    (*state >> 11) as f64 / (1u64 << 53) as f64
}
