//! Durable capture runs: the samples of a run streamed to a file that survives a crash
//! ([`resume`]), and the capture run itself, one ensemble per point of an ε or spin sweep,
//! written as tables and resumable ([`sweep`]).

pub mod resume;
pub mod sweep;
