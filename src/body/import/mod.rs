//! Bodies from a robot or multibody model: a body file's `[model]` names a URDF or MJCF file
//! (path relative to the body file) whose root link or body is the base, and a motion schedule
//! giving every movable joint, by the model's own name, a profile of τ or a constant.
//!
//! Both readers ([`urdf`], [`mjcf`]) walk the XML with `roxmltree` (which keeps every node's
//! position, so each error names the file, the element and its line) into one description: a
//! tree of bodies, each with its frame in its parent's at zero joint coordinates, at most one
//! joint (its point and axis in the body's frame) and its inertial. [`build`] turns that into
//! the base's mass properties and [`LinkSpec`]s. Our link frames keep the parent's axes at zero
//! coordinates, so a model body turned by R relative to its parent becomes a link whose axes
//! are the base's turned by the product Q of the turns above it: its joint axis becomes Q·a, its
//! inertial centre Q·(c − d) (d the joint's point) and its tensor Q·I·Qᵀ, the joint's point in
//! the parent's link frame Q_p·(p + R·d − d_p). The mass geometry is the model's exactly.
//!
//! Elements that change the dynamics and that we do not model are refused; elements that do not
//! change the mass geometry (visuals, collisions, materials, sensors, actuators, …) are skipped
//! and listed once ([`Imported::skipped`]). The format: docs/body-files.md § Models.

pub mod mjcf;
pub mod urdf;

use super::{Base, JointSpec, LinkSpec, MassPropertiesSpec, Profile};
use nalgebra::{Matrix3, Rotation3, Vector3};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The `[model]` section of a body file.
#[derive(Debug, Clone, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelSpec {
    /// The URDF or MJCF file, relative to the body file.
    pub file: PathBuf,
    /// `urdf` or `mjcf`; default from the extension (`.urdf`; `.xml`, `.mjcf`).
    #[serde(default)]
    pub format: Option<ModelFormat>,
    /// Every movable joint by its name in the model: a profile of τ (`{ kind = .. }`), a
    /// constant (a number), or for a ball joint three of them (its rotation vector in the
    /// joint's body frame).
    #[serde(default)]
    pub schedule: BTreeMap<String, toml::Value>,
}

/// The model file's format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ModelFormat {
    /// The Unified Robot Description Format.
    Urdf,
    /// MuJoCo's XML.
    Mjcf,
}

/// A model element that cannot be imported: where and why.
#[derive(Debug, Clone, PartialEq)]
pub struct ImportError {
    /// The line (1-based), where the problem has one.
    pub line: Option<u64>,
    /// The element, e.g. `<joint name="hinge">`, or `model.schedule.hinge`.
    pub element: String,
    /// What is wrong.
    pub message: String,
    /// A stable identifier (`unknown_joint`, `missing_inertial`, …).
    pub kind: &'static str,
}

impl ImportError {
    pub(crate) fn new(
        line: Option<u64>,
        element: impl Into<String>,
        kind: &'static str,
        message: impl Into<String>,
    ) -> Self {
        ImportError {
            line,
            element: element.into(),
            message: message.into(),
            kind,
        }
    }

    /// As a body error naming the model file.
    pub fn at(self, path: &Path) -> super::BodyError {
        super::BodyError::External {
            path: path.to_path_buf(),
            line: self.line,
            element: self.element,
            message: self.message,
            kind: format!("body.model.{}", self.kind),
        }
    }
}

/// The kind of a model joint we can prescribe.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModelJointKind {
    /// A hinge (URDF revolute or continuous, MJCF hinge).
    Hinge,
    /// A slide (URDF prismatic, MJCF slide).
    Slide,
    /// A ball (MJCF ball).
    Ball,
}

/// A movable joint of a model body: its name, kind, point and axis in the body's frame.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelJoint {
    /// Its name in the model.
    pub name: String,
    /// Its line.
    pub line: u64,
    /// Hinge, slide or ball.
    pub kind: ModelJointKind,
    /// The joint's point in the body's frame (URDF: the origin).
    pub point: Vector3<f64>,
    /// Its axis in the body's frame (unit; unused for a ball).
    pub axis: Vector3<f64>,
}

/// Mass, centre and tensor about the centre in a body's frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelInertial {
    /// Mass.
    pub mass: f64,
    /// Centre of mass.
    pub center: Vector3<f64>,
    /// Inertia about the centre.
    pub tensor: Matrix3<f64>,
}

