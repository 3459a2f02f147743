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
//! - `num_solver_iterations` is the number of substeps h = dt/n. rapier keeps every body's
//!   world inverse inertia (and the SIMD joint builders their mass properties) from the start of
//!   the step through its substeps, so with joints the error is first order in dt whatever the
//!   substeps: one substep is the default.
//! - With joints, rapier's step loses kinetic energy and |L| at a rate ∝ dt (measured on the
//!   symmetric body with its parts frozen: 1.8e-7 of the energy per time unit at dt = 1e-3,
//!   one substep); the frequency error this makes grows the phase error of G like dt·t². Neither
//!   more Gauss–Seidel sweeps, nor the motor gains, nor a half-step stagger of the start (the
//!   conjugation that makes symplectic Euler second order) changed it.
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
use crate::geometry::GeometryError;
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
    /// Options that do not go together.
    #[error("{0}")]
    Incompatible(&'static str),
    /// rapier refused a multibody joint.
    #[error("rapier refused the multibody joint of part '{0}'")]
    MultibodyRefused(String),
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
    /// How the parts are joined to the base.
    pub joints: Joints,
    /// rapier's unbiased joint passes after the position update
    /// (`num_internal_stabilization_iterations`, rapier's default 1). 0 (default) keeps the
    /// world angular momentum 5.5× better; 1 removes the position-correction velocity and
    /// follows G 3.4× better (symmetric body, T = 200, dt = 2.5e-4: drift 9.3e-6 against
    /// 5.1e-5, |ΔG| 2.0e-3 against 5.7e-4).
    pub stabilization: usize,
}

/// The joints that impose the prescribed motions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, clap::ValueEnum)]
pub enum Joints {
    /// Impulse joints (maximal coordinates: every part a free body held by velocity-level
    /// constraints) with position motors on the slides and velocity motors on the rotors.
    Impulse,
    /// One multibody (reduced coordinates, the base its free root) whose links are driven by
    /// rapier's joint motors.
    MultibodyMotor,
    /// One multibody whose link coordinates are kinematic: their rates are set to the
    /// prescribed ones every step and, since rapier's kinematic links do not push back on the
    /// root, the change of momentum and angular momentum this causes is returned to the root
    /// by hand.
    MultibodyKinematic,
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
    /// integrated exactly (axisymmetric bodies) or by RK4. On a single rigid body it removes
    /// rapier's gyroscopic error (9.7e-13 of |G| over T = 20 against 2.2e-5); with joints what
    /// is left is the first-order error of rapier's joint step, 7.5× smaller than with
    /// rapier's term at one substep (symmetric body, T = 200, dt = 2.5e-4: 2.0e-3 against
    /// 1.5e-2). The default.
    Strang,
}

/// Default time step, chosen from the measured table in the README (symmetric body, T = 200):
/// with one substep and the split gyroscopic term, |ΔG| against the reduced model is 7.8e-3 at
/// dt = 1e-3 and 2.0e-3 at 2.5e-4 (first order), the world drift 4.7e-8 per time unit, 24 s per
/// 1000 time units; rapier's 16 substeps at 1e-3 cost as much for 1.1e-2.
pub const DEFAULT_DT: f64 = 2.5e-4;

/// Largest number of rapier stabilization passes accepted (2 measured no better than 1).
pub const MAX_STABILIZATION: usize = 16;

/// Largest number of rapier substeps per step accepted.
pub const MAX_SUBSTEPS: usize = 1024;

/// Largest number of rapier substeps of one run (steps × substeps; 10¹⁰ take ~3 hours here): a
/// guard against a run that would not end.
pub const MAX_SUBSTEP_COUNT: f64 = 1e10;

/// Interval between observations (L_world, G, energy, tracking, domain events), in units of the
/// fastest rotation time C/|G|: 1e-2 keeps our observation cost ≤ 10% of rapier's step at the
/// default dt (every step cost 36%, `cargo bench --bench full`), and the maxima of the drifts
/// and tracking errors are taken over these observations.
pub const OBSERVE_FRACTION: f64 = 1e-2;

