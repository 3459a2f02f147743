//! A model file described as its reader reads it (`overturn model FILE`): every body with its
//! mass and centre, every joint with its kind, axis, range and coupling, the whole at the
//! model's own pose (every joint at its `ref`), and what was skipped.

use super::{read_model, Coupling, ModelBody, ModelFormat, ModelJoint, ModelJointKind};
use crate::body::BodyError;
use nalgebra::{Matrix3, Rotation3, Vector3};
use std::path::{Path, PathBuf};

/// A body of the model at the model's pose, in the root's frame.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyLine {
    /// The body as read.
    pub body: ModelBody,
    /// Its depth in the tree (the root 0).
    pub depth: usize,
    /// Its frame's origin in the root's frame.
    pub origin: Vector3<f64>,
    /// Its frame's axes in the root's.
    pub rotation: Rotation3<f64>,
}

impl BodyLine {
    /// Its own mass (0 without one).
    pub fn mass(&self) -> f64 {
        self.body.inertial.map_or(0.0, |i| i.mass)
    }

    /// Its centre of mass in the root's frame, where it has a mass.
    pub fn center(&self) -> Option<Vector3<f64>> {
        self.body
            .inertial
            .map(|i| self.origin + self.rotation * i.center)
    }

    /// A joint's axis in the root's frame.
    pub fn axis(&self, j: &ModelJoint) -> Vector3<f64> {
        self.rotation * j.axis
    }
}

/// The deepest level of the tree drawn by indentation in [`Description`]'s text (deeper
/// bodies are marked with their depth): enough for any robot, and a chain of 100,000 bodies
/// prints 100,000 lines, not 10¹⁰ spaces.
pub const MAX_INDENT: usize = 32;

/// What a model file holds, for a person reading it.
#[derive(Debug, Clone, PartialEq)]
pub struct Description {
    /// The file.
    pub file: PathBuf,
    /// Its format.
    pub format: ModelFormat,
    /// The bodies in tree order, the root first.
    pub bodies: Vec<BodyLine>,
    /// The joints that follow others.
    pub couplings: Vec<Coupling>,
    /// The total mass.
    pub mass: f64,
    /// The centre of mass at the model's pose, root frame.
    pub center: Vector3<f64>,
    /// The principal moments about it, largest first.
    pub moments: [f64; 3],
    /// What the reader skipped.
    pub skipped: Vec<String>,
    /// Every file read (the model, its includes and meshes).
    pub files: Vec<PathBuf>,
}

impl Description {
    /// The movable joints no coupling sets: those a schedule gives.
    pub fn independent(&self) -> Vec<(&BodyLine, &ModelJoint)> {
        let coupled: std::collections::HashSet<&str> =
            self.couplings.iter().map(|c| c.joint.as_str()).collect();
        self.bodies
            .iter()
            .flat_map(|b| b.body.joints.iter().map(move |j| (b, j)))
            .filter(|(_, j)| !coupled.contains(j.name.as_str()))
            .collect()
    }

    /// The coupling that sets joint `name`.
    pub fn coupling(&self, name: &str) -> Option<&Coupling> {
        self.couplings.iter().find(|c| c.joint == name)
    }
}

/// Reads the model at `path` (`format`, or from its extension) and describes it.
pub fn describe(
    path: &Path,
    format: Option<ModelFormat>,
    root: Option<&str>,
) -> Result<Description, BodyError> {
    let format = match format {
        Some(f) => f,
        None => super::format_of(path).map_err(|e| e.at(path))?,
    };
    let (model, skipped, sources) = read_model(path, format, root)?;
    // The model as a body would take it, every independent joint at its ref: what the
    // import refuses (a moving body without mass, a broken coupling) is refused here too.
    let mut schedule = std::collections::BTreeMap::new();
    let coupled: std::collections::HashSet<&str> =
        model.couplings.iter().map(|c| c.joint.as_str()).collect();
    for j in model.bodies.iter().flat_map(|b| b.joints.iter()) {
        if coupled.contains(j.name.as_str()) {
            continue;
        }
        let v = match j.kind {
            ModelJointKind::Ball => toml::Value::Array(vec![toml::Value::Float(0.0); 3]),
            _ => toml::Value::Float(j.reference),
        };
        schedule.insert(j.name.clone(), v);
    }
    let cx = super::Context {
        body_file: path,
        horizon: 1.0,
    };
    super::build(&model, &schedule, super::Skipped::default(), cx).map_err(|e| e.at(path))?;
    let mut bodies: Vec<BodyLine> = Vec::with_capacity(model.bodies.len());
    for b in &model.bodies {
        let (depth, origin, rotation) = match b.parent {
            None => (0, Vector3::zeros(), Rotation3::identity()),
            Some(p) => {
                let up = &bodies[p];
                (
                    up.depth + 1,
                    up.origin + up.rotation * b.position,
                    up.rotation * b.rotation,
                )
            }
        };
        bodies.push(BodyLine {
            body: b.clone(),
            depth,
            origin,
            rotation,
        });
    }
    let mass: f64 = bodies.iter().map(BodyLine::mass).sum();
    let center = if mass > 0.0 {
        bodies
            .iter()
            .filter_map(|b| b.center().map(|c| c * b.mass()))
            .sum::<Vector3<f64>>()
            / mass
    } else {
        Vector3::zeros()
    };
    let tensor: Matrix3<f64> = bodies
        .iter()
        .filter_map(|b| {
            let i = b.body.inertial?;
            let r = b.center()? - center;
            let rm = b.rotation.matrix();
            Some(
                rm * i.tensor * rm.transpose()
                    + (Matrix3::identity() * r.norm_squared() - r * r.transpose()) * i.mass,
            )
        })
        .sum();
    let mut moments: Vec<f64> = tensor.symmetric_eigenvalues().iter().copied().collect();
    moments.sort_by(|a, b| b.total_cmp(a));
    Ok(Description {
        file: path.to_path_buf(),
        format,
        bodies,
        couplings: model.couplings,
        mass,
        center,
        moments: [moments[0], moments[1], moments[2]],
        skipped: skipped.list(),
        files: sources.files,
    })
}