/// A body of the model (URDF link, MJCF body) in tree order, the root first.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelBody {
    /// Its name.
    pub name: String,
    /// Its line.
    pub line: u64,
    /// The parent's index (earlier in the list), `None` for the root.
    pub parent: Option<usize>,
    /// Its frame's origin in the parent's frame at zero joint coordinates.
    pub position: Vector3<f64>,
    /// Its frame's turn relative to the parent's.
    pub rotation: Rotation3<f64>,
    /// Its joint to the parent (`None`: fixed).
    pub joint: Option<ModelJoint>,
    /// Its mass (`None`: massless, allowed for a leaf only, which is then skipped).
    pub inertial: Option<ModelInertial>,
}

/// A model read into base + links.
#[derive(Debug, Clone, PartialEq)]
pub struct Imported {
    /// The base (the root's mass properties).
    pub base: Base,
    /// The links, a parent before its children.
    pub links: Vec<LinkSpec>,
    /// What was skipped (element names with their counts, e.g. `visual ×3`), once each.
    pub skipped: Vec<String>,
}

/// The elements skipped while reading, counted by name.
#[derive(Debug, Default)]
pub struct Skipped(BTreeMap<String, usize>);

impl Skipped {
    /// Counts one skipped `what`.
    pub fn add(&mut self, what: impl Into<String>) {
        *self.0.entry(what.into()).or_default() += 1;
    }

    fn list(&self) -> Vec<String> {
        self.0
            .iter()
            .map(|(k, n)| {
                if *n == 1 {
                    k.clone()
                } else {
                    format!("{k} ×{n}")
                }
            })
            .collect()
    }
}

/// Reads the model `spec` names (relative to `folder`): the imported parts and the file's
/// bytes (for the body's fingerprint).
pub fn import(spec: &ModelSpec, folder: &Path) -> Result<(Imported, Vec<u8>), super::BodyError> {
    let path = folder.join(&spec.file);
    let bytes = std::fs::read(&path).map_err(|error| super::BodyError::Read {
        path: path.clone(),
        error,
    })?;
    let format = match spec.format {
        Some(f) => f,
        None => match path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase) {
            Some(e) if e == "urdf" => ModelFormat::Urdf,
            Some(e) if e == "xml" || e == "mjcf" => ModelFormat::Mjcf,
            other => {
                return Err(ImportError::new(
                    None,
                    "model.format",
                    "format",
                    format!(
                        "cannot tell the format from the extension {other:?}: give model.format = \"urdf\" or \"mjcf\""
                    ),
                )
                .at(&path))
            }
        },
    };
    let text = std::str::from_utf8(&bytes).map_err(|e| {
        ImportError::new(None, "file", "not_utf8", format!("not UTF-8 text: {e}")).at(&path)
    })?;
    let doc = roxmltree::Document::parse(text).map_err(|e| {
        ImportError::new(
            Some(u64::from(e.pos().row)),
            "XML",
            "malformed_xml",
            format!("malformed XML: {e}"),
        )
        .at(&path)
    })?;
    let mut skipped = Skipped::default();
    let bodies = match format {
        ModelFormat::Urdf => urdf::read(&doc, &mut skipped),
        ModelFormat::Mjcf => mjcf::read(&doc, &mut skipped),
    }
    .map_err(|e| e.at(&path))?;
    let imported = build(&bodies, &spec.schedule, skipped).map_err(|e| e.at(&path))?;
    Ok((imported, bytes))
}

/// An error at `node`: its line and its tag (with its name).
pub(crate) fn err(
    node: &roxmltree::Node,
    kind: &'static str,
    message: impl Into<String>,
) -> ImportError {
    ImportError::new(Some(line_of(node)), describe(node), kind, message)
}

/// An element's child elements.
pub(crate) fn children<'a, 'i>(
    node: &roxmltree::Node<'a, 'i>,
) -> impl Iterator<Item = roxmltree::Node<'a, 'i>> {
    node.children().filter(|c| c.is_element())
}

/// A node's line.
pub(crate) fn line_of(node: &roxmltree::Node) -> u64 {
    u64::from(node.document().text_pos_at(node.range().start).row)
}

/// `<tag name="…">` for messages.
pub(crate) fn describe(node: &roxmltree::Node) -> String {
    match node.attribute("name") {
        Some(n) => format!("<{} name=\"{n}\">", node.tag_name().name()),
        None => format!("<{}>", node.tag_name().name()),
    }
}

