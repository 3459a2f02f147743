//! The URDF reader: `<link>`s with their `<inertial>` (origin xyz/rpy, mass, the full tensor),
//! `<joint>`s revolute, continuous, prismatic and fixed with their origin and axis, and
//! `<mimic>` couplings (joint = multiplier·master + offset).
//!
//! URDF's own conventions: a joint's origin is the child link's frame in the parent's, rpy the
//! fixed-axis roll–pitch–yaw turn R = Rz(y)·Ry(p)·Rx(r); the axis is in the child's frame
//! (default x); the inertial's origin places the centre of mass and turns the tensor's axes in
//! the link's frame; ixy, ixz, iyz are the tensor's off-diagonal entries.
//!
//! The elements that decide the mass geometry (`robot`, `link`, `inertial`, `origin`, `mass`,
//! `inertia`, `joint`, `axis`, `parent`, `child`, `mimic`, `limit`) take only their own
//! attributes and children: anything else there is refused with the closest known name, so
//! that a misspelt `rpy` cannot pass. What changes no mass is skipped and listed: visuals,
//! collisions, materials, transmissions, a joint's dynamics, calibration and safety
//! controller, and the extensions other readers add (gazebo, pybullet's `contact`, Drake's
//! elements, `joint_properties`, `self_collision_checking`, `frame`, MuJoCo's `<mujoco>`, and
//! any element or attribute in a namespace). Floating and planar joints cannot be prescribed.
//!
//! Not `urdf-rs` (0.10): it reads through serde-xml-rs from a re-written string, so it keeps no
//! line, drops unknown elements silently and gives a link without `<inertial>` mass 0.

use super::xml::{did_you_mean, elide, short, Element};
use super::{
    check_inertial, err, numbers, Coupling, ImportError, Model, ModelBody, ModelInertial,
    ModelJoint, ModelJointKind, Skipped,
};
use nalgebra::{Matrix3, Rotation3, Vector3};
use std::collections::HashMap;

/// The attributes and children each element that decides the mass geometry takes.
const SCHEMA: [(&str, &[&str], &[&str]); 12] = [
    (
        "robot",
        &["name", "version"],
        &["link", "joint", "material", "transmission", "gazebo"],
    ),
    (
        "link",
        // `concave` is pybullet's (its collision shapes are concave).
        &["name", "type", "concave"],
        &["inertial", "visual", "collision"],
    ),
    ("inertial", &[], &["origin", "mass", "inertia"]),
    ("origin", &["xyz", "rpy"], &[]),
    ("mass", &["value"], &[]),
    ("inertia", &["ixx", "ixy", "ixz", "iyy", "iyz", "izz"], &[]),
    (
        "joint",
        &["name", "type"],
        &[
            "origin",
            "parent",
            "child",
            "axis",
            "calibration",
            "dynamics",
            "limit",
            "mimic",
            "safety_controller",
        ],
    ),
    ("axis", &["xyz"], &[]),
    ("parent", &["link"], &[]),
    ("child", &["link"], &[]),
    ("mimic", &["joint", "multiplier", "offset"], &[]),
    // `twist` is pybullet's (a spherical joint's limit).
    (
        "limit",
        &["lower", "upper", "effort", "velocity", "twist"],
        &[],
    ),
];

/// Extension elements other URDF readers add, skipped wherever they appear (with any element
/// in a namespace).
const EXTENSIONS: [&str; 7] = [
    "gazebo",
    "contact",
    "joint_properties",
    "self_collision_checking",
    "frame",
    "mujoco",
    "sensor",
];

/// Children of a link or joint that change no mass: skipped with their contents.
const SKIP_CONTENT: [&str; 8] = [
    "visual",
    "collision",
    "material",
    "transmission",
    "calibration",
    "dynamics",
    "safety_controller",
    "limit",
];