/// A body's indentation: by depth up to [`MAX_INDENT`] levels, deeper bodies marked with their
/// depth, so that the text of a chain of n bodies stays proportional to n.
fn indent(depth: usize) -> String {
    let pad = "  ".repeat(depth.min(MAX_INDENT) + 1);
    if depth > MAX_INDENT {
        format!("{pad}[depth {depth}] ")
    } else {
        pad
    }
}

impl std::fmt::Display for Description {
    /// The tree, one body a line (indented by depth, with its mass and centre) and one joint a
    /// line below it; then the couplings and what was skipped.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        use super::xml::short;
        // Components below 1e-12 of the vector's largest are rounding (cos 90° = 6e-17): 0.
        let v = |x: &Vector3<f64>| {
            let floor = 1e-12 * x.amax();
            let c = |y: f64| if y.abs() < floor { 0.0 } else { y };
            format!("({}, {}, {})", short(c(x.x)), short(c(x.y)), short(c(x.z)))
        };
        let joints: usize = self.bodies.iter().map(|b| b.body.joints.len()).sum();
        writeln!(
            f,
            "model {} ({}): {} bodies, {} movable joints ({} independent, {} coupled), total mass {}",
            self.file.display(),
            match self.format {
                ModelFormat::Urdf => "URDF",
                ModelFormat::Mjcf => "MJCF",
            },
            self.bodies.len(),
            joints,
            joints - self.couplings.len(),
            self.couplings.len(),
            short(self.mass)
        )?;
        writeln!(
            f,
            "at the model's pose (every joint at its ref; positions in the root body's frame): centre of mass {}, principal moments {}, {}, {}",
            v(&self.center),
            short(self.moments[0]),
            short(self.moments[1]),
            short(self.moments[2])
        )?;
        let by_joint: std::collections::HashMap<&str, &Coupling> = self
            .couplings
            .iter()
            .map(|c| (c.joint.as_str(), c))
            .collect();
        for b in &self.bodies {
            let pad = indent(b.depth);
            let mass = match b.center() {
                Some(c) => format!("mass {}, centre {}", short(b.mass()), v(&c)),
                None => "no mass".to_owned(),
            };
            let root = if b.body.parent.is_none() {
                " (the root: the base)"
            } else {
                ""
            };
            writeln!(f, "{pad}{}{root}: {mass}", b.body.name)?;
            for j in &b.body.joints {
                let axis = match j.kind {
                    ModelJointKind::Ball => String::new(),
                    _ => format!(", axis {}", v(&b.axis(j))),
                };
                let range = j.range.map_or(String::new(), |r| {
                    format!(", range [{}, {}]", short(r[0]), short(r[1]))
                });
                let reference = if j.reference == 0.0 {
                    String::new()
                } else {
                    format!(", ref {}", short(j.reference))
                };
                let follows = by_joint.get(j.name.as_str()).map_or(String::new(), |c| {
                    format!(
                        ", follows {}",
                        c.master.as_deref().unwrap_or("nothing (held)")
                    )
                });
                writeln!(
                    f,
                    "{pad}  {} {}{axis}{range}{reference}{follows}",
                    j.kind.name(),
                    j.name
                )?;
            }
        }
        for c in &self.couplings {
            let mut poly = String::new();
            for (k, x) in c
                .coefficients
                .iter()
                .enumerate()
                .filter(|(_, x)| **x != 0.0)
            {
                let power = match k {
                    0 => String::new(),
                    1 => "·x".to_owned(),
                    _ => format!("·x^{k}"),
                };
                let sign = match (poly.is_empty(), *x < 0.0) {
                    (true, true) => "−",
                    (true, false) => "",
                    (false, true) => " − ",
                    (false, false) => " + ",
                };
                poly.push_str(&format!("{sign}{}{power}", short(x.abs())));
            }
            writeln!(
                f,
                "coupling: {} − ref = {} with x = {} − ref ({}, line {})",
                c.joint,
                if poly.is_empty() {
                    "0".to_owned()
                } else {
                    poly
                },
                c.master.as_deref().unwrap_or("0"),
                c.element,
                c.line
            )?;
        }
        if !self.skipped.is_empty() {
            writeln!(
                f,
                "skipped (no effect on the mass geometry): {}",
                self.skipped.join(", ")
            )?;
        }
        Ok(())
    }
}