/// The numbers of an attribute, `n` of them (`None` for any count).
pub(crate) fn numbers(
    node: &roxmltree::Node,
    attr: &str,
    n: Option<usize>,
) -> Result<Option<Vec<f64>>, ImportError> {
    node.attribute(attr)
        .map(|text| parse_numbers(node, attr, text, n))
        .transpose()
}

/// The numbers of `text`, the value of `node`'s attribute `attr` (its own or its class's), `n`
/// of them (`None` for any count).
pub(crate) fn parse_numbers(
    node: &roxmltree::Node,
    attr: &str,
    text: &str,
    n: Option<usize>,
) -> Result<Vec<f64>, ImportError> {
    let bad = |why: String| {
        ImportError::new(
            Some(line_of(node)),
            format!("{} {attr}=\"{text}\"", describe(node)),
            "bad_number",
            why,
        )
    };
    let v = text
        .split_whitespace()
        .map(|t| {
            t.parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| bad(format!("{t:?} is not a finite number")))
        })
        .collect::<Result<Vec<f64>, _>>()?;
    if let Some(n) = n {
        if v.len() != n {
            return Err(bad(format!("needs {n} numbers, has {}", v.len())));
        }
    }
    Ok(v)
}

/// A tensor is a body's: positive definite, each principal moment ≤ the sum of the others
/// ([`crate::rigid::physical_moments`], as the body file's `mass_properties`).
pub(crate) fn check_inertial(node: &roxmltree::Node, i: &ModelInertial) -> Result<(), ImportError> {
    let here = || (Some(line_of(node)), describe(node));
    if i.mass.is_nan() || i.mass <= 0.0 {
        let (l, e) = here();
        return Err(ImportError::new(
            l,
            e,
            "negative_mass",
            format!("mass {} must be positive", i.mass),
        ));
    }
    crate::rigid::physical_moments(&i.tensor).map(|_| ()).map_err(|e| {
        let (l, el) = here();
        ImportError::new(
            l,
            el,
            "not_an_inertia",
            format!(
                "principal moments {:.6e}, {:.6e}, {:.6e}: not a body's inertia (positive, each at most the sum of the others)",
                e[0], e[1], e[2]
            ),
        )
    })
}

/// Smallest deviation from the identity, per entry, of a turn treated as none (a ball joint's
/// body frame must keep the base's axes): rounding of a few products of f64 rotations.
const NO_TURN: f64 = 1e-12;

