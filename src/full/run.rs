//! The run loop of the rapier model: rapier's step with the joints driven and the gyroscopic
//! kicks around it, observed at a fixed fraction of the fastest rotation time.

use super::{FullError, FullModel, FullRun, Gyro};
use crate::reduced::{Frozen, Recorder};
use crate::rigid::classify;
use rapier3d_f64::math::Vector;

/// A progress report of rapier runs: (steps just taken, steps announced). Each run announces its
/// total once with (0, n), then reports (k, 0) as it goes; several runs may share one.
pub type StepProgress<'a> = &'a (dyn Fn(u64, u64) + Sync);

/// Largest number of rapier substeps of one run (steps × substeps; 10¹⁰ take ~3 hours here): a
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

impl FullModel {
    /// One rapier step of `params.dt`, its wall time added to `rapier_seconds`.
    fn step_pipeline(&mut self) {
        let clock = std::time::Instant::now();
        self.pipeline.step(
            Vector::ZERO,
            &self.params,
            &mut self.islands,
            &mut self.broad_phase,
            &mut self.narrow_phase,
            &mut self.bodies,
            &mut self.colliders,
            &mut self.impulse_joints,
            &mut self.multibody_joints,
            &mut self.soft_bodies,
            &mut self.ccd,
            &(),
            &(),
        );
        self.rapier_seconds += clock.elapsed().as_secs_f64();
    }

    /// Wall time spent inside rapier's step so far, seconds (the rest of a run's time is our
    /// driving and observation).
    pub fn rapier_seconds(&self) -> f64 {
        self.rapier_seconds
    }

    /// Advances `n` steps of dt with the motors driven and the gyroscopic kicks applied, without
    /// observing (for benchmarks of the step itself).
    pub fn advance(&mut self, n: usize) -> Result<(), FullError> {
        let h = self.opts.dt;
        self.params.dt = h;
        for _ in 0..n {
            let t1 = self.t + h;
            self.drive(t1)?;
            if self.opts.gyro == Gyro::Strang {
                self.gyro_kick(0.5 * h);
            }
            self.step_pipeline();
            if self.opts.gyro == Gyro::Strang {
                self.gyro_kick(0.5 * h);
            }
            self.t = t1;
        }
        Ok(())
    }

    /// Runs to t_end, observing at least every [`OBSERVE_FRACTION`] of the fastest rotation time
    /// and keeping `samples` + 1 rows at t_end·i/samples (the step is shortened so that every
    /// sample time is a step end).
    pub fn run(self, t_end: f64, samples: usize) -> Result<FullRun, FullError> {
        self.run_observed(t_end, samples, &|_, _| {})
    }

    /// The steps per sample interval of a run to `t_end` with `samples` intervals, after
    /// checking `t_end` (finite, positive, within the geometry's horizon K/ε) and the run's
    /// total of rapier substeps (at most [`MAX_STEPS`]).
    fn steps_per_sample_checked(&self, t_end: f64, samples: usize) -> Result<usize, FullError> {
        if !(t_end.is_finite() && t_end > 0.0) {
            return Err(FullError::BadOption {
                what: "t_end",
                value: t_end,
            });
        }
        let every = steps_per_sample(t_end, samples, self.opts.dt) as f64;
        let substeps = every * samples as f64 * self.opts.substeps as f64;
        if substeps > MAX_STEPS {
            return Err(FullError::OutOfRange {
                what: "rapier substeps (t_end/dt × substeps)",
                value: substeps,
                max: MAX_STEPS,
            });
        }
        // The geometry is validated on [0, K] only.
        let t_max = self.geometry.horizon() / self.eps;
        if t_end > t_max * (1.0 + 1e-12) {
            return Err(FullError::OutOfRange {
                what: "t_end",
                value: t_end,
                max: t_max,
            });
        }
        Ok(every as usize)
    }

