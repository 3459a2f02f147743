//! From a model's bodies to the base and our links.
//!
//! Our link frames keep the parent's axes at zero coordinates, so a model body turned by R
//! relative to its parent becomes a link whose axes are the base's turned by the product Q of
//! the turns above it: its joint axis becomes Q·a, its inertial centre Q·(c − d) (d the joint's
//! point) and its tensor Q·I·Qᵀ, the joint's point in the parent's link frame
//! Q_p·(p + R·d − d_p).
//!
//! A body with several joints (MJCF) moves by T·J₁(q₁)·J₂(q₂)⋯ with Jₖ = Trans(pₖ)·Mₖ(qₖ)·
//! Trans(−pₖ) in its own frame, each joint acting in the frame the ones before it moved (as
//! MuJoCo's kinematics applies them): it becomes a chain of links, one per joint, all but the
//! last massless, the k-th with its frame at pₖ and its joint at p_k − p_{k−1} in the one before.
//!
//! The schedule gives every independent joint its coordinate q(τ); the link turns or slides by
//! q − ref. A coupled joint follows its master (q − ref = Σ c_k (q_m − ref_m)^k) with exact
//! τ-derivatives; a schedule that names it too must agree with that.

use super::{
    Context, Coupling, ImportError, Imported, Model, ModelBody, ModelInertial, ModelJoint,
    ModelJointKind, Skipped,
};
use crate::body::{Base, JointSpec, LinkSpec, MassPropertiesSpec, Profile, BASE_NAME};
use nalgebra::{Matrix3, Rotation3, Vector3};
use std::collections::{BTreeMap, HashMap};

/// Largest deviation from the identity, per entry, of a turn treated as none (a ball joint's
/// rotation vector is then taken as given): rounding of a few products of f64 rotations.
const NO_TURN: f64 = 1e-12;

/// Points of [0, K] at which a coupled joint's own schedule is compared with its coupling (the
/// geometry's grid).
const COUPLING_CHECK_POINTS: usize = 2048;

/// The largest difference (relative to max(1, |q|)) between a coupled joint's own schedule and
/// its coupling still taken as agreement: a schedule written from the coupling differs from it
/// by rounding only (~1e-15); 1e-9 leaves room for coefficients rounded to ten digits.
const COUPLING_AGREEMENT: f64 = 1e-9;

/// The effective coordinate of a joint: what the link turns or slides by (q − ref).
#[derive(Debug, Clone)]
enum Effective {
    /// A hinge's or slide's.
    Scalar(Profile),
    /// A ball's rotation vector.
    Vector([Profile; 3]),
}

