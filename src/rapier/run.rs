//! The run loop of the rapier model: rapier's step with the joints driven and the gyroscopic
//! kicks around it, observed at a fixed fraction of the fastest rotation time.

use super::{Gyro, RapierError, RapierModel};
use crate::full::{steps_per_sample, FullRow, FullRun, StepProgress, MAX_STEPS, OBSERVE_FRACTION};
use crate::reduced::{Frozen, Recorder};
use crate::rigid_body::classify;
use crate::setting::SettingError;
use rapier3d_f64::math::Vector;

impl RapierModel {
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

    /// rapier's substeps per step.
    pub fn substeps(&self) -> usize {
        self.opts.substeps
    }

    /// The stiffness of the links' motors: the one asked, capped by the drive criterion
    /// ([`super::link_stiffness`]).
    pub fn link_motor_stiffness(&self) -> f64 {
        self.opts.link_motor_stiffness
    }

    /// Wall time spent inside rapier's step so far, seconds (the rest of a run's time is our
    /// driving and observation).
    pub fn rapier_seconds(&self) -> f64 {
        self.rapier_seconds
    }

    /// Advances `n` steps of dt with the motors driven and the gyroscopic kicks applied, without
    /// observing (for benchmarks of the step itself).
    pub fn advance(&mut self, n: usize) -> Result<(), RapierError> {
        let h = self.opts.dt;
        self.params.dt = h;
        let strang = self.opts.gyro == Gyro::Strang;
        for _ in 0..n {
            let t1 = self.t + h;
            self.drive(t1)?;
            for sys in 0..self.systems.len() {
                if strang {
                    self.gyro_kick(sys, 0.5 * h);
                }
            }
            self.step_pipeline();
            for sys in 0..self.systems.len() {
                if strang {
                    self.gyro_kick(sys, 0.5 * h);
                }
            }
            self.t = t1;
        }
        Ok(())
    }

    /// Runs to t_end, observing at least every [`OBSERVE_FRACTION`] of the fastest rotation time
    /// and keeping `samples` + 1 rows at t_end·i/samples (the step is shortened so that every
    /// sample time is a step end).
    pub fn run(self, t_end: f64, samples: usize) -> Result<FullRun, RapierError> {
        self.run_observed(t_end, samples, &|_, _| {})
    }

    /// The steps per sample interval of a run to `t_end` with `samples` intervals, after
    /// checking `t_end` (finite, positive, within the geometry's horizon K/ε) and the run's
    /// total of rapier substeps (at most [`MAX_STEPS`]).
    fn steps_per_sample_checked(&self, t_end: f64, samples: usize) -> Result<usize, RapierError> {
        if !(t_end.is_finite() && t_end > 0.0) {
            return Err(RapierError::from(SettingError::new(
                "t_end",
                t_end,
                "must be finite and positive",
            )));
        }
        let every = steps_per_sample(t_end, samples, self.opts.dt) as f64;
        let substeps = every * samples as f64 * self.opts.substeps as f64;
        if substeps > MAX_STEPS {
            return Err(RapierError::from(SettingError::new(
                "rapier substeps (t_end/dt × substeps)",
                crate::text::short(substeps),
                format!("exceeds its limit {}", crate::text::short(MAX_STEPS)),
            )));
        }
        // The geometry is validated on [0, K] only.
        let t_max = self.geometry.horizon() / self.eps;
        if t_end > t_max * (1.0 + 1e-12) {
            return Err(RapierError::from(SettingError::new(
                "t_end",
                crate::text::short(t_end),
                format!("exceeds its limit {}", crate::text::short(t_max)),
            )));
        }
        Ok(every as usize)
    }

    /// [`run`](Self::run), reporting its progress: `progress(0, n)` once with the number of
    /// steps n, then `progress(k, 0)` about a thousand times with the k steps just taken.
    pub fn run_observed(
        self,
        t_end: f64,
        samples: usize,
        progress: StepProgress<'_>,
    ) -> Result<FullRun, RapierError> {
        if self.systems.len() != 1 {
            return Err(RapierError::Incompatible(
                "a world of several copies runs with run_batch",
            ));
        }
        self.run_batch(t_end, samples, progress)?
            .pop()
            .unwrap_or(Err(RapierError::Incompatible("the world has no copy")))
    }

