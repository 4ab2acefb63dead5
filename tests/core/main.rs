//! The pure core, without the service or the command line: the physics
//! against closed forms (docs/testing.md, "The physics against closed forms";
//! the model itself in docs/model.md), the projection onto the axis against
//! brute force, the validation of bad designs, the danger zones, and
//! property-based fuzzing of all of them on hostile input.

/// Property tests at volume: no panic, rides within their caps, no NaN.
mod fuzz;
/// Synthetic measured runs: import, alignment, comparison, calibration.
mod measured;
/// Rides against closed forms, each with its tolerance and why.
mod physics;
/// Nearest-axis-point projection against brute-force sampling.
mod projection;
/// The validation set: real slides against their published figures.
mod real_slides;
/// The model revision raised whenever results change.
mod revision;
/// The full model's adaptive step against its fixed step.
mod step;
/// The test helpers every binary shares.
#[path = "../support/mod.rs"]
mod support;
/// One test per class of bad design, each refused naming the field.
mod validation;
/// Ring tubes and rafts: the inflated tube that folds instead of wedging.
mod vehicles;
/// Danger zones and the verdict, and the G rules' durations on exact signals.
mod zones;
