//! The model revision: the number of the computation behind every result
//! document. Two builds with the same revision give the same result, byte for
//! byte, for the same request; a build that would give a different one (the
//! physics, a rider's parameters, a rule set, the filter, a field added to a
//! result, the report's markup) has a higher revision.
//!
//! The service keys the results it reuses on it (with the request), so a
//! design resubmitted after the model changed is computed anew instead of
//! being answered with what the old model computed; every result carries it
//! (`model_revision`) so a filed result says which model made it.
//!
//! `tests/core/revision.rs` holds the digest of a fixed set of results (rides
//! of every example in both models, a check, a comparison) recorded for this
//! revision: a change to any of them fails that test until the revision is
//! raised and the new digest recorded beside it.

/// The current model revision.
pub const MODEL_REVISION: u32 = 16;