    /// Runs every copy of the body to t_end as [`run_observed`](Self::run_observed) runs one:
    /// the run of each copy, in the order of the starts, each the same bits as alone. A copy
    /// that fails (not finite, on a separatrix) has its error and is no longer kicked or
    /// observed; the others go on. The error of the whole call is one of the world (options,
    /// the geometry's horizon). Each run's `rapier_seconds` is its share of the world's.
    pub fn run_batch(
        mut self,
        t_end: f64,
        samples: usize,
        progress: StepProgress<'_>,
    ) -> Result<Vec<Result<FullRun, RapierError>>, RapierError> {
        // A whole number of steps per sample interval (the step shortened to fit), so that the
        // rows fall at t_end·i/samples like the reduced model's.
        let samples = samples.max(1);
        let every = self.steps_per_sample_checked(t_end, samples)?;
        let n_steps = every * samples;
        progress(0, n_steps as u64);
        // Reported in about a thousand parts, whatever the number of samples.
        let report = (n_steps / 1000).max(1);
        let dt_used = t_end / n_steps as f64;
        let mut obs: Vec<Result<Observer, RapierError>> = (0..self.systems.len())
            .map(|sys| Observer::new(&self, sys, dt_used))
            .collect();
        let strang = self.opts.gyro == Gyro::Strang;
        for step in 1..=n_steps {
            let t_prev = self.t;
            let t1 = t_end * step as f64 / n_steps as f64;
            let h = t1 - t_prev;
            self.params.dt = h;
            self.drive(t1)?;
            if strang {
                for (sys, o) in obs.iter().enumerate() {
                    if let Ok(o) = o {
                        // The trailing half kick of an unobserved step is merged with this
                        // leading one (the flow with the attitude frozen is the same over
                        // h/2 + h/2).
                        self.gyro_kick(sys, o.deferred + 0.5 * h);
                    }
                }
            }
            self.step_pipeline();
            self.t = t1;
            if step % report == 0 {
                progress(report as u64, 0);
            }
            for (sys, slot) in obs.iter_mut().enumerate() {
                let Ok(o) = slot else { continue };
                o.run.steps = step;
                if !(step % o.stride == 0 || step % every == 0) {
                    o.deferred = if strang { 0.5 * h } else { 0.0 };
                    continue;
                }
                if strang {
                    self.gyro_kick(sys, 0.5 * h);
                }
                o.deferred = 0.0;
                if let Err(e) = o.observe(&self, sys, step % every == 0) {
                    *slot = Err(e);
                }
            }
        }
        progress((n_steps % report) as u64, 0);
        let share = self.rapier_seconds / self.systems.len() as f64;
        Ok(obs
            .into_iter()
            .map(|o| {
                o.map(|o| {
                    let mut run = o.run;
                    run.rows = o.rows;
                    run.transitions = o.rec.transitions;
                    run.end_domain = o.rec.domain;
                    run.rapier_seconds = share;
                    run
                })
            })
            .collect())
    }
}

/// What a run keeps of one copy of the body between its observations.
struct Observer {
    rec: Recorder,
    rows: Vec<FullRow>,
    run: FullRun,
    lw0: nalgebra::Vector3<f64>,
    /// |G| at t = 0.
    g_norm0: f64,
    e0: f64,
    fr0: crate::reduced::Frozen,
    g_prev: [f64; 3],
    t_obs: f64,
    /// The half kick left over from the last step (unobserved steps merge it with the next).
    deferred: f64,
    /// Observed every `stride` steps (and at every sample): the interval is at most
    /// OBSERVE_FRACTION of the fastest rotation time, so E between observations is still
    /// located on a straight line to ~(ω Δt)²/8 ≈ 1e-5.
    stride: usize,
}