    /// [`run`](Self::run), reporting its progress: `progress(0, n)` once with the number of
    /// steps n, then `progress(k, 0)` about a thousand times with the k steps just taken.
    pub fn run_observed(
        mut self,
        t_end: f64,
        samples: usize,
        progress: StepProgress<'_>,
    ) -> Result<FullRun, FullError> {
        // A whole number of steps per sample interval (the step shortened to fit), so that the
        // rows fall at t_end·i/samples like the reduced model's.
        let samples = samples.max(1);
        let every = self.steps_per_sample_checked(t_end, samples)?;
        let n_steps = every * samples;
        progress(0, n_steps as u64);
        // Reported in about a thousand parts, whatever the number of samples.
        let report = (n_steps / 1000).max(1);
        let (lw0, e0, qb0) = self.totals();
        let g0 = self.principal_g(&lw0, &qb0)?;
        let fr0 = self.frozen(0.0)?;
        let start = classify(&fr0.moments, &g0).ok_or(FullError::OnSeparatrix)?;
        let g0a = [g0.x, g0.y, g0.z];
        let mut rec = Recorder::new(self.eps, &g0a, &fr0, start, None, false);
        let mut rows = Vec::new();
        let mut run = FullRun {
            rows: Vec::new(),
            transitions: Vec::new(),
            start,
            end_domain: start,
            max_lw_drift: 0.0,
            max_kinetic_drift: 0.0,
            max_track_position: 0.0,
            max_track_spin: 0.0,
            steps: 0,
            dt_used: t_end / n_steps as f64,
            rapier_seconds: 0.0,
        };
        rows.push(self.row(&lw0, &lw0, e0, &g0, &fr0));
        let mut g_prev = g0a;
        let mut t_obs = 0.0;
        let mut deferred = 0.0;
        // Observed every `stride` steps (and at every sample): the interval is at most
        // OBSERVE_FRACTION of the fastest rotation time, so E between observations is still
        // located on a straight line to ~(ω Δt)²/8 ≈ 1e-5.
        let stride =
            ((OBSERVE_FRACTION * self.rotation_time / run.dt_used).floor() as usize).max(1);
        for step in 1..=n_steps {
            let t_prev = self.t;
            let t1 = t_end * step as f64 / n_steps as f64;
            let h = t1 - t_prev;
            self.params.dt = h;
            self.drive(t1)?;
            let strang = self.opts.gyro == Gyro::Strang;
            if strang {
                // The trailing half kick of an unobserved step is merged with this leading one
                // (the flow with the attitude frozen is the same over h/2 + h/2).
                self.gyro_kick(deferred + 0.5 * h);
            }
            self.step_pipeline();
            self.t = t1;
            run.steps = step;
            if step % report == 0 {
                progress(report as u64, 0);
            }
            if !(step % stride == 0 || step % every == 0) {
                deferred = if strang { 0.5 * h } else { 0.0 };
                continue;
            }
            if strang {
                self.gyro_kick(0.5 * h);
            }
            deferred = 0.0;
            let (lw, e, qb) = self.totals();
            if !(lw.iter().all(|x| x.is_finite()) && e.is_finite()) {
                return Err(FullError::NotFinite { t: t1 });
            }
            let gp = self.principal_g(&lw, &qb)?;
            let ga = [gp.x, gp.y, gp.z];
            run.max_lw_drift = run.max_lw_drift.max((lw - lw0).norm() / lw0.norm());
            run.max_kinetic_drift = run.max_kinetic_drift.max((e - e0).abs() / e0);
            let (tp, ts) = self.tracking();
            run.max_track_position = run.max_track_position.max(tp);
            run.max_track_spin = run.max_track_spin.max(ts);
            // Transitions: E located on the straight line between observations (≪ a period).
            let geometry = &self.geometry;
            let frozen = |tau: f64| {
                geometry
                    .sample(tau)
                    .map(|s| Frozen::new(s.moments, [s.f.x, s.f.y, s.f.z]))
                    .unwrap_or(fr0)
            };
            let (gp0, gp1, t_prev) = (g_prev, ga, t_obs);
            let mut interp = |t: f64| {
                let a = (t - t_prev) / (t1 - t_prev);
                [
                    gp0[0] + a * (gp1[0] - gp0[0]),
                    gp0[1] + a * (gp1[1] - gp0[1]),
                    gp0[2] + a * (gp1[2] - gp0[2]),
                ]
            };
            rec.end_step(t_prev, t1, &ga, &frozen, &mut interp);
            g_prev = ga;
            t_obs = t1;
            if step % every == 0 {
                let fr = self.frozen(self.eps * t1)?;
                rows.push(self.row(&lw, &lw0, e, &gp, &fr));
            }
        }
        progress((n_steps % report) as u64, 0);
        run.rows = rows;
        run.transitions = rec.transitions;
        run.end_domain = rec.domain;
        run.rapier_seconds = self.rapier_seconds;
        Ok(run)
    }
}
