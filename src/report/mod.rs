//! Presentation, apart from what it presents: the printable HTML reports of
//! a check, of a comparison and of a diff, their inline SVG pictures, the one G colour
//! scale the reports and the page share, and the report's identification,
//! rule table, page furniture and approval. Each renders a result document
//! (`check::CheckResult`, `measured::ComparisonResult`, `diff::DiffResult`) and computes nothing
//! of its own.

/// The printable report of a check.
pub mod check;
/// The one G colour scale of the report and the page.
pub mod colour;
/// The diff's report: what changed between two revisions.
pub mod diff;
/// The report's identification, rule table, page furniture and approval.
mod inspect;
/// The comparison's report: its "Measured against design" section.
pub mod measured;
/// Inline SVG pictures for the report.
mod svg;

pub use inspect::population_friction;
