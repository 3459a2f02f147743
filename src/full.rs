//! What the two full-dynamics engines (rapier, and MuJoCo behind its feature) share: the row of
//! an observation ([`FullRow`]) and of a link joint's tracking ([`JointRow`]), a run's result
//! ([`FullRun`]), the progress callback ([`StepProgress`]), the guard on a run's length
//! ([`MAX_STEPS`]), the interval between observations ([`OBSERVE_FRACTION`],
//! [`steps_per_sample`]) and a run's health: the guards every full run is checked against
//! ([`FULL_LW_DRIFT_MAX`], [`FULL_G_DRIFT_MAX`], [`FULL_KINETIC_EXCESS_MAX`]), what a run
//! measured of them ([`Health`]) and the error of a run past one ([`GuardFailure`]). Each
//! engine's own model, options and traps stay in its module.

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
    /// The run's health against its guards (see [`Health`]).
    pub health: Health,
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

/// Guard on a full run's world angular momentum about the system's centre of mass:
/// |L_world − L_world(0)|/|L_world(0)| beyond this fails the run. No torque acts, so the drift
/// is the engine's error alone: 9e-5 over 1000 time units at the default dt on the shipped
/// bodies, 36 to 1e113 on the runs that blew up (issue 43).
pub const FULL_LW_DRIFT_MAX: f64 = 1e-3;

/// Guard on |G| against its start, relative: |G| is the norm of the conserved world angular
/// momentum seen in the principal frame, so it moves only by the engine's error (as
/// [`FULL_LW_DRIFT_MAX`]); a blown-up run's |G| went from 1 to 50.
pub const FULL_G_DRIFT_MAX: f64 = 1e-3;

/// Guard on the kinetic energy T against the reduced model's ½ G·I(τ)⁻¹G of the same G at
/// the same τ, relative: with L = Iω + g, T − ½ G·I⁻¹G = T_int − ½ g·I⁻¹g (Routh), the parts'
/// kinetic energy relative to the base less that of their internal angular momentum g = O(ε),
/// O(ε²) on slow parts: at most 4.5e-5 on the shipped link bodies and the stress set (a
/// fast-spinning link's own spin energy the largest); the blown-up runs reached 20 to 9e4.
pub const FULL_KINETIC_EXCESS_MAX: f64 = 5e-2;

/// One of the guards a full run is checked against.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum Guard {
    /// The world angular momentum's drift ([`FULL_LW_DRIFT_MAX`]).
    WorldL,
    /// |G| against its start ([`FULL_G_DRIFT_MAX`]).
    GNorm,
    /// The kinetic energy against the reduced model's ([`FULL_KINETIC_EXCESS_MAX`]).
    Kinetic,
}

impl Guard {
    /// Every guard, in the order they are reported.
    pub const ALL: [Guard; 3] = [Guard::WorldL, Guard::GNorm, Guard::Kinetic];

    /// The guard's stable name (the summary tables' `failed_guard` column).
    pub fn name(self) -> &'static str {
        match self {
            Guard::WorldL => "world_l_drift",
            Guard::GNorm => "g_norm_drift",
            Guard::Kinetic => "kinetic_excess",
        }
    }

    /// What it measures, in words.
    pub fn what(self) -> &'static str {
        match self {
            Guard::WorldL => "world angular momentum drift |ΔL|/|L|",
            Guard::GNorm => "|G| drift against its start",
            Guard::Kinetic => "kinetic energy against the reduced model's ½G·I⁻¹G",
        }
    }

    /// Its bound and the bound's name.
    pub fn limit(self) -> (f64, &'static str) {
        match self {
            Guard::WorldL => (FULL_LW_DRIFT_MAX, "FULL_LW_DRIFT_MAX"),
            Guard::GNorm => (FULL_G_DRIFT_MAX, "FULL_G_DRIFT_MAX"),
            Guard::Kinetic => (FULL_KINETIC_EXCESS_MAX, "FULL_KINETIC_EXCESS_MAX"),
        }
    }

    fn index(self) -> usize {
        self as usize
    }
}

/// A guard a run went past: the largest value it reached and where it first went past.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Violation {
    /// The guard.
    pub guard: Guard,
    /// The largest value over the run.
    pub max: f64,
    /// The time of the first observation past the guard.
    pub t: f64,
    /// Its slow time.
    pub tau: f64,
}

impl std::fmt::Display for Violation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        use crate::text::short;
        let (limit, name) = self.guard.limit();
        write!(
            f,
            "{} reached {} (guard {name} = {}), first past it at τ = {} (t = {})",
            self.guard.what(),
            short(self.max),
            short(limit),
            short(self.tau),
            short(self.t)
        )
    }
}

/// A run's health: the largest value of every guarded quantity over its observations, and
/// the first observation past each guard. A value that is not finite counts as past.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Health {
    /// Largest value of each guarded quantity (in [`Guard::ALL`]'s order).
    pub max: [f64; 3],
    /// The first observation (t, τ) past each guard.
    pub first_past: [Option<(f64, f64)>; 3],
}

impl Health {
    /// Folds in an observation at (`t`, `tau`): world-L drift `lw_drift`, |G| `g_norm` against
    /// `g_norm0`, kinetic energy `kinetic` against the reduced model's `reduced_kinetic`.
    pub fn observe(
        &mut self,
        (t, tau): (f64, f64),
        lw_drift: f64,
        (g_norm, g_norm0): (f64, f64),
        (kinetic, reduced_kinetic): (f64, f64),
    ) {
        let values = [
            lw_drift,
            (g_norm - g_norm0).abs() / g_norm0,
            (kinetic - reduced_kinetic).abs() / reduced_kinetic,
        ];
        for g in Guard::ALL {
            let (v, i) = (values[g.index()], g.index());
            let v = if v.is_nan() { f64::INFINITY } else { v };
            self.max[i] = self.max[i].max(v);
            if v > g.limit().0 && self.first_past[i].is_none() {
                self.first_past[i] = Some((t, tau));
            }
        }
    }

