//! A body as MuJoCo XML (MJCF): the bodies, joints, motors and the start keyframe of the model
//! described in [`super`], and the prescribed joint trajectories that go with it.
//!
//! Numbers are written with Rust's shortest round-trip formatting, so MuJoCo's parser reads
//! back the same doubles (`tests/val_mujoco.rs` compiles the file and compares its masses,
//! centres and inertias with ours).

use super::MujocoError;
use crate::body::{Body, Kind, PathSpec, Profile};
use crate::kinematics::{spherical_motion, Motion};
use crate::mass_geometry::{base_mass, rotor_inertia, MultibodyGeometry, WorldStart};
use crate::output::units::{Row, SLOW_TIME, TIME};
use crate::setting::SettingError;
use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use serde::Serialize;
use std::fmt::Write;

/// The default integration step written into the file (MuJoCo's RK4 at this step keeps the
/// world angular momentum of the shipped bodies to about 1e-11 over 1000 time units).
pub const DEFAULT_TIMESTEP: f64 = 1e-3;

/// The RK4 step of MuJoCo capture ensembles (`capture --engine mujoco`, `evidence
/// --full-engine mujoco` at ε = 1e-3): the outcomes need less than a trajectory. On 160 paired
/// Sobol starts of rotor_case1 at ε = 1e-3 every step from 5e-3 to 0.5 ends every start where
/// the reduced model (DOP853) does, the world-L drift fourth order in the step (2.0e-7 at 0.1,
/// 1.3e-4 at 0.5); at 1, 122 of 160 starts exceed the drift guard (docs/mujoco.md, the dt
/// study, results/mujoco_dt/). 0.1 is five times below the largest step that kept every
/// outcome.
pub const ENSEMBLE_DT: f64 = 0.1;

/// The kind of a part joint.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum JointKind {
    /// A slide joint: its coordinate is a length.
    Slide,
    /// A hinge: its coordinate is an angle in radians.
    Hinge,
    /// A ball joint: four coordinates (a unit quaternion w, x, y, z) and three velocities (the
    /// angular velocity in the child's frame, as MuJoCo integrates them); the body file's and the
    /// trajectory table's coordinates are the rotation vector θ with exp([θ]×) the rotation.
    Ball,
}

/// Which prescribed coordinate a part joint carries.
#[derive(Debug, Clone, PartialEq)]
enum Drive {
    /// s(τ) of a line path.
    Line(Profile),
    /// One coordinate of a 3-D curve.
    Curve(Profile),
    /// The spin angle φ(τ) of a rotor.
    Spin(Profile),
    /// A link's hinge angle or slide displacement.
    Link(Profile),
    /// A link's ball joint: its rotation vector θ(τ).
    Ball([Profile; 3]),
}

/// A part joint of the model, in MuJoCo's order of its coordinates.
#[derive(Debug, Clone, PartialEq)]
pub struct MjcfJoint {
    /// Its name in the file (also its motor's, with `_x`, `_y`, `_z` for a ball's three).
    pub name: String,
    /// Slide, hinge or ball.
    pub kind: JointKind,
    drive: Drive,
    /// The link it moves (tree order), `None` for a point mass's or a rotor's.
    pub link: Option<usize>,
    /// Its first coordinate in qpos.
    pub qpos_adr: usize,
    /// Its first velocity in qvel.
    pub dof_adr: usize,
}

/// The prescribed state of one joint at one time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointState {
    /// Coordinate q.
    pub q: f64,
    /// dq/dt.
    pub qdot: f64,
    /// d²q/dt².
    pub qddot: f64,
}

/// A profile's value and its time derivatives at t = τ/ε.
fn component(p: &Profile, tau: f64, eps: f64) -> JointState {
    let s = p.sample(tau);
    JointState {
        q: s.value,
        qdot: eps * s.d1,
        qddot: eps * eps * s.d2,
    }
}

impl MjcfJoint {
    /// The profile of the prescribed coordinate (a ball's first rotation-vector component).
    fn profile(&self) -> &Profile {
        match &self.drive {
            Drive::Line(p) | Drive::Curve(p) | Drive::Spin(p) | Drive::Link(p) => p,
            Drive::Ball(r) => &r[0],
        }
    }

