//! The trajectory record shared by the models: output samples, domain transitions and
//! conservation diagnostics, filled as an integrator steps.

use super::table::Frozen;
use crate::rigid_body::{classify, Deprit, Domain};
use crate::theory::action::action_at;
use nalgebra::Vector3;

/// One output sample of a trajectory.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TrajectoryRow {
    /// Time t.
    pub t: f64,
    /// Slow time τ = εt.
    pub tau: f64,
    /// G1 (principal axes).
    pub g1: f64,
    /// G2.
    pub g2: f64,
    /// G3.
    pub g3: f64,
    /// |G|.
    pub g_norm: f64,
    /// Kinetic energy H0 = ½ G·I⁻¹G at τ.
    pub h0: f64,
    /// E = H0 − G²/2B at τ.
    pub e: f64,
    /// The action of the current level in the current domain at τ.
    pub action: f64,
    /// Current domain (1..=4), 0 exactly on a separatrix.
    pub domain: u8,
    /// Andoyer–Deprit l.
    pub l: f64,
    /// Andoyer–Deprit L = G3.
    #[serde(rename = "L")]
    pub big_l: f64,
}

impl TrajectoryRow {
    /// The row for the state `g` at time `t` with the slow parameters `fr` at τ = εt.
    pub fn new(t: f64, tau: f64, g: &[f64; 3], fr: &Frozen) -> Self {
        let v = Vector3::from(*g);
        let m = &fr.moments;
        let d = Deprit::from_components(&v);
        Self {
            t,
            tau,
            g1: g[0],
            g2: g[1],
            g3: g[2],
            g_norm: v.norm(),
            h0: m.energy(&v),
            e: m.energy_offset(&v),
            action: action_at(m, &v),
            domain: classify(m, &v).map_or(0, Domain::index),
            l: d.l,
            big_l: d.big_l,
        }
    }
}

/// A change of domain, located in time.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Transition {
    /// Time of the separatrix crossing (E = 0).
    pub t: f64,
    /// Slow time of the crossing.
    pub tau: f64,
    /// Domain before.
    pub from: Domain,
    /// Domain after.
    pub to: Domain,
}

/// Bisection steps locating E = 0 inside a step from its interpolant: 2⁻⁶⁰ of the step.
const EVENT_BISECTIONS: usize = 60;

/// Sub-intervals in which a step whose end lies in a new domain is searched for its
/// transitions (several transitions in one step need steps near a rotation period long).
const EVENT_SCAN_POINTS: usize = 8;

/// Collects samples, transitions and drift figures while an integrator advances.
#[derive(Debug, Clone)]
pub struct Recorder {
    /// ε (τ = εt).
    pub eps: f64,
    /// Output samples: `(t_end, n)` for the n + 1 times t_end·i/n, i = 0..=n, or `None`.
    pub samples: Option<(f64, usize)>,
    /// Stop at the first transition.
    pub stop_at_first_crossing: bool,
    /// Samples taken.
    pub rows: Vec<TrajectoryRow>,
    /// Transitions found.
    pub transitions: Vec<Transition>,
    /// Domain at the last accepted step.
    pub domain: Domain,
    /// |G| at t = 0.
    pub g_norm0: f64,
    /// H0 at t = 0 (meaningful as a conserved quantity when ε = 0).
    pub h0_initial: f64,
    /// max |(|G| − |G0|)|/|G0| over accepted steps.
    pub max_g_drift: f64,
    /// max |H0 − H0(0)|/H0(0) over accepted steps (energy changes physically when ε > 0).
    pub max_h0_drift: f64,
    next_sample: usize,
}

impl Recorder {
    /// A recorder for a run starting at `g0` (t = 0) in `start`.
    pub fn new(
        eps: f64,
        g0: &[f64; 3],
        fr0: &Frozen,
        start: Domain,
        samples: Option<(f64, usize)>,
        stop_at_first_crossing: bool,
    ) -> Self {
        let v = Vector3::from(*g0);
        let mut r = Self {
            eps,
            samples,
            stop_at_first_crossing,
            rows: Vec::new(),
            transitions: Vec::new(),
            domain: start,
            g_norm0: v.norm(),
            h0_initial: fr0.moments.energy(&v),
            max_g_drift: 0.0,
            max_h0_drift: 0.0,
            next_sample: 0,
        };
        if samples.is_some() {
            r.rows.push(TrajectoryRow::new(0.0, 0.0, g0, fr0));
            r.next_sample = 1;
        }
        r
    }

