//! The table of the rapier dt study: one quantity at dt, dt/2, dt/4 with its observed order
//! and Richardson extrapolation ([`DtStudyRow`]).

/// One quantity of a dt study.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DtStudyRow {
    /// The quantity.
    pub quantity: String,
    /// The base step dt (the columns are at dt, dt/2, dt/4).
    pub dt: f64,
    /// The runs' end time.
    pub t_end: f64,
    /// At dt.
    pub at_dt: f64,
    /// At dt/2.
    pub at_dt_2: f64,
    /// At dt/4.
    pub at_dt_4: f64,
    /// Observed order p = log₂((q₁ − q₂)/(q₂ − q₃)) for a converging value, or log₂(q₂/q₃)
    /// for a drift (which tends to 0).
    pub observed_order: f64,
    /// Richardson-extrapolated value q₃ + (q₃ − q₂)/(2ᵖ − 1) (0 for a drift, by definition).
    pub richardson: f64,
}

/// One quantity of the study as the command line prints it.
impl std::fmt::Display for DtStudyRow {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "  {:<24} {:>14.7e} {:>14.7e} {:>14.7e}   order {:>5.2}   Richardson {:.9e}",
            self.quantity,
            self.at_dt,
            self.at_dt_2,
            self.at_dt_4,
            self.observed_order,
            self.richardson
        )
    }
}

/// The unit of every column of this module's tables.
mod columns {
    use super::DtStudyRow;
    use crate::output::units::*;

    impl crate::output::Row for DtStudyRow {
        const UNITS: &'static [(&'static str, &'static str)] = &[
            ("quantity", LABEL),
            ("dt", TIME),
            ("t_end", TIME),
            ("at_dt", OF_THE_QUANTITY),
            ("at_dt_2", OF_THE_QUANTITY),
            ("at_dt_4", OF_THE_QUANTITY),
            ("observed_order", DIMENSIONLESS),
            ("richardson", OF_THE_QUANTITY),
        ];
    }
}