    /// The prescribed coordinate of a slide or hinge and its time derivatives at t = τ/ε (a
    /// ball's first rotation-vector component).
    pub fn state(&self, tau: f64, eps: f64) -> JointState {
        component(self.profile(), tau, eps)
    }

    /// The prescribed coordinates and their time derivatives at t = τ/ε: one for a slide or a
    /// hinge, the rotation vector's three for a ball.
    pub fn components(&self, tau: f64, eps: f64) -> Vec<JointState> {
        match &self.drive {
            Drive::Ball(r) => r.iter().map(|p| component(p, tau, eps)).collect(),
            _ => vec![self.state(tau, eps)],
        }
    }

    /// Its number of coordinates in qpos (4 for a ball) and of velocities in qvel (3).
    pub fn sizes(&self) -> (usize, usize) {
        match self.kind {
            JointKind::Ball => (4, 3),
            _ => (1, 1),
        }
    }

    /// Whether it drives a rotor (its error is a rate, not a coordinate).
    pub fn is_rotor(&self) -> bool {
        matches!(self.drive, Drive::Spin(_))
    }

    /// MuJoCo's prescribed qpos of the joint at τ: the coordinate, or a ball's quaternion
    /// (w, x, y, z) of exp([θ]×).
    pub fn qpos(&self, tau: f64) -> Vec<f64> {
        match &self.drive {
            Drive::Ball(r) => {
                let q = UnitQuaternion::from_matrix(&spherical_motion(r, tau).rotation);
                vec![q.w, q.i, q.j, q.k]
            }
            _ => vec![self.state(tau, 1.0).q],
        }
    }

    /// MuJoCo's prescribed qvel and qacc of the joint at t = τ/ε: the coordinate's rates, or a
    /// ball's angular velocity in the child's frame Jᵀ ω_j and its rate Jᵀ ω_j′ (the term
    /// J′ᵀ ω_j = −Jᵀ [ω_j]× ω_j vanishes), each ε·d/dτ.
    pub fn rates(&self, tau: f64, eps: f64) -> (Vec<f64>, Vec<f64>) {
        match &self.drive {
            Drive::Ball(r) => {
                let j = spherical_motion(r, tau);
                let w = j.rotation.transpose() * j.omega * eps;
                let dw = j.rotation.transpose() * j.d_omega * (eps * eps);
                (vec![w.x, w.y, w.z], vec![dw.x, dw.y, dw.z])
            }
            _ => {
                let s = self.state(tau, eps);
                (vec![s.qdot], vec![s.qddot])
            }
        }
    }
}

/// One row of the trajectory table: a joint's prescribed coordinate at one time.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrajectoryRow {
    /// Time t.
    pub t: f64,
    /// Slow time τ = εt.
    pub tau: f64,
    /// The joint's name in the MJCF file (a ball's with `[x]`, `[y]`, `[z]` for the components
    /// of its rotation vector).
    pub joint: String,
    /// Slide, hinge or ball.
    pub kind: JointKind,
    /// Its (first) qpos index in MuJoCo.
    pub qpos_index: usize,
    /// q.
    pub q: f64,
    /// dq/dt.
    pub qdot: f64,
    /// d²q/dt².
    pub qddot: f64,
}

impl Row for TrajectoryRow {
    const UNITS: &'static [(&'static str, &'static str)] = &[
        ("t", TIME),
        ("tau", SLOW_TIME),
        ("joint", "-"),
        ("kind", "-"),
        ("qpos_index", "-"),
        (
            "q",
            "L for a slide, rad for a hinge or a ball's rotation-vector component",
        ),
        ("qdot", "L/T for a slide, rad/T for a hinge or a ball"),
        ("qddot", "L/T² for a slide, rad/T² for a hinge or a ball"),
    ];
}

/// A body as MJCF: the XML text and what an engine needs to drive it.
#[derive(Debug, Clone, PartialEq)]
pub struct Mjcf {
    /// The MuJoCo XML.
    pub xml: String,
    /// The part joints, in the order of their coordinates after the free joint's seven.
    pub joints: Vec<MjcfJoint>,
    /// The start: qpos (free joint's seven, then the part joints').
    pub qpos0: Vec<f64>,
    /// The start: qvel (free joint's six, then the part joints').
    pub qvel0: Vec<f64>,
    /// ε the start was made for.
    pub eps: f64,
    /// Slow-time horizon K.
    pub horizon: f64,
}

