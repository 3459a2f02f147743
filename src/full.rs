//! What the two full-dynamics engines (rapier, and MuJoCo behind its feature) share: the row of
//! an observation ([`FullRow`]) and of a link joint's tracking ([`JointRow`]), a run's result
//! ([`FullRun`]), the progress callback ([`StepProgress`]), the guard on a run's length
//! ([`MAX_STEPS`]) and the interval between observations ([`OBSERVE_FRACTION`],
//! [`steps_per_sample`]). Each engine's own model, options and traps stay in its module.

use crate::reduced::{TrajectoryRow, Transition};
use crate::rigid_body::Domain;
use nalgebra::Vector3;

/// A progress report of full-dynamics runs: (steps just taken, steps announced). Each run announces its
/// total once with (0, n), then reports (k, 0) as it goes; several runs may share one.
pub type StepProgress<'a> = &'a (dyn Fn(u64, u64) + Sync);

/// Largest number of substeps of one full-dynamics run (steps × substeps; 10¹⁰ take ~3 hours here): a
/// guard against a run that would not end.
pub const MAX_STEPS: f64 = 1e10;

/// Interval between observations (L_world, G, energy, tracking, domain events), in units of the
/// fastest rotation time C/|G|: 1e-2 keeps our observation cost ≤ 10% of rapier's step at the
/// default dt (every step cost 36%, `cargo bench --bench full`), and the maxima of the drifts
/// and tracking errors are taken over these observations.
pub const OBSERVE_FRACTION: f64 = 1e-2;

/// Whole steps per sample interval for a step of at most `dt` (the step is shortened to fit).
/// The relative 1e-12 keeps dt/2 at exactly twice the steps of dt despite rounding, so that the
/// dt study and the Richardson extrapolation see step sizes in the exact ratio 2.
pub fn steps_per_sample(t_end: f64, samples: usize, dt: f64) -> usize {
    (t_end / (samples.max(1) as f64 * dt) * (1.0 - 1e-12))
        .ceil()
        .max(1.0) as usize
}

/// One observation of a full-dynamics model (rapier's or MuJoCo's).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct FullRow {
    /// Time.
    pub t: f64,
    /// Slow time.
    pub tau: f64,
    /// G in body principal axes.
    pub g1: f64,
    /// G2.
    pub g2: f64,
    /// G3.
    pub g3: f64,
    /// |G|.
    pub g_norm: f64,
    /// E = H0 − G²/2B with the geometry at τ.
    pub e: f64,
    /// Action of the current level.
    pub action: f64,
    /// Domain (1..=4, 0 on a separatrix).
    pub domain: u8,
    /// World angular momentum about the system centre of mass, x.
    pub lw1: f64,
    /// World y.
    pub lw2: f64,
    /// World z.
    pub lw3: f64,
    /// |L_world − L_world(0)|/|L_world(0)|.
    pub lw_drift: f64,
    /// Total kinetic energy.
    pub kinetic: f64,
    /// Largest tracking error of the point masses' positions (length units).
    pub track_position: f64,
    /// Largest error of the rotors' spin rates relative to their largest rate over [0, K].
    pub track_spin: f64,
}

impl FullRow {
    /// The row of a full-dynamics observation (rapier's or MuJoCo's): the reduced model's
    /// quantities of G at this time `tr`, the world angular momentum `lw` (`lw0` at t = 0),
    /// the kinetic energy and the tracking errors.
    pub fn observed(
        tr: &TrajectoryRow,
        lw: &Vector3<f64>,
        lw0: &Vector3<f64>,
        kinetic: f64,
        track_position: f64,
        track_spin: f64,
    ) -> Self {
        FullRow {
            t: tr.t,
            tau: tr.tau,
            g1: tr.g1,
            g2: tr.g2,
            g3: tr.g3,
            g_norm: tr.g_norm,
            e: tr.e,
            action: tr.action,
            domain: tr.domain,
            lw1: lw.x,
            lw2: lw.y,
            lw3: lw.z,
            lw_drift: (lw - lw0).norm() / lw0.norm(),
            kinetic,
            track_position,
            track_spin,
        }
    }
}

/// One link joint's tracking at a sample time: how far the link's pose relative to its parent
/// is from the prescribed one.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct JointRow {
    /// Time.
    pub t: f64,
    /// Slow time.
    pub tau: f64,
    /// The link's name.
    pub link: String,
    /// Its joint's kind.
    pub joint: &'static str,
    /// |x − x_prescribed| of the link frame's origin in the parent's frame.
    pub position_error: f64,
    /// The angle of R_prescribedᵀ R of the link's rotation relative to its parent.
    pub angle_error: f64,
}

/// The result of a full-dynamics run (rapier's or MuJoCo's).
#[derive(Debug, Clone)]
pub struct FullRun {
    /// Observations at the sample times.
    pub rows: Vec<FullRow>,
    /// Domain transitions of G in principal axes.
    pub transitions: Vec<Transition>,
    /// Start domain.
    pub start: Domain,
    /// Domain at the end.
    pub end_domain: Domain,
    /// max |L_world − L_world(0)|/|L_world(0)| over all steps.
    pub max_lw_drift: f64,
    /// max |ΔE|/E of the kinetic energy over all steps (it changes physically when parts move).
    pub max_kinetic_drift: f64,
    /// Largest position tracking error over all steps.
    pub max_track_position: f64,
    /// Largest relative spin-rate tracking error over all steps.
    pub max_track_spin: f64,
    /// Largest angle error of a link's rotation relative to its parent over all observations
    /// (radians; 0 without links).
    pub max_track_angle: f64,
    /// The tracking of every link joint at every sample time (empty without links).
    pub joint_rows: Vec<JointRow>,
    /// Steps taken.
    pub steps: usize,
    /// The step actually used: t_end/steps (≤ the dt asked for, so that samples fall on steps).
    pub dt_used: f64,
    /// Wall time spent inside rapier's step, seconds.
    pub rapier_seconds: f64,
}

/// The unit of every column of the full models' trajectory and joint tables.
mod columns {
    use super::{FullRow, JointRow};
    use crate::output::units::*;

    impl crate::output::Row for JointRow {
        const UNITS: &'static [(&'static str, &'static str)] = &[
            ("t", TIME),
            ("tau", SLOW_TIME),
            ("link", LABEL),
            ("joint", LABEL),
            ("position_error", LENGTH),
            ("angle_error", ANGLE),
        ];
    }

    impl crate::output::Row for FullRow {
        const UNITS: &'static [(&'static str, &'static str)] = &[
            ("t", TIME),
            ("tau", SLOW_TIME),
            ("g1", ANGULAR_MOMENTUM),
            ("g2", ANGULAR_MOMENTUM),
            ("g3", ANGULAR_MOMENTUM),
            ("g_norm", ANGULAR_MOMENTUM),
            ("e", ENERGY),
            ("action", ANGULAR_MOMENTUM),
            ("domain", LABEL),
            ("lw1", ANGULAR_MOMENTUM),
            ("lw2", ANGULAR_MOMENTUM),
            ("lw3", ANGULAR_MOMENTUM),
            ("lw_drift", RELATIVE),
            ("kinetic", ENERGY),
            ("track_position", LENGTH),
            ("track_spin", RELATIVE),
        ];
    }
}
