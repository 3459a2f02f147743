//! The report: tables and figures for papers.
//! [`figures`] renders the figures to PNG and SVG; [`contour`] traces the level curves they draw.

pub mod contour;
pub mod figures;