impl Mjcf {
    /// The motion schedule of the part joints as body-file TOML (`name = {profile}` lines, a
    /// ball's three in an array): with `[model] file = "<body>.xml"` it reads the body back
    /// (`export mjcf` writes `<body>_model.toml` so; docs/body-files.md § Models).
    pub fn schedule_toml(&self) -> String {
        let inline = |p: &Profile| {
            toml::Value::try_from(p).map_or_else(|e| format!("\"{e}\""), |v| v.to_string())
        };
        let mut out = String::new();
        for j in &self.joints {
            let value = match &j.drive {
                Drive::Line(p) | Drive::Curve(p) | Drive::Spin(p) | Drive::Link(p) => inline(p),
                Drive::Ball(ps) => format!(
                    "[{}, {}, {}]",
                    inline(&ps[0]),
                    inline(&ps[1]),
                    inline(&ps[2])
                ),
            };
            let _ = writeln!(out, "{} = {value}", j.name);
        }
        out
    }
}

/// A double as MuJoCo reads it back exactly (shortest round-trip digits).
fn num(x: f64) -> String {
    // `{:?}` is the shortest representation that parses back to the same double, in exponent
    // form for very small and very large magnitudes; -0 is written as 0.
    if x == 0.0 {
        "0".to_owned()
    } else {
        format!("{x:?}") // exact: a number of the model MuJoCo reads back
    }
}

/// A vector as MJCF's three numbers, each read back exactly ([`num`]).
fn vec3(v: &Vector3<f64>) -> String {
    format!("{} {} {}", num(v.x), num(v.y), num(v.z))
}

/// The base's `inertial` element: `diaginertia` for a diagonal tensor; otherwise its principal
/// moments and the quaternion of its principal frame, decomposed here at full precision
/// (MuJoCo's own decomposition of `fullinertia` leaves off-diagonal residues of 2e-10 of the
/// tensor, measured on the probe body of `tests/val_mujoco.rs`).
fn base_inertial(center: &Vector3<f64>, mass: f64, i: &Matrix3<f64>) -> String {
    let off = [i[(0, 1)], i[(0, 2)], i[(1, 2)]];
    if off.iter().all(|x| *x == 0.0) {
        return format!(
            r#"<inertial pos="{}" mass="{}" diaginertia="{} {} {}"/>"#,
            vec3(center),
            num(mass),
            num(i[(0, 0)]),
            num(i[(1, 1)]),
            num(i[(2, 2)])
        );
    }
    let e = nalgebra::SymmetricEigen::new(*i);
    let mut axes = e.eigenvectors;
    if axes.determinant() < 0.0 {
        axes.set_column(2, &(-axes.column(2)));
    }
    let q = UnitQuaternion::from_matrix(&axes);
    let q = q.quaternion();
    format!(
        r#"<inertial pos="{}" mass="{}" quat="{} {} {} {}" diaginertia="{} {} {}"/>"#,
        vec3(center),
        num(mass),
        num(q.w),
        num(q.i),
        num(q.j),
        num(q.k),
        num(e.eigenvalues.x),
        num(e.eigenvalues.y),
        num(e.eigenvalues.z)
    )
}

/// XML attribute text with the five special characters escaped.
fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
        .replace('\'', "&apos;")
}

/// A geom that only shows the part: no contact, no mass (inertias come from `inertial`).
const VISUAL: &str = r#"contype="0" conaffinity="0""#;

/// An error unless `timestep` is a positive step and `eps` lies in (0, 1).
fn check_step_and_eps(eps: f64, timestep: f64) -> Result<(), MujocoError> {
    if !(timestep.is_finite() && timestep > 0.0) {
        return Err(MujocoError::from(SettingError::new(
            "timestep",
            timestep,
            "a positive step",
        )));
    }
    if !(eps.is_finite() && eps > 0.0 && eps < 1.0) {
        return Err(MujocoError::from(SettingError::new(
            "epsilon",
            eps,
            "in (0, 1)",
        )));
    }
    Ok(())
}