/// Base + links from the model's bodies and the schedule.
pub fn build(
    bodies: &[ModelBody],
    schedule: &BTreeMap<String, toml::Value>,
    skipped: Skipped,
) -> Result<Imported, ImportError> {
    let mut skipped = skipped;
    let folded = fold_massless(bodies, &mut skipped)?;
    let bodies = folded.as_slice();
    let root = bodies
        .first()
        .ok_or_else(|| ImportError::new(None, "model", "no_bodies", "the model has no body"))?;
    let Some(root_in) = root.inertial else {
        return Err(ImportError::new(
            Some(root.line),
            format!("root {:?}", root.name),
            "missing_inertial",
            "the root (the base) has no inertial: the base needs a mass",
        ));
    };
    // Every movable joint, for the schedule.
    let movable: Vec<&ModelJoint> = bodies.iter().filter_map(|b| b.joint.as_ref()).collect();
    let known = || {
        let names: Vec<&str> = movable.iter().map(|j| j.name.as_str()).collect();
        if names.is_empty() {
            "none: the model has no movable joint".to_owned()
        } else {
            names.join(", ")
        }
    };
    for (k, j) in movable.iter().enumerate() {
        if movable[..k].iter().any(|o| o.name == j.name) {
            return Err(ImportError::new(
                Some(j.line),
                format!("joint {:?}", j.name),
                "duplicate_name",
                "a second movable joint of this name: one schedule entry cannot tell them apart",
            ));
        }
    }
    for name in schedule.keys() {
        if !movable.iter().any(|j| &j.name == name) {
            return Err(ImportError::new(
                None,
                format!("model.schedule.{name}"),
                "unknown_joint",
                format!("names no movable joint of the model (known: {})", known()),
            ));
        }
    }
    // Q (our link frame's axes in the base's) and d (the joint's point in the body's frame)
    // of every body.
    let mut q: Vec<Matrix3<f64>> = Vec::with_capacity(bodies.len());
    let mut d: Vec<Vector3<f64>> = Vec::with_capacity(bodies.len());
    let mut links = Vec::new();
    let mut names: Vec<String> = Vec::with_capacity(bodies.len());
    for b in bodies {
        let Some(p) = b.parent else {
            q.push(Matrix3::identity());
            d.push(Vector3::zeros());
            names.push(super::BASE_NAME.to_owned());
            if let Some(j) = &b.joint {
                return Err(ImportError::new(
                    Some(j.line),
                    format!("joint {:?}", j.name),
                    "root_joint",
                    "the root is the free base: it cannot have a prescribed joint",
                ));
            }
            continue;
        };
        let qc = q[p] * b.rotation.matrix();
        let dc = b.joint.as_ref().map_or(Vector3::zeros(), |j| j.point);
        q.push(qc);
        d.push(dc);
        // Massless subtrees and fixed frames are gone (`fold_massless`): what is left without
        // a mass sits on a movable joint and carries massive bodies.
        let Some(inertial) = b.inertial else {
            return Err(ImportError::new(
                Some(b.line),
                format!("{:?}", b.name),
                "missing_inertial",
                "has no inertial but carries other bodies on a movable joint: give it a mass (a massless frame between joints is not modelled)",
            ));
        };
        let parent_name = names[p].clone();

        if !super::valid_name(&b.name) {
            return Err(ImportError::new(
                Some(b.line),
                format!("{:?}", b.name),
                "bad_name",
                "a body's name becomes a link's and names output files: letters, digits, '_', '-', '.', not starting with '.'",
            ));
        }
        let anchor = q[p] * (b.position + b.rotation * dc - d[p]);
        let profile = |j: &ModelJoint| -> Result<&toml::Value, ImportError> {
            schedule.get(&j.name).ok_or_else(|| {
                ImportError::new(
                    Some(j.line),
                    format!("joint {:?}", j.name),
                    "unscheduled_joint",
                    format!(
                        "has no schedule: give model.schedule.{} a profile of τ or a constant",
                        j.name
                    ),
                )
            })
        };
        let a = |v: Vector3<f64>| [v.x, v.y, v.z];
        let joint = match &b.joint {
            None => JointSpec::Fixed { anchor: a(anchor) },
            Some(j) => match j.kind {
                ModelJointKind::Hinge => JointSpec::Revolute {
                    anchor: a(anchor),
                    axis: a(qc * j.axis),
                    angle: scalar(&j.name, profile(j)?)?,
                },
                ModelJointKind::Slide => JointSpec::Prismatic {
                    anchor: a(anchor),
                    axis: a(qc * j.axis),
                    displacement: scalar(&j.name, profile(j)?)?,
                },
                ModelJointKind::Ball => {
                    if (qc - Matrix3::identity()).amax() > NO_TURN {
                        return Err(ImportError::new(
                            Some(j.line),
                            format!("joint {:?}", j.name),
                            "turned_ball",
                            "a ball joint in a body whose frame is turned relative to the root's: not supported (give the body and its ancestors no rotation)",
                        ));
                    }
                    JointSpec::Spherical {
                        anchor: a(anchor),
                        rotation: vector(&j.name, profile(j)?)?,
                    }
                }
            },
        };
        let center = qc * (inertial.center - dc);
        let t = qc * inertial.tensor * qc.transpose();
        links.push(LinkSpec {
            name: b.name.clone(),
            parent: parent_name,
            joint,
            shape: None,
            offset: [0.0; 3],
            density: None,
            mass_properties: Some(MassPropertiesSpec {
                mass: inertial.mass,
                center: a(center),
                inertia: six(&t),
            }),
        });
        names.push(b.name.clone());
    }
    Ok(Imported {
        base: Base {
            shape: None,
            density: None,
            mass_properties: Some(MassPropertiesSpec {
                mass: root_in.mass,
                center: [root_in.center.x, root_in.center.y, root_in.center.z],
                inertia: six(&root_in.tensor),
            }),
        },
        links,
        skipped: skipped.list(),
    })
}

