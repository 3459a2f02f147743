//! The MuJoCo model of a body run with its prescribed motions (feature `mujoco`): the exported
//! MJCF ([`super::mjcf`]) stepped by MuJoCo's RK4, the part joints driven by feed-forward of the
//! generalised force that gives them their prescribed acceleration, at every RK4 stage.
//!
//! The feed-forward: with the mass matrix M and bias forces c of the stage's state
//! (M q̈ + c = the actuator forces, zero on the free base), partitioned into the base's six
//! coordinates b and the part joints' j, the prescribed joint accelerations a = q̈ⱼ(t) fix the
//! base's, q̈_b = −M_bb⁻¹ (c_b + M_bj a), and the joint forces u = M_jb q̈_b + M_jj a + c_j. The
//! joints then integrate their own prescribed acceleration, so they follow the prescribed
//! coordinates to RK4's error on q̈ⱼ(t); the tracking errors are measured at every observation
//! and kept in the rows as the rapier model keeps them. Stiff feedback is not needed (the
//! rotor's torque ∝ the base's angular acceleration is in M_jb q̈_b).

use super::engine::{Data, Model, Stage};
use super::mjcf::{JointKind, Mjcf};
use super::MujocoError;
use crate::body::Body;
use crate::full::{FullRow, FullRun, JointRow, StepProgress, MAX_STEPS, OBSERVE_FRACTION};
use crate::mass_geometry::{GeometryError, MultibodyGeometry};
use crate::reduced::{Frozen, Recorder, TrajectoryRow};
use crate::rigid_body::classify;
use crate::setting::SettingError;
use nalgebra::{DMatrix, DVector, Matrix3, Quaternion, UnitQuaternion, Vector3};

/// A body's MuJoCo model, ready to run from its start.
pub struct MujocoModel {
    mjcf: Mjcf,
    model: Model,
    geometry: MultibodyGeometry,
    eps: f64,
    dt: f64,
    /// The fastest rotation time C/|G| at τ = 0.
    rotation_time: f64,
    /// Per part joint: the scale of its rate error, max |ε φ′| over [0, K] for a rotor (1 if it
    /// never spins); unused for slides (their error is a length).
    rate_scale: Vec<f64>,
}

/// Points of [0, K] at which a rotor's rate is sampled for its scale (as the rapier model).
const RATE_SCALE_POINTS: usize = 1000;

impl MujocoModel {
    /// The MuJoCo model of `body` at ε started from `g0` (principal axes at τ = 0), RK4 at `dt`.
    pub fn new(body: &Body, eps: f64, g0: &Vector3<f64>, dt: f64) -> Result<Self, MujocoError> {
        let mjcf = Mjcf::new(body, eps, g0, dt)?;
        let model = Model::from_xml(&mjcf.xml)?;
        let geometry = MultibodyGeometry::new(body)?;
        let s0 = geometry.sample(0.0)?;
        let horizon = geometry.horizon();
        let rate_scale = mjcf
            .joints
            .iter()
            .map(|j| {
                let m = (0..=RATE_SCALE_POINTS)
                    .map(|i| {
                        let tau = horizon * i as f64 / RATE_SCALE_POINTS as f64;
                        j.state(tau, eps).qdot.abs()
                    })
                    .fold(0.0, f64::max);
                if m > 0.0 {
                    m
                } else {
                    1.0
                }
            })
            .collect();
        Ok(Self {
            rotation_time: s0.moments.c / g0.norm(),
            mjcf,
            model,
            geometry,
            eps,
            dt,
            rate_scale,
        })
    }

    /// The model's MJCF.
    pub fn mjcf(&self) -> &Mjcf {
        &self.mjcf
    }