/// The MJCF text of a model as it is written, and its part joints in the order of their
/// coordinates.
struct MjcfWriter {
    /// The XML so far.
    x: String,
    /// The part joints written so far.
    joints: Vec<MjcfJoint>,
}

// Writing to a String cannot fail: the `writeln!` results below are ignored.
impl MjcfWriter {
    /// Appends a joint after the ones written so far (its coordinates follow theirs).
    fn push_joint(&mut self, name: String, kind: JointKind, drive: Drive, link: Option<usize>) {
        let (qpos_adr, dof_adr) = self.joints.last().map_or((7, 6), |j| {
            let (nq, nv) = j.sizes();
            (j.qpos_adr + nq, j.dof_adr + nv)
        });
        self.joints.push(MjcfJoint {
            name,
            kind,
            drive,
            link,
            qpos_adr,
            dof_adr,
        });
    }

    /// Link `i` of `geometry` (tree order) as a body nested in its parent's, at its anchor with
    /// the parent's axes (the link frame at zero coordinates), its joint (none for a fixed
    /// one), its mass properties, its shape if it has one, then its children (`children[i]`),
    /// indented `depth` levels. A massless link with one child (a frame between two joints, as
    /// a model body with several joints is read) is written with it as one body holding both
    /// joints, MuJoCo's way: the body at the last link's frame, each joint at its own point.
    fn link(
        &mut self,
        geometry: &MultibodyGeometry,
        specs: &[&crate::body::LinkSpec],
        children: &[Vec<usize>],
        taken: &mut std::collections::BTreeSet<String>,
        i: usize,
        depth: usize,
    ) {
        let links = geometry.links();
        let frame = |k: usize| {
            links[k].mass == 0.0 && links[k].inertia == Matrix3::zeros() && specs[k].shape.is_none()
        };
        let mut chain = vec![i];
        while let (true, [c]) = (
            frame(chain[chain.len() - 1]),
            children[chain[chain.len() - 1]].as_slice(),
        ) {
            chain.push(*c);
        }
        let m = chain[chain.len() - 1];
        let parts: Vec<String> = chain
            .iter()
            .map(|&k| unique(taken, "l", Some(geometry.link_name(k)), k))
            .collect();
        let pad = "  ".repeat(depth);
        let at: Vector3<f64> = chain.iter().map(|&k| links[k].anchor).sum();
        let _ = writeln!(
            self.x,
            r#"{pad}<body name="{}" pos="{}">"#,
            parts[parts.len() - 1],
            vec3(&at)
        );
        for (n, &k) in chain.iter().enumerate() {
            let after: Vector3<f64> = chain[n + 1..].iter().map(|&c| links[c].anchor).sum();
            self.joint(&pad, &parts[n], &links[k].motion, &(-after), k);
        }
        let tl = &links[m];
        let _ = writeln!(
            self.x,
            "{pad}  {}",
            base_inertial(&tl.center, tl.mass, &tl.inertia)
        );
        if let Some(shape) = &specs[m].shape {
            let _ = writeln!(
                self.x,
                "{pad}  {}",
                shape_geom_at(shape, &Vector3::from(specs[m].offset))
            );
        }
        for &c in &children[m] {
            self.link(geometry, specs, children, taken, c, depth + 1);
        }
        let _ = writeln!(self.x, "{pad}</body>");
    }

