//! The tables of single runs as plain rows: what the runs write and the report reads back
//! typed to draw its figures, below both. Each row declares the unit of every column
//! ([`crate::output::Row`]) and prints itself where the command line shows it.

mod compare;
mod dt_study;
mod engines;
mod reduced;

pub use compare::{CompareRow, CompareSummary};
pub use dt_study::DtStudyRow;
pub use engines::{EngineSummary, EnginesRow};
pub use reduced::ReducedSummary;
