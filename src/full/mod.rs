//! The full model: the body as free-floating rapier rigid bodies (double precision) linked by
//! joints that impose the prescribed motions, and the observation of its angular momentum.
//!
//! ## Model
//! - The base is a dynamic body with the base's mass properties (no collider; mass properties
//!   given explicitly). Point masses are dynamic balls on prismatic joints (line paths) or on
//!   generic joints with the three rotations locked (3-D paths), whose linear motors track
//!   r(τ) in base axes; rotors are dynamic bodies on revolute joints whose velocity motor
//!   tracks the spin rate ε φ′(τ) (a position target would wrap at ±π; the rotor is
//!   axisymmetric, so only its rate enters the dynamics).
//! - Zero gravity, no colliders (no contacts), sleeping off, every damping zero, gyroscopic
//!   forces on, fast rotation allowed; rapier's joint "stabilization" pass is off
//!   (`num_internal_stabilization_iterations = 0`), which measured 13–240× smaller angular
//!   momentum leaks with impulse joints (see the README).
//! - The world frame is the principal frame at t = 0 and the system centre of mass sits at the
//!   world origin at rest: the base turns at ω = I⁻¹(G − εh) (base axes) and every part moves
//!   with the base's velocity field plus its prescribed relative velocity, so the full and the
//!   reduced model start from the same G in principal axes.
//!
//! ## Observation
//! At every step: the total angular momentum about the system centre of mass in world axes,
//! in body principal axes (G = (Q_b R(τ))ᵀ L_world with Q_b the base's attitude and R(τ) the
//! principal axes in base axes), the kinetic energy, the tracking error of every joint and the
//! drift of the world angular momentum.
//!
//! ## Traps measured on rapier3d-f64 0.36.1 (prototype, this project's first session)
//! - `num_solver_iterations` is the number of substeps h = dt/n; every error below scales with h.
//! - The gyroscopic update is an explicit Euler step of the body-frame L renormalised to |L|
//!   (`gyroscopic_corrected_angvel`): |L| is kept, but a free body's energy drifts linearly, by
//!   h²·½|u|²[û·I⁻¹û − L̂·I⁻¹L̂] per substep with u = L × ω, always towards the separatrix, and G
//!   drifts in phase (first order in h). This limits rapier-vs-reduced agreement over long runs.
//! - `num_internal_stabilization_iterations` (default 1) leaks angular momentum through impulse
//!   joints: 0 cut the leak 13–240×.
//! - Mass properties given with `additional_mass_properties` are folded in only at the first
//!   step: step once with dt = 0 before observing.
//! - parry's `MassProperties::with_inertia_matrix` takes glam eigenvectors that are not
//!   orthonormal for an axisymmetric tensor and builds a wrong principal rotation: compute the
//!   principal frame elsewhere (here: `mass_props`, with nalgebra).
//! - Multibody joints: a default damping of 0.1 on free DOFs, re-applied by every insert (zero
//!   it after all inserts); their gyroscopic terms are always semi-implicit (dissipative);
//!   kinematic links do not push back on the root (apply the reaction by hand); link body
//!   velocities lag one substep (read Jacobian × q̇).
//! - Angular speed is capped at (π/4)/dt per step without `allow_fast_rotation`; linear speed at
//!   `normalized_max_linear_velocity`.
//!
//! ## References
//! - rapier 0.36 source: `dynamics/rigid_body.rs` (`gyroscopic_corrected_angvel`),
//!   `dynamics/integration_parameters.rs`; `shared/physics.md` (measured traps).

use crate::body::{Body, Kind, PathSpec};
use crate::error::GeometryError;
use crate::geometry::{path_state, rotor_inertia, MultibodyGeometry};
use crate::reduced::{Frozen, Recorder, TrajectoryRow, Transition};
use crate::theory::portrait::{classify, Domain};
use nalgebra::{Matrix3, Vector3};
use rapier3d_f64::math::{Matrix, Pose, Rotation, Vector};
use rapier3d_f64::prelude::*;