    /// The joint of link `k` moving by `motion`, named `part`, at `pos` in its body's frame.
    fn joint(&mut self, pad: &str, part: &str, motion: &Motion, pos: &Vector3<f64>, k: usize) {
        let joint = match motion {
            Motion::Revolute { axis, angle } => Some((
                format!(r#"type="hinge" axis="{}""#, vec3(axis)),
                JointKind::Hinge,
                Drive::Link(angle.clone()),
            )),
            Motion::Prismatic { axis, displacement } => Some((
                format!(r#"type="slide" axis="{}""#, vec3(axis)),
                JointKind::Slide,
                Drive::Link(displacement.clone()),
            )),
            Motion::Spherical { rotation } => Some((
                r#"type="ball""#.to_owned(),
                JointKind::Ball,
                Drive::Ball(rotation.clone()),
            )),
            Motion::Fixed => None,
        };
        if let Some((attrs, kind, drive)) = joint {
            let at = if *pos == Vector3::zeros() {
                String::new()
            } else {
                format!(r#" pos="{}""#, vec3(pos))
            };
            let _ = writeln!(self.x, r#"{pad}  <joint name="{part}" {attrs}{at}/>"#);
            self.push_joint(part.to_owned(), kind, drive, Some(k));
        }
    }

    /// The opening of the file: the model, the comment saying where it comes from, the
    /// compiler and the options (RK4 at `timestep`, no gravity, contacts or limits).
    fn header(body: &Body, eps: f64, g0: &Vector3<f64>, timestep: f64) -> Self {
        let mut x = String::new();
        let name = escape(&body.name);
        let _ = writeln!(x, r#"<mujoco model="{name}">"#);
        let _ = writeln!(
            x,
            "  <!-- Written by overturn from the body `{}` at epsilon = {}: world = principal frame at t = 0, system centre of mass at rest at the origin; keyframe `start` is G = ({}) in principal axes. The part joints' prescribed coordinates are in the trajectory table written beside this file. -->",
            escape(&body.name).replace("--", "- -"),
            num(eps),
            vec3(g0)
        );
        let _ = writeln!(x, r#"  <compiler angle="radian" inertiafromgeom="false"/>"#);
        let _ = writeln!(
            x,
            r#"  <option timestep="{}" integrator="RK4" gravity="0 0 0" density="0" viscosity="0">"#,
            num(timestep)
        );
        let _ = writeln!(
            x,
            r#"    <flag contact="disable" gravity="disable" frictionloss="disable" limit="disable"/>"#
        );
        let _ = writeln!(x, "  </option>");
        Self {
            x,
            joints: Vec::new(),
        }
    }

    /// Opens the world and the base body at its start pose `start` (orientation `q`): its
    /// free joint, its mass properties `bm` and its shape if the body file gives one.
    fn open_base(
        &mut self,
        spec: &crate::body::BodySpec,
        start: &WorldStart,
        q: &nalgebra::Quaternion<f64>,
        bm: &crate::mass_geometry::RigidMass,
    ) {
        let x = &mut self.x;
        let _ = writeln!(x, "  <worldbody>");
        let _ = writeln!(
            x,
            r#"    <body name="base" pos="{}" quat="{} {} {} {}">"#,
            vec3(&start.x_base),
            num(q.w),
            num(q.i),
            num(q.j),
            num(q.k)
        );
        let _ = writeln!(x, r#"      <freejoint name="base"/>"#);
        let _ = writeln!(
            x,
            "      {}",
            base_inertial(&bm.center, bm.mass, &bm.inertia)
        );
        if let Some(shape) = spec.base.as_ref().and_then(|b| b.shape.as_ref()) {
            let _ = writeln!(x, "      {}", shape_geom(shape));
        }
    }

    /// A point mass as the body `part`: one slide joint along a line path, three along the
    /// base axes for a 3-D curve; a small sphere of its radius shows it.
    fn point_mass(&mut self, part: &str, p: &crate::body::PointMass) {
        let own = 0.4 * p.mass * p.radius * p.radius;
        let inertial = format!(
            r#"<inertial pos="0 0 0" mass="{}" diaginertia="{} {} {}"/>"#,
            num(p.mass),
            num(own),
            num(own),
            num(own)
        );
        let geom = format!(r#"<geom type="sphere" size="{}" {VISUAL}/>"#, num(p.radius));
        match &p.path {
            PathSpec::Line {
                offset,
                direction,
                s,
            } => {
                let d = crate::body::unit_vector(direction).unwrap_or_else(Vector3::x);
                let _ = writeln!(
                    self.x,
                    r#"      <body name="{part}" pos="{}">"#,
                    vec3(&Vector3::from(*offset))
                );
                let _ = writeln!(
                    self.x,
                    r#"        <joint name="{part}" type="slide" axis="{}"/>"#,
                    vec3(&d)
                );
                self.push_joint(
                    part.to_owned(),
                    JointKind::Slide,
                    Drive::Line(s.clone()),
                    None,
                );
            }
            PathSpec::Curve {
                x: px,
                y: py,
                z: pz,
            } => {
                let _ = writeln!(self.x, r#"      <body name="{part}" pos="0 0 0">"#);
                for (c, axis, prof) in [("x", "1 0 0", px), ("y", "0 1 0", py), ("z", "0 0 1", pz)]
                {
                    let _ = writeln!(
                        self.x,
                        r#"        <joint name="{part}_{c}" type="slide" axis="{axis}"/>"#
                    );
                    self.push_joint(
                        format!("{part}_{c}"),
                        JointKind::Slide,
                        Drive::Curve(prof.clone()),
                        None,
                    );
                }
            }
        }
        let x = &mut self.x;
        let _ = writeln!(x, "        {inertial}");
        let _ = writeln!(x, "        {geom}");
        let _ = writeln!(x, "      </body>");
    }

    /// A rotor as the body `part`: its local z along the rotor's axis, one hinge about it, and
    /// a cylinder of its size.
    fn rotor(&mut self, part: String, r: &crate::body::Rotor) {
        let x = &mut self.x;
        let axis = crate::body::unit_vector(&r.axis).unwrap_or_else(Vector3::y);
        let (axial, transverse) = rotor_inertia(r.mass, r.radius, r.inner_radius, r.half_length);
        let _ = writeln!(
            x,
            r#"      <body name="{part}" pos="{}" zaxis="{}">"#,
            vec3(&Vector3::from(r.position)),
            vec3(&axis)
        );
        let _ = writeln!(
            x,
            r#"        <joint name="{part}" type="hinge" axis="0 0 1"/>"#
        );
        let _ = writeln!(
            x,
            r#"        <inertial pos="0 0 0" mass="{}" diaginertia="{} {} {}"/>"#,
            num(r.mass),
            num(transverse),
            num(transverse),
            num(axial)
        );
        let _ = writeln!(
            x,
            r#"        <geom type="cylinder" size="{} {}" {VISUAL}/>"#,
            num(r.radius),
            num(r.half_length)
        );
        let _ = writeln!(x, "      </body>");
        self.push_joint(part, JointKind::Hinge, Drive::Spin(r.spin.clone()), None);
    }

    /// Closes the base and the world, writes a motor for every part joint and appends each
    /// joint's prescribed coordinate and rate at t = 0 to the start `qpos` and `qvel`.
    fn close_base_and_motors(&mut self, eps: f64, qpos: &mut Vec<f64>, qvel: &mut Vec<f64>) {
        let x = &mut self.x;
        let _ = writeln!(x, "    </body>");
        let _ = writeln!(x, "  </worldbody>");
        let _ = writeln!(x, "  <actuator>");
        for j in &self.joints {
            if j.kind == JointKind::Ball {
                // One motor per velocity, about the child frame's axes: ctrl is in qvel order.
                for (c, gear) in [("x", "1 0 0"), ("y", "0 1 0"), ("z", "0 0 1")] {
                    let _ = writeln!(
                        x,
                        r#"    <motor name="{}_{c}" joint="{}" gear="{gear}"/>"#,
                        j.name, j.name
                    );
                }
            } else {
                let _ = writeln!(
                    x,
                    r#"    <motor name="{}" joint="{}" gear="1"/>"#,
                    j.name, j.name
                );
            }
            qpos.extend(j.qpos(0.0));
            qvel.extend(j.rates(0.0, eps).0);
        }
        let _ = writeln!(x, "  </actuator>");
    }

    /// The keyframe `start` (`qpos`, `qvel`) and the end of the file.
    fn keyframe_and_end(&mut self, qpos: &[f64], qvel: &[f64]) {
        let x = &mut self.x;
        let list = |v: &[f64]| v.iter().map(|x| num(*x)).collect::<Vec<_>>().join(" ");
        let _ = writeln!(x, "  <keyframe>");
        let _ = writeln!(
            x,
            r#"    <key name="start" time="0" qpos="{}" qvel="{}"/>"#,
            list(qpos),
            list(qvel)
        );
        let _ = writeln!(x, "  </keyframe>");
        let _ = writeln!(x, "</mujoco>");
    }
}

/// The free joint's start: qpos (the base's position, then its orientation `q` as w, x, y,
/// z) and qvel (the velocity of the base's origin in world axes, then its angular velocity in
/// base axes).
fn free_joint_start(start: &WorldStart, q: &nalgebra::Quaternion<f64>) -> (Vec<f64>, Vec<f64>) {
    let qpos = vec![
        start.x_base.x,
        start.x_base.y,
        start.x_base.z,
        q.w,
        q.i,
        q.j,
        q.k,
    ];
    let omega_local = start.q.transpose() * start.omega;
    let qvel = vec![
        start.v_origin.x,
        start.v_origin.y,
        start.v_origin.z,
        omega_local.x,
        omega_local.y,
        omega_local.z,
    ];
    (qpos, qvel)
}

impl Mjcf {
    /// The MJCF of `body` at ε, started from `g0` (G in principal axes at τ = 0), with the RK4
    /// step `timestep`.
    pub fn new(
        body: &Body,
        eps: f64,
        g0: &Vector3<f64>,
        timestep: f64,
    ) -> Result<Self, MujocoError> {
        if body.kind == Kind::Abstract {
            return Err(MujocoError::AbstractBody);
        }
        check_step_and_eps(eps, timestep)?;
        let spec = &body.spec;
        let geometry = MultibodyGeometry::new(body)?;
        let fr = geometry
            .sample(0.0)?
            .frame
            .ok_or(MujocoError::AbstractBody)?;
        let start = WorldStart::new(&fr, g0, eps)?;
        let bm = base_mass(spec).ok_or(MujocoError::AbstractBody)?;
        let quat = UnitQuaternion::from_matrix(&start.q);
        let q = quat.quaternion();

        let mut w = MjcfWriter::header(body, eps, g0, timestep);
        w.open_base(spec, &start, q, &bm);
        let (mut qpos, mut qvel) = free_joint_start(&start, q);
        let mut taken = std::collections::BTreeSet::new();
        for (i, p) in spec.point_mass.iter().enumerate() {
            let part = unique(&mut taken, "p", p.name.as_deref(), i);
            w.point_mass(&part, p);
        }
        for (i, r) in spec.rotor.iter().enumerate() {
            let part = unique(&mut taken, "r", r.name.as_deref(), i);
            w.rotor(part, r);
        }
        let order = crate::body::link_order(&spec.link);
        let specs: Vec<&crate::body::LinkSpec> =
            order.iter().map(|&(i, _)| &spec.link[i]).collect();
        let mut children = vec![Vec::new(); order.len()];
        for (i, tl) in geometry.links().iter().enumerate() {
            if let Some(p) = tl.parent {
                children[p].push(i);
            }
        }
        for (i, tl) in geometry.links().iter().enumerate() {
            if tl.parent.is_none() {
                w.link(&geometry, &specs, &children, &mut taken, i, 3);
            }
        }
        w.close_base_and_motors(eps, &mut qpos, &mut qvel);
        w.keyframe_and_end(&qpos, &qvel);
        Ok(Self {
            xml: w.x,
            joints: w.joints,
            qpos0: qpos,
            qvel0: qvel,
            eps,
            horizon: spec.experiment.horizon,
        })
    }

    /// The prescribed joint coordinates at `rows` times evenly spread over [0, K/ε] (at least
    /// two), one row per joint and time.
    pub fn trajectory(&self, rows: usize) -> Result<Vec<TrajectoryRow>, MujocoError> {
        if rows < 2 {
            return Err(MujocoError::from(SettingError::new(
                "rows",
                rows as f64,
                "at least 2 (the start and the end)",
            )));
        }
        let t_end = self.horizon / self.eps;
        let mut out = Vec::with_capacity(rows * self.joints.len());
        for n in 0..rows {
            let t = t_end * n as f64 / (rows - 1) as f64;
            let tau = self.eps * t;
            for j in &self.joints {
                let parts = j.components(tau, self.eps);
                let ball = parts.len() > 1;
                for (c, s) in ["[x]", "[y]", "[z]"].iter().zip(parts) {
                    out.push(TrajectoryRow {
                        t,
                        tau,
                        joint: if ball {
                            format!("{}{c}", j.name)
                        } else {
                            j.name.clone()
                        },
                        kind: j.kind,
                        qpos_index: j.qpos_adr,
                        q: s.q,
                        qdot: s.qdot,
                        qddot: s.qddot,
                    });
                }
            }
        }
        Ok(out)
    }
}

/// Writes `out/<name>.xml` and `out/<name>_trajectory.csv` (with its provenance sidecar; the
/// table at `rows` times), atomically; returns the paths.
pub fn write(
    m: &Mjcf,
    name: &str,
    rows: usize,
    out: &std::path::Path,
    prov: &crate::output::Provenance,
) -> Result<Vec<std::path::PathBuf>, MujocoError> {
    let table = m.trajectory(rows)?;
    let xml = out.join(format!("{name}.xml"));
    crate::output::write_atomic(&xml, m.xml.as_bytes())?;
    let csv = out.join(format!("{name}_trajectory.csv"));
    prov.write_table(&csv, &table)?;
    Ok(vec![xml, csv])
}

/// The MJCF geom of a link's shape with its centre at `offset` in the link frame.
fn shape_geom_at(shape: &crate::body::Shape, offset: &Vector3<f64>) -> String {
    shape_geom(shape).replacen("<geom ", &format!(r#"<geom pos="{}" "#, vec3(offset)), 1)
}

/// The MJCF geom of a base shape (MuJoCo's cylinders and capsules lie along their local z).
fn shape_geom(shape: &crate::body::Shape) -> String {
    use crate::body::Shape;
    match shape {
        Shape::Cuboid { half_extents: h } => format!(
            r#"<geom type="box" size="{}" {VISUAL}/>"#,
            vec3(&Vector3::from(*h))
        ),
        Shape::Ball { radius } => {
            format!(r#"<geom type="sphere" size="{}" {VISUAL}/>"#, num(*radius))
        }
        Shape::Cylinder {
            half_height,
            radius,
            axis,
        } => format!(
            r#"<geom type="cylinder" size="{} {}" zaxis="{}" {VISUAL}/>"#,
            num(*radius),
            num(*half_height),
            vec3(&crate::body::unit_vector(axis).unwrap_or_else(Vector3::y))
        ),
        Shape::Capsule {
            half_height,
            radius,
            axis,
        } => format!(
            r#"<geom type="capsule" size="{} {}" zaxis="{}" {VISUAL}/>"#,
            num(*radius),
            num(*half_height),
            vec3(&crate::body::unit_vector(axis).unwrap_or_else(Vector3::y))
        ),
    }
}

/// A name for part `i` of a kind (`p` points, `r` rotors): `<kind>_<name>` with the name's
/// characters outside [A-Za-z0-9_-] replaced by `_`, or `<kind><i>`; made unique by a suffix.
fn unique(
    taken: &mut std::collections::BTreeSet<String>,
    kind: &str,
    name: Option<&str>,
    i: usize,
) -> String {
    let base = match name {
        Some(n) if !n.is_empty() => format!(
            "{kind}_{}",
            n.chars()
                .map(|c| if c.is_ascii_alphanumeric() || c == '-' {
                    c
                } else {
                    '_'
                })
                .collect::<String>()
        ),
        _ => format!("{kind}{i}"),
    };
    let mut name = base.clone();
    let mut k = 2;
    while !taken.insert(name.clone()) || name == "base" {
        name = format!("{base}_{k}");
        k += 1;
    }
    name
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_read_back_as_the_same_doubles() {
        for x in [
            0.1,
            1.0 / 3.0,
            -2.5e-17,
            6.02214076e23,
            std::f64::consts::PI,
            -0.0,
        ] {
            let back: f64 = num(x).parse().expect("a number");
            assert_eq!(back, x, "{x} written as {}", num(x));
        }
    }

    #[test]
    fn names_are_unique_and_plain() {
        let mut taken = std::collections::BTreeSet::new();
        assert_eq!(unique(&mut taken, "p", Some("a b"), 0), "p_a_b");
        assert_eq!(unique(&mut taken, "p", Some("a&b"), 1), "p_a_b_2");
        assert_eq!(unique(&mut taken, "r", None, 0), "r0");
        assert_eq!(escape(r#"<"a'&>"#), "&lt;&quot;a&apos;&amp;&gt;");
    }
}