/// Largest time step accepted, in units of the fastest rotation time C/|G|.
pub const MAX_DT_FRACTION: f64 = 0.05;
/// Default substeps: one. rapier keeps each body's world inverse inertia and the joint
/// geometry of the step's start through its substeps, so substeps do not reduce the step's
/// first-order error in dt (measured: 1.4e-2 at 4 and 1.6e-2 at 16 substeps against 7.8e-3 at
/// one, dt = 1e-3, split gyroscopic term); a finer dt does.
pub const DEFAULT_SUBSTEPS: usize = 1;

impl Default for FullOptions {
    fn default() -> Self {
        Self {
            dt: DEFAULT_DT,
            substeps: DEFAULT_SUBSTEPS,
            motor_stiffness: 1e6,
            motor_damping: 1e3,
            rotor_gain: 1e6,
            gyro: Gyro::Strang,
            joints: Joints::Impulse,
            stabilization: 0,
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

/// A part's joint: an impulse joint, or a link of the multibody (its id and the index of its
/// first coordinate in the generalized vector).
#[derive(Debug, Clone, Copy)]
enum Link {
    Impulse(ImpulseJointHandle),
    Multibody { id: usize, dof: usize },
}

struct PointPart {
    body: RigidBodyHandle,
    joint: Link,
    kind: PointJoint,
    path: PathSpec,
}

struct RotorPart {
    body: RigidBodyHandle,
    joint: Link,
    axis: Vector3<f64>,
    spin: crate::body::Profile,
    /// max |ε φ′| over [0, K] (1 if the rotor never spins): the scale of its tracking error.
    rate_scale: f64,
}

/// A progress report of rapier runs: (steps just taken, steps announced). Each run announces its
/// total once with (0, n), then reports (k, 0) as it goes; several runs may share one.
pub type StepProgress<'a> = &'a (dyn Fn(u64, u64) + Sync);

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
    /// A handle of the multibody (the variants with multibody joints).
    multibody: Option<MultibodyJointHandle>,
    points: Vec<PointPart>,
    rotors: Vec<RotorPart>,
    t: f64,
    /// The fastest rotation time C/|G| at τ = 0.
    rotation_time: f64,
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

/// The exact flow of dL/dt = L × I⁻¹L over a time `s` for moments `m` with m[k+1] = m[k+2]
/// (indices mod 3): I⁻¹L = L/m_t + (1/m_k − 1/m_t) L_k e_k, so L turns about e_k at the
/// constant rate (1/m_k − 1/m_t) L_k.
fn axisymmetric_flow(l: &mut [f64; 3], m: [f64; 3], k: usize, s: f64) {
    let (i, j) = ((k + 1) % 3, (k + 2) % 3);
    let c = (1.0 / m[k] - 1.0 / m[i]) * l[k] * s;
    let (sn, cs) = c.sin_cos();
    let (li, lj) = (l[i], l[j]);
    l[i] = li * cs + lj * sn;
    l[j] = -li * sn + lj * cs;
}

/// One classical Runge–Kutta step of dL/dt = L × I⁻¹L over `s` (`inv` = 1/I): 4th order, and at
/// the kick's sω ≤ 1e-3 its local error ~ (sω)⁵/120 is below rounding; it costs a tenth of a
/// Lie–Poisson composition, which matters at one call per rapier step.
fn euler_rk4(l: &mut [f64; 3], inv: [f64; 3], s: f64) {
    let f = |l: [f64; 3]| {
        let w = [l[0] * inv[0], l[1] * inv[1], l[2] * inv[2]];
        [
            l[1] * w[2] - l[2] * w[1],
            l[2] * w[0] - l[0] * w[2],
            l[0] * w[1] - l[1] * w[0],
        ]
    };
    let add =
        |a: [f64; 3], b: [f64; 3], c: f64| [a[0] + c * b[0], a[1] + c * b[1], a[2] + c * b[2]];
    let k1 = f(*l);
    let k2 = f(add(*l, k1, 0.5 * s));
    let k3 = f(add(*l, k2, 0.5 * s));
    let k4 = f(add(*l, k3, s));
    for i in 0..3 {
        l[i] += s / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
}

/// Whole steps per sample interval for a step of at most `dt` (the step is shortened to fit).
/// The relative 1e-12 keeps dt/2 at exactly twice the steps of dt despite rounding, so that the
/// dt study and the Richardson extrapolation see step sizes in the exact ratio 2.
pub fn steps_per_sample(t_end: f64, samples: usize, dt: f64) -> usize {
    (t_end / (samples.max(1) as f64 * dt) * (1.0 - 1e-12))
        .ceil()
        .max(1.0) as usize
}

/// Momentum, angular momentum and kinetic energy of all bodies, world axes.
struct Sums {
    /// Linear momentum.
    p: Vector3<f64>,
    /// Angular momentum about the system centre of mass.
    l: Vector3<f64>,
    /// The system centre of mass.
    c: Vector3<f64>,
    /// Total mass.
    m: f64,
    /// Inertia tensor about the centre of mass.
    i_sys: Matrix3<f64>,
    /// Kinetic energy.
    e: f64,
}

/// A body's inertia tensor about its centre of mass, world axes.
fn world_inertia(rb: &RigidBody) -> Matrix3<f64> {
    let mp = &rb.mass_properties().local_mprops;
    let r = nm(&Matrix::from_quat(
        *rb.rotation() * mp.principal_inertia_local_frame,
    ));
    r * Matrix3::from_diagonal(&n(mp.principal_inertia())) * r.transpose()
}

/// Joins the part `h` to the base with `joint` as `joints` asks; `multibody` keeps a handle of
/// the multibody.
fn attach(
    joints: Joints,
    sets: &mut (&mut ImpulseJointSet, &mut MultibodyJointSet),
    base: RigidBodyHandle,
    h: RigidBodyHandle,
    joint: GenericJoint,
    name: &str,
    multibody: &mut Option<MultibodyJointHandle>,
) -> Result<Link, FullError> {
    let refused = || FullError::MultibodyRefused(name.to_owned());
    let mh = match joints {
        Joints::Impulse => return Ok(Link::Impulse(sets.0.insert(base, h, joint, true))),
        Joints::MultibodyMotor => sets.1.insert(base, h, joint, true),
        Joints::MultibodyKinematic => sets.1.insert_kinematic(base, h, joint, true),
    }
    .ok_or_else(refused)?;
    let (mb, id) = sets.1.get(mh).ok_or_else(refused)?;
    let dof = mb.link(id).ok_or_else(refused)?.assembly_id();
    *multibody = Some(mh);
    Ok(Link::Multibody { id, dof })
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
        if opts.stabilization > MAX_STABILIZATION {
            return Err(FullError::OutOfRange {
                what: "stabilization",
                value: opts.stabilization as f64,
                max: MAX_STABILIZATION as f64,
            });
        }
        if opts.joints != Joints::Impulse && opts.gyro != Gyro::Rapier {
            return Err(FullError::Incompatible(
                "multibody joints integrate the gyroscopic terms themselves: use gyro = rapier with them",
            ));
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
            num_internal_stabilization_iterations: opts.stabilization,
            ..IntegrationParameters::default()
        };
        let mut bodies = RigidBodySet::new();
        let mut impulse_joints = ImpulseJointSet::new();
        let mut multibody_joints = MultibodyJointSet::new();
        let colliders = ColliderSet::new();
        let motors = opts.joints != Joints::MultibodyKinematic;
        // Mass properties folded in at once (rapier would otherwise do it at the first step,
        // after the multibody has been set up).
        let insert_body = |bodies: &mut RigidBodySet, rb: RigidBody| {
            let h = bodies.insert(rb);
            bodies[h].recompute_mass_properties_from_colliders(&colliders);
            h
        };
        let bm = crate::geometry::base_mass(&body.spec).ok_or(FullError::AbstractBody)?;
        let base_com_world = x_base + q * bm.center;
        let rapier_gyro = opts.gyro == Gyro::Rapier;
        let base = insert_body(
            &mut bodies,
            free_body(
                mass_props(&bm.center, bm.mass, &bm.inertia),
                Pose::from_parts(g(&x_base), rot),
                g(&field(&base_com_world)),
                g(&omega),
                rapier_gyro,
            ),
        );
        let mut sets = (&mut impulse_joints, &mut multibody_joints);
        let mut multibody = None;
        let mut points = Vec::new();
        for p in &body.spec.point_mass {
            let st = path_state(&p.path, 0.0);
            let x = x_base + q * st.r;
            let v = field(&x) + q * st.dr * eps;
            let ball = 0.4 * p.mass * p.radius * p.radius;
            let h = insert_body(
                &mut bodies,
                free_body(
                    MassProperties::new(Vector::ZERO, p.mass, Vector::splat(ball)),
                    Pose::from_parts(g(&x), rot),
                    g(&v),
                    g(&omega),
                    rapier_gyro,
                ),
            );
            let (joint, kind) = match &p.path {
                PathSpec::Line {
                    offset,
                    direction,
                    s,
                } => {
                    let axis = crate::body::unit_vector(direction).unwrap_or_else(Vector3::x);
                    let s0 = s.sample(0.0);
                    let mut j: GenericJoint = PrismaticJointBuilder::new(g(&axis))
                        .local_anchor1(g(&Vector3::from(*offset)))
                        .local_anchor2(Vector::ZERO)
                        .contacts_enabled(false)
                        .build()
                        .into();
                    if motors {
                        j.set_motor(
                            JointAxis::LinX,
                            s0.value,
                            s0.d1 * eps,
                            opts.motor_stiffness,
                            opts.motor_damping,
                        );
                    }
                    (j, PointJoint::Line)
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
                        if motors {
                            j.set_motor(
                                axis,
                                st.r[k],
                                st.dr[k] * eps,
                                opts.motor_stiffness,
                                opts.motor_damping,
                            );
                        }
                    }
                    (j, PointJoint::Curve)
                }
            };
            let name = p.name.clone().unwrap_or_else(|| "point_mass".to_owned());
            let jh = attach(
                opts.joints,
                &mut sets,
                base,
                h,
                joint,
                &name,
                &mut multibody,
            )?;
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
            let h = insert_body(
                &mut bodies,
                free_body(
                    mass_props(&Vector3::zeros(), r.mass, &inertia),
                    Pose::from_parts(g(&x), rot),
                    g(&field(&x)),
                    g(&(omega + q * axis * rate)),
                    rapier_gyro,
                ),
            );
            let mut j: GenericJoint = RevoluteJointBuilder::new(g(&axis))
                .local_anchor1(g(&pos))
                .local_anchor2(Vector::ZERO)
                .contacts_enabled(false)
                .build()
                .into();
            if motors {
                j.set_motor_velocity(JointAxis::AngX, rate, opts.rotor_gain);
            }
            let name = r.name.clone().unwrap_or_else(|| "rotor".to_owned());
            let jh = attach(opts.joints, &mut sets, base, h, j, &name, &mut multibody)?;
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
            colliders,
            impulse_joints,
            multibody_joints,
            soft_bodies: SoftBodySet::new(),
            ccd: CCDSolver::new(),
            base,
            multibody,
            points,
            rotors,
            t: 0.0,
            rotation_time: s0.moments.c / g0.norm(),
            rapier_seconds: 0.0,
        };
        if model.multibody.is_some() {
            model.setup_multibody(&omega, &field(&base_com_world), eps)?;
        }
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
    /// body-frame L (principal axes of the body) follows dL/dt = L × I⁻¹L: exactly for an
    /// axisymmetric body, by one classical RK4 step otherwise (error O((sω)⁵), below rounding at
    /// the default dt).
    fn gyro_kick(&mut self, s: f64) {
        for rb in self.bodies.iter_mut().map(|(_, rb)| rb) {
            let mp = rb.mass_properties().local_mprops;
            let pi = n(mp.principal_inertia());
            if (pi.x - pi.y).abs() <= f64::EPSILON * pi.x
                && (pi.y - pi.z).abs() <= f64::EPSILON * pi.y
            {
                continue; // isotropic: no gyroscopic term
            }
            let q = *rb.rotation() * mp.principal_inertia_local_frame;
            let w = q.inverse() * rb.angvel();
            let mut l = [pi.x * w.x, pi.y * w.y, pi.z * w.z];
            let m = [pi.x, pi.y, pi.z];
            let close = |a: f64, b: f64| (a - b).abs() <= 1e-14 * a.max(b);
            // An axisymmetric body (a rotor): L turns about the symmetry axis e_k at the constant
            // rate (1/I_k − 1/I_t) L_k, exactly.
            let axis = (0..3).find(|&k| close(m[(k + 1) % 3], m[(k + 2) % 3]));
            if let Some(k) = axis {
                axisymmetric_flow(&mut l, m, k, s);
                let w_new = q * Vector::new(l[0] / m[0], l[1] / m[1], l[2] / m[2]);
                rb.set_angvel(w_new, true);
                continue;
            }
            euler_rk4(&mut l, [1.0 / m[0], 1.0 / m[1], 1.0 / m[2]], s);
            let w_new = q * Vector::new(l[0] / pi.x, l[1] / pi.y, l[2] / pi.z);
            rb.set_angvel(w_new, true);
        }
    }

    /// The joint data of a part, for setting its motor.
    fn joint_data(&mut self, link: Link) -> Option<&mut GenericJoint> {
        match link {
            Link::Impulse(h) => self.impulse_joints.get_mut(h, false).map(|j| &mut j.data),
            Link::Multibody { id, .. } => {
                let (mb, _) = self.multibody_joints.get_mut(self.multibody?)?;
                mb.link_mut(id).map(|l| &mut l.joint.data)
            }
        }
    }

    /// The prescribed rates of every part's coordinates over the step ending at t1 (at its
    /// midpoint): (first coordinate index, rates).
    fn prescribed_rates(&self, t1: f64) -> Vec<(Link, Vec<f64>)> {
        let eps = self.eps;
        let tau_mid = eps * (t1 - 0.5 * self.opts.dt);
        let mut out = Vec::with_capacity(self.points.len() + self.rotors.len());
        for p in &self.points {
            let rates = match (&p.kind, &p.path) {
                (PointJoint::Line, PathSpec::Line { s, .. }) => vec![s.sample(tau_mid).d1 * eps],
                _ => {
                    let d = path_state(&p.path, tau_mid).dr * eps;
                    vec![d.x, d.y, d.z]
                }
            };
            out.push((p.joint, rates));
        }
        for r in &self.rotors {
            out.push((r.joint, vec![r.spin.sample(tau_mid).d1 * eps]));
        }
        out
    }

    /// Sets every motor's target for the step ending at t1 (or, with kinematic links, their
    /// rates, with the reaction on the root).
    fn drive(&mut self, t1: f64) -> Result<(), FullError> {
        if self.opts.joints == Joints::MultibodyKinematic {
            return self.drive_kinematic(t1);
        }
        let (eps, dt) = (self.eps, self.opts.dt);
        let tau1 = eps * t1;
        let tau_mid = eps * (t1 - 0.5 * dt);
        let (k, c) = (self.opts.motor_stiffness, self.opts.motor_damping);
        for i in 0..self.points.len() {
            let (link, end, mid, line) = {
                let p = &self.points[i];
                match (&p.kind, &p.path) {
                    (PointJoint::Line, PathSpec::Line { s, .. }) => (
                        p.joint,
                        Vector3::new(s.value(tau1), 0.0, 0.0),
                        Vector3::new(s.sample(tau_mid).d1 * eps, 0.0, 0.0),
                        true,
                    ),
                    _ => (
                        p.joint,
                        path_state(&p.path, tau1).r,
                        path_state(&p.path, tau_mid).dr * eps,
                        false,
                    ),
                }
            };
            let Some(j) = self.joint_data(link) else {
                continue;
            };
            if line {
                j.set_motor(JointAxis::LinX, end.x, mid.x, k, c);
            } else {
                for (a, axis) in [JointAxis::LinX, JointAxis::LinY, JointAxis::LinZ]
                    .into_iter()
                    .enumerate()
                {
                    j.set_motor(axis, end[a], mid[a], k, c);
                }
            }
        }
        let gain = self.opts.rotor_gain;
        for i in 0..self.rotors.len() {
            let (link, rate) = (
                self.rotors[i].joint,
                self.rotors[i].spin.sample(tau_mid).d1 * eps,
            );
            if let Some(j) = self.joint_data(link) {
                j.set_motor_velocity(JointAxis::AngX, rate, gain);
            }
        }
        Ok(())
    }

    /// Kinematic links: their rates set to the prescribed ones, and the change of the total
    /// momentum and angular momentum this makes undone by a rigid change of the root's velocity
    /// (rapier's kinematic links do not push back on the root).
    fn drive_kinematic(&mut self, t1: f64) -> Result<(), FullError> {
        let rates = self.prescribed_rates(t1);
        let Sums { p: p0, l: l0, .. } = self.sums();
        {
            let mb = self.multibody_mut()?;
            let mut v = mb.generalized_velocity_mut();
            for (link, r) in &rates {
                if let Link::Multibody { dof, .. } = link {
                    for (k, x) in r.iter().enumerate() {
                        v[dof + k] = *x;
                    }
                }
            }
        }
        let Sums {
            p: p1,
            l: l1,
            c,
            m,
            i_sys,
            ..
        } = self.sums();
        let inv = i_sys
            .try_inverse()
            .ok_or(FullError::NotFinite { t: self.t })?;
        let dw = -(inv * (l1 - l0));
        let xb = n(self.bodies[self.base].center_of_mass());
        let dvb = -(p1 - p0) / m + dw.cross(&(xb - c));
        self.add_root_twist(&dvb, &dw)
    }

    fn multibody_mut(&mut self) -> Result<&mut Multibody, FullError> {
        let mh = self
            .multibody
            .ok_or(FullError::Incompatible("the model has no multibody"))?;
        self.multibody_joints
            .get_mut(mh)
            .map(|(mb, _)| mb)
            .ok_or(FullError::Incompatible("the multibody is gone"))
    }

    /// Adds to the root's generalized velocity what changes the base's centre-of-mass velocity
    /// by `dv` and its angular velocity by `dw` (world axes).
    fn add_root_twist(&mut self, dv: &Vector3<f64>, dw: &Vector3<f64>) -> Result<(), FullError> {
        let t = self.t;
        let mb = self.multibody_mut()?;
        let a: nalgebra::Matrix6<f64> = mb.body_jacobian(0).fixed_view::<6, 6>(0, 0).into_owned();
        let want = nalgebra::Vector6::new(dv.x, dv.y, dv.z, dw.x, dw.y, dw.z);
        let dq = a.lu().solve(&want).ok_or(FullError::NotFinite { t })?;
        let mut v = mb.generalized_velocity_mut();
        for k in 0..6 {
            v[k] += dq[k];
        }
        Ok(())
    }

    /// Puts the multibody's coordinates and velocities on the initial state: link coordinates
    /// from the paths at τ = 0, the base moving with (v_base at its centre of mass, ω), the links'
    /// rates prescribed; every damping zeroed (rapier puts 0.1 on every free coordinate).
    fn setup_multibody(
        &mut self,
        omega: &Vector3<f64>,
        v_base: &Vector3<f64>,
        eps: f64,
    ) -> Result<(), FullError> {
        let mut disp = Vec::new();
        let rates = self.prescribed_rates(0.5 * self.opts.dt);
        let coords: Vec<(Link, Vec<f64>)> = self
            .points
            .iter()
            .map(|p| {
                let c = match (&p.kind, &p.path) {
                    (PointJoint::Line, PathSpec::Line { s, .. }) => vec![s.value(0.0)],
                    _ => {
                        let r = path_state(&p.path, 0.0).r;
                        vec![r.x, r.y, r.z]
                    }
                };
                (p.joint, c)
            })
            .collect();
        let rates0: Vec<(Link, Vec<f64>)> = rates
            .iter()
            .enumerate()
            .map(|(i, (link, r))| {
                // Rates at τ = 0 exactly for the initial state.
                let r0 = if i < self.points.len() {
                    match (&self.points[i].kind, &self.points[i].path) {
                        (PointJoint::Line, PathSpec::Line { s, .. }) => {
                            vec![s.sample(0.0).d1 * eps]
                        }
                        (_, path) => {
                            let d = path_state(path, 0.0).dr * eps;
                            vec![d.x, d.y, d.z]
                        }
                    }
                } else {
                    vec![self.rotors[i - self.points.len()].spin.sample(0.0).d1 * eps]
                };
                debug_assert_eq!(r0.len(), r.len());
                (*link, r0)
            })
            .collect();
        {
            let bodies = &mut self.bodies;
            let mh = self
                .multibody
                .ok_or(FullError::Incompatible("the model has no multibody"))?;
            let (mb, _) = self
                .multibody_joints
                .get_mut(mh)
                .ok_or(FullError::Incompatible("the multibody is gone"))?;
            mb.damping_mut().fill(0.0);
            disp.resize(mb.ndofs(), 0.0);
            for (link, c) in &coords {
                if let Link::Multibody { dof, .. } = link {
                    for (k, x) in c.iter().enumerate() {
                        disp[dof + k] = *x;
                    }
                }
            }
            mb.apply_displacements(&disp);
            mb.forward_kinematics(bodies, true);
            mb.update_rigid_bodies(bodies, true);
            let mut v = mb.generalized_velocity_mut();
            v.fill(0.0);
            for (link, r) in &rates0 {
                if let Link::Multibody { dof, .. } = link {
                    for (k, x) in r.iter().enumerate() {
                        v[dof + k] = *x;
                    }
                }
            }
        }
        // The root's velocity: the base's, with the links' rates already in place.
        let (dv, dw) = {
            let vel = self.velocities();
            (v_base - vel[0].1, omega - vel[0].2)
        };
        self.add_root_twist(&dv, &dw)
    }

    /// (handle, linear velocity of the centre of mass, angular velocity) of every body, base
    /// first: rapier's for impulse joints, J·q̇ for multibody links (their rigid-body velocities
    /// lag one step).
    fn velocities(&self) -> Vec<(RigidBodyHandle, Vector3<f64>, Vector3<f64>)> {
        let handles = std::iter::once(self.base)
            .chain(self.points.iter().map(|p| p.body))
            .chain(self.rotors.iter().map(|r| r.body));
        let mb = self
            .multibody
            .and_then(|mh| self.multibody_joints.get(mh))
            .map(|(mb, _)| mb);
        handles
            .map(|h| {
                if let (Some(mb), Some(link)) = (mb, self.multibody_joints.rigid_body_link(h)) {
                    let v6 = mb.body_jacobian(link.id) * mb.generalized_velocity();
                    (
                        h,
                        Vector3::new(v6[0], v6[1], v6[2]),
                        Vector3::new(v6[3], v6[4], v6[5]),
                    )
                } else {
                    let rb = &self.bodies[h];
                    (h, n(rb.linvel()), n(rb.angvel()))
                }
            })
            .collect()
    }

    /// Totals of every body, world axes, about the system centre of mass.
    fn sums(&self) -> Sums {
        let vel = self.velocities();
        let mut m = 0.0;
        let mut mc = Vector3::zeros();
        for (h, ..) in &vel {
            let rb = &self.bodies[*h];
            m += rb.mass();
            mc += n(rb.center_of_mass()) * rb.mass();
        }
        let c = mc / m;
        let mut t = Sums {
            p: Vector3::zeros(),
            l: Vector3::zeros(),
            c,
            m,
            i_sys: Matrix3::zeros(),
            e: 0.0,
        };
        for (h, v, w) in &vel {
            let rb = &self.bodies[*h];
            let iw = world_inertia(rb);
            let x = n(rb.center_of_mass()) - c;
            t.p += v * rb.mass();
            t.l += iw * w + x.cross(v) * rb.mass();
            t.i_sys +=
                iw + (Matrix3::identity() * x.norm_squared() - x * x.transpose()) * rb.mass();
            t.e += 0.5 * rb.mass() * v.norm_squared() + 0.5 * w.dot(&(iw * w));
        }
        t
    }

    /// (L_world about the system COM, kinetic energy, base attitude).
    fn totals(&self) -> (Vector3<f64>, f64, Matrix3<f64>) {
        let t = self.sums();
        let qb = nm(&Matrix::from_quat(*self.bodies[self.base].rotation()));
        (t.l, t.e, qb)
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
        let vel = self.velocities();
        let wb = vel[0].2;
        let spin = self
            .rotors
            .iter()
            .enumerate()
            .map(|(i, r)| {
                let want = r.spin.sample(tau).d1 * self.eps;
                let got = (vel[1 + self.points.len() + i].2 - wb).dot(&(qb * r.axis));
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

    /// Runs to t_end, observing every step and keeping `samples` + 1 rows at t_end·i/samples
    /// (the step is shortened so that every sample time is a step end).
    pub fn run(self, t_end: f64, samples: usize) -> Result<FullRun, FullError> {
        self.run_observed(t_end, samples, &|_, _| {})
    }

    /// [`run`](Self::run), reporting its progress: `progress(0, n)` once with the number of
    /// steps n, then `progress(k, 0)` about a thousand times with the k steps just taken.
    pub fn run_observed(
        mut self,
        t_end: f64,
        samples: usize,
        progress: StepProgress<'_>,
    ) -> Result<FullRun, FullError> {
        if !(t_end.is_finite() && t_end > 0.0) {
            return Err(FullError::BadOption {
                what: "t_end",
                value: t_end,
            });
        }
        // A whole number of steps per sample interval (the step shortened to fit), so that the
        // rows fall at t_end·i/samples like the reduced model's.
        let samples = samples.max(1);
        let every = steps_per_sample(t_end, samples, self.opts.dt) as f64;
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
                rows.push(row(&self, &lw, e, &gp, &fr));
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The closed-form axisymmetric flow against the 4th-order Lie–Poisson splitting in 10⁴
    /// steps (truncation ~ (hω)⁴ ≈ 1e-16 per step; the rounding of 10⁴ steps measured 3e-12):
    /// a wrong sign or rate would give O(1).
    const FLOW_TOL: f64 = 1e-10;

    #[test]
    fn axisymmetric_flow_matches_the_splitting_integrator() {
        let weights = crate::reduced::Composition::Suzuki4.weights();
        for k in 0..3 {
            let mut m = [0.9, 0.9, 0.9];
            m[k] = 0.35;
            let l0 = [0.3, -0.7, 0.5];
            let mut exact = l0;
            axisymmetric_flow(&mut exact, m, k, 2.0);
            let fr = Frozen {
                moments: crate::theory::portrait::Moments {
                    a: m[0],
                    b: m[1],
                    c: m[2],
                },
                inv: [1.0 / m[0], 1.0 / m[1], 1.0 / m[2]],
                f: [0.0; 3],
            };
            let mut num = l0;
            let n = 10_000;
            for i in 0..n {
                let t = 2.0 * i as f64 / n as f64;
                crate::reduced::splitting::step(
                    &mut num,
                    t,
                    2.0 / n as f64,
                    0.0,
                    &weights,
                    &|_| fr,
                );
            }
            let err = (0..3)
                .map(|a| (exact[a] - num[a]).abs())
                .fold(0.0, f64::max);
            assert!(err <= FLOW_TOL, "axis {k}: {err:e}");
        }
    }
}