/// Base + links from the model's bodies, its couplings and the schedule.
pub fn build(
    model: &Model,
    schedule: &BTreeMap<String, toml::Value>,
    skipped: Skipped,
    cx: Context,
) -> Result<Imported, ImportError> {
    let mut skipped = skipped;
    let (folded, placed) = fuse_static(&model.bodies, &mut skipped);
    let bodies = folded.as_slice();
    let root = bodies
        .first()
        .ok_or_else(|| ImportError::new(None, "model", "no_bodies", "the model has no body"))?;
    let Some(root_in) = root.inertial else {
        return Err(ImportError::new(
            Some(root.line),
            format!("root \"{}\"", super::xml::elide(&root.name)),
            "missing_inertial",
            "the root (the base) has no inertial: the base needs a mass",
        ));
    };
    if let Some(j) = root.joints.first() {
        return Err(ImportError::new(
            Some(j.line),
            format!("joint \"{}\"", super::xml::elide(&j.name)),
            "root_joint",
            "the root is the free base: it cannot have a prescribed joint",
        ));
    }
    // Joints of the file the body does not have (the root's, tying it to the world; those of
    // bodies dropped as massless): a schedule entry for one is passed over, and listed.
    let present: std::collections::HashSet<&str> = bodies
        .iter()
        .flat_map(|b| b.joints.iter().map(|j| j.name.as_str()))
        .collect();
    let gone: std::collections::HashSet<&str> = model
        .bodies
        .iter()
        .flat_map(|b| b.joints.iter().map(|j| j.name.as_str()))
        .filter(|n| !present.contains(n))
        .collect();
    let mut kept = schedule.clone();
    kept.retain(|name, _| {
        let keep = !gone.contains(&name.as_str());
        if !keep {
            skipped.add("schedule entry of a joint the body does not have (the root's or a massless body's)");
        }
        keep
    });
    let coordinates = resolve(bodies, &model.couplings, &kept, cx)?;
    // Q (our link frame's axes in the base's) and d (the last joint's point in the body's
    // frame) of every body, and its link's name.
    let mut q: Vec<Matrix3<f64>> = vec![Matrix3::identity()];
    let mut d: Vec<Vector3<f64>> = vec![Vector3::zeros()];
    // Each kept body's frame origin in the base's frame at the model's pose.
    let mut origin: Vec<Vector3<f64>> = vec![Vector3::zeros()];
    let mut names: Vec<String> = vec![BASE_NAME.to_owned()];
    let mut links = Vec::new();
    for b in &bodies[1..] {
        let p = b.parent.unwrap_or(0);
        let qc = q[p] * b.rotation.matrix();
        // Massless subtrees and fixed frames are gone (`fold_massless`): what is left without
        // a mass sits on a movable joint and carries massive bodies.
        let inertial = moving_mass(b)?;
        if !crate::body::valid_name(&b.name) {
            return Err(ImportError::new(
                Some(b.line),
                format!("\"{}\"", super::xml::elide(&b.name)),
                "bad_name",
                "a body's name becomes a link's and names output files: letters, digits, '_', '-', '.', not starting with '.'",
            ));
        }
        let last = body_links(b, &names[p], q[p], qc, d[p], &coordinates, &mut links)?;
        let center = qc * (inertial.center - last);
        let t = qc * inertial.tensor * qc.transpose();
        if let Some(link) = links.last_mut() {
            link.mass_properties = Some(MassPropertiesSpec {
                mass: inertial.mass,
                center: arr(center),
                inertia: six(&t),
            });
        }
        origin.push(origin[p] + q[p] * b.position);
        q.push(qc);
        d.push(last);
        names.push(b.name.clone());
    }
    let at = Frames {
        q: &q,
        d: &d,
        origin: &origin,
        names: &names,
    };
    let closures = model
        .closures
        .iter()
        .map(|c| closure(c, &model.bodies, &placed, &at))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Imported {
        base: Base {
            shape: None,
            density: None,
            mass_properties: Some(MassPropertiesSpec {
                mass: root_in.mass,
                center: arr(root_in.center),
                inertia: six(&root_in.tensor),
            }),
        },
        links,
        skipped: skipped.list(),
        closures,
    })
}

/// The kept bodies' frames at the model's pose: their axes Q, the point d of their last joint
/// (their link frame's origin) in their frame, their frame's origin in the base's, their
/// links' names.
struct Frames<'a> {
    q: &'a [Matrix3<f64>],
    d: &'a [Vector3<f64>],
    origin: &'a [Vector3<f64>],
    names: &'a [String],
}

/// A loop closure in our links: the anchor of body 1 in the base's frame at the model's pose,
/// then in each body's link frame (whose axes are the base's at the model's pose).
fn closure(
    c: &super::ModelClosure,
    bodies: &[ModelBody],
    placed: &[Placement],
    at: &Frames,
) -> Result<super::Closure, ImportError> {
    let find = |name: &str| -> Result<(usize, Frame), ImportError> {
        let i = bodies.iter().position(|b| b.name == name).ok_or_else(|| {
            ImportError::new(
                Some(c.line),
                c.element.clone(),
                "unknown_body",
                format!(
                    "names the body \"{}\", which the model lacks",
                    super::xml::elide(name)
                ),
            )
        })?;
        placed[i].ok_or_else(|| {
            ImportError::new(Some(c.line), c.element.clone(), "unsupported", format!("the body \"{}\" carries no mass and was dropped: a closure on it holds nothing", super::xml::elide(name)))
        })
    };
    let (k1, (p1, r1)) = find(&c.body1)?;
    let (k2, _) = find(&c.body2)?;
    // The anchor in the base's frame, then from each link frame's origin (base axes).
    let point = at.origin[k1] + at.q[k1] * (p1 + r1 * c.anchor);
    let from = |k: usize| point - (at.origin[k] + at.q[k] * at.d[k]);
    Ok(super::Closure {
        element: c.element.clone(),
        link1: at.names[k1].clone(),
        point1: arr(from(k1)),
        link2: at.names[k2].clone(),
        point2: arr(from(k2)),
        weld: c.weld,
    })
}