impl Observer {
    /// The observer of copy `sys` at t = 0, with its first row.
    fn new(m: &RapierModel, sys: usize, dt_used: f64) -> Result<Self, RapierError> {
        let (lw0, e0, qb0) = m.totals(sys);
        let g0 = m.principal_g(&lw0, &qb0)?;
        let fr0 = m.frozen(0.0)?;
        let start = classify(&fr0.moments, &g0).ok_or(RapierError::OnSeparatrix)?;
        let g0a = [g0.x, g0.y, g0.z];
        let rec = Recorder::new(m.eps, &g0a, &fr0, start, None, false);
        let links = m.link_errors(sys);
        let track = m.tracking(sys, &links);
        let rows = vec![m.row(track, &lw0, &lw0, e0, &g0, &fr0)];
        let joint_rows = m.joint_rows(&links, sys);
        Ok(Observer {
            rec,
            rows,
            run: FullRun {
                rows: Vec::new(),
                transitions: Vec::new(),
                start,
                end_domain: start,
                max_lw_drift: 0.0,
                max_kinetic_drift: 0.0,
                max_track_position: 0.0,
                max_track_spin: 0.0,
                max_track_angle: 0.0,
                joint_rows,
                steps: 0,
                dt_used,
                rapier_seconds: 0.0,
                health: crate::full::Health::default(),
            },
            lw0,
            g_norm0: g0.norm(),
            e0,
            fr0,
            g_prev: g0a,
            t_obs: 0.0,
            deferred: 0.0,
            stride: ((OBSERVE_FRACTION * m.systems[sys].rotation_time / dt_used).floor() as usize)
                .max(1),
        })
    }

    /// Observes copy `sys` of `m` now (its kicks done), with a row if `sample`.
    fn observe(&mut self, m: &RapierModel, sys: usize, sample: bool) -> Result<(), RapierError> {
        let t1 = m.t;
        let (lw, e, qb) = m.totals(sys);
        if !(lw.iter().all(|x| x.is_finite()) && e.is_finite()) {
            return Err(RapierError::NotFinite { t: t1 });
        }
        let gp = m.principal_g(&lw, &qb)?;
        let ga = [gp.x, gp.y, gp.z];
        let run = &mut self.run;
        run.max_lw_drift = run
            .max_lw_drift
            .max((lw - self.lw0).norm() / self.lw0.norm());
        run.max_kinetic_drift = run.max_kinetic_drift.max((e - self.e0).abs() / self.e0);
        let links = m.link_errors(sys);
        let (tp, ts) = m.tracking(sys, &links);
        run.max_track_position = run.max_track_position.max(tp);
        run.max_track_spin = run.max_track_spin.max(ts);
        run.max_track_angle = links
            .iter()
            .map(|e| e.1)
            .fold(run.max_track_angle, f64::max);
        // Transitions: E located on the straight line between observations (≪ a period).
        let geometry = &m.geometry;
        let fr0 = self.fr0;
        let frozen = |tau: f64| {
            geometry
                .sample(tau)
                .map(|s| Frozen::new(s.moments, [s.f.x, s.f.y, s.f.z]))
                .unwrap_or(fr0)
        };
        let tau1 = m.eps * t1;
        run.health.observe(
            (t1, tau1),
            (lw - self.lw0).norm() / self.lw0.norm(),
            (gp.norm(), self.g_norm0),
            (e, crate::full::reduced_kinetic(&frozen(tau1), &ga)),
        );
        let (gp0, gp1, t_prev) = (self.g_prev, ga, self.t_obs);
        let mut interp = |t: f64| {
            let a = (t - t_prev) / (t1 - t_prev);
            [
                gp0[0] + a * (gp1[0] - gp0[0]),
                gp0[1] + a * (gp1[1] - gp0[1]),
                gp0[2] + a * (gp1[2] - gp0[2]),
            ]
        };
        self.rec.end_step(t_prev, t1, &ga, &frozen, &mut interp);
        self.g_prev = ga;
        self.t_obs = t1;
        if sample {
            let fr = m.frozen(m.eps * t1)?;
            self.rows.push(m.row((tp, ts), &lw, &self.lw0, e, &gp, &fr));
            self.run.joint_rows.extend(m.joint_rows(&links, sys));
        }
        Ok(())
    }
}
