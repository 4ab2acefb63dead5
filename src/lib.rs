//! slidecheck: design checks for recreational water slides by simulating the ride.
//!
//! Data flows one way, through three layers:
//! - **The core**, pure and deterministic: design JSON -> validated
//!   [`geometry::Design`] -> [`geometry::Axis`] -> the ride loop ([`sim`],
//!   riding a [`rider`]) -> per-step records and series -> [`safety`] (G
//!   filtered, danger zones, verdict, by a rule set of either kind). [`input`]
//!   reads user JSON with a path in every error; [`math`] holds shared numerics.
//!   [`hash`] writes hashes and hex once; [`revision`] numbers the model.
//! - **The use cases**, each a request read once, a run and a result document:
//!   one ride ([`ride`]), the acceptance check over a rider population
//!   ([`check`]) and measured runs against a design ([`measured`]), all riding
//!   through the same core, many rides at a time through [`rides`]; a failed
//!   run is one [`sim::RunError`]. [`report`] renders their results as
//!   printable HTML and computes nothing of its own.
//! - **The shells**: the HTTP service ([`service`], the only module using tokio
//!   and axum), and the command line (`src/cli/`, in the binary). Both build the
//!   same `{"design", "options"}` requests and call the same use cases.
//!
//! The core imports neither the use cases nor the shells. The user-facing
//! contract is `docs/contract.md`; the physics and its sources `docs/model.md`.

/// The acceptance check: the rider population, envelope, dispatch interval.
pub mod check;
/// What changed between two revisions of a design: the geometry aligned,
/// both checks compared.
pub mod diff;
/// Whether a rider fits the chute, decided when a request is read.
pub mod fit;
/// Pure geometry: design document, axis, frames, projection, audit.
pub mod geometry;
/// Hashes and hex: SHA-256, hex of bytes, random hex.
pub mod hash;
/// Reading user JSON with the path of every field in every error.
pub mod input;
/// Shared numerics: g, a fast atan2, four-lane arithmetic.
pub mod math;
/// Measured runs: logger files read, aligned, compared and calibrated against.
pub mod measured;
/// Presentation: the printable reports' markup, SVG, colour and print.
pub mod report;
/// The model revision every result carries and the service's reuse is keyed on.
pub mod revision;
/// One ride: the request, the run judged by its rule set, the result document.
pub mod ride;
/// Rider presets and custom riders.
pub mod rider;
/// Where a job's rides run and the turns they take.
pub mod rides;
/// Pure safety judgement: filtering, rule sets and their choice, zones, verdict.
pub mod safety;
/// The HTTP service: routes, jobs, storage.
pub mod service;
/// Pure ride simulation: body, contact, integrator, the ride loop, series.
pub mod sim;
#[cfg(test)]
mod test_support;
/// Calendar dates in UTC: RFC 3339 written and read.
pub mod time;

/// The validation set as a least-squares problem: the model's free
/// parameters fitted to the real slides' published figures.
pub mod validation;