    /// Runs to `t_end` with `samples` + 1 rows at t_end·i/samples (the step shortened to fit a
    /// whole number of steps per interval, and MuJoCo's timestep set to it), observing every [`OBSERVE_FRACTION`] of the fastest
    /// rotation time for the transitions and the maxima; `progress` as the rapier model's.
    /// `FullRun::rapier_seconds` holds the wall time inside MuJoCo's steps.
    pub fn run(
        &mut self,
        t_end: f64,
        samples: usize,
        progress: StepProgress<'_>,
    ) -> Result<FullRun, MujocoError> {
        let t_max = self.geometry.horizon() / self.eps;
        if !(t_end.is_finite() && t_end > 0.0 && t_end <= t_max * (1.0 + 1e-12)) {
            return Err(MujocoError::from(SettingError::new(
                "t_end",
                t_end,
                "positive and within the body's horizon K/ε",
            )));
        }
        let samples = samples.max(1);
        let every = crate::full::steps_per_sample(t_end, samples, self.dt);
        let n_steps = every * samples;
        if n_steps as f64 > MAX_STEPS {
            return Err(MujocoError::from(SettingError::new(
                "MuJoCo steps (t_end/dt)",
                n_steps as f64,
                "at most 1e10",
            )));
        }
        let dt_used = t_end / n_steps as f64;
        self.model.set_timestep(dt_used);
        let stride =
            ((OBSERVE_FRACTION * self.rotation_time / dt_used).floor() as usize).clamp(1, every);
        // Observations at every multiple of `stride` and at every sample.
        let mut d = Data::new(&self.model)?;
        d.reset_to_key(0)?;
        let mut drive = Feedforward::new(&self.mjcf, self.eps);
        let obs0 = self.observe(&mut d, 0.0)?;
        let fr0 = self.frozen(0.0)?;
        let start = classify(&fr0.moments, &obs0.g).ok_or(MujocoError::OnSeparatrix)?;
        let g0a = [obs0.g.x, obs0.g.y, obs0.g.z];
        let mut rec = Recorder::new(self.eps, &g0a, &fr0, start, None, false);
        let mut run = FullRun {
            rows: vec![self.row(&obs0, &obs0, &fr0)],
            transitions: Vec::new(),
            start,
            end_domain: start,
            max_lw_drift: 0.0,
            max_kinetic_drift: 0.0,
            max_track_position: obs0.track_position,
            max_track_spin: obs0.track_spin,
            max_track_angle: 0.0,
            joint_rows: self.joint_rows(&obs0),
            steps: 0,
            dt_used,
            rapier_seconds: 0.0,
            health: crate::full::Health::default(),
        };
        progress(0, n_steps as u64);
        let (mut g_prev, mut t_prev) = (g0a, 0.0);
        let mut dg_prev = fr0.rate(&g0a, self.eps);
        let mut step = 0;
        let geometry = &self.geometry;
        let frozen = |tau: f64| {
            geometry
                .sample(tau)
                .map(|s| Frozen::new(s.moments, [s.f.x, s.f.y, s.f.z]))
                .unwrap_or(fr0)
        };
        while step < n_steps {
            // Up to the next observation: a multiple of the stride or of a sample interval.
            let next_obs = ((step / stride) + 1) * stride;
            let next_sample = ((step / every) + 1) * every;
            let to = next_obs.min(next_sample).min(n_steps);
            let clock = std::time::Instant::now();
            d.step_driven(to - step, &mut |s: Stage<'_>| drive.control(s))?;
            run.rapier_seconds += clock.elapsed().as_secs_f64();
            progress((to - step) as u64, 0);
            step = to;
            run.steps = step;
            if let Some(e) = drive.failed.take() {
                return Err(e);
            }
            let t1 = d.time();
            let o = self.observe(&mut d, t1)?;
            fold_maxima(&mut run, &o, &obs0);
            let ga = [o.g.x, o.g.y, o.g.z];
            run.health.observe(
                (t1, self.eps * t1),
                (o.lw - obs0.lw).norm() / obs0.lw.norm(),
                (o.g.norm(), obs0.g.norm()),
                (
                    o.kinetic,
                    crate::full::reduced_kinetic(&frozen(self.eps * t1), &ga),
                ),
            );
            let dg = frozen(self.eps * t1).rate(&ga, self.eps);
            let (gp0, gp1, dg0, dg1) = (g_prev, ga, dg_prev, dg);
            let t0 = t_prev;
            // G between the observations: the cubic Hermite interpolant with the rates of the
            // Liouville equation at both ends (an error ∝ h⁴ between observations h apart: at
            // the ensemble step MuJoCo observes every step, and a linear interpolant put the
            // crossings 1.6e-4 time units off at dt = 0.1).
            let mut interp = |t: f64| hermite(t, (t0, t1), (&gp0, &gp1), (&dg0, &dg1));
            rec.end_step(t0, t1, &ga, &frozen, &mut interp);
            g_prev = ga;
            dg_prev = dg;
            t_prev = t1;
            if step % every == 0 {
                let fr = self.frozen(self.eps * t1)?;
                run.rows.push(self.row(&o, &obs0, &fr));
                run.joint_rows.extend(self.joint_rows(&o));
            }
        }
        run.transitions = rec.transitions;
        run.end_domain = rec.domain;
        Ok(run)
    }

    fn frozen(&self, tau: f64) -> Result<Frozen, GeometryError> {
        let s = self.geometry.sample(tau)?;
        Ok(Frozen::new(s.moments, [s.f.x, s.f.y, s.f.z]))
    }

    /// The state now: world angular momentum, G in principal axes, kinetic energy, tracking.
    fn observe(&self, d: &mut Data<'_>, t: f64) -> Result<Observation, MujocoError> {
        let all = d.subtree(0)?;
        let lw = all.angular_momentum;
        let qpos = d.qpos().to_vec();
        let qvel = d.qvel().to_vec();
        if !(lw.iter().all(|x| x.is_finite()) && qpos.iter().all(|x| x.is_finite())) {
            return Err(MujocoError::NotFinite { t });
        }
        let nv = qvel.len();
        let m = DMatrix::from_row_slice(nv, nv, &d.mass_matrix());
        let v = DVector::from_vec(qvel.clone());
        let kinetic = 0.5 * v.dot(&(&m * &v));
        let qb =
            UnitQuaternion::from_quaternion(Quaternion::new(qpos[3], qpos[4], qpos[5], qpos[6]))
                .to_rotation_matrix()
                .into_inner();
        let tau = self.eps * t;
        let axes = self
            .geometry
            .sample(tau)?
            .frame
            .map_or_else(Matrix3::identity, |f| f.axes);
        let g = (qb * axes).transpose() * lw;
        let (mut track_position, mut track_spin) = (0.0_f64, 0.0_f64);
        let mut links = Vec::new();
        for (i, j) in self.mjcf.joints.iter().enumerate() {
            let want = j.state(tau, self.eps);
            let (qa, va) = (j.qpos_adr, j.dof_adr);
            if j.is_rotor() {
                track_spin = track_spin.max((qvel[va] - want.qdot).abs() / self.rate_scale[i]);
                continue;
            }
            // (position error, angle error) of the joint's coordinate.
            let err = match j.kind {
                JointKind::Slide => ((qpos[qa] - want.q).abs(), 0.0),
                JointKind::Hinge => (0.0, wrapped(qpos[qa] - want.q).abs()),
                JointKind::Ball => {
                    let got = UnitQuaternion::from_quaternion(Quaternion::new(
                        qpos[qa],
                        qpos[qa + 1],
                        qpos[qa + 2],
                        qpos[qa + 3],
                    ));
                    let w = j.qpos(tau);
                    let want =
                        UnitQuaternion::from_quaternion(Quaternion::new(w[0], w[1], w[2], w[3]));
                    (0.0, want.angle_to(&got))
                }
            };
            track_position = track_position.max(err.0);
            if let Some(l) = j.link {
                links.push((l, err.0, err.1));
            }
        }
        Ok(Observation {
            t,
            lw,
            g,
            kinetic,
            track_position,
            track_spin,
            links,
        })
    }

    /// The joint rows of the link joints in the observation `o`.
    fn joint_rows(&self, o: &Observation) -> Vec<JointRow> {
        o.links
            .iter()
            .map(|&(l, p, a)| JointRow {
                t: o.t,
                tau: self.eps * o.t,
                link: self.geometry.link_name(l).to_owned(),
                joint: self.geometry.links()[l].motion.kind(),
                position_error: p,
                angle_error: a,
            })
            .collect()
    }

    fn row(&self, o: &Observation, o0: &Observation, fr: &Frozen) -> FullRow {
        let tr = TrajectoryRow::new(o.t, self.eps * o.t, &[o.g.x, o.g.y, o.g.z], fr);
        FullRow::observed(
            &tr,
            &o.lw,
            &o0.lw,
            o.kinetic,
            o.track_position,
            o.track_spin,
        )
    }
}

/// One observation of the MuJoCo state.
struct Observation {
    t: f64,
    lw: Vector3<f64>,
    g: Vector3<f64>,
    kinetic: f64,
    track_position: f64,
    track_spin: f64,
    /// Per link joint: (link, position error, angle error) of its coordinate.
    links: Vec<(usize, f64, f64)>,
}

/// An angle difference taken into (−π, π].
fn wrapped(a: f64) -> f64 {
    let two_pi = std::f64::consts::TAU;
    a - two_pi * (a / two_pi).round()
}

/// The feed-forward of the prescribed motions at each stage (module docs).
struct Feedforward<'a> {
    mjcf: &'a Mjcf,
    eps: f64,
    failed: Option<MujocoError>,
}

