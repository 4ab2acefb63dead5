//! Whether a rider fits the chute it is to ride, decided when a request is
//! read and before any ride: a body, a ring tube or a raft wider than the
//! narrowest tube (or open channel) from its start on can only wedge, so it
//! is an input error naming the rider, its width and the chute's.

use crate::geometry::{Axis, Section};
use crate::rider::{Rider, Vehicle};
use std::f64::consts::FRAC_PI_2;

/// The rider's width across the chute (m): its contact spheres' widest
/// reach to either side, sphere radius included, over both contact layouts
/// (the seed's and the full model's, an inflated vehicle's tube with its
/// cross-section); a ring tube's taken round its centre, as it turns freely
/// about its own axis; never less than its wetted width.
pub fn width_m(rider: &Rider) -> f64 {
    let full = rider.full_contact.iter().flat_map(|f| f.spheres_m.iter());
    let side = |p: &[f64; 3]| match rider.vehicle {
        Vehicle::Tube => p[0].hypot(p[1]),
        Vehicle::Body | Vehicle::Raft => p[1].abs(),
    };
    let reach = |ps: &mut dyn Iterator<Item = &[f64; 3]>, r: f64| {
        ps.map(|p| side(p) + r).fold(0.0, f64::max)
    };
    let spheres = reach(
        &mut rider.spheres_m.iter().chain(full),
        rider.sphere_radius_m,
    );
    // An inflated vehicle's tube, its cross-section round each sample.
    let tube = rider
        .inflated
        .as_ref()
        .map_or(0.0, |i| reach(&mut i.samples_m.iter(), i.tube_radius_m));
    (2.0 * spheres.max(tube)).max(rider.wetted_width_m)
}

/// The width a rider has in `s`: a closed tube's diameter, an open
/// channel's width across its rims (the diameter once the rims reach the
/// axis' height or above).
fn chute_width_m(s: &Section) -> f64 {
    2.0 * s.tube_radius_m * s.open_angle_rad.min(FRAC_PI_2).sin()
}

/// Why `rider` cannot ride `axis` from `start_s_m`, or `None` when it fits:
/// the narrowest section from the start on, and the rider's width against
/// it.
pub fn misfit(rider: &Rider, axis: &Axis, start_s_m: f64) -> Option<String> {
    let spans: Vec<(f64, &Section)> = axis.sections().collect();
    let end = axis.length_m();
    let (at, narrowest) = spans
        .iter()
        .enumerate()
        .filter(|(i, (_, _))| {
            let to = spans.get(i + 1).map_or(end, |n| n.0);
            to > start_s_m
        })
        .map(|(_, (from, s))| (from.max(start_s_m), *s))
        .min_by(|a, b| chute_width_m(a.1).total_cmp(&chute_width_m(b.1)))?;
    let (w, d) = (width_m(rider), chute_width_m(narrowest));
    if w < d {
        return None;
    }
    let what = if narrowest.open_angle_rad >= std::f64::consts::PI - 1e-9 {
        format!("the tube's diameter, {d:.3} m")
    } else {
        format!("the open channel's width, {d:.3} m")
    };
    Some(format!(
        "the rider \"{}\" ({}) is {w:.3} m wide and does not fit {what}, from s = {at:.1} m: \
         it would wedge; choose a rider narrower than the chute or a wider tube",
        rider.name,
        rider.vehicle.as_str()
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Design;
    use serde_json::json;

    fn tube(radius: f64) -> Design {
        Design::from_json(
            &json!({"tube_radius_m": radius, "start": {"slope_deg": -10},
            "elements": [{"type": "straight", "length_m": 10}]}),
        )
        .unwrap()
    }

    #[test]
    fn each_presets_width_is_its_widest_contact() {
        let w = |n: &str| width_m(&Rider::preset(n).unwrap());
        // A ring of spheres at 0.42 m, radius 0.12 m: 1.08 m across.
        assert!((w("tube") - 1.08).abs() < 1e-12, "{}", w("tube"));
        for body in ["child", "adult", "heavy"] {
            assert!(w(body) > 0.2 && w(body) < 0.8, "{body}: {}", w(body));
        }
    }

    #[test]
    fn a_ring_fits_a_wider_tube_and_not_a_narrower_one() {
        let ring = Rider::preset("tube").unwrap();
        let m = misfit(&ring, &tube(0.5).axis, 0.0).expect("1.08 m in 1.0 m");
        assert!(
            m.contains("1.080 m wide") && m.contains("the tube's diameter, 1.000 m"),
            "{m}"
        );
        assert_eq!(misfit(&ring, &tube(0.6).axis, 0.0), None);
        assert_eq!(
            misfit(&Rider::preset("adult").unwrap(), &tube(0.5).axis, 0.0),
            None
        );
    }

    #[test]
    fn only_the_sections_from_the_start_on_count() {
        let d = Design::from_json(&json!({"tube_radius_m": 0.6, "start": {"slope_deg": -10},
            "elements": [{"type": "straight", "length_m": 5, "tube_radius_m": 0.5},
            {"type": "straight", "length_m": 10}]}))
        .unwrap();
        let ring = Rider::preset("tube").unwrap();
        let m = misfit(&ring, &d.axis, 0.0).expect("the first 5 m are too narrow");
        assert!(m.contains("from s = 0.0 m"), "{m}");
        assert_eq!(misfit(&ring, &d.axis, 6.0), None);
    }
}
