//! Pure ride simulation: the rider as a 6-DOF rigid body with contact spheres,
//! the force model, the integrator, the ride loop and what it records.

/// The force of a stream on a body that blocks it, in closed form.
pub mod blocking;
/// Rigid-body state and the rider's constants for the hot loop.
pub mod body;
/// Penalty contact, friction and gravity (docs/model.md, eq. 1-5).
pub mod contact;
/// The full model's inflated tubes and rafts: a membrane's patch, the fold.
pub mod inflated;
/// Velocity Verlet with one force evaluation per step.
pub mod integrator;
/// Options, defaults and limits.
pub mod options;
/// The water's profile: gradually varied flow with its depth's pressure.
pub mod profile;
/// The start pose at rest on the bottom.
pub mod rest;
/// The ride loop and its outcomes.
pub mod ride;
/// Per-step records and the sampled series.
pub mod series;
/// The water flowing down the chute (the full model).
pub mod water;

pub use integrator::Simulator;
pub use options::SimOptions;
pub use ride::{
    NoObserver, Observer, Outcome, Recording, Ride, RunError, Share, Stretch, run, run_recording,
};
pub use series::Series;