/// Failures of the full model.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FullError {
    /// The abstract kind has no parts to simulate.
    #[error("the full (rapier) model needs a base and parts: an abstract body gives A(τ), B(τ), C(τ), f(τ) only (use the reduced model)")]
    AbstractBody,
    /// Mass geometry.
    #[error(transparent)]
    Geometry(#[from] GeometryError),
    /// An option out of range.
    #[error("{what} = {value} must be finite and positive")]
    BadOption {
        /// Option name.
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// An option above its limit.
    #[error("{what} = {value:e} exceeds its limit {max:e}")]
    OutOfRange {
        /// Option name.
        what: &'static str,
        /// Its value.
        value: f64,
        /// The limit.
        max: f64,
    },
    /// The start lies on a separatrix.
    #[error("initial point lies on a separatrix")]
    OnSeparatrix,
    /// The simulation produced a non-finite state.
    #[error("rapier state not finite at t = {t}")]
    NotFinite {
        /// Time.
        t: f64,
    },
}

/// Settings of the rapier model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FullOptions {
    /// Time step.
    pub dt: f64,
    /// rapier substeps per step (`num_solver_iterations`).
    pub substeps: usize,
    /// Stiffness of the linear position motors (per unit mass: rapier's motors are
    /// acceleration-based by default).
    pub motor_stiffness: f64,
    /// Damping of the linear position motors.
    pub motor_damping: f64,
    /// Gain of the rotors' velocity motors: at 1e3 the spin rate lagged its target by 1.1%
    /// (rotor_case1), which made G differ from the reduced model by 3e-4 over 50 time units; 1e5
    /// gave 1.1e-4 and 1e7 1.3e-6 of the rate.
    pub rotor_gain: f64,
    /// How the gyroscopic term is integrated.
    pub gyro: Gyro,
}

/// Treatment of the gyroscopic term ω × Iω of every body.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, clap::ValueEnum)]
pub enum Gyro {
    /// rapier's own: an explicit Euler step of the body-frame L per substep, renormalised to |L|
    /// (first order; the energy drifts towards the separatrix).
    Rapier,
    /// A symmetric splitting around each rapier step (rapier's gyroscopic forces off): the
    /// rotation with constant ω and the joint impulses are rapier's step; half a step before
    /// and after it, each body's body-frame L evolves by its own Euler equations
    /// dL/dt = L × I⁻¹L with the attitude frozen (the two vector fields sum to the exact one),
    /// integrated by the 4th-order Lie–Poisson splitting of the reduced model. On a single
    /// rigid body it removes rapier's gyroscopic error (2.7e-12 of |G| over T = 20 against
    /// 2.2e-5); with joints the first-order coupling of rapier's step dominates, and at the
    /// default 16 substeps it is no better than `rapier` (measured 1.6e-2 vs 1.1e-2 of |G| over
    /// T = 200 on the symmetric body; 4.8e-4 vs 3.6e-3 at 1 substep of 6.25e-5).
    Strang,
}

/// Default time step.
pub const DEFAULT_DT: f64 = 1e-3;

/// Largest number of rapier substeps per step accepted.
pub const MAX_SUBSTEPS: usize = 1024;

/// Largest number of rapier substeps of one run (steps × substeps; 10¹⁰ take ~3 hours here): a
/// guard against a run that would not end.
pub const MAX_SUBSTEP_COUNT: f64 = 1e10;

/// Largest time step accepted, in units of the fastest rotation time C/|G|.
pub const MAX_DT_FRACTION: f64 = 0.05;
/// Default substeps: the prototype measured a tenfold lower energy error at 16 than at 4 for
/// impulse joints, at 25% lower speed.
pub const DEFAULT_SUBSTEPS: usize = 16;

impl Default for FullOptions {
    fn default() -> Self {
        Self {
            dt: DEFAULT_DT,
            substeps: DEFAULT_SUBSTEPS,
            motor_stiffness: 1e6,
            motor_damping: 1e3,
            rotor_gain: 1e6,
            gyro: Gyro::Rapier,
        }
    }
}

fn g(v: &Vector3<f64>) -> Vector {
    Vector::new(v.x, v.y, v.z)
}