/// The smallest mass and principal moment MuJoCo takes for a moving body (its `mjMINVAL`; it
/// refuses a body on a joint below it with "mass and inertia of moving bodies must be larger
/// than mjMINVAL").
const MJMINVAL: f64 = 1e-15;

/// A moving body's mass (its fixed descendants fused in), as MuJoCo takes it: a mass and
/// principal moments of at least [`MJMINVAL`], a tensor a body's.
fn moving_mass(b: &ModelBody) -> Result<ModelInertial, ImportError> {
    let refuse = |what: String| {
        ImportError::new(
            Some(b.line),
            format!("body \"{}\"", super::xml::elide(&b.name)),
            "massless_moving_body",
            format!("{what}: MuJoCo refuses it (\"mass and inertia of moving bodies must be larger than mjMINVAL\", {MJMINVAL:e}), and so do we; give it a mass and a tensor"),
        )
    };
    let Some(i) = b.inertial else {
        return Err(refuse(
            "moves on a joint and has no mass, nor a fixed body with one".to_owned(),
        ));
    };
    let moments = crate::rigid_body::physical_moments(&i.tensor);
    let smallest = match moments {
        Ok(m) | Err(m) => m.iter().copied().fold(f64::INFINITY, f64::min),
    };
    if !(i.mass >= MJMINVAL && smallest >= MJMINVAL) {
        use super::xml::short;
        return Err(refuse(format!(
            "moves on a joint with mass {} and smallest principal moment {}",
            short(i.mass),
            short(smallest)
        )));
    }
    if moments.is_err() {
        return Err(ImportError::new(
            Some(b.line),
            format!("body \"{}\"", super::xml::elide(&b.name)),
            "not_an_inertia",
            "its tensor (its fixed bodies' included) is not a body's: each principal moment must be at most the sum of the others",
        ));
    }
    Ok(i)
}

/// The links of body `b` (one per joint, a fixed one if it has none; the last named as the
/// body and given its mass by the caller, the others massless), hanging from `parent` whose
/// axes are `qp` and whose last joint sits at `dp` in its frame; `qc` is the body's axes.
/// Returns the point of its last joint in its frame.
fn body_links(
    b: &ModelBody,
    parent: &str,
    qp: Matrix3<f64>,
    qc: Matrix3<f64>,
    dp: Vector3<f64>,
    coordinates: &HashMap<String, Effective>,
    links: &mut Vec<LinkSpec>,
) -> Result<Vector3<f64>, ImportError> {
    let first = b.joints.first().map_or(Vector3::zeros(), |j| j.point);
    let mut anchor = qp * (b.position + b.rotation * first - dp);
    let mut parent = parent.to_owned();
    let massless = || MassPropertiesSpec {
        mass: 0.0,
        center: [0.0; 3],
        inertia: [0.0; 6],
    };
    if b.joints.is_empty() {
        links.push(link(
            &b.name,
            &parent,
            JointSpec::Fixed {
                anchor: arr(anchor),
            },
        ));
        links.last_mut().expect("pushed").mass_properties = Some(massless());
        return Ok(Vector3::zeros());
    }
    for (k, j) in b.joints.iter().enumerate() {
        let joint = match (&coordinates[&j.name], j.kind) {
            (Effective::Scalar(angle), ModelJointKind::Hinge) => JointSpec::Revolute {
                anchor: arr(anchor),
                axis: arr(qc * j.axis),
                angle: angle.clone(),
            },
            (Effective::Scalar(displacement), ModelJointKind::Slide) => JointSpec::Prismatic {
                anchor: arr(anchor),
                axis: arr(qc * j.axis),
                displacement: displacement.clone(),
            },
            (Effective::Vector(rotation), ModelJointKind::Ball) => JointSpec::Spherical {
                anchor: arr(anchor),
                rotation: turned(rotation, &qc),
            },
            _ => unreachable!("`resolve` gives a ball a vector and the others a scalar"),
        };
        let name = if k + 1 == b.joints.len() {
            b.name.clone()
        } else {
            format!("{}.{}", b.name, sanitized(&j.name))
        };
        links.push(link(&name, &parent, joint));
        links.last_mut().expect("pushed").mass_properties = Some(massless());
        if let Some(next) = b.joints.get(k + 1) {
            anchor = qc * (next.point - j.point);
        }
        parent = name;
    }
    Ok(b.joints.last().map_or(Vector3::zeros(), |j| j.point))
}

