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

mod build;
pub mod describe;
pub mod mesh;
pub mod mjcf;
pub mod schema;
pub mod urdf;
pub mod xml;

use super::{Base, LinkSpec};
pub use build::build;
use nalgebra::{Matrix3, Rotation3, Vector3};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use xml::Element;

/// The `[model]` section of a body file.
#[derive(Debug, Clone, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelSpec {
    /// The URDF or MJCF file, relative to the body file.
    pub file: PathBuf,
    /// `urdf` or `mjcf`; default from the extension (`.urdf`; `.xml`, `.mjcf`).
    #[serde(default)]
    pub format: Option<ModelFormat>,
    /// MJCF: the world body that is the base, where the world holds several (a robot and the
    /// objects of its scene); the others are skipped.
    #[serde(default)]
    pub root: Option<String>,
    /// Every independent movable joint by its name in the model: a profile of τ
    /// (`{ kind = .. }`), a constant (a number), or for a ball joint three of them (its rotation
    /// vector in the joint's body frame). A coupled joint follows its master; it may be named
    /// too where its schedule agrees with the coupling.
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
    /// The file at fault, where it is not the model file itself (an included file, a mesh, the
    /// body file for its schedule).
    pub file: Option<PathBuf>,
    /// The line (1-based), where the problem has one.
    pub line: Option<u64>,
    /// The element, e.g. `<joint name="hinge">`, or `[model.schedule] hinge`.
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
            file: None,
            line,
            element: element.into(),
            message: message.into(),
            kind,
        }
    }

    /// The same error in `path`, unless it already names a file.
    pub(crate) fn in_file(mut self, path: &Path) -> Self {
        if self.file.is_none() {
            self.file = Some(path.to_path_buf());
        }
        self
    }

    /// As a body error naming its file (`model`, the model file, unless it names another).
    pub fn at(self, model: &Path) -> super::BodyError {
        super::BodyError::External {
            path: self.file.unwrap_or_else(|| model.to_path_buf()),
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

impl ModelJointKind {
    /// Its name in messages.
    pub fn name(self) -> &'static str {
        match self {
            ModelJointKind::Hinge => "hinge",
            ModelJointKind::Slide => "slide",
            ModelJointKind::Ball => "ball",
        }
    }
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
    /// The coordinate at which the body is in its model frame (MJCF `ref`; 0 in URDF): the
    /// joint turns or slides by q − ref.
    pub reference: f64,
    /// Its range (MJCF `range`, URDF `<limit lower upper>`), where given, in radians or
    /// lengths: for the model's description and placeholder schedules.
    pub range: Option<[f64; 2]>,
}

/// A joint that follows another: joint − its ref = Σ c_k (master − its ref)^k (MJCF
/// `<equality><joint joint1 joint2 polycoef>`, joint1 following joint2; URDF `<mimic joint
/// multiplier offset>`: c = [offset, multiplier]).
#[derive(Debug, Clone, PartialEq)]
pub struct Coupling {
    /// The dependent joint.
    pub joint: String,
    /// The joint it follows (`None`: held at c_0).
    pub master: Option<String>,
    /// c_0, c_1, ….
    pub coefficients: Vec<f64>,
    /// The element that states it, for messages.
    pub element: String,
    /// Its line.
    pub line: u64,
}

/// A loop closure of the model as read (MJCF `connect`: a point of body1 kept on body2;
/// `weld`: body2's pose in body1's kept), by body names, the anchor in body1's frame.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelClosure {
    /// Body 1.
    pub body1: String,
    /// Body 2.
    pub body2: String,
    /// The point, in body 1's frame (`connect`); its frame's origin for a `weld`.
    pub anchor: Vector3<f64>,
    /// A weld (the relative rotation kept too).
    pub weld: bool,
    /// The element, for messages.
    pub element: String,
    /// Its line.
    pub line: u64,
}

/// A loop closure in our links: the point `point1` of `link1` (its frame) stays on the point
/// `point2` of `link2` (`base` for the base); for a weld the two links' axes also keep their
/// relative turn at the model's pose (none: at zero coordinates every link keeps the base's
/// axes).
#[derive(Debug, Clone, PartialEq)]
pub struct Closure {
    /// The element that states it, with its file and line, for messages.
    pub element: String,
    /// Link 1 (or `base`).
    pub link1: String,
    /// The point in link 1's frame.
    pub point1: [f64; 3],
    /// Link 2 (or `base`).
    pub link2: String,
    /// The same point in link 2's frame at the model's pose.
    pub point2: [f64; 3],
    /// A weld: the relative turn kept too.
    pub weld: bool,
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
    /// Its joints to the parent, applied in this order, each in the frame the ones before it
    /// moved (MJCF); none: fixed.
    pub joints: Vec<ModelJoint>,
    /// Its mass (`None`: massless, allowed for a leaf only, which is then skipped).
    pub inertial: Option<ModelInertial>,
}

/// A model as its reader read it: the bodies in tree order and the couplings of its joints.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Model {
    /// The bodies, the root first.
    pub bodies: Vec<ModelBody>,
    /// Joints that follow others.
    pub couplings: Vec<Coupling>,
    /// Loop closures between its bodies.
    pub closures: Vec<ModelClosure>,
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
    /// The loop closures the schedule must keep.
    pub closures: Vec<Closure>,
}

/// The elements skipped while reading, counted by name.
#[derive(Debug, Default)]
pub struct Skipped(BTreeMap<String, usize>);

impl Skipped {
    /// Counts one skipped `what`.
    pub fn add(&mut self, what: impl Into<String>) {
        *self.0.entry(what.into()).or_default() += 1;
    }

