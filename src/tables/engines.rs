//! The tables of the three-way engines comparison: the engines sample by sample
//! ([`EnginesRow`]) and a line per engine ([`EngineSummary`]).

/// One sample of the three-way comparison.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EnginesRow {
    /// Time.
    pub t: f64,
    /// Slow time.
    pub tau: f64,
    /// The reduced model's G1 (principal axes).
    pub reduced_g1: f64,
    /// Reduced G2.
    pub reduced_g2: f64,
    /// Reduced G3.
    pub reduced_g3: f64,
    /// rapier's G1.
    pub rapier_g1: f64,
    /// rapier G2.
    pub rapier_g2: f64,
    /// rapier G3.
    pub rapier_g3: f64,
    /// MuJoCo's G1.
    pub mujoco_g1: f64,
    /// MuJoCo G2.
    pub mujoco_g2: f64,
    /// MuJoCo G3.
    pub mujoco_g3: f64,
    /// |G_rapier − G_reduced|/|G|.
    pub rapier_diff: f64,
    /// |G_Richardson − G_reduced|/|G| (with `--richardson`).
    pub richardson_diff: Option<f64>,
    /// |G_MuJoCo − G_reduced|/|G|.
    pub mujoco_diff: f64,
    /// |G_rapier − G_MuJoCo|/|G|.
    pub rapier_mujoco_diff: f64,
    /// The reduced model's domain.
    pub reduced_domain: u8,
    /// rapier's domain.
    pub rapier_domain: u8,
    /// MuJoCo's domain.
    pub mujoco_domain: u8,
}

/// One engine's line of the three-way comparison.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EngineSummary {
    /// Body name.
    pub body: String,
    /// `reduced`, `rapier`, `rapier Richardson` or `mujoco`.
    pub engine: String,
    /// ε.
    pub epsilon: f64,
    /// The engine's step (the reduced model's DOP853 is adaptive: none); for Richardson the
    /// coarsest of dt, dt/2, dt/4.
    pub dt: Option<f64>,
    /// End time.
    pub t_end: f64,
    /// τ of the first transition (none for Richardson, which extrapolates G only).
    pub first_crossing_tau: Option<f64>,
    /// Domain entered at the first transition.
    pub first_into: Option<String>,
    /// Domain at the end.
    pub final_domain: Option<String>,
    /// max |ΔG|/|G| against the reduced model before the reduced model's first crossing.
    pub max_diff_before_crossing: f64,
    /// max |ΔG|/|G| against the reduced model over all samples.
    pub max_diff: f64,
    /// max |L_world − L_world(0)|/|L_world(0)| (full engines).
    pub max_lw_drift: Option<f64>,
    /// Largest position tracking error of the point masses (full engines).
    pub max_track_position: Option<f64>,
    /// Largest relative spin-rate error of the rotors (full engines).
    pub max_track_spin: Option<f64>,
    /// Wall seconds of the engine's run(s) (Richardson: the three runs' sum, core-seconds).
    pub seconds: f64,
    /// `seconds` per 1000 time units.
    pub seconds_per_1000: f64,
}

/// The engine's line as the command line prints it.
impl std::fmt::Display for EngineSummary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let s = self;
        write!(
            f,
            "{:<18} dt {:<8} first crossing {:<22} final {:<3} max |ΔG|/|G| against reduced: before the crossing {:.2e}, all {:.2e}; world L drift {}; {:.1} s per 1000 time units",
            s.engine,
            s.dt.map_or("adaptive".to_owned(), |d| format!("{d:e}")),
            s.first_crossing_tau.map_or("-".to_owned(), |t| format!("τ = {t:.6} → {}", s.first_into.as_deref().unwrap_or("?"))),
            s.final_domain.as_deref().unwrap_or("-"),
            s.max_diff_before_crossing,
            s.max_diff,
            s.max_lw_drift.map_or("-".to_owned(), |d| format!("{d:.2e}")),
            s.seconds_per_1000
        )
    }
}

/// The unit of every column of this module's tables.
mod columns {
    use super::{EngineSummary, EnginesRow};
    use crate::output::units::*;

    impl crate::output::Row for EnginesRow {
        const UNITS: &'static [(&'static str, &'static str)] = &[
            ("t", TIME),
            ("tau", SLOW_TIME),
            ("reduced_g1", ANGULAR_MOMENTUM),
            ("reduced_g2", ANGULAR_MOMENTUM),
            ("reduced_g3", ANGULAR_MOMENTUM),
            ("rapier_g1", ANGULAR_MOMENTUM),
            ("rapier_g2", ANGULAR_MOMENTUM),
            ("rapier_g3", ANGULAR_MOMENTUM),
            ("mujoco_g1", ANGULAR_MOMENTUM),
            ("mujoco_g2", ANGULAR_MOMENTUM),
            ("mujoco_g3", ANGULAR_MOMENTUM),
            ("rapier_diff", RELATIVE),
            ("richardson_diff", RELATIVE),
            ("mujoco_diff", RELATIVE),
            ("rapier_mujoco_diff", RELATIVE),
            ("reduced_domain", LABEL),
            ("rapier_domain", LABEL),
            ("mujoco_domain", LABEL),
        ];
    }

    impl crate::output::Row for EngineSummary {
        const UNITS: &'static [(&'static str, &'static str)] = &[
            ("body", LABEL),
            ("engine", LABEL),
            ("epsilon", DIMENSIONLESS),
            ("dt", TIME),
            ("t_end", TIME),
            ("first_crossing_tau", SLOW_TIME),
            ("first_into", LABEL),
            ("final_domain", LABEL),
            ("max_diff_before_crossing", RELATIVE),
            ("max_diff", RELATIVE),
            ("max_lw_drift", RELATIVE),
            ("max_track_position", LENGTH),
            ("max_track_spin", RELATIVE),
            ("seconds", "s (wall)"),
            ("seconds_per_1000", "s (wall) per 1000 T"),
        ];
    }
}