    /// The times of the samples falling in (t0, t1]: t_end·i/n, exact at i = n.
    pub fn sample_times(&mut self, t0: f64, t1: f64) -> Vec<f64> {
        let mut out = Vec::new();
        if let Some((t_end, n)) = self.samples {
            while self.next_sample <= n {
                let ts = t_end * self.next_sample as f64 / n as f64;
                if ts > t1 {
                    break;
                }
                if ts > t0 {
                    out.push(ts);
                }
                self.next_sample += 1;
            }
        }
        out
    }

    /// Records a sample.
    pub fn push_sample(&mut self, t: f64, g: &[f64; 3], fr: &Frozen) {
        self.rows.push(TrajectoryRow::new(t, self.eps * t, g, fr));
    }

    /// Processes the end of an accepted step [t0, t1]: drift figures and, if the domain at t1
    /// differs from the current one, the transition located by bisection of E on `interp`.
    /// `frozen(τ)` gives the slow parameters. Returns true when the run should stop.
    pub fn end_step(
        &mut self,
        t0: f64,
        t1: f64,
        g1: &[f64; 3],
        frozen: &dyn Fn(f64) -> Frozen,
        interp: &mut dyn FnMut(f64) -> [f64; 3],
    ) -> bool {
        let v1 = Vector3::from(*g1);
        let fr1 = frozen(self.eps * t1);
        let drift = (v1.norm() - self.g_norm0).abs() / self.g_norm0;
        self.max_g_drift = self.max_g_drift.max(drift);
        let dh = (fr1.moments.energy(&v1) - self.h0_initial).abs() / self.h0_initial;
        self.max_h0_drift = self.max_h0_drift.max(dh);
        let Some(now) = classify(&fr1.moments, &v1) else {
            return false; // exactly on a separatrix: decide at the next step
        };
        if now == self.domain {
            return false;
        }
        // The step holds one transition or more: walk it in sub-intervals of the interpolant;
        // each whose end lies in another domain holds a transition, located by bisection of E.
        let eps = self.eps;
        let e_at = |t: f64, g: &[f64; 3]| frozen(eps * t).moments.energy_offset(&Vector3::from(*g));
        let mut cur = self.domain;
        let mut a = t0;
        for k in 1..=EVENT_SCAN_POINTS {
            let b = if k == EVENT_SCAN_POINTS {
                t1
            } else {
                t0 + (t1 - t0) * k as f64 / EVENT_SCAN_POINTS as f64
            };
            let gb = if k == EVENT_SCAN_POINTS {
                *g1
            } else {
                interp(b)
            };
            let Some(db) = classify(&frozen(eps * b).moments, &Vector3::from(gb)) else {
                continue;
            };
            if db == cur {
                a = b;
                continue;
            }
            let old_above = cur.above_separatrix();
            let (mut lo, mut hi) = (a, b);
            // A change of side is an E sign change; two domains on the same side (D1 and D4, or
            // D2 and D3) cannot border each other, so such a sub-interval held two crossings
            // (not resolved: recorded as one, at the sub-interval's midpoint).
            if old_above != db.above_separatrix() {
                for _ in 0..EVENT_BISECTIONS {
                    let mid = 0.5 * (lo + hi);
                    if mid <= lo || mid >= hi {
                        break;
                    }
                    let e = e_at(mid, &interp(mid));
                    if (e > 0.0) == old_above {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
            }
            let t = 0.5 * (lo + hi);
            self.transitions.push(Transition {
                t,
                tau: eps * t,
                from: cur,
                to: db,
            });
            cur = db;
            a = b;
        }
        self.domain = cur;
        self.stop_at_first_crossing
    }
}

/// The unit of every column of this module's tables.
mod columns {
    use super::*;
    use crate::output::units::*;

    impl crate::output::Row for TrajectoryRow {
        const UNITS: &'static [(&'static str, &'static str)] = &[
            ("t", TIME),
            ("tau", SLOW_TIME),
            ("g1", ANGULAR_MOMENTUM),
            ("g2", ANGULAR_MOMENTUM),
            ("g3", ANGULAR_MOMENTUM),
            ("g_norm", ANGULAR_MOMENTUM),
            ("h0", ENERGY),
            ("e", ENERGY),
            ("action", ANGULAR_MOMENTUM),
            ("domain", LABEL),
            ("l", ANGLE),
            ("L", ANGULAR_MOMENTUM),
        ];
    }

    impl crate::output::Row for Transition {
        const UNITS: &'static [(&'static str, &'static str)] = &[
            ("t", TIME),
            ("tau", SLOW_TIME),
            ("from", LABEL),
            ("to", LABEL),
        ];
    }
}
