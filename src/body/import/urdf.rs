//! The URDF reader: `<link>`s with their `<inertial>` (origin xyz/rpy, mass, the full tensor),
//! `<joint>`s revolute, continuous, prismatic and fixed with their origin and axis.
//!
//! URDF's own conventions: a joint's origin is the child link's frame in the parent's, rpy the
//! fixed-axis roll–pitch–yaw turn R = Rz(y)·Ry(p)·Rx(r); the axis is in the child's frame
//! (default x); the inertial's origin places the centre of mass and turns the tensor's axes in
//! the link's frame; ixy, ixz, iyz are the tensor's off-diagonal entries. Floating and planar
//! joints cannot be prescribed; `<visual>`, `<collision>`, `<material>`, `<transmission>`,
//! `<gazebo>` and a joint's `<limit>`, `<dynamics>`, `<mimic>`, `<calibration>`,
//! `<safety_controller>` do not change the mass geometry of a prescribed motion and are skipped.
//! Anything else is refused (we cannot tell what it would change).
//!
//! Not `urdf-rs` (0.10): it reads through serde-xml-rs from a re-written string, so it keeps no
//! line, drops unknown elements silently and gives a link without `<inertial>` mass 0.

use super::{
    check_inertial, children, err, line_of, numbers, ImportError, ModelBody, ModelInertial,
    ModelJoint, ModelJointKind, Skipped,
};
use nalgebra::{Matrix3, Rotation3, Vector3};
use std::collections::HashMap;

fn required<'a>(node: &roxmltree::Node<'a, '_>, attr: &str) -> Result<&'a str, ImportError> {
    node.attribute(attr).ok_or_else(|| {
        err(
            node,
            "missing_attribute",
            format!("needs the attribute {attr}"),
        )
    })
}

/// `<origin xyz rpy>` (absent: the identity).
fn origin(node: &roxmltree::Node) -> Result<(Vector3<f64>, Rotation3<f64>), ImportError> {
    let mut found = children(node).filter(|c| c.has_tag_name("origin"));
    let Some(o) = found.next() else {
        return Ok((Vector3::zeros(), Rotation3::identity()));
    };
    if let Some(second) = found.next() {
        return Err(err(&second, "duplicate_element", "a second <origin>"));
    }
    let xyz = numbers(&o, "xyz", Some(3))?.unwrap_or_else(|| vec![0.0; 3]);
    let rpy = numbers(&o, "rpy", Some(3))?.unwrap_or_else(|| vec![0.0; 3]);
    Ok((
        Vector3::new(xyz[0], xyz[1], xyz[2]),
        Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]),
    ))
}