fn n(v: Vector) -> Vector3<f64> {
    Vector3::new(v.x, v.y, v.z)
}

fn gm(m: &Matrix3<f64>) -> Matrix {
    Matrix::from_cols(
        g(&m.column(0).into_owned()),
        g(&m.column(1).into_owned()),
        g(&m.column(2).into_owned()),
    )
}

fn nm(m: &Matrix) -> Matrix3<f64> {
    Matrix3::from_columns(&[n(m.x_axis), n(m.y_axis), n(m.z_axis)])
}

/// How a point mass is held: a prismatic joint (line path) or a generic joint with its
/// rotations locked (3-D path).
enum PointJoint {
    Line,
    Curve,
}

struct PointPart {
    body: RigidBodyHandle,
    joint: ImpulseJointHandle,
    kind: PointJoint,
    path: PathSpec,
}

struct RotorPart {
    body: RigidBodyHandle,
    joint: ImpulseJointHandle,
    axis: Vector3<f64>,
    spin: crate::body::Profile,
    /// max |ε φ′| over [0, K] (1 if the rotor never spins): the scale of its tracking error.
    rate_scale: f64,
}

/// One observation of the rapier system.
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

/// The result of a rapier run.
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
    /// Steps taken.
    pub steps: usize,
    /// The step actually used: t_end/steps (≤ the dt asked for, so that samples fall on steps).
    pub dt_used: f64,
    /// Wall time spent inside rapier's step, seconds.
    pub rapier_seconds: f64,
}

/// The rapier world of one body.
pub struct FullModel {
    geometry: MultibodyGeometry,
    eps: f64,
    opts: FullOptions,
    pipeline: PhysicsPipeline,
    params: IntegrationParameters,
    islands: IslandManager,
    broad_phase: DefaultBroadPhase,
    narrow_phase: NarrowPhase,
    bodies: RigidBodySet,
    colliders: ColliderSet,
    impulse_joints: ImpulseJointSet,
    multibody_joints: MultibodyJointSet,
    soft_bodies: SoftBodySet,
    ccd: CCDSolver,
    base: RigidBodyHandle,
    points: Vec<PointPart>,
    rotors: Vec<RotorPart>,
    t: f64,
    /// Wall time spent inside rapier's `PhysicsPipeline::step`, seconds.
    rapier_seconds: f64,
}

/// Mass properties from an inertia tensor about the centre `center` (body frame), with the
/// principal frame computed here: parry's `with_inertia_matrix` takes glam's eigenvectors, which
/// are not orthonormal for a degenerate (axisymmetric) tensor, and then builds a wrong rotation.
fn mass_props(center: &Vector3<f64>, mass: f64, inertia: &Matrix3<f64>) -> MassProperties {
    let eig = nalgebra::SymmetricEigen::new(*inertia);
    let mut v = eig.eigenvectors;
    let mut vals = eig.eigenvalues;
    if v.determinant() < 0.0 {
        v.swap_columns(1, 2);
        vals.swap_rows(1, 2);
    }
    let frame = Rotation::from_mat3(&gm(&v)).normalize();
    MassProperties::with_principal_inertia_frame(g(center), mass, g(&vals), frame)
}

/// A dynamic body with no collider, explicit mass properties and every silent default off.
fn free_body(
    mp: MassProperties,
    pose: Pose,
    linvel: Vector,
    angvel: Vector,
    rapier_gyro: bool,
) -> RigidBody {
    RigidBodyBuilder::dynamic()
        .pose(pose)
        .additional_mass_properties(mp)
        .can_sleep(false)
        .linear_damping(0.0)
        .angular_damping(0.0)
        .gyroscopic_forces_enabled(rapier_gyro)
        .allow_fast_rotation(true)
        .linvel(linvel)
        .angvel(angvel)
        .build()
}