/// Checks `e`'s attributes and children against [`SCHEMA`] and counts the skipped ones.
fn check(e: &Element, skipped: &mut Skipped) -> Result<(), ImportError> {
    let Some((_, attrs, kids)) = SCHEMA.iter().find(|(t, _, _)| *t == e.tag) else {
        return Ok(());
    };
    for (name, _) in &e.attrs {
        if name.contains(':') {
            skipped.add(format!("attribute {name}"));
        } else if !attrs.contains(&name.as_str()) {
            return Err(err(
                e,
                "unknown_attribute",
                format!(
                    "`{}` is not an attribute of <{}> in URDF{}: refused, since it could change the mass geometry (takes: {})",
                    elide(name),
                    e.tag,
                    did_you_mean(name, attrs.iter().copied()),
                    if attrs.is_empty() { "none".to_owned() } else { attrs.join(", ") }
                ),
            ));
        }
    }
    for c in &e.children {
        if c.tag.contains(':') || EXTENSIONS.contains(&c.tag.as_str()) {
            skipped.add(format!("{} (extension)", c.tag));
        } else if !kids.contains(&c.tag.as_str()) {
            return Err(err(
                c,
                "unknown_element",
                format!(
                    "<{}> is not an element of <{}> in URDF{}: refused, since it could change the mass geometry (takes: {})",
                    elide(&c.tag),
                    e.tag,
                    did_you_mean(&c.tag, kids.iter().copied()),
                    if kids.is_empty() { "none".to_owned() } else { kids.join(", ") }
                ),
            ));
        } else if SKIP_CONTENT.contains(&c.tag.as_str()) && c.tag != "limit" {
            skipped.add(c.tag.clone());
        } else {
            check(c, skipped)?;
        }
    }
    Ok(())
}

fn required<'a>(node: &'a Element, attr: &str) -> Result<&'a str, ImportError> {
    node.attr(attr).ok_or_else(|| {
        err(
            node,
            "missing_attribute",
            format!("needs the attribute {attr}"),
        )
    })
}

/// The one child `<tag>` of `node`, if any.
fn only<'a>(node: &'a Element, tag: &str) -> Result<Option<&'a Element>, ImportError> {
    let mut found = node.children.iter().filter(|c| c.is(tag));
    let first = found.next();
    if let Some(second) = found.next() {
        return Err(err(
            second,
            "duplicate_element",
            format!("a second <{tag}> in {}", node.describe()),
        ));
    }
    Ok(first)
}

/// `<origin xyz rpy>` (absent: the identity).
fn origin(node: &Element) -> Result<(Vector3<f64>, Rotation3<f64>), ImportError> {
    let Some(o) = only(node, "origin")? else {
        return Ok((Vector3::zeros(), Rotation3::identity()));
    };
    let xyz = numbers(o, "xyz", Some(3))?.unwrap_or_else(|| vec![0.0; 3]);
    let rpy = numbers(o, "rpy", Some(3))?.unwrap_or_else(|| vec![0.0; 3]);
    Ok((
        Vector3::new(xyz[0], xyz[1], xyz[2]),
        Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]),
    ))
}

/// A link's `<inertial>` (`None`: massless — no inertial, or mass and tensor 0).
fn inertial(link: &Element, skipped: &mut Skipped) -> Result<Option<ModelInertial>, ImportError> {
    let Some(node) = only(link, "inertial")? else {
        return Ok(None);
    };
    let (center, turn) = origin(node)?;
    let mass_node =
        only(node, "mass")?.ok_or_else(|| err(node, "missing_inertial", "has no <mass>"))?;
    let mass = numbers(mass_node, "value", Some(1))?
        .ok_or_else(|| err(mass_node, "missing_attribute", "needs the attribute value"))?[0];
    let i =
        only(node, "inertia")?.ok_or_else(|| err(node, "missing_inertial", "has no <inertia>"))?;
    let mut v = [0.0; 6];
    for (k, name) in ["ixx", "iyy", "izz", "ixy", "ixz", "iyz"]
        .iter()
        .enumerate()
    {
        v[k] = numbers(i, name, Some(1))?.ok_or_else(|| {
            err(
                i,
                "missing_attribute",
                format!("needs the attribute {name}"),
            )
        })?[0];
    }
    if mass == 0.0 && v.iter().all(|x| *x == 0.0) {
        // Mass and tensor 0: a massless link, as one without <inertial> (URDF exporters write
        // frames so).
        return Ok(None);
    }
    if mass == 0.0 {
        // A placeholder (a common ROS idiom): MuJoCo keeps the tensor on a body of mass 0.
        skipped.add(format!(
            "link \"{}\": mass 0 with a non-zero tensor, read as MuJoCo reads it (a tensor without mass; on a moving link it is refused); to make the link massless give every inertia entry 0",
            elide(link.attr("name").unwrap_or_default())
        ));
    }
    let local: Matrix3<f64> = crate::rigid_body::inertia_from_six(&v);
    let tensor = turn.matrix() * local * turn.matrix().transpose();
    let out = ModelInertial {
        mass,
        center,
        tensor,
    };
    check_inertial(i, &out, false).map_err(|e| {
        // A mass problem belongs to <mass>, a tensor one to <inertia>.
        if e.kind == "negative_mass" {
            err(mass_node, e.kind, e.message)
        } else {
            e
        }
    })?;
    Ok(Some(out))
}