/// Massless bodies, as robot models have them (a `world` or footprint root, sensor and tool
/// frames): a subtree without any mass is dropped; a massless body on a fixed joint (or no
/// joint) is folded into its children, whose frames then hang from its parent; a massless root
/// whose one massive child is fixed to it gives way to that child (the base). A massless body
/// on a movable joint that carries mass is refused by [`build`] (it would need a massless frame
/// between joints), as a massless root with several children.
fn fold_massless(
    bodies: &[ModelBody],
    skipped: &mut Skipped,
) -> Result<Vec<ModelBody>, ImportError> {
    let n = bodies.len();
    // Whether a body or one below it has mass (children come after their parents).
    let mut massive = vec![false; n];
    for i in (0..n).rev() {
        if bodies[i].inertial.is_some() {
            massive[i] = true;
        }
        if let (true, Some(p)) = (massive[i], bodies[i].parent) {
            massive[p] = true;
        }
    }
    // The root: a massless root with one massive child fixed to it gives way to that child.
    let mut root = 0;
    while bodies.get(root).is_some_and(|b| b.inertial.is_none()) {
        let kids: Vec<usize> = (0..n)
            .filter(|&k| bodies[k].parent == Some(root) && massive[k])
            .collect();
        match kids.as_slice() {
            [k] if bodies[*k].joint.is_none() => {
                skipped.add("massless root");
                root = *k;
            }
            _ => break,
        }
    }
    // New index of every kept body, or for a folded one: (its new parent, its frame in it).
    enum Place {
        Kept(usize),
        Folded(Option<usize>, Vector3<f64>, Rotation3<f64>),
        Dropped,
    }
    let mut place: Vec<Place> = (0..n).map(|_| Place::Dropped).collect();
    let mut out: Vec<ModelBody> = Vec::with_capacity(n);
    for i in 0..n {
        let b = &bodies[i];
        let under_root = {
            let mut at = Some(i);
            while let Some(k) = at {
                if k == root {
                    break;
                }
                at = bodies[k].parent;
            }
            at == Some(root)
        };
        if !under_root {
            // Above the new root: the massless roots given way (their other children carry
            // no mass).
            continue;
        }
        if i == root {
            place[i] = Place::Kept(out.len());
            out.push(ModelBody {
                parent: None,
                position: Vector3::zeros(),
                rotation: Rotation3::identity(),
                ..b.clone()
            });
            continue;
        }
        if !massive[i] {
            skipped.add("massless frame");
            continue;
        }
        // The parent's place: a kept body, or a folded one whose frame composes with ours.
        let (parent, position, rotation) = match b.parent.map(|p| &place[p]) {
            Some(Place::Kept(k)) => (Some(*k), b.position, b.rotation),
            Some(Place::Folded(k, p, r)) => (*k, p + r * b.position, r * b.rotation),
            _ => continue,
        };
        if b.inertial.is_none() && b.joint.is_none() {
            place[i] = Place::Folded(parent, position, rotation);
            skipped.add("massless fixed frame (folded)");
            continue;
        }
        place[i] = Place::Kept(out.len());
        out.push(ModelBody {
            parent,
            position,
            rotation,
            ..b.clone()
        });
    }
    Ok(out)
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
fn scalar(joint: &str, v: &toml::Value) -> Result<Profile, ImportError> {
    let field = format!("model.schedule.{joint}");
    match v {
        toml::Value::Float(x) => Ok(Profile::Constant { value: *x }),
        toml::Value::Integer(x) => Ok(Profile::Constant { value: *x as f64 }),
        toml::Value::Table(_) => v.clone().try_into::<Profile>().map_err(|e| {
            ImportError::new(None, field, "bad_schedule", format!("not a profile: {e}"))
        }),
        other => Err(ImportError::new(
            None,
            field,
            "bad_schedule",
            format!(
                "a hinge or slide takes a profile {{ kind = .. }} or a number, not {}",
                other.type_str()
            ),
        )),
    }
}

/// A ball's schedule: three profiles or numbers (the rotation vector).
fn vector(joint: &str, v: &toml::Value) -> Result<[Profile; 3], ImportError> {
    let field = format!("model.schedule.{joint}");
    match v {
        toml::Value::Array(items) if items.len() == 3 => {
            let p: Vec<Profile> = items
                .iter()
                .map(|x| scalar(joint, x))
                .collect::<Result<_, _>>()?;
            Ok([p[0].clone(), p[1].clone(), p[2].clone()])
        }
        _ => Err(ImportError::new(
            None,
            field,
            "bad_schedule",
            "a ball joint takes three profiles or numbers: its rotation vector θx, θy, θz (radians, the joint's body frame)",
        )),
    }
}