impl<'a> Feedforward<'a> {
    fn new(mjcf: &'a Mjcf, eps: f64) -> Self {
        Self {
            mjcf,
            eps,
            failed: None,
        }
    }

    fn control(&mut self, s: Stage<'_>) {
        let tau = self.eps * s.time;
        let a = DVector::from_vec(
            self.mjcf
                .joints
                .iter()
                .flat_map(|j| j.rates(tau, self.eps).1)
                .collect(),
        );
        let nj = a.len();
        let nv = 6 + nj;
        let m = DMatrix::from_row_slice(nv, nv, s.mass);
        let c = DVector::from_column_slice(s.bias);
        let m_bb = m.view((0, 0), (6, 6)).into_owned();
        let m_bj = m.view((0, 6), (6, nj));
        let m_jb = m.view((6, 0), (nj, 6));
        let m_jj = m.view((6, 6), (nj, nj));
        let rhs = -(c.rows(0, 6) + m_bj * &a);
        let Some(acc_b) = m_bb.cholesky().map(|ch| ch.solve(&rhs)) else {
            self.failed.get_or_insert(MujocoError::Engine {
                call: "feed-forward",
                message: format!(
                    "the base's mass matrix is not positive definite at t = {}",
                    s.time
                ),
            });
            return;
        };
        let u = m_jb * acc_b + m_jj * &a + c.rows(6, nj);
        s.ctrl.copy_from_slice(u.as_slice());
    }
}