/// A joint of the tree: its element, parent and child links.
struct Joint<'a> {
    node: &'a Element,
    parent: String,
    child: String,
}

/// The model's links in tree order, the root first, and its mimic couplings.
pub fn read(robot: &Element, skipped: &mut Skipped) -> Result<Model, ImportError> {
    if !robot.is("robot") {
        return Err(err(
            robot,
            "not_urdf",
            "a URDF file's root element is <robot>",
        ));
    }
    check(robot, skipped)?;
    let mut links: Vec<(String, &Element, Option<ModelInertial>)> = Vec::new();
    let mut joints: Vec<Joint> = Vec::new();
    let mut names = std::collections::HashSet::new();
    for c in &robot.children {
        match c.tag.as_str() {
            "link" => {
                let name = required(c, "name")?.to_owned();
                if !names.insert(name.clone()) {
                    return Err(err(c, "duplicate_name", "a second link of this name"));
                }
                links.push((name, c, inertial(c, skipped)?));
            }
            "joint" => {
                let parent = only(c, "parent")?
                    .ok_or_else(|| err(c, "missing_attribute", "has no <parent link=..>"))?;
                let child = only(c, "child")?
                    .ok_or_else(|| err(c, "missing_attribute", "has no <child link=..>"))?;
                joints.push(Joint {
                    node: c,
                    parent: required(parent, "link")?.to_owned(),
                    child: required(child, "link")?.to_owned(),
                });
            }
            _ => {}
        }
    }
    let (order, up) = tree(robot, &links, &joints)?;
    let position: HashMap<usize, usize> = order.iter().enumerate().map(|(k, &i)| (i, k)).collect();
    let index: HashMap<&str, usize> = links
        .iter()
        .enumerate()
        .map(|(i, (n, _, _))| (n.as_str(), i))
        .collect();
    let mut out = Vec::with_capacity(order.len());
    let mut couplings = Vec::new();
    for &i in &order {
        let (name, node, inertial) = &links[i];
        let mut body = ModelBody {
            name: name.clone(),
            line: node.line,
            parent: None,
            position: Vector3::zeros(),
            rotation: Rotation3::identity(),
            joints: Vec::new(),
            inertial: *inertial,
        };
        if let Some(k) = up[i] {
            let j = &joints[k];
            let (p, r) = origin(j.node)?;
            body.parent = Some(position[&index[j.parent.as_str()]]);
            body.position = p;
            body.rotation = r;
            if let Some(joint) = joint(j.node)? {
                if let Some(m) = only(j.node, "mimic")? {
                    couplings.push(mimic(m, &joint.name)?);
                }
                body.joints.push(joint);
            }
        }
        out.push(body);
    }
    Ok(Model {
        bodies: out,
        couplings,
        closures: Vec::new(),
    })
}

