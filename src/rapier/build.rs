//! Building the rapier world of a body: the model's state, its start (the base turning with
//! the body's angular momentum, every part on its path), the bodies and the joints.

use super::convert::{mass_props, to_rapier_matrix, to_rapier_vector};
use super::{Gyro, Joints, RapierError, RapierOptions};
use crate::body::{Body, Kind, PathSpec, PointMass, Profile, Rotor};
use crate::kinematics::{joint_motion, states, LinkState, Motion};
use crate::mass_geometry::{
    base_mass, path_state, rotor_inertia, Frame, MultibodyGeometry, PointState, WorldStart,
};
use crate::setting::SettingError;
use nalgebra::{Matrix3, Vector3};
use rapier3d_f64::math::{Pose, Rotation, Vector};
use rapier3d_f64::prelude::*;

/// How a point mass is held: a prismatic joint (line path) or a generic joint with its
/// rotations locked (3-D path).
pub(super) enum PointJoint {
    Line,
    Curve,
}

/// A part's joint: an impulse joint, or a link of the multibody (its id and the index of its
/// first coordinate in the generalized vector).
#[derive(Debug, Clone, Copy)]
pub(super) enum Link {
    Impulse(ImpulseJointHandle),
    Multibody { id: usize, dof: usize },
}

/// A point mass: its rapier body, its joint and the path it follows in base axes.
pub(super) struct PointPart {
    pub(super) body: RigidBodyHandle,
    pub(super) joint: Link,
    pub(super) kind: PointJoint,
    pub(super) path: PathSpec,
}

/// A rotor: its rapier body, its joint, its axis in base axes and its spin angle φ(τ).
pub(super) struct RotorPart {
    pub(super) body: RigidBodyHandle,
    pub(super) joint: Link,
    pub(super) axis: Vector3<f64>,
    pub(super) spin: Profile,
    /// max |ε φ′| over [0, K] (1 if the rotor never spins): the scale of its tracking error.
    pub(super) rate_scale: f64,
}

/// A link of the tree: its rapier body (whose frame is the link frame, at the joint), its joint
/// to its parent's body and its index in the geometry's links (tree order).
pub(super) struct LinkPart {
    pub(super) body: RigidBodyHandle,
    pub(super) joint: Link,
    pub(super) index: usize,
}

/// One copy of the body in the world: its base and parts, started from its own G.
pub(super) struct System {
    pub(super) base: RigidBodyHandle,
    pub(super) points: Vec<PointPart>,
    pub(super) rotors: Vec<RotorPart>,
    /// The links, in the geometry's tree order (a parent before its children).
    pub(super) links: Vec<LinkPart>,
    /// The fastest rotation time C/|G| at τ = 0.
    pub(super) rotation_time: f64,
}

impl System {
    /// Its bodies, base first, then the points, the rotors and the links.
    pub(super) fn handles(&self) -> impl Iterator<Item = RigidBodyHandle> + '_ {
        std::iter::once(self.base)
            .chain(self.points.iter().map(|p| p.body))
            .chain(self.rotors.iter().map(|r| r.body))
            .chain(self.links.iter().map(|l| l.body))
    }

    /// The body of link `i`'s parent: the base or an earlier link.
    pub(super) fn parent_body(&self, parent: Option<usize>) -> RigidBodyHandle {
        parent.map_or(self.base, |p| self.links[p].body)
    }
}

/// The rapier world of a body: one copy of it ([`RapierModel::new`]) or several started from
/// different G, side by side in one world ([`RapierModel::batch`]): no colliders, so each copy is
/// an island of its own that rapier solves as if it were alone (bit for bit, `tests/val_full.rs`),
/// while the world's fixed cost per step is shared.
pub struct RapierModel {
    pub(super) geometry: MultibodyGeometry,
    pub(super) eps: f64,
    pub(super) opts: RapierOptions,
    pub(super) pipeline: PhysicsPipeline,
    pub(super) params: IntegrationParameters,
    pub(super) islands: IslandManager,
    pub(super) broad_phase: DefaultBroadPhase,
    pub(super) narrow_phase: NarrowPhase,
    pub(super) bodies: RigidBodySet,
    pub(super) colliders: ColliderSet,
    pub(super) impulse_joints: ImpulseJointSet,
    pub(super) multibody_joints: MultibodyJointSet,
    pub(super) soft_bodies: SoftBodySet,
    pub(super) ccd: CCDSolver,
    /// The copies of the body (one unless batched).
    pub(super) systems: Vec<System>,
    /// A handle of the multibody (the variants with multibody joints; one system only).
    pub(super) multibody: Option<MultibodyJointHandle>,
    pub(super) t: f64,
    /// Wall time spent inside rapier's `PhysicsPipeline::step`, seconds.
    pub(super) rapier_seconds: f64,
}

