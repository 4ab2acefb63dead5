//! The acceptance check through the library, end to end: verdicts and
//! governing cases on the example designs, each rule triggered by a design
//! made to break it, and the dispatch interval against hand-worked cases and
//! a brute force (docs/model.md, "The acceptance check"). The command line's
//! `slidecheck check` is tested in `tests/cli/`.

/// The dispatch interval against hand-worked cases and a brute force.
mod dispatch;
/// The full model's rider: holding position, landings, tubes and rafts.
mod full_model;
/// What would pass: hints applied to their designs and checked again.
mod hints;
/// The printed report an inspector files: rule table, citations, print.
mod report;
/// Each rule of the rule sets, triggered by a design made to break it.
mod rules;
/// The test helpers every binary shares.
#[path = "../support/mod.rs"]
mod support;
/// Verdicts, governing cases, the envelope, seeded samples, progress.
mod verdicts;