impl FullModel {
    /// Builds the rapier model of `body` at ε, starting from `g0` (principal axes at τ = 0).
    pub fn new(
        body: &Body,
        eps: f64,
        g0: &Vector3<f64>,
        opts: FullOptions,
    ) -> Result<Self, FullError> {
        if body.kind == Kind::Abstract {
            return Err(FullError::AbstractBody);
        }
        for (what, value) in [
            ("dt", opts.dt),
            ("motor_stiffness", opts.motor_stiffness),
            ("motor_damping", opts.motor_damping),
            ("rotor_gain", opts.rotor_gain),
            ("eps", eps),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(FullError::BadOption { what, value });
            }
        }
        if opts.substeps == 0 {
            return Err(FullError::BadOption {
                what: "substeps",
                value: 0.0,
            });
        }
        if opts.substeps > MAX_SUBSTEPS {
            return Err(FullError::OutOfRange {
                what: "substeps",
                value: opts.substeps as f64,
                max: MAX_SUBSTEPS as f64,
            });
        }
        let geometry = MultibodyGeometry::new(body)?;
        let s0 = geometry.sample(0.0)?;
        let max_dt = MAX_DT_FRACTION * s0.moments.c / g0.norm();
        if opts.dt > max_dt {
            return Err(FullError::OutOfRange {
                what: "dt",
                value: opts.dt,
                max: max_dt,
            });
        }
        let fr = s0.frame.ok_or(FullError::AbstractBody)?;
        // World = principal frame at t = 0: base attitude Q = Rᵀ; system COM at the origin.
        let q = fr.axes.transpose();
        let rot = Rotation::from_mat3(&gm(&q)).normalize();
        let x_base = -(q * fr.com);
        let g_base = fr.axes * g0;
        let inv =
            fr.inertia
                .try_inverse()
                .ok_or(FullError::Geometry(GeometryError::NotFinite {
                    what: "inverse inertia".to_owned(),
                    tau: 0.0,
                }))?;
        let omega = q * (inv * (g_base - fr.h * eps));
        // Base-origin velocity with zero total momentum: v_o = ω × (x_o − c) − ε Q c'.
        let v_origin = omega.cross(&x_base) - q * fr.d_com * eps;
        let field = |x: &Vector3<f64>| v_origin + omega.cross(&(x - x_base));

        let params = IntegrationParameters {
            dt: opts.dt,
            num_solver_iterations: opts.substeps,
            num_internal_stabilization_iterations: 0,
            ..IntegrationParameters::default()
        };
        let mut bodies = RigidBodySet::new();
        let mut impulse_joints = ImpulseJointSet::new();