/// The start ([`WorldStart`]) with its attitude as rapier's rotation.
struct Start {
    world: WorldStart,
    /// Q as rapier's rotation.
    rot: Rotation,
}

impl std::ops::Deref for Start {
    type Target = WorldStart;
    fn deref(&self) -> &WorldStart {
        &self.world
    }
}

impl Start {
    /// The start of a body whose principal frame at τ = 0 is `fr`, with G = `g0` in principal
    /// axes, at ε.
    fn new(fr: &Frame, g0: &Vector3<f64>, eps: f64) -> Result<Self, RapierError> {
        let world = WorldStart::new(fr, g0, eps)?;
        let rot = Rotation::from_mat3(&to_rapier_matrix(&world.q)).normalize();
        Ok(Self { world, rot })
    }
}

/// rapier's settings for the options: zero gravity is the step's argument, every other silent
/// default (damping, sleeping, fast-rotation cap) is set per body by [`free_body`].
fn integration_parameters(opts: &RapierOptions) -> IntegrationParameters {
    IntegrationParameters {
        dt: opts.dt,
        num_solver_iterations: opts.substeps,
        num_internal_stabilization_iterations: opts.stabilization,
        ..IntegrationParameters::default()
    }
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

/// The rapier sets being filled: bodies, (empty) colliders and both kinds of joints, with the
/// multibody once a part has joined it.
#[derive(Default)]
struct World {
    bodies: RigidBodySet,
    colliders: ColliderSet,
    impulse_joints: ImpulseJointSet,
    multibody_joints: MultibodyJointSet,
    multibody: Option<MultibodyJointHandle>,
}

impl World {
    /// Inserts `rb` with its mass properties folded in at once (rapier would otherwise do it at
    /// the first step, after the multibody has been set up).
    fn insert(&mut self, rb: RigidBody) -> RigidBodyHandle {
        let h = self.bodies.insert(rb);
        self.bodies[h].recompute_mass_properties_from_colliders(&self.colliders);
        h
    }

    /// Joins the part `h` (named `name`) to the base with `joint` as `joints` asks, keeping a
    /// handle of the multibody.
    fn attach(
        &mut self,
        joints: Joints,
        base: RigidBodyHandle,
        h: RigidBodyHandle,
        joint: GenericJoint,
        name: &str,
    ) -> Result<Link, RapierError> {
        let refused = || RapierError::MultibodyRefused(name.to_owned());
        let mh = match joints {
            Joints::Impulse => {
                return Ok(Link::Impulse(
                    self.impulse_joints.insert(base, h, joint, true),
                ))
            }
            Joints::MultibodyMotor => self.multibody_joints.insert(base, h, joint, true),
            Joints::MultibodyKinematic => {
                self.multibody_joints.insert_kinematic(base, h, joint, true)
            }
        }
        .ok_or_else(refused)?;
        let (mb, id) = self.multibody_joints.get(mh).ok_or_else(refused)?;
        let dof = mb.link(id).ok_or_else(refused)?.assembly_id();
        self.multibody = Some(mh);
        Ok(Link::Multibody { id, dof })
    }

    /// Adds the point mass `p` on its path at τ = 0, joined to `base`.
    fn add_point(
        &mut self,
        p: &PointMass,
        base: RigidBodyHandle,
        start: &Start,
        eps: f64,
        opts: &RapierOptions,
    ) -> Result<PointPart, RapierError> {
        let st = path_state(&p.path, 0.0);
        let x = start.x_base + start.q * st.r;
        let v = start.velocity(&x) + start.q * st.dr * eps;
        let ball = 0.4 * p.mass * p.radius * p.radius;
        let h = self.insert(free_body(
            MassProperties::new(Vector::ZERO, p.mass, Vector::splat(ball)),
            Pose::from_parts(to_rapier_vector(&x), start.rot),
            to_rapier_vector(&v),
            to_rapier_vector(&start.omega),
            opts.gyro == Gyro::Rapier,
        ));
        let (joint, kind) = point_joint(&p.path, &st, eps, opts);
        let name = p.name.clone().unwrap_or_else(|| "point_mass".to_owned());
        let jh = self.attach(opts.joints, base, h, joint, &name)?;
        Ok(PointPart {
            body: h,
            joint: jh,
            kind,
            path: p.path.clone(),
        })
    }

    /// Adds the rotor `r` at its spin rate at τ = 0, joined to `base`; `horizon` is K.
    fn add_rotor(
        &mut self,
        r: &Rotor,
        base: RigidBodyHandle,
        start: &Start,
        eps: f64,
        opts: &RapierOptions,
        horizon: f64,
    ) -> Result<RotorPart, RapierError> {
        let axis = crate::body::unit_vector(&r.axis).unwrap_or_else(Vector3::y);
        let (ja, jt) = rotor_inertia(r.mass, r.radius, r.inner_radius, r.half_length);
        // Local frame of the rotor body = base frame: inertia axisymmetric about `axis`.
        let inertia = Matrix3::identity() * jt + axis * axis.transpose() * (ja - jt);
        let pos = Vector3::from(r.position);
        let x = start.x_base + start.q * pos;
        let rate = r.spin.sample(0.0).d1 * eps;
        let h = self.insert(free_body(
            mass_props(&Vector3::zeros(), r.mass, &inertia),
            Pose::from_parts(to_rapier_vector(&x), start.rot),
            to_rapier_vector(&start.velocity(&x)),
            to_rapier_vector(&(start.omega + start.q * axis * rate)),
            opts.gyro == Gyro::Rapier,
        ));
        let mut j: GenericJoint = RevoluteJointBuilder::new(to_rapier_vector(&axis))
            .local_anchor1(to_rapier_vector(&pos))
            .local_anchor2(Vector::ZERO)
            .contacts_enabled(false)
            .build()
            .into();
        if opts.joints != Joints::MultibodyKinematic {
            j.set_motor_velocity(JointAxis::AngX, rate, opts.rotor_gain);
        }
        let name = r.name.clone().unwrap_or_else(|| "rotor".to_owned());
        let jh = self.attach(opts.joints, base, h, j, &name)?;
        let rate_scale = (0..=256)
            .map(|i| (r.spin.sample(horizon * i as f64 / 256.0).d1 * eps).abs())
            .fold(0.0, f64::max);
        Ok(RotorPart {
            body: h,
            joint: jh,
            axis,
            spin: r.spin.clone(),
            rate_scale: if rate_scale > 0.0 { rate_scale } else { 1.0 },
        })
    }
}

impl World {
    /// Adds link `i` of `geometry` (tree order) in its state at τ = 0 (`states`, base axes),
    /// joined to `parent`, its body frame the link frame.
    #[allow(clippy::too_many_arguments)]
    fn add_link(
        &mut self,
        geometry: &MultibodyGeometry,
        i: usize,
        states: &[LinkState],
        parent: RigidBodyHandle,
        start: &Start,
        eps: f64,
        opts: &RapierOptions,
    ) -> Result<LinkPart, RapierError> {
        let tl = &geometry.links()[i];
        let st = &states[i];
        let x = start.x_base + start.q * st.origin;
        let [c, dc, _] = st.point(&tl.center);
        let v = start.velocity(&(start.x_base + start.q * c)) + start.q * dc * eps;
        let w = start.omega + start.q * st.omega * eps;
        let rot = start.rot * Rotation::from_mat3(&to_rapier_matrix(&st.rotation)).normalize();
        let h = self.insert(free_body(
            mass_props(&tl.center, tl.mass, &tl.inertia),
            Pose::from_parts(to_rapier_vector(&x), rot),
            to_rapier_vector(&v),
            to_rapier_vector(&w),
            opts.gyro == Gyro::Rapier,
        ));
        let mut joint = link_joint(&tl.motion, &tl.anchor);
        if let Some(frame2) = spherical_frame2(&tl.motion, 0.0) {
            joint.set_local_frame2(frame2);
        }
        for (axis, target, rate) in link_targets(&tl.motion, 0.0, 0.0, eps) {
            joint.set_motor(
                axis,
                target,
                rate,
                opts.link_motor_stiffness,
                opts.motor_damping,
            );
        }
        let jh = self.attach(opts.joints, parent, h, joint, geometry.link_label(i))?;
        Ok(LinkPart {
            body: h,
            joint: jh,
            index: i,
        })
    }
}

/// The rapier joint of a link moving by `motion` from the anchor `anchor` of its parent's frame:
/// the joint frames are the parent's axes at the anchor and the link frame (revolute and
/// prismatic: rapier turns both so that its X is the axis, the same way), and the free
/// coordinates are driven by position motors ([`link_targets`]).
fn link_joint(motion: &Motion, anchor: &Vector3<f64>) -> GenericJoint {
    let a1 = to_rapier_vector(anchor);
    match motion {
        Motion::Revolute { axis, .. } => RevoluteJointBuilder::new(to_rapier_vector(axis))
            .local_anchor1(a1)
            .local_anchor2(Vector::ZERO)
            .contacts_enabled(false)
            .build()
            .into(),
        Motion::Prismatic { axis, .. } => PrismaticJointBuilder::new(to_rapier_vector(axis))
            .local_anchor1(a1)
            .local_anchor2(Vector::ZERO)
            .contacts_enabled(false)
            .build()
            .into(),
        Motion::Spherical { .. } => SphericalJointBuilder::new()
            .local_anchor1(a1)
            .local_anchor2(Vector::ZERO)
            .contacts_enabled(false)
            .build()
            .into(),
        Motion::Fixed => FixedJointBuilder::new()
            .local_anchor1(a1)
            .local_anchor2(Vector::ZERO)
            .contacts_enabled(false)
            .build()
            .into(),
    }
}

/// The motor commands of a link's joint for a step whose midpoint is τ_mid: (axis, position
/// target at `tau1`, rate target at τ_mid per unit t). The drive gives the position targets
/// at the step's start, where rapier measures the joint's error.
///
/// Revolute: the angle on rapier's AngX, wrapped into [−π, π): rapier measures the joint's
/// angle as 2 asin of the relative rotation's quaternion component (w ≥ 0), in [−π, π], and
/// takes one 2π off the difference to the target at most (`smallest_abs_diff_between_angles`),
/// so an unwrapped target past 3π left an error of 2π and whipped the link round (issue 43);
/// the rate target is the angle's rate, continuous through the wrap. Prismatic: the
/// displacement on LinX. Spherical: the joint's second frame is re-anchored every step to
/// the prescribed rotation ([`spherical_frame2`]), so that the motors on AngX, AngY, AngZ
/// see the error rotation R R(τ1)ᵀ (parent axes) and drive its components to 0, with the
/// relative angular velocity J_l(θ) θ′ ε in parent axes as their rate targets (what rapier's
/// angular motor rows constrain): right at any rotation, where the three angles 2 asin(q_k)
/// of the rotation itself are coordinates of the rotation only near the identity.
pub(super) fn link_targets(
    motion: &Motion,
    tau1: f64,
    tau_mid: f64,
    eps: f64,
) -> Vec<(JointAxis, f64, f64)> {
    match motion {
        Motion::Revolute { angle, .. } => {
            vec![(
                JointAxis::AngX,
                wrapped_angle(angle.value(tau1)),
                angle.sample(tau_mid).d1 * eps,
            )]
        }
        Motion::Prismatic { displacement, .. } => vec![(
            JointAxis::LinX,
            displacement.value(tau1),
            displacement.sample(tau_mid).d1 * eps,
        )],
        Motion::Spherical { .. } => {
            let w = joint_motion(motion, tau_mid).omega * eps;
            [JointAxis::AngX, JointAxis::AngY, JointAxis::AngZ]
                .into_iter()
                .enumerate()
                .map(|(k, axis)| (axis, 0.0, w[k]))
                .collect()
        }
        Motion::Fixed => Vec::new(),
    }
}

/// `angle` in [−π, π), the range in which rapier measures a revolute joint's angle.
pub(super) fn wrapped_angle(angle: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    let a = (angle + PI).rem_euclid(TAU) - PI;
    // rem_euclid may round up to TAU itself.
    if a >= PI {
        a - TAU
    } else {
        a
    }
}

/// The second frame of a spherical joint moving by `motion`, re-anchored at τ1 (the link's
/// origin, turned by the prescribed rotation's inverse R(τ1)ᵀ): the joint's relative rotation
/// is then the identity when the link is where it should be, whatever the prescribed angle.
pub(super) fn spherical_frame2(motion: &Motion, tau1: f64) -> Option<Pose> {
    matches!(motion, Motion::Spherical { .. }).then(|| {
        let r = joint_motion(motion, tau1).rotation;
        Pose::from_parts(
            Vector::ZERO,
            Rotation::from_mat3(&to_rapier_matrix(&r.transpose())).normalize(),
        )
    })
}

/// The joint of a point mass on `path` (`st` its state at τ = 0), with its motors (unless the
/// links are kinematic) on the path's position and rate at τ = 0.
fn point_joint(
    path: &PathSpec,
    st: &PointState,
    eps: f64,
    opts: &RapierOptions,
) -> (GenericJoint, PointJoint) {
    let motors = opts.joints != Joints::MultibodyKinematic;
    match path {
        PathSpec::Line {
            offset,
            direction,
            s,
        } => {
            let axis = crate::body::unit_vector(direction).unwrap_or_else(Vector3::x);
            let s0 = s.sample(0.0);
            let mut j: GenericJoint = PrismaticJointBuilder::new(to_rapier_vector(&axis))
                .local_anchor1(to_rapier_vector(&Vector3::from(*offset)))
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
    }
}

/// Largest number of copies of a body in one world: a guard on memory and on the step's
/// length (64 copies measured 1.6× cheaper per copy-step than one; more gain nothing).
pub const MAX_BATCH: usize = 1024;

impl RapierModel {
    /// Builds the rapier model of `body` at ε, starting from `g0` (principal axes at τ = 0).
    pub fn new(
        body: &Body,
        eps: f64,
        g0: &Vector3<f64>,
        opts: RapierOptions,
    ) -> Result<Self, RapierError> {
        Self::batch(body, eps, std::slice::from_ref(g0), opts)
    }

    /// Builds one world holding a copy of `body` at ε for every start in `g0s` (principal axes
    /// at τ = 0): each copy moves as it would alone ([`RapierModel::new`]), bit for bit. Impulse
    /// joints only when there is more than one copy (a multibody is one per world here).
    pub fn batch(
        body: &Body,
        eps: f64,
        g0s: &[Vector3<f64>],
        opts: RapierOptions,
    ) -> Result<Self, RapierError> {
        if body.kind == Kind::Abstract {
            return Err(RapierError::AbstractBody);
        }
        if !body.spec.link.is_empty() && opts.joints != Joints::Impulse {
            return Err(RapierError::Links(body.spec.link.len()));
        }
        if g0s.is_empty() || g0s.len() > MAX_BATCH {
            return Err(RapierError::from(SettingError::new(
                "copies of the body in one world",
                crate::text::short(g0s.len() as f64),
                format!("exceeds its limit {}", crate::text::short(MAX_BATCH as f64)),
            )));
        }
        if g0s.len() > 1 && opts.joints != Joints::Impulse {
            return Err(RapierError::Incompatible(
                "several copies of a body in one world need impulse joints",
            ));
        }
        // The options' own errors are reported before the geometry's, the limit on dt (which
        // needs the geometry) after them.
        let geometry = MultibodyGeometry::new(body).and_then(|g| Ok((g.sample(0.0)?, g)));
        for g0 in g0s {
            let rotation = geometry
                .as_ref()
                .ok()
                .map(|(s0, _)| (s0.moments.c, g0.norm()));
            opts.validate(eps, rotation)?;
        }
        let (s0, geometry) = geometry?;
        if base_mass(&body.spec).is_some_and(|b| b.mass == 0.0) {
            return Err(RapierError::MasslessLink {
                link: "base".to_owned(),
            });
        }
        if let Some(i) = geometry.links().iter().position(|l| l.mass == 0.0) {
            return Err(RapierError::MasslessLink {
                link: geometry.link_label(i).to_owned(),
            });
        }
        let fr = s0.frame.ok_or(RapierError::AbstractBody)?;
        // The links' motors within the drive criterion for this step.
        let opts = RapierOptions {
            link_motor_stiffness: super::options::link_stiffness(
                opts.link_motor_stiffness,
                opts.dt,
                opts.substeps,
            ),
            ..opts
        };
        let params = integration_parameters(&opts);
        let mut world = World::default();
        let bm = base_mass(&body.spec).ok_or(RapierError::AbstractBody)?;
        let horizon = body.spec.experiment.horizon;
        let link_states = states(geometry.links(), 0.0);
        let mut systems = Vec::with_capacity(g0s.len());
        let mut first_start = None;
        for g0 in g0s {
            let start = Start::new(&fr, g0, eps)?;
            let base_com_world = start.x_base + start.q * bm.center;
            let base_velocity = start.velocity(&base_com_world);
            let base = world.insert(free_body(
                mass_props(&bm.center, bm.mass, &bm.inertia),
                Pose::from_parts(to_rapier_vector(&start.x_base), start.rot),
                to_rapier_vector(&base_velocity),
                to_rapier_vector(&start.omega),
                opts.gyro == Gyro::Rapier,
            ));
            let mut points = Vec::new();
            for p in &body.spec.point_mass {
                points.push(world.add_point(p, base, &start, eps, &opts)?);
            }
            let mut rotors = Vec::new();
            for r in &body.spec.rotor {
                rotors.push(world.add_rotor(r, base, &start, eps, &opts, horizon)?);
            }
            let mut links: Vec<LinkPart> = Vec::with_capacity(link_states.len());
            for (i, tl) in geometry.links().iter().enumerate() {
                let parent = tl.parent.map_or(base, |p| links[p].body);
                links.push(world.add_link(
                    &geometry,
                    i,
                    &link_states,
                    parent,
                    &start,
                    eps,
                    &opts,
                )?);
            }
            systems.push(System {
                base,
                points,
                rotors,
                links,
                rotation_time: s0.moments.c / g0.norm(),
            });
            first_start.get_or_insert((start.omega, base_velocity));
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
            bodies: world.bodies,
            colliders: world.colliders,
            impulse_joints: world.impulse_joints,
            multibody_joints: world.multibody_joints,
            soft_bodies: SoftBodySet::new(),
            ccd: CCDSolver::new(),
            systems,
            multibody: world.multibody,
            t: 0.0,
            rapier_seconds: 0.0,
        };
        if let (Some(_), Some((omega, v_base))) = (model.multibody, first_start) {
            model.setup_multibody(&omega, &v_base, eps)?;
        }
        Ok(model)
    }

    /// The number of copies of the body in the world.
    pub fn copies(&self) -> usize {
        self.systems.len()
    }

    /// Puts the multibody's coordinates and velocities on the initial state: link coordinates
    /// from the paths at τ = 0, the base moving with (v_base at its centre of mass, ω), the links'
    /// rates prescribed; every damping zeroed (rapier puts 0.1 on every free coordinate).
    fn setup_multibody(
        &mut self,
        omega: &Vector3<f64>,
        v_base: &Vector3<f64>,
        eps: f64,
    ) -> Result<(), RapierError> {
        let mut disp = Vec::new();
        let rates = self.prescribed_rates(0.5 * self.opts.dt);
        let sys = &self.systems[0];
        let coords: Vec<(Link, Vec<f64>)> = sys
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
                let r0 = if i < sys.points.len() {
                    match (&sys.points[i].kind, &sys.points[i].path) {
                        (PointJoint::Line, PathSpec::Line { s, .. }) => {
                            vec![s.sample(0.0).d1 * eps]
                        }
                        (_, path) => {
                            let d = path_state(path, 0.0).dr * eps;
                            vec![d.x, d.y, d.z]
                        }
                    }
                } else {
                    vec![sys.rotors[i - sys.points.len()].spin.sample(0.0).d1 * eps]
                };
                debug_assert_eq!(r0.len(), r.len());
                (*link, r0)
            })
            .collect();
        {
            let bodies = &mut self.bodies;
            let mh = self
                .multibody
                .ok_or(RapierError::Incompatible("the model has no multibody"))?;
            let (mb, _) = self
                .multibody_joints
                .get_mut(mh)
                .ok_or(RapierError::Incompatible("the multibody is gone"))?;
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
            let vel = self.velocities(0);
            (v_base - vel[0].1, omega - vel[0].2)
        };
        self.add_root_twist(&dv, &dw)
    }
}