/// The maxima of a run's drifts and tracking errors with the observation `o` folded in
/// (`obs0` the observation at t = 0).
fn fold_maxima(run: &mut FullRun, o: &Observation, obs0: &Observation) {
    run.max_lw_drift = run
        .max_lw_drift
        .max((o.lw - obs0.lw).norm() / obs0.lw.norm());
    run.max_kinetic_drift = run
        .max_kinetic_drift
        .max((o.kinetic - obs0.kinetic).abs() / obs0.kinetic);
    run.max_track_position = run.max_track_position.max(o.track_position);
    run.max_track_spin = run.max_track_spin.max(o.track_spin);
    run.max_track_angle = o
        .links
        .iter()
        .map(|l| l.2)
        .fold(run.max_track_angle, f64::max);
}

/// G at `t` in [t0, t1] by the cubic Hermite interpolant through the values `g` and the rates
/// `dg` at both ends.
fn hermite(
    t: f64,
    (t0, t1): (f64, f64),
    (gp0, gp1): (&[f64; 3], &[f64; 3]),
    (dg0, dg1): (&[f64; 3], &[f64; 3]),
) -> [f64; 3] {
    let h = t1 - t0;
    let a = (t - t0) / h;
    let (a2, a3) = (a * a, a * a * a);
    let (h00, h10, h01, h11) = (
        2.0 * a3 - 3.0 * a2 + 1.0,
        a3 - 2.0 * a2 + a,
        -2.0 * a3 + 3.0 * a2,
        a3 - a2,
    );
    std::array::from_fn(|k| h00 * gp0[k] + h10 * h * dg0[k] + h01 * gp1[k] + h11 * h * dg1[k])
}