/// The tree: the links' order from the root and each link's joint to its parent.
#[allow(clippy::type_complexity)]
fn tree(
    robot: &Element,
    links: &[(String, &Element, Option<ModelInertial>)],
    joints: &[Joint],
) -> Result<(Vec<usize>, Vec<Option<usize>>), ImportError> {
    let index: HashMap<&str, usize> = links
        .iter()
        .enumerate()
        .map(|(i, (n, _, _))| (n.as_str(), i))
        .collect();
    let mut up: Vec<Option<usize>> = vec![None; links.len()];
    for (k, j) in joints.iter().enumerate() {
        for (what, name) in [("parent", &j.parent), ("child", &j.child)] {
            if !index.contains_key(name.as_str()) {
                let known: Vec<&str> = links.iter().map(|(n, _, _)| n.as_str()).collect();
                return Err(err(
                    j.node,
                    "unknown_link",
                    format!(
                        "its {what} \"{}\" is no link{} (known: {})",
                        elide(name),
                        did_you_mean(name, known.iter().copied()),
                        elide(&known.join(", "))
                    ),
                ));
            }
        }
        let c = index[j.child.as_str()];
        if up[c].is_some() {
            return Err(err(
                j.node,
                "cycle",
                format!(
                    "link \"{}\" is the child of a second joint: a URDF is a tree",
                    elide(&j.child)
                ),
            ));
        }
        up[c] = Some(k);
    }
    let roots: Vec<usize> = (0..links.len()).filter(|&i| up[i].is_none()).collect();
    let root = match roots.as_slice() {
        [r] => *r,
        [] => {
            return Err(err(
                robot,
                "cycle",
                if links.is_empty() {
                    "has no link"
                } else {
                    "every link is a joint's child: the joints close a loop"
                },
            ))
        }
        many => {
            let names: Vec<&str> = many.iter().map(|&i| links[i].0.as_str()).collect();
            return Err(err(
                robot,
                "two_roots",
                format!(
                    "links {} are no joint's child: a URDF has one root",
                    elide(&names.join(", "))
                ),
            ));
        }
    };
    // Tree order from the root (children by their joints' order); a link not reached sits on a
    // loop.
    let mut kids: Vec<Vec<usize>> = vec![Vec::new(); links.len()];
    for j in joints {
        kids[index[j.parent.as_str()]].push(index[j.child.as_str()]);
    }
    let mut order = vec![root];
    let mut at = 0;
    while at < order.len() {
        order.extend(kids[order[at]].iter().copied());
        at += 1;
    }
    if order.len() < links.len() {
        let mut reached = vec![false; links.len()];
        for &i in &order {
            reached[i] = true;
        }
        let lost = (0..links.len()).find(|&i| !reached[i]).unwrap_or(0);
        return Err(err(
            links[lost].1,
            "cycle",
            "is not reached from the root: its joints close a loop",
        ));
    }
    Ok((order, up))
}

/// A joint's coordinate (`None`: fixed).
fn joint(j: &Element) -> Result<Option<ModelJoint>, ImportError> {
    let kind = match required(j, "type")? {
        "revolute" | "continuous" => ModelJointKind::Hinge,
        "prismatic" => ModelJointKind::Slide,
        // Not in the URDF standard; MuJoCo's URDF reader and pybullet read it as a ball.
        "spherical" => ModelJointKind::Ball,
        "fixed" => return Ok(None),
        t @ ("floating" | "planar") => {
            return Err(err(j, "unsupported_joint", format!("a {t} joint has no single coordinate to prescribe")))
        }
        t => {
            return Err(err(
                j,
                "unsupported_joint",
                format!("unknown joint type \"{}\" (revolute, continuous, prismatic, fixed, spherical, floating, planar)", elide(t)),
            ))
        }
    };
    let axis = match only(j, "axis")? {
        Some(a) => numbers(a, "xyz", Some(3))?.unwrap_or_else(|| vec![1.0, 0.0, 0.0]),
        None => vec![1.0, 0.0, 0.0],
    };
    let axis = crate::body::unit_vector(&[axis[0], axis[1], axis[2]]).ok_or_else(|| {
        err(
            j,
            "zero_axis",
            format!(
                "axis {} has zero length",
                axis.iter().map(|x| short(*x)).collect::<Vec<_>>().join(" ")
            ),
        )
    })?;
    let range = match (required(j, "type")?, only(j, "limit")?) {
        ("continuous", _) | (_, None) => None,
        (_, Some(l)) => match (numbers(l, "lower", Some(1))?, numbers(l, "upper", Some(1))?) {
            (Some(lo), Some(hi)) => Some([lo[0], hi[0]]),
            _ => None,
        },
    };
    Ok(Some(ModelJoint {
        name: required(j, "name")?.to_owned(),
        line: j.line,
        kind,
        point: Vector3::zeros(),
        axis,
        reference: 0.0,
        range,
    }))
}

/// `<mimic joint multiplier offset>` of joint `name`: it follows `joint` as
/// multiplier·q + offset (defaults 1 and 0).
fn mimic(m: &Element, name: &str) -> Result<Coupling, ImportError> {
    let master = required(m, "joint")?;
    let multiplier = numbers(m, "multiplier", Some(1))?.map_or(1.0, |v| v[0]);
    let offset = numbers(m, "offset", Some(1))?.map_or(0.0, |v| v[0]);
    Ok(Coupling {
        joint: name.to_owned(),
        master: Some(master.to_owned()),
        coefficients: vec![offset, multiplier],
        element: format!(
            "<mimic joint=\"{}\"> of joint \"{}\"",
            elide(master),
            elide(name)
        ),
        line: m.line,
    })
}