/// A ball's rotation vector given in its body's frame (θ, as MuJoCo's ball turns the body by
/// exp([θ]×) on the right), in the link's axes: Q·exp([θ]×) = exp([Qθ]×)·Q, so the link turns by
/// Qθ, each component a weighted sum of the schedule's three (unchanged for a body not turned).
fn turned(rotation: &[Profile; 3], q: &Matrix3<f64>) -> [Profile; 3] {
    if (q - Matrix3::identity()).amax() <= NO_TURN {
        return rotation.clone();
    }
    std::array::from_fn(|i| Profile::Sum {
        terms: (0..3)
            .filter(|&j| q[(i, j)] != 0.0)
            .map(|j| crate::body::profile::Term {
                weight: q[(i, j)],
                profile: rotation[j].clone(),
            })
            .collect(),
    })
}

fn link(name: &str, parent: &str, joint: JointSpec) -> LinkSpec {
    LinkSpec {
        name: name.to_owned(),
        parent: parent.to_owned(),
        joint,
        shape: None,
        offset: [0.0; 3],
        density: None,
        mass_properties: None,
    }
}

/// `name` with every character a link name may not hold replaced by `_`.
fn sanitized(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || "_-.".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect()
}

fn arr(v: Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// The schedule's element name for joint `name`.
fn entry(name: &str) -> String {
    format!("[model.schedule] {}", super::xml::elide(name))
}

/// Every movable joint's effective coordinate: its schedule's q − ref, or for a coupled joint
/// its coupling's polynomial of its master's.
fn resolve(
    bodies: &[ModelBody],
    couplings: &[Coupling],
    schedule: &BTreeMap<String, toml::Value>,
    cx: Context,
) -> Result<HashMap<String, Effective>, ImportError> {
    let body_file = cx.body_file;
    let movable: Vec<&ModelJoint> = bodies.iter().flat_map(|b| b.joints.iter()).collect();
    let by_name: HashMap<&str, &ModelJoint> =
        movable.iter().map(|j| (j.name.as_str(), *j)).collect();
    let mut names = std::collections::HashSet::with_capacity(movable.len());
    for j in &movable {
        if !names.insert(j.name.as_str()) {
            return Err(ImportError::new(
                Some(j.line),
                format!("joint \"{}\"", super::xml::elide(&j.name)),
                "duplicate_name",
                "a second movable joint of this name: one schedule entry cannot tell them apart",
            ));
        }
    }
    let mut coupled: HashMap<&str, &Coupling> = HashMap::new();
    for c in couplings {
        check_coupling(c, &by_name)?;
        if coupled.insert(c.joint.as_str(), c).is_some() {
            return Err(ImportError::new(
                Some(c.line),
                c.element.clone(),
                "coupled_twice",
                format!(
                    "joint \"{}\" follows a second coupling: one may set it",
                    super::xml::elide(&c.joint)
                ),
            ));
        }
    }
    let independent = || {
        let names: Vec<&str> = movable
            .iter()
            .map(|j| j.name.as_str())
            .filter(|n| !coupled.contains_key(n))
            .collect();
        if names.is_empty() {
            "none: the model has no independent movable joint".to_owned()
        } else {
            names.join(", ")
        }
    };
    for name in schedule.keys() {
        if !by_name.contains_key(name.as_str()) {
            return Err(ImportError::new(
                None,
                entry(name),
                "unknown_joint",
                format!(
                    "names no movable joint of the model{} (the independent ones: {})",
                    super::xml::did_you_mean(name, movable.iter().map(|j| j.name.as_str())),
                    independent()
                ),
            )
            .in_file(body_file));
        }
    }
    check_chains(&movable, &coupled)?;
    let mut out: HashMap<String, Effective> = HashMap::new();
    for j in &movable {
        effective(j, &by_name, &coupled, schedule, cx, &mut out, 0)?;
    }
    Ok(out)
}

/// The longest chain of couplings accepted (a joint following one that follows another …):
/// each link of a chain nests the coupled joint's profile one level deeper in its master's
/// (evaluated by recursion, as the resolution is), so the chain is bounded before anything
/// recurses on it. A mimic chain in a robot is a few joints long (a gripper's fingers).
pub const MAX_COUPLING_CHAIN: usize = 64;

/// Every chain of couplings ends at an independent joint (no loop) within
/// [`MAX_COUPLING_CHAIN`] links; checked without recursion, each joint's length once.
fn check_chains(
    movable: &[&ModelJoint],
    coupled: &HashMap<&str, &Coupling>,
) -> Result<(), ImportError> {
    let mut length: HashMap<&str, usize> = HashMap::new();
    for j in movable {
        let mut walk: Vec<&str> = Vec::new();
        let mut at = j.name.as_str();
        let base = loop {
            if let Some(&n) = length.get(at) {
                break n;
            }
            let Some(c) = coupled.get(at) else {
                break 0;
            };
            if walk.contains(&at) || walk.len() > MAX_COUPLING_CHAIN {
                let (kind, why) = if walk.contains(&at) {
                    (
                        "coupling_loop",
                        "the couplings close a loop: no joint of it is independent".to_owned(),
                    )
                } else {
                    (
                        "coupling_chain",
                        format!("a chain of more than {MAX_COUPLING_CHAIN} couplings (each joint following the next) starts at joint \"{}\": refused (each link of a chain nests a profile one level deeper)", super::xml::elide(&j.name)),
                    )
                };
                return Err(ImportError::new(Some(c.line), c.element.clone(), kind, why));
            }
            walk.push(at);
            match &c.master {
                Some(m) => at = m.as_str(),
                None => break 0,
            }
        };
        if base + walk.len() > MAX_COUPLING_CHAIN {
            let c = coupled[j.name.as_str()];
            return Err(ImportError::new(
                Some(c.line),
                c.element.clone(),
                "coupling_chain",
                format!("a chain of more than {MAX_COUPLING_CHAIN} couplings (each joint following the next) starts at joint \"{}\": refused (each link of a chain nests a profile one level deeper)", super::xml::elide(&j.name)),
            ));
        }
        for (k, name) in walk.iter().rev().enumerate() {
            length.insert(name, base + k + 1);
        }
    }
    Ok(())
}

/// The coupling's joints exist and are hinges or slides.
fn check_coupling(c: &Coupling, by_name: &HashMap<&str, &ModelJoint>) -> Result<(), ImportError> {
    for name in std::iter::once(&c.joint).chain(c.master.as_ref()) {
        match by_name.get(name.as_str()) {
            None => {
                return Err(ImportError::new(
                    Some(c.line),
                    c.element.clone(),
                    "unknown_joint",
                    format!("couples \"{}\", which is no movable joint of the model", super::xml::elide(name)),
                ))
            }
            Some(j) if j.kind == ModelJointKind::Ball => {
                return Err(ImportError::new(
                    Some(c.line),
                    c.element.clone(),
                    "coupled_ball",
                    format!("couples the ball joint \"{}\": a coupling relates two scalar coordinates (MuJoCo's joint equality takes hinges and slides)", super::xml::elide(name)),
                ))
            }
            Some(_) => {}
        }
    }
    Ok(())
}

/// Joint `j`'s effective coordinate, into `out` (its master's first).
fn effective(
    j: &ModelJoint,
    by_name: &HashMap<&str, &ModelJoint>,
    coupled: &HashMap<&str, &Coupling>,
    schedule: &BTreeMap<String, toml::Value>,
    cx: Context,
    out: &mut HashMap<String, Effective>,
    depth: usize,
) -> Result<(), ImportError> {
    if out.contains_key(&j.name) {
        return Ok(());
    }
    let given = schedule.get(&j.name);
    let Some(c) = coupled.get(j.name.as_str()) else {
        let v = given.ok_or_else(|| {
            ImportError::new(
                Some(j.line),
                format!("joint \"{}\"", super::xml::elide(&j.name)),
                "unscheduled_joint",
                format!(
                    "has no schedule: give it a profile of τ or a constant in the body file's [model.schedule] ({} = …)",
                    j.name
                ),
            )
        })?;
        let e = match j.kind {
            ModelJointKind::Ball => Effective::Vector(vector(&j.name, v, cx)?),
            _ => Effective::Scalar(less(scalar(&j.name, v, cx)?, j.reference)),
        };
        out.insert(j.name.clone(), e);
        return Ok(());
    };
    if depth > by_name.len() {
        return Err(ImportError::new(
            Some(c.line),
            c.element.clone(),
            "coupling_loop",
            "the couplings close a loop: no joint of it is independent",
        ));
    }
    let master = match &c.master {
        Some(m) => {
            let mj = by_name[m.as_str()];
            effective(mj, by_name, coupled, schedule, cx, out, depth + 1)?;
            match &out[m] {
                Effective::Scalar(p) => p.clone(),
                Effective::Vector(_) => unreachable!("checked: a coupling's master is scalar"),
            }
        }
        None => Profile::Constant { value: 0.0 },
    };
    let follows = if c.coefficients == [0.0, 1.0] {
        master
    } else {
        Profile::Polynomial {
            coefficients: c.coefficients.clone(),
            of: Box::new(master),
        }
    };
    if let Some(v) = given {
        let own = less(scalar(&j.name, v, cx)?, j.reference);
        agree(j, c, &own, &follows, cx)?;
    }
    out.insert(j.name.clone(), Effective::Scalar(follows));
    Ok(())
}

/// A coupled joint's own schedule agrees with its coupling on the grid over [0, K].
fn agree(
    j: &ModelJoint,
    c: &Coupling,
    own: &Profile,
    follows: &Profile,
    cx: Context,
) -> Result<(), ImportError> {
    for n in 0..=COUPLING_CHECK_POINTS {
        let tau = cx.horizon * n as f64 / COUPLING_CHECK_POINTS as f64;
        let (a, b) = (own.value(tau), follows.value(tau));
        let agrees = (a - b).abs() <= COUPLING_AGREEMENT * b.abs().max(1.0);
        if !agrees {
            use super::xml::short;
            return Err(ImportError::new(
                None,
                entry(&j.name),
                "coupled_schedule",
                format!(
                    "this joint follows the coupling {} (line {} of the model), and its schedule parts from it at τ = {}: {} against the coupling's {} (give no schedule for it, or one that agrees to {COUPLING_AGREEMENT:e})",
                    c.element,
                    c.line,
                    short(tau),
                    short(a + j.reference),
                    short(b + j.reference)
                ),
            )
            .in_file(cx.body_file));
        }
    }
    Ok(())
}

/// q − ref (q itself when ref = 0).
fn less(q: Profile, reference: f64) -> Profile {
    if reference == 0.0 {
        q
    } else {
        Profile::Polynomial {
            coefficients: vec![-reference, 1.0],
            of: Box::new(q),
        }
    }
}

/// The moving bodies of the model, each with the mass of the fixed bodies it carries: a body
/// without joints is fused into its parent (its mass, centre and tensor carried over, its
/// children hung from the parent), which changes no mass geometry and is how MuJoCo's
/// `fusestatic` reads a model; the root takes its fixed descendants. Then a subtree without
/// any mass is dropped (sensor and tool frames). What is left without a mass sits on a joint
/// and carries massive bodies: [`build`] refuses it, as MuJoCo does.
/// Where a body of the model went: the index of the kept body it is (or was fused into), and
/// its frame's pose in that body's frame; `None` for a body dropped or above the root.
type Placement = Option<(usize, Frame)>;

/// A frame's origin and turn in another's.
type Frame = (Vector3<f64>, Rotation3<f64>);

fn fuse_static(bodies: &[ModelBody], skipped: &mut Skipped) -> (Vec<ModelBody>, Vec<Placement>) {
    let n = bodies.len();
    let root = new_root(bodies, skipped);
    // Each body's host (the nearest moving ancestor-or-self, or the root) and its pose there;
    // `usize::MAX` for a body not below the root.
    let mut host = vec![usize::MAX; n];
    let mut pose: Vec<(Vector3<f64>, Rotation3<f64>)> =
        vec![(Vector3::zeros(), Rotation3::identity()); n];
    for (i, b) in bodies.iter().enumerate() {
        match b.parent {
            _ if i == root => host[i] = i,
            Some(p) if host[p] == usize::MAX => {}
            Some(p) if b.joints.is_empty() => {
                host[i] = host[p];
                pose[i] = (pose[p].0 + pose[p].1 * b.position, pose[p].1 * b.rotation);
            }
            Some(_) => host[i] = i,
            None => {}
        }
    }
    let mut parts: Vec<Vec<ModelInertial>> = vec![Vec::new(); n];
    for (i, b) in bodies.iter().enumerate() {
        if host[i] == usize::MAX {
            continue;
        }
        if let Some(m) = &b.inertial {
            let (p, r) = pose[i];
            parts[host[i]].push(ModelInertial {
                mass: m.mass,
                center: p + r * m.center,
                tensor: r.matrix() * m.tensor * r.matrix().transpose(),
            });
            if host[i] != i {
                skipped.add("fixed body (fused into its parent)");
            }
        }
    }
    // The moving bodies (and the root), re-indexed; a parent before its children.
    let mut index = vec![usize::MAX; n];
    let mut out: Vec<ModelBody> = Vec::new();
    for (i, b) in bodies.iter().enumerate() {
        if host[i] != i {
            if host[i] != usize::MAX && b.inertial.is_none() {
                skipped.add("massless frame");
            }
            continue;
        }
        let (parent, position, rotation) = match b.parent {
            _ if i == root => (None, Vector3::zeros(), Rotation3::identity()),
            None => (None, Vector3::zeros(), Rotation3::identity()),
            Some(p) => {
                let (hp, hr) = pose[p];
                (Some(index[host[p]]), hp + hr * b.position, hr * b.rotation)
            }
        };
        index[i] = out.len();
        out.push(ModelBody {
            parent,
            position,
            rotation,
            inertial: combine(&parts[i]),
            // The root's joints tie it to what is not the body: the base is free.
            joints: if i == root {
                Vec::new()
            } else {
                b.joints.clone()
            },
            ..b.clone()
        });
    }
    let (out, kept) = drop_massless(out, skipped);
    let placed = (0..n)
        .map(|i| {
            let h = host[i];
            (h != usize::MAX && index[h] != usize::MAX && kept[index[h]] != usize::MAX)
                .then(|| (kept[index[h]], pose[i]))
        })
        .collect();
    (out, placed)
}

/// Whether each body, or one below it, has mass (children after their parents).
fn massive(bodies: &[ModelBody]) -> Vec<bool> {
    let mut massive = vec![false; bodies.len()];
    for i in (0..bodies.len()).rev() {
        massive[i] |= bodies[i].inertial.is_some();
        if let (true, Some(p)) = (massive[i], bodies[i].parent) {
            massive[p] = true;
        }
    }
    massive
}

/// The root: the model's, or where it is massless and carries mass on one child only (a
/// robot's `world` or footprint frame), that child (repeatedly), fixed to it or not.
fn new_root(bodies: &[ModelBody], skipped: &mut Skipped) -> usize {
    let n = bodies.len();
    let massive = massive(bodies);
    let mut root = 0;
    while bodies.get(root).is_some_and(|b| b.inertial.is_none()) {
        let kids: Vec<usize> = (0..n)
            .filter(|&k| bodies[k].parent == Some(root) && massive[k])
            .collect();
        match kids.as_slice() {
            [k] => {
                skipped.add("massless root");
                // Hung from a massless root by joints (a URDF's `world` link): the body is
                // free instead, as a root's joints to the world are.
                for _ in &bodies[*k].joints {
                    skipped.add("joint to a massless root (the base is free)");
                }
                root = *k;
            }
            _ => break,
        }
    }
    root
}

/// `bodies` without the subtrees that carry no mass (a parent before its children), and the
/// new index of each body (`usize::MAX`: dropped).
fn drop_massless(bodies: Vec<ModelBody>, skipped: &mut Skipped) -> (Vec<ModelBody>, Vec<usize>) {
    let n = bodies.len();
    let massive = massive(&bodies);
    let mut index = vec![usize::MAX; n];
    let mut out = Vec::with_capacity(n);
    for (i, b) in bodies.into_iter().enumerate() {
        if i > 0 && !massive[i] {
            skipped.add("massless frame");
            continue;
        }
        index[i] = out.len();
        out.push(ModelBody {
            parent: b.parent.map(|p| index[p]),
            ..b
        });
    }
    (out, index)
}

/// One inertial of several in one frame (parallel axes); their tensors summed when they carry
/// no mass (a tensor without mass, as MuJoCo keeps it on a body of mass 0).
fn combine(parts: &[ModelInertial]) -> Option<ModelInertial> {
    match parts {
        [] => None,
        [one] => Some(*one),
        _ => {
            let m: f64 = parts.iter().map(|p| p.mass).sum();
            let c = if m > 0.0 {
                parts
                    .iter()
                    .map(|p| p.center * p.mass)
                    .sum::<Vector3<f64>>()
                    / m
            } else {
                Vector3::zeros()
            };
            let t = parts
                .iter()
                .map(|p| {
                    let r = p.center - c;
                    p.tensor + (Matrix3::identity() * r.norm_squared() - r * r.transpose()) * p.mass
                })
                .sum();
            Some(ModelInertial {
                mass: m,
                center: c,
                tensor: t,
            })
        }
    }
}

/// [Ixx, Iyy, Izz, Ixy, Ixz, Iyz] of a tensor (its symmetric part).
fn six(t: &Matrix3<f64>) -> [f64; 6] {
    [
        t[(0, 0)],
        t[(1, 1)],
        t[(2, 2)],
        0.5 * (t[(0, 1)] + t[(1, 0)]),
        0.5 * (t[(0, 2)] + t[(2, 0)]),
        0.5 * (t[(1, 2)] + t[(2, 1)]),
    ]
}

/// A hinge's or slide's schedule: a number (a constant) or a profile.
fn scalar(joint: &str, v: &toml::Value, cx: Context) -> Result<Profile, ImportError> {
    let bad =
        |m: String| ImportError::new(None, entry(joint), "bad_schedule", m).in_file(cx.body_file);
    match v {
        toml::Value::Float(x) => Ok(Profile::Constant { value: *x }),
        toml::Value::Integer(x) => Ok(Profile::Constant { value: *x as f64 }),
        toml::Value::Table(_) => v
            .clone()
            .try_into::<Profile>()
            .map_err(|e| bad(format!("not a profile: {e}"))),
        other => Err(bad(format!(
            "a hinge or slide takes a profile {{ kind = .. }} or a number, not {}",
            other.type_str()
        ))),
    }
}

/// A ball's schedule: three profiles or numbers (the rotation vector).
fn vector(joint: &str, v: &toml::Value, cx: Context) -> Result<[Profile; 3], ImportError> {
    match v {
        toml::Value::Array(items) if items.len() == 3 => {
            let p: Vec<Profile> = items
                .iter()
                .map(|x| scalar(joint, x, cx))
                .collect::<Result<_, _>>()?;
            Ok([p[0].clone(), p[1].clone(), p[2].clone()])
        }
        _ => Err(ImportError::new(
            None,
            entry(joint),
            "bad_schedule",
            format!(
                "a ball joint takes three profiles or numbers: its rotation vector θx, θy, θz (radians, the joint's body frame), not {}",
                match v {
                    toml::Value::Array(items) => format!("an array of length {}", items.len()),
                    other => format!("a {}", other.type_str()),
                }
            ),
        )
        .in_file(cx.body_file)),
    }
}