        let bm = crate::geometry::base_mass(&body.spec).ok_or(FullError::AbstractBody)?;
        let base_com_world = x_base + q * bm.center;
        let rapier_gyro = opts.gyro == Gyro::Rapier;
        let base = bodies.insert(free_body(
            mass_props(&bm.center, bm.mass, &bm.inertia),
            Pose::from_parts(g(&x_base), rot),
            g(&field(&base_com_world)),
            g(&omega),
            rapier_gyro,
        ));
        let mut points = Vec::new();
        for p in &body.spec.point_mass {
            let st = path_state(&p.path, 0.0);
            let x = x_base + q * st.r;
            let v = field(&x) + q * st.dr * eps;
            let ball = 0.4 * p.mass * p.radius * p.radius;
            let h = bodies.insert(free_body(
                MassProperties::new(Vector::ZERO, p.mass, Vector::splat(ball)),
                Pose::from_parts(g(&x), rot),
                g(&v),
                g(&omega),
                rapier_gyro,
            ));
            let (joint, kind) = match &p.path {
                PathSpec::Line {
                    offset,
                    direction,
                    s,
                } => {
                    let axis = crate::body::unit_vector(direction).unwrap_or_else(Vector3::x);
                    let s0 = s.sample(0.0);
                    let j = PrismaticJointBuilder::new(g(&axis))
                        .local_anchor1(g(&Vector3::from(*offset)))
                        .local_anchor2(Vector::ZERO)
                        .contacts_enabled(false)
                        .set_motor(
                            s0.value,
                            s0.d1 * eps,
                            opts.motor_stiffness,
                            opts.motor_damping,
                        )
                        .build();
                    (j.into(), PointJoint::Line)
                }
                PathSpec::Curve { .. } => {
                    let mut j = GenericJointBuilder::new(JointAxesMask::ANG_AXES)
                        .contacts_enabled(false)
                        .build();
                    for (axis, k) in [
                        (JointAxis::LinX, 0),
                        (JointAxis::LinY, 1),
                        (JointAxis::LinZ, 2),
                    ] {
                        j.set_motor(
                            axis,
                            st.r[k],
                            st.dr[k] * eps,
                            opts.motor_stiffness,
                            opts.motor_damping,
                        );
                    }
                    (j, PointJoint::Curve)
                }
            };
            let jh = impulse_joints.insert(base, h, joint, true);
            points.push(PointPart {
                body: h,
                joint: jh,
                kind,
                path: p.path.clone(),
            });
        }
        let mut rotors = Vec::new();
        for r in &body.spec.rotor {
            let axis = crate::body::unit_vector(&r.axis).unwrap_or_else(Vector3::y);
            let (ja, jt) = rotor_inertia(r.mass, r.radius, r.inner_radius, r.half_length);
            // Local frame of the rotor body = base frame: inertia axisymmetric about `axis`.
            let inertia = Matrix3::identity() * jt + axis * axis.transpose() * (ja - jt);
            let pos = Vector3::from(r.position);
            let x = x_base + q * pos;
            let rate = r.spin.sample(0.0).d1 * eps;
            let h = bodies.insert(free_body(
                mass_props(&Vector3::zeros(), r.mass, &inertia),
                Pose::from_parts(g(&x), rot),
                g(&field(&x)),
                g(&(omega + q * axis * rate)),
                rapier_gyro,
            ));
            let j = RevoluteJointBuilder::new(g(&axis))
                .local_anchor1(g(&pos))
                .local_anchor2(Vector::ZERO)
                .contacts_enabled(false)
                .motor_velocity(rate, opts.rotor_gain)
                .build();
            let jh = impulse_joints.insert(base, h, j, true);
            let k = body.spec.experiment.horizon;
            let rate_scale = (0..=256)
                .map(|i| (r.spin.sample(k * i as f64 / 256.0).d1 * eps).abs())
                .fold(0.0, f64::max);
            rotors.push(RotorPart {
                body: h,
                joint: jh,
                axis,
                spin: r.spin.clone(),
                rate_scale: if rate_scale > 0.0 { rate_scale } else { 1.0 },
            });
        }
        let mut model = Self {
            geometry,
            eps,
            opts,
            pipeline: PhysicsPipeline::new(),
            params,
            islands: IslandManager::new(),
            broad_phase: DefaultBroadPhase::default(),
            narrow_phase: NarrowPhase::new(),
            bodies,
            colliders: ColliderSet::new(),
            impulse_joints,
            multibody_joints: MultibodyJointSet::new(),
            soft_bodies: SoftBodySet::new(),
            ccd: CCDSolver::new(),
            base,
            points,
            rotors,
            t: 0.0,
            rapier_seconds: 0.0,
        };
        // rapier folds `additional_mass_properties` in at the first step: a step of zero length.
        model.params.dt = 0.0;
        model.step_pipeline();
        model.params.dt = model.opts.dt;
        Ok(model)
    }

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

    /// Advances every body's gyroscopic flow with the attitude frozen for a time `s`: the
    /// body-frame L (principal axes of the body) follows dL/dt = L × I⁻¹L, one step of the
    /// 4th-order Lie–Poisson splitting (error O((sω)⁵), ~1e-16 per step at dt = 1e-3).
    fn gyro_kick(&mut self, s: f64) {
        let weights = crate::reduced::Composition::Suzuki4.weights();
        for rb in self.bodies.iter_mut().map(|(_, rb)| rb) {
            let mp = rb.mass_properties().local_mprops;
            let pi = n(mp.principal_inertia());
            if (pi.x - pi.y).abs() <= f64::EPSILON * pi.x
                && (pi.y - pi.z).abs() <= f64::EPSILON * pi.y
            {
                continue; // isotropic: no gyroscopic term
            }
            let r = nm(&Matrix::from_quat(
                *rb.rotation() * mp.principal_inertia_local_frame,
            ));
            let w = r.transpose() * n(rb.angvel());
            let mut l = [pi.x * w.x, pi.y * w.y, pi.z * w.z];
            let fr = Frozen {
                moments: crate::theory::portrait::Moments {
                    a: pi.x,
                    b: pi.y,
                    c: pi.z,
                },
                inv: [1.0 / pi.x, 1.0 / pi.y, 1.0 / pi.z],
                f: [0.0; 3],
            };
            crate::reduced::splitting::step(&mut l, 0.0, s, 0.0, &weights, &|_| fr);
            let w_new = r * Vector3::new(l[0] / pi.x, l[1] / pi.y, l[2] / pi.z);
            rb.set_angvel(g(&w_new), true);
        }
    }

    /// Sets every motor's target for the step ending at t1.
    fn drive(&mut self, t1: f64) {
        let (eps, dt) = (self.eps, self.opts.dt);
        let tau1 = eps * t1;
        let tau_mid = eps * (t1 - 0.5 * dt);
        let (k, c) = (self.opts.motor_stiffness, self.opts.motor_damping);
        for p in &self.points {
            let Some(j) = self.impulse_joints.get_mut(p.joint, false) else {
                continue;
            };
            let (end, mid) = (path_state(&p.path, tau1), path_state(&p.path, tau_mid));
            match (&p.kind, &p.path) {
                (PointJoint::Line, PathSpec::Line { s, .. }) => {
                    j.data.set_motor(
                        JointAxis::LinX,
                        s.value(tau1),
                        s.sample(tau_mid).d1 * eps,
                        k,
                        c,
                    );
                }
                _ => {
                    for (axis, i) in [
                        (JointAxis::LinX, 0),
                        (JointAxis::LinY, 1),
                        (JointAxis::LinZ, 2),
                    ] {
                        j.data.set_motor(axis, end.r[i], mid.dr[i] * eps, k, c);
                    }
                }
            }
        }
        for r in &self.rotors {
            if let Some(j) = self.impulse_joints.get_mut(r.joint, false) {
                j.data.set_motor_velocity(
                    JointAxis::AngX,
                    r.spin.sample(tau_mid).d1 * eps,
                    self.opts.rotor_gain,
                );
            }
        }
    }

    /// (L_world about the system COM, kinetic energy, base attitude).
    fn totals(&self) -> (Vector3<f64>, f64, Matrix3<f64>) {
        let handles: Vec<RigidBodyHandle> = std::iter::once(self.base)
            .chain(self.points.iter().map(|p| p.body))
            .chain(self.rotors.iter().map(|r| r.body))
            .collect();
        let mut m = 0.0;
        let mut mc = Vector3::zeros();
        for h in &handles {
            let rb = &self.bodies[*h];
            m += rb.mass();
            mc += n(rb.center_of_mass()) * rb.mass();
        }
        let c = mc / m;
        let mut l = Vector3::zeros();
        let mut e = 0.0;
        for h in &handles {
            let rb = &self.bodies[*h];
            let mp = &rb.mass_properties().local_mprops;
            let r = nm(&Matrix::from_quat(
                *rb.rotation() * mp.principal_inertia_local_frame,
            ));
            let iw = r * Matrix3::from_diagonal(&n(mp.principal_inertia())) * r.transpose();
            let (v, w) = (n(rb.linvel()), n(rb.angvel()));
            let x = n(rb.center_of_mass()) - c;
            l += iw * w + x.cross(&v) * rb.mass();
            e += 0.5 * rb.mass() * v.norm_squared() + 0.5 * w.dot(&(iw * w));
        }
        let qb = nm(&Matrix::from_quat(*self.bodies[self.base].rotation()));
        (l, e, qb)
    }

    /// Tracking errors now: (largest position error of the balls, largest relative spin-rate
    /// error of the rotors).
    fn tracking(&self) -> (f64, f64) {
        let base = &self.bodies[self.base];
        let qb = nm(&Matrix::from_quat(*base.rotation()));
        let xb = n(base.translation());
        let tau = self.eps * self.t;
        let pos = self
            .points
            .iter()
            .map(|p| {
                let x = n(self.bodies[p.body].translation());
                (qb.transpose() * (x - xb) - path_state(&p.path, tau).r).norm()
            })
            .fold(0.0, f64::max);
        let wb = n(base.angvel());
        let spin = self
            .rotors
            .iter()
            .map(|r| {
                let want = r.spin.sample(tau).d1 * self.eps;
                let got = (n(self.bodies[r.body].angvel()) - wb).dot(&(qb * r.axis));
                (got - want).abs() / r.rate_scale
            })
            .fold(0.0, f64::max);
        (pos, spin)
    }

    /// G in principal axes at the current τ, from L_world and the base attitude.
    fn principal_g(&self, lw: &Vector3<f64>, qb: &Matrix3<f64>) -> Result<Vector3<f64>, FullError> {
        let s = self.geometry.sample(self.eps * self.t)?;
        let axes = s.frame.map_or_else(Matrix3::identity, |f| f.axes);
        Ok((qb * axes).transpose() * lw)
    }

    /// The slow parameters at τ, as the reduced model's recorder wants them.
    fn frozen(&self, tau: f64) -> Result<Frozen, FullError> {
        let s = self.geometry.sample(tau)?;
        Ok(Frozen::new(s.moments, [s.f.x, s.f.y, s.f.z]))
    }

    /// Runs to t_end, observing every step and keeping `samples` + 1 rows at t_end·i/samples
    /// (the step is shortened so that every sample time is a step end).
    pub fn run(mut self, t_end: f64, samples: usize) -> Result<FullRun, FullError> {
        if !(t_end.is_finite() && t_end > 0.0) {
            return Err(FullError::BadOption {
                what: "t_end",
                value: t_end,
            });
        }
        // A whole number of steps per sample interval (the step shortened to fit), so that the
        // rows fall at t_end·i/samples like the reduced model's.
        let samples = samples.max(1);
        let every = (t_end / (samples as f64 * self.opts.dt)).ceil().max(1.0);
        let substeps = every * samples as f64 * self.opts.substeps as f64;
        if substeps > MAX_SUBSTEP_COUNT {
            return Err(FullError::OutOfRange {
                what: "rapier substeps (t_end/dt × substeps)",
                value: substeps,
                max: MAX_SUBSTEP_COUNT,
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
        let every = every as usize;
        let n_steps = every * samples;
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
        let row = |model: &Self, lw: &Vector3<f64>, e: f64, gp: &Vector3<f64>, fr: &Frozen| {
            let tr = TrajectoryRow::new(model.t, model.eps * model.t, &[gp.x, gp.y, gp.z], fr);
            let (tp, ts) = model.tracking();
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
                kinetic: e,
                track_position: tp,
                track_spin: ts,
            }
        };
        rows.push(row(&self, &lw0, e0, &g0, &fr0));
        let mut g_prev = g0a;
        for step in 1..=n_steps {
            let t_prev = self.t;
            let t1 = t_end * step as f64 / n_steps as f64;
            let h = t1 - t_prev;
            self.params.dt = h;
            self.drive(t1);
            if self.opts.gyro == Gyro::Strang {
                self.gyro_kick(0.5 * h);
            }
            self.step_pipeline();
            if self.opts.gyro == Gyro::Strang {
                self.gyro_kick(0.5 * h);
            }
            self.t = t1;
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
            // Transitions: E located on the straight line between the step ends (dt ≪ period).
            let geometry = &self.geometry;
            let frozen = |tau: f64| {
                geometry
                    .sample(tau)
                    .map(|s| Frozen::new(s.moments, [s.f.x, s.f.y, s.f.z]))
                    .unwrap_or(fr0)
            };
            let (gp0, gp1) = (g_prev, ga);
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
            if step % every == 0 {
                let fr = self.frozen(self.eps * t1)?;
                rows.push(row(&self, &lw, e, &gp, &fr));
            }
            run.steps = step;
        }
        run.rows = rows;
        run.transitions = rec.transitions;
        run.end_domain = rec.domain;
        run.rapier_seconds = self.rapier_seconds;
        Ok(run)
    }
}