fn inertial(link: &roxmltree::Node) -> Result<Option<ModelInertial>, ImportError> {
    let mut found = children(link).filter(|c| c.has_tag_name("inertial"));
    let Some(node) = found.next() else {
        return Ok(None);
    };
    if let Some(second) = found.next() {
        return Err(err(
            &second,
            "duplicate_element",
            "a second <inertial> in one link",
        ));
    }
    let (center, turn) = origin(&node)?;
    let mass_node = children(&node)
        .find(|c| c.has_tag_name("mass"))
        .ok_or_else(|| err(&node, "missing_inertial", "has no <mass>"))?;
    let mass = numbers(&mass_node, "value", Some(1))?
        .ok_or_else(|| err(&mass_node, "missing_attribute", "needs the attribute value"))?[0];
    let i = children(&node)
        .find(|c| c.has_tag_name("inertia"))
        .ok_or_else(|| err(&node, "missing_inertial", "has no <inertia>"))?;
    let mut v = [0.0; 6];
    for (k, name) in ["ixx", "iyy", "izz", "ixy", "ixz", "iyz"]
        .iter()
        .enumerate()
    {
        v[k] = numbers(&i, name, Some(1))?.ok_or_else(|| {
            err(
                &i,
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
    let local: Matrix3<f64> = crate::rigid::inertia_from_six(&v);
    let tensor = turn.matrix() * local * turn.matrix().transpose();
    let out = ModelInertial {
        mass,
        center,
        tensor,
    };
    check_inertial(&i, &out).map_err(|e| {
        // A mass problem belongs to <mass>, a tensor one to <inertia>.
        if e.kind == "negative_mass" {
            err(&mass_node, e.kind, e.message)
        } else {
            e
        }
    })?;
    Ok(Some(out))
}

/// Elements of a `<robot>`, a `<link>` and a `<joint>` that do not change a prescribed body's
/// mass geometry.
const SKIP_ROBOT: [&str; 3] = ["material", "transmission", "gazebo"];
const SKIP_LINK: [&str; 2] = ["visual", "collision"];
const SKIP_JOINT: [&str; 5] = [
    "limit",
    "dynamics",
    "mimic",
    "calibration",
    "safety_controller",
];

/// The model's bodies in tree order, the root first.
pub fn read(
    doc: &roxmltree::Document,
    skipped: &mut Skipped,
) -> Result<Vec<ModelBody>, ImportError> {
    let robot = doc.root_element();
    if !robot.has_tag_name("robot") {
        return Err(err(
            &robot,
            "not_urdf",
            "a URDF file's root element is <robot>",
        ));
    }
    struct Link<'a, 'i> {
        node: roxmltree::Node<'a, 'i>,
        inertial: Option<ModelInertial>,
    }
    struct Joint<'a, 'i> {
        node: roxmltree::Node<'a, 'i>,
        parent: String,
        child: String,
    }
    let mut links: Vec<(String, Link)> = Vec::new();
    let mut joints: Vec<Joint> = Vec::new();
    for c in children(&robot) {
        let tag = c.tag_name().name();
        match tag {
            "link" => {
                let name = required(&c, "name")?.to_owned();
                if links.iter().any(|(n, _)| *n == name) {
                    return Err(err(&c, "duplicate_name", "a second link of this name"));
                }
                for e in children(&c) {
                    let t = e.tag_name().name();
                    if SKIP_LINK.contains(&t) {
                        skipped.add(t);
                    } else if t != "inertial" {
                        return Err(err(&e, "unsupported", format!("<{t}> in a link is not URDF we know (inertial, visual, collision)")));
                    }
                }
                let inertial = inertial(&c)?;
                links.push((name, Link { node: c, inertial }));
            }
            "joint" => {
                let parent = children(&c)
                    .find(|e| e.has_tag_name("parent"))
                    .ok_or_else(|| err(&c, "missing_attribute", "has no <parent link=..>"))?;
                let child = children(&c)
                    .find(|e| e.has_tag_name("child"))
                    .ok_or_else(|| err(&c, "missing_attribute", "has no <child link=..>"))?;
                for e in children(&c) {
                    let t = e.tag_name().name();
                    if SKIP_JOINT.contains(&t) {
                        skipped.add(format!("joint {t}"));
                    } else if !["origin", "parent", "child", "axis"].contains(&t) {
                        return Err(err(&e, "unsupported", format!("<{t}> in a joint is not URDF we know")));
                    }
                }
                joints.push(Joint {
                    node: c,
                    parent: required(&parent, "link")?.to_owned(),
                    child: required(&child, "link")?.to_owned(),
                });
            }
            t if SKIP_ROBOT.contains(&t) => skipped.add(t),
            t => {
                return Err(err(&c, "unsupported", format!("<{t}> is not a URDF element we know (link, joint, material, transmission, gazebo): refused rather than ignored")))
            }
        }
    }
    let index: HashMap<&str, usize> = links
        .iter()
        .enumerate()
        .map(|(i, (n, _))| (n.as_str(), i))
        .collect();
    // Each link's joint to its parent.
    let mut up: Vec<Option<usize>> = vec![None; links.len()];
    for (k, j) in joints.iter().enumerate() {
        for (what, name) in [("parent", &j.parent), ("child", &j.child)] {
            if !index.contains_key(name.as_str()) {
                let known: Vec<&str> = links.iter().map(|(n, _)| n.as_str()).collect();
                return Err(err(
                    &j.node,
                    "unknown_link",
                    format!(
                        "its {what} {name:?} is no link (known: {})",
                        known.join(", ")
                    ),
                ));
            }
        }
        let c = index[j.child.as_str()];
        if up[c].is_some() {
            return Err(err(
                &j.node,
                "cycle",
                format!(
                    "link {:?} is the child of a second joint: a URDF is a tree",
                    j.child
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
                &robot,
                "cycle",
                if links.is_empty() {
                    "has no link".to_owned()
                } else {
                    "every link is a joint's child: the joints close a loop".to_owned()
                },
            ))
        }
        many => {
            let names: Vec<&str> = many.iter().map(|&i| links[i].0.as_str()).collect();
            return Err(err(
                &robot,
                "two_roots",
                format!(
                    "links {} are no joint's child: a URDF has one root",
                    names.join(", ")
                ),
            ));
        }
    };
    // Tree order from the root; a link not reached sits on a loop.
    let mut order = vec![root];
    let mut at = 0;
    while at < order.len() {
        let p = order[at];
        for (k, j) in joints.iter().enumerate() {
            if index[j.parent.as_str()] == p {
                let c = index[j.child.as_str()];
                debug_assert_eq!(up[c], Some(k));
                order.push(c);
            }
        }
        at += 1;
    }
    if order.len() < links.len() {
        let lost = (0..links.len()).find(|i| !order.contains(i)).unwrap_or(0);
        return Err(err(
            &links[lost].1.node,
            "cycle",
            "is not reached from the root: its joints close a loop",
        ));
    }
    let position: HashMap<usize, usize> = order.iter().enumerate().map(|(k, &i)| (i, k)).collect();
    let mut out = Vec::with_capacity(order.len());
    for &i in &order {
        let (name, link) = &links[i];
        let mut body = ModelBody {
            name: name.clone(),
            line: line_of(&link.node),
            parent: None,
            position: Vector3::zeros(),
            rotation: Rotation3::identity(),
            joint: None,
            inertial: link.inertial,
        };
        if let Some(k) = up[i] {
            let j = &joints[k];
            let (p, r) = origin(&j.node)?;
            body.parent = Some(position[&index[j.parent.as_str()]]);
            body.position = p;
            body.rotation = r;
            let kind = match required(&j.node, "type")? {
                "revolute" | "continuous" => Some(ModelJointKind::Hinge),
                "prismatic" => Some(ModelJointKind::Slide),
                "fixed" => None,
                t @ ("floating" | "planar") => {
                    return Err(err(
                        &j.node,
                        "unsupported_joint",
                        format!("a {t} joint has no single coordinate to prescribe"),
                    ))
                }
                t => {
                    return Err(err(
                        &j.node,
                        "unsupported_joint",
                        format!(
                            "unknown joint type {t:?} (revolute, continuous, prismatic, fixed)"
                        ),
                    ))
                }
            };
            if let Some(kind) = kind {
                let axis = match children(&j.node).find(|c| c.has_tag_name("axis")) {
                    Some(a) => numbers(&a, "xyz", Some(3))?.unwrap_or_else(|| vec![1.0, 0.0, 0.0]),
                    None => vec![1.0, 0.0, 0.0],
                };
                let axis =
                    crate::body::unit_vector(&[axis[0], axis[1], axis[2]]).ok_or_else(|| {
                        err(
                            &j.node,
                            "zero_axis",
                            format!("axis {axis:?} has zero length"),
                        )
                    })?;
                body.joint = Some(ModelJoint {
                    name: required(&j.node, "name")?.to_owned(),
                    line: line_of(&j.node),
                    kind,
                    point: Vector3::zeros(),
                    axis,
                });
            }
        }
        out.push(body);
    }
    Ok(out)
}