    /// What was skipped, each once with its count.
    pub fn list(&self) -> Vec<String> {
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

/// Where a model is read for: the body file naming it (its schedule's errors name it) and the
/// body's horizon K (a coupled joint's own schedule is checked over [0, K]).
#[derive(Debug, Clone, Copy)]
pub struct Context<'a> {
    /// The body file.
    pub body_file: &'a Path,
    /// K.
    pub horizon: f64,
}

/// Reads the model `spec` names (relative to the body file's folder): the imported parts and
/// the bytes of every file read (for the body's fingerprint).
pub fn import(spec: &ModelSpec, cx: Context) -> Result<(Imported, Vec<u8>), super::BodyError> {
    let folder = cx.body_file.parent().unwrap_or_else(|| Path::new(""));
    let path = folder.join(&spec.file);
    let format = match spec.format {
        Some(f) => f,
        None => format_of(&path).map_err(|e| e.in_file(cx.body_file).at(&path))?,
    };
    let (model, skipped, sources) = read_model(&path, format, spec.root.as_deref())?;
    let imported = build(&model, &spec.schedule, skipped, cx).map_err(|e| e.at(&path))?;
    Ok((imported, sources.bytes))
}

/// The format a model file's extension tells (`.urdf`; `.xml`, `.mjcf`).
pub fn format_of(path: &Path) -> Result<ModelFormat, ImportError> {
    match path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
    {
        Some(e) if e == "urdf" => Ok(ModelFormat::Urdf),
        Some(e) if e == "xml" || e == "mjcf" => Ok(ModelFormat::Mjcf),
        other => {
            let what = other.map_or_else(
                || "it has no extension".to_owned(),
                |e| {
                    format!(
                        "its extension .{} is neither .urdf nor .xml/.mjcf",
                        xml::elide(&e)
                    )
                },
            );
            Err(ImportError::new(
                None,
                "[model] format",
                "format",
                format!("cannot tell the model's format: {what}; give format = \"urdf\" or \"mjcf\" in [model]"),
            ))
        }
    }
}

/// The model at `path` as its reader reads it, what was skipped, and the files read.
pub fn read_model(
    path: &Path,
    format: ModelFormat,
    root: Option<&str>,
) -> Result<(Model, Skipped, xml::Sources), super::BodyError> {
    let mut sources = xml::Sources::default();
    let mut skipped = Skipped::default();
    let model = (|| {
        let top = sources.parse(path)?;
        match format {
            ModelFormat::Urdf => {
                if let Some(r) = root {
                    return Err(ImportError::new(None, "[model] root", "unsupported", format!("root = \"{}\": a URDF has one root; root chooses among an MJCF world's bodies", xml::elide(r))));
                }
                urdf::read(&top, &mut skipped)
            }
            ModelFormat::Mjcf => mjcf::read(top, path, root, &mut sources, &mut skipped),
        }
    })()
    .map_err(|e| e.at(path))?;
    Ok((model, skipped, sources))
}

/// An error at `node`: its file, line and tag (with its name).
pub(crate) fn err(node: &Element, kind: &'static str, message: impl Into<String>) -> ImportError {
    node.err(kind, message)
}

/// The numbers of an attribute, `n` of them (`None` for any count).
pub(crate) fn numbers(
    node: &Element,
    attr: &str,
    n: Option<usize>,
) -> Result<Option<Vec<f64>>, ImportError> {
    node.attr(attr)
        .map(|text| parse_numbers(node, attr, text, n))
        .transpose()
}

/// The numbers of `text`, the value of `node`'s attribute `attr` (its own or its class's), `n`
/// of them (`None` for any count).
pub(crate) fn parse_numbers(
    node: &Element,
    attr: &str,
    text: &str,
    n: Option<usize>,
) -> Result<Vec<f64>, ImportError> {
    let bad = |why: String| {
        ImportError::new(
            Some(node.line),
            format!("{} {attr}=\"{}\"", node.describe(), xml::elide(text)),
            "bad_number",
            why,
        )
        .in_file(&node.file)
    };
    let v = text
        .split_whitespace()
        .map(|t| {
            t.parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| bad(format!("\"{}\" is not a finite number", xml::elide(t))))
        })
        .collect::<Result<Vec<f64>, _>>()?;
    if let Some(n) = n {
        if v.len() != n {
            return Err(bad(format!("needs {n} numbers, has {}", v.len())));
        }
    }
    Ok(v)
}

/// An explicit inertial as MuJoCo checks one: a mass not negative, a tensor a body's
/// (positive definite, each principal moment at most the sum of the others), or all zero where
/// `zero_ok` (MJCF `diaginertia`; a mass without a tensor is left to [`build`], which takes it
/// only on a fixed body). Moving bodies are checked again after their fixed bodies are fused.
pub(crate) fn check_inertial(
    node: &Element,
    i: &ModelInertial,
    zero_ok: bool,
) -> Result<(), ImportError> {
    if i.mass.is_nan() || i.mass < 0.0 {
        return Err(node.err(
            "negative_mass",
            format!("mass {} is negative", xml::short(i.mass)),
        ));
    }
    if zero_ok && i.tensor == Matrix3::zeros() {
        return Ok(());
    }
    check_tensor(node, &i.tensor)
}

/// The tensor is a body's (positive definite, the triangle inequalities).
pub(crate) fn check_tensor(node: &Element, t: &Matrix3<f64>) -> Result<(), ImportError> {
    crate::rigid_body::physical_moments(t).map(|_| ()).map_err(|e| {
        node.err(
            "not_an_inertia",
            format!(
                "principal moments {:.6e}, {:.6e}, {:.6e}: not a body's inertia (positive, each at most the sum of the others)",
                e[0], e[1], e[2]
            ),
        )
    })
}