    /// The largest value over the run of `guard`'s quantity.
    pub fn max_of(&self, guard: Guard) -> f64 {
        self.max[guard.index()]
    }

    /// The guards the run went past, the first in time first.
    pub fn violations(&self) -> Vec<Violation> {
        let mut v: Vec<Violation> = Guard::ALL
            .into_iter()
            .filter_map(|g| {
                self.first_past[g.index()].map(|(t, tau)| Violation {
                    guard: g,
                    max: self.max[g.index()],
                    t,
                    tau,
                })
            })
            .collect();
        v.sort_by(|a, b| a.t.total_cmp(&b.t));
        v
    }

    /// The run's failure, if it went past a guard (`engine`: its name in the message).
    pub fn failure(&self, engine: &'static str, report: String) -> Option<GuardFailure> {
        let violations = self.violations();
        (!violations.is_empty()).then_some(GuardFailure {
            engine,
            violations,
            report,
        })
    }

    /// The health line a run's summary prints.
    pub fn line(&self) -> String {
        use crate::text::short;
        let v = self.violations();
        if v.is_empty() {
            let parts: Vec<String> = Guard::ALL
                .into_iter()
                .map(|g| {
                    let (limit, _) = g.limit();
                    format!("{} {} ≤ {}", g.name(), short(self.max_of(g)), short(limit))
                })
                .collect();
            format!("health: within its guards ({})", parts.join(", "))
        } else {
            let parts: Vec<String> = v.iter().map(|x| x.to_string()).collect();
            format!("FAILED: {}", parts.join("; "))
        }
    }
}

/// A full run past one of its guards: it did not model the body (it blew up or drifted), and
/// its outcome is not a result. Its tables are written all the same.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("the {engine} run failed its health check: {}; its tables are written, its outcome is not a result", violations.iter().map(|v| v.to_string()).collect::<Vec<_>>().join("; "))]
pub struct GuardFailure {
    /// The engine (rapier, MuJoCo).
    pub engine: &'static str,
    /// The guards it went past, the first in time first.
    pub violations: Vec<Violation>,
    /// What the run printed (its summary and the files written), for the command line to
    /// show before the error.
    pub report: String,
}

impl GuardFailure {
    /// The stable kind of the error: `full.guard.<the first guard's name>`.
    pub fn kind(&self) -> &'static str {
        match self.violations.first().map(|v| v.guard) {
            Some(Guard::GNorm) => "full.guard.g_norm_drift",
            Some(Guard::Kinetic) => "full.guard.kinetic_excess",
            _ => "full.guard.world_l_drift",
        }
    }
}

/// The reduced model's kinetic energy ½ G·I(τ)⁻¹G of G (principal axes) with the slow
/// parameters `fr` at τ: what [`FULL_KINETIC_EXCESS_MAX`] compares a full run's with.
pub fn reduced_kinetic(fr: &crate::reduced::Frozen, g: &[f64; 3]) -> f64 {
    0.5 * (0..3).map(|i| g[i] * g[i] * fr.inv[i]).sum::<f64>()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A run that drifts past the world-L guard at t = 2 and whose kinetic energy runs away at
    /// t = 3: both named, in time order, with their largest values and where they began.
    #[test]
    fn a_run_past_its_guards_is_a_failure_naming_them() {
        let mut h = Health::default();
        h.observe((1.0, 0.001), 1e-5, (1.0, 1.0), (0.5, 0.5));
        assert!(h.violations().is_empty());
        assert!(
            h.line().starts_with("health: within its guards"),
            "{}",
            h.line()
        );
        assert!(h.failure("rapier", String::new()).is_none());
        h.observe((2.0, 0.002), 2e-3, (1.0002, 1.0), (0.5, 0.5));
        h.observe((3.0, 0.003), 49.0, (50.0, 1.0), (90.0, 0.5));
        let v = h.violations();
        let guards: Vec<Guard> = v.iter().map(|x| x.guard).collect();
        assert_eq!(guards, [Guard::WorldL, Guard::GNorm, Guard::Kinetic]);
        assert_eq!((v[0].t, v[0].tau, v[0].max), (2.0, 0.002, 49.0));
        assert_eq!((v[1].t, v[1].max), (3.0, 49.0));
        let f = h.failure("rapier", "report".to_owned()).unwrap();
        assert_eq!(f.kind(), "full.guard.world_l_drift");
        let msg = f.to_string();
        assert!(
            msg.starts_with("the rapier run failed its health check: world angular momentum drift |ΔL|/|L| reached 49 (guard FULL_LW_DRIFT_MAX = 0.001), first past it at τ = 0.002 (t = 2)"),
            "{msg}"
        );
        assert!(!msg.contains("Some(") && !msg.contains("None") && !msg.contains("{ "));
        assert!(h.line().starts_with("FAILED: world angular momentum"));
    }

    /// A value that is not a number counts as past its guard.
    #[test]
    fn a_nan_is_past_the_guard() {
        let mut h = Health::default();
        h.observe((1.0, 0.5), f64::NAN, (1.0, 1.0), (0.5, 0.5));
        assert_eq!(h.violations()[0].guard, Guard::WorldL);
        assert_eq!(h.max_of(Guard::WorldL), f64::INFINITY);
    }
}
