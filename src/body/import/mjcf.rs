//! The MJCF reader: nested `<body>`s with `<inertial>` (pos, quat/euler/axisangle/xyaxes/zaxis,
//! mass, diaginertia or fullinertia) or their inertia from `<geom>`s (`inertiafromgeom`,
//! density or mass; sphere, box, capsule, cylinder, ellipsoid, `fromto`), hinge, slide and ball
//! joints, a free joint at the root only, `<compiler angle eulerseq inertiafromgeom>` and the
//! `<default>` classes of joints and geoms (class, childclass, nesting).
//!
//! MuJoCo's conventions (its XML reference): angles in degrees unless `<compiler
//! angle="radian">`; quat = (w, x, y, z); euler by `eulerseq` (default `xyz`: lowercase turns
//! about the moving axes, uppercase about the fixed ones); zaxis the smallest turn taking z to
//! it; fullinertia = (I11, I22, I33, I12, I13, I23); geoms along their z (capsule and cylinder
//! sizes radius and half-length), default type sphere and density 1000, `mass` overriding the
//! density; `inertiafromgeom="auto"` (the default) takes the geoms only for a body without
//! `<inertial>`; a joint's default type is hinge, its default axis z. One joint per body (more
//! would need massless frames between them). Constraints (`<equality>`, `<tendon>`), `<frame>`,
//! `<include>`, `<composite>`, `<flexcomp>`, `<replicate>`, `<attach>`, joints with a non-zero
//! `ref`, shell inertia and mesh geoms that would carry mass are refused; `<option>`,
//! `<visual>`, `<asset>`, `<actuator>`, `<sensor>`, `<contact>`, `<keyframe>`, sites,
//! cameras, lights and world geoms are skipped.

use super::{
    check_inertial, children, err, line_of, numbers, parse_numbers, ImportError, ModelBody,
    ModelInertial, ModelJoint, ModelJointKind, Skipped,
};
use nalgebra::{Matrix3, Rotation3, Unit, UnitQuaternion, Vector3};
use std::collections::HashMap;

/// The compiler's settings that change what the numbers mean.
#[derive(Debug, Clone)]
struct Compiler {
    /// Radians per unit of a written angle.
    angle: f64,
    /// The euler sequence.
    eulerseq: Vec<char>,
    /// `auto`, `true` or `false`.
    inertia_from_geom: String,
}

/// A default class: its parent and the attributes it sets for joints and geoms.
#[derive(Debug, Default, Clone)]
struct Class {
    parent: Option<String>,
    joint: HashMap<String, String>,
    geom: HashMap<String, String>,
}

struct Reader<'a> {
    compiler: Compiler,
    classes: HashMap<String, Class>,
    skipped: &'a mut Skipped,
}

/// The top class of the defaults.
const MAIN: &str = "main";

/// Top-level elements that do not change a prescribed body's mass geometry.
const SKIP_TOP: [&str; 10] = [
    "option",
    "size",
    "visual",
    "statistic",
    "asset",
    "contact",
    "actuator",
    "sensor",
    "keyframe",
    "custom",
];
/// Elements of a body (or the world) that do not change the mass geometry.
const SKIP_BODY: [&str; 4] = ["site", "camera", "light", "plugin"];

/// The model's bodies in tree order, the root first.
pub fn read(
    doc: &roxmltree::Document,
    skipped: &mut Skipped,
) -> Result<Vec<ModelBody>, ImportError> {
    let root = doc.root_element();
    if !root.has_tag_name("mujoco") {
        return Err(err(
            &root,
            "not_mjcf",
            "an MJCF file's root element is <mujoco>",
        ));
    }
    let mut r = Reader {
        compiler: Compiler {
            angle: std::f64::consts::PI / 180.0,
            eulerseq: "xyz".chars().collect(),
            inertia_from_geom: "auto".to_owned(),
        },
        classes: HashMap::new(),
        skipped,
    };
    r.classes.insert(MAIN.to_owned(), Class::default());
    let mut world = None;
    for c in children(&root) {
        let tag = c.tag_name().name();
        match tag {
            "compiler" => r.compiler(&c)?,
            "default" => r.defaults(&c, None)?,
            "worldbody" => {
                if world.is_some() {
                    return Err(err(&c, "unsupported", "a second <worldbody>"));
                }
                world = Some(c);
            }
            t if SKIP_TOP.contains(&t) => r.skipped.add(t),
            "equality" | "tendon" => {
                return Err(err(&c, "unsupported", format!("<{tag}> constrains the motion: the parts' motion is prescribed by the schedule only")))
            }
            "include" => return Err(err(&c, "unsupported", "<include> is not read: put the included file's elements in this one")),
            t => return Err(err(&c, "unsupported", format!("<{t}> is not an MJCF element we read: refused rather than ignored"))),
        }
    }
    let world = world.ok_or_else(|| err(&root, "no_bodies", "has no <worldbody>"))?;
    let mut top = None;
    for c in children(&world) {
        let tag = c.tag_name().name();
        match tag {
            "body" => {
                if top.is_some() {
                    return Err(err(
                        &c,
                        "two_roots",
                        "a second body in the world: the model is one body (its root the base)",
                    ));
                }
                top = Some(c);
            }
            "geom" => r.skipped.add("world geom"),
            t if SKIP_BODY.contains(&t) => r.skipped.add(t),
            t => {
                return Err(err(
                    &c,
                    "unsupported",
                    format!("<{t}> in the world is not read"),
                ))
            }
        }
    }
    let top = top.ok_or_else(|| err(&world, "no_bodies", "has no <body>"))?;
    let mut out = Vec::new();
    r.body(&top, None, MAIN, &mut out)?;
    Ok(out)
}

impl Reader<'_> {
    fn compiler(&mut self, c: &roxmltree::Node) -> Result<(), ImportError> {
        for a in c.attributes() {
            match a.name() {
                "angle" => {
                    self.compiler.angle = match a.value() {
                        "degree" => std::f64::consts::PI / 180.0,
                        "radian" => 1.0,
                        v => {
                            return Err(err(
                                c,
                                "bad_value",
                                format!("angle={v:?}: degree or radian"),
                            ))
                        }
                    }
                }
                "eulerseq" => {
                    let s: Vec<char> = a.value().chars().collect();
                    if s.len() != 3 || !s.iter().all(|ch| "xyzXYZ".contains(*ch)) {
                        return Err(err(
                            c,
                            "bad_value",
                            format!("eulerseq={:?}: three of x, y, z, X, Y, Z", a.value()),
                        ));
                    }
                    self.compiler.eulerseq = s;
                }
                "inertiafromgeom" => {
                    let v = a.value();
                    if !["auto", "true", "false"].contains(&v) {
                        return Err(err(
                            c,
                            "bad_value",
                            format!("inertiafromgeom={v:?}: auto, true or false"),
                        ));
                    }
                    self.compiler.inertia_from_geom = v.to_owned();
                }
                "coordinate" if a.value() != "local" => {
                    return Err(err(
                        c,
                        "unsupported",
                        "coordinate=\"global\": only local coordinates are read",
                    ))
                }
                "inertiagrouprange" => {
                    return Err(err(
                        c,
                        "unsupported",
                        "inertiagrouprange= leaves geoms out of the inertia: not read",
                    ))
                }
                "settotalmass" | "boundmass" | "boundinertia" | "balanceinertia"
                | "exactmeshinertia" | "fitaabb" | "fusestatic" | "alignfree" => {
                    return Err(err(
                        c,
                        "unsupported",
                        format!("{}= changes the masses MuJoCo compiles: not read", a.name()),
                    ))
                }
                other => self.skipped.add(format!("compiler {other}")),
            }
        }
        Ok(())
    }

    /// A `<default>` and its nested classes.
    fn defaults(&mut self, d: &roxmltree::Node, parent: Option<&str>) -> Result<(), ImportError> {
        let name = match (parent, d.attribute("class")) {
            (None, None) => MAIN.to_owned(),
            (None, Some(c)) => c.to_owned(),
            (Some(_), Some(c)) => c.to_owned(),
            (Some(_), None) => {
                return Err(err(
                    d,
                    "missing_attribute",
                    "a nested <default> needs a class",
                ))
            }
        };
        let mut class = self.classes.get(&name).cloned().unwrap_or_default();
        if name != MAIN {
            class.parent = Some(parent.unwrap_or(MAIN).to_owned());
        }
        for c in children(d) {
            match c.tag_name().name() {
                "default" => {}
                "joint" => {
                    for a in c.attributes() {
                        class
                            .joint
                            .insert(a.name().to_owned(), a.value().to_owned());
                    }
                }
                "geom" => {
                    for a in c.attributes() {
                        class.geom.insert(a.name().to_owned(), a.value().to_owned());
                    }
                }
                t => self.skipped.add(format!("default {t}")),
            }
        }
        self.classes.insert(name.clone(), class);
        for c in children(d).filter(|c| c.has_tag_name("default")) {
            self.defaults(&c, Some(&name))?;
        }
        Ok(())
    }

    /// The attribute `attr` of `node` (a joint or geom) after its class: the node's own value,
    /// else its class's or the nearest ancestor class's.
    fn attr(
        &self,
        node: &roxmltree::Node,
        class: &str,
        attr: &str,
        joint: bool,
    ) -> Result<Option<String>, ImportError> {
        if let Some(v) = node.attribute(attr) {
            return Ok(Some(v.to_owned()));
        }
        let mut at = Some(node.attribute("class").unwrap_or(class).to_owned());
        while let Some(c) = at {
            let Some(cl) = self.classes.get(&c) else {
                let known: Vec<&String> = self.classes.keys().collect();
                return Err(err(
                    node,
                    "unknown_class",
                    format!("class {c:?} is not defined (known: {known:?})"),
                ));
            };
            let map = if joint { &cl.joint } else { &cl.geom };
            if let Some(v) = map.get(attr) {
                return Ok(Some(v.clone()));
            }
            at = cl.parent.clone();
        }
        Ok(None)
    }

    /// Numbers of an attribute after the class (for joints and geoms).
    fn class_numbers(
        &self,
        node: &roxmltree::Node,
        class: &str,
        attr: &str,
        n: Option<usize>,
        joint: bool,
    ) -> Result<Option<Vec<f64>>, ImportError> {
        self.attr(node, class, attr, joint)?
            .map(|text| parse_numbers(node, attr, &text, n))
            .transpose()
    }

    /// The frame an element's pos and orientation attributes give, in its parent's.
    fn frame(
        &self,
        node: &roxmltree::Node,
        attrs: Option<(&Reader, &str, bool)>,
    ) -> Result<(Vector3<f64>, Rotation3<f64>), ImportError> {
        let get = |a: &str, n: Option<usize>| match attrs {
            Some((r, class, joint)) => r.class_numbers(node, class, a, n, joint),
            None => numbers(node, a, n),
        };
        let pos = get("pos", Some(3))?.map_or(Vector3::zeros(), |p| Vector3::new(p[0], p[1], p[2]));
        const TURNS: [&str; 5] = ["quat", "axisangle", "euler", "xyaxes", "zaxis"];
        // The element's own orientation wins over its class's (MuJoCo's rule); only one may be
        // given at either level.
        let own: Vec<&str> = TURNS
            .into_iter()
            .filter(|a| node.attribute(*a).is_some())
            .collect();
        let given: Vec<&str> = if own.is_empty() {
            TURNS
                .into_iter()
                .filter(|a| get(a, None).ok().flatten().is_some())
                .collect()
        } else {
            own
        };
        if given.len() > 1 {
            return Err(err(
                node,
                "bad_value",
                format!("two orientations given ({})", given.join(", ")),
            ));
        }
        let rot = match given.first().copied() {
            None => Rotation3::identity(),
            Some("quat") => {
                let q = get("quat", Some(4))?.unwrap_or_default();
                let q = nalgebra::Quaternion::new(q[0], q[1], q[2], q[3]);
                if q.norm() < 1e-12 {
                    return Err(err(node, "bad_value", "quat of zero length"));
                }
                UnitQuaternion::from_quaternion(q).to_rotation_matrix()
            }
            Some("axisangle") => {
                let v = get("axisangle", Some(4))?.unwrap_or_default();
                let axis = crate::body::unit_vector(&[v[0], v[1], v[2]]).ok_or_else(|| {
                    err(node, "zero_axis", "axisangle with an axis of zero length")
                })?;
                Rotation3::from_axis_angle(&Unit::new_unchecked(axis), v[3] * self.compiler.angle)
            }
            Some("euler") => {
                let v = get("euler", Some(3))?.unwrap_or_default();
                let mut r = Rotation3::identity();
                for (k, ch) in self.compiler.eulerseq.iter().enumerate() {
                    let axis = match ch.to_ascii_lowercase() {
                        'x' => Vector3::x_axis(),
                        'y' => Vector3::y_axis(),
                        _ => Vector3::z_axis(),
                    };
                    let turn = Rotation3::from_axis_angle(&axis, v[k] * self.compiler.angle);
                    r = if ch.is_ascii_lowercase() {
                        r * turn
                    } else {
                        turn * r
                    };
                }
                r
            }
            Some("xyaxes") => {
                let v = get("xyaxes", Some(6))?.unwrap_or_default();
                let x = crate::body::unit_vector(&[v[0], v[1], v[2]])
                    .ok_or_else(|| err(node, "zero_axis", "xyaxes: x of zero length"))?;
                let y0 = Vector3::new(v[3], v[4], v[5]);
                let y = crate::body::unit_vector(&(y0 - x * x.dot(&y0)).into())
                    .ok_or_else(|| err(node, "zero_axis", "xyaxes: y along x"))?;
                Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, x.cross(&y)]))
            }
            Some(_) => {
                let v = get("zaxis", Some(3))?.unwrap_or_default();
                let z = crate::body::unit_vector(&[v[0], v[1], v[2]])
                    .ok_or_else(|| err(node, "zero_axis", "zaxis of zero length"))?;
                Rotation3::rotation_between(&Vector3::z(), &z).unwrap_or_else(|| {
                    Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
                })
            }
        };
        Ok((pos, rot))
    }

    /// A body and, depth first, its children.
    fn body(
        &mut self,
        b: &roxmltree::Node,
        parent: Option<usize>,
        class: &str,
        out: &mut Vec<ModelBody>,
    ) -> Result<(), ImportError> {
        let class = b.attribute("childclass").unwrap_or(class).to_owned();
        if !self.classes.contains_key(&class) {
            return Err(err(
                b,
                "unknown_class",
                format!("childclass {class:?} is not defined"),
            ));
        }
        if b.attribute("mocap") == Some("true") {
            return Err(err(
                b,
                "unsupported",
                "a mocap body is moved by the user, not by the dynamics",
            ));
        }
        let (position, rotation) = self.frame(b, None)?;
        let line = line_of(b);
        let name = b
            .attribute("name")
            .map_or_else(|| format!("body_line{line}"), str::to_owned);
        let mut joints = Vec::new();
        let mut inertial_node = None;
        let mut geoms = Vec::new();
        let mut kids = Vec::new();
        for c in children(b) {
            let tag = c.tag_name().name();
            match tag {
                "inertial" => inertial_node = Some(c),
                "joint" => joints.push(c),
                "freejoint" => {
                    if parent.is_some() {
                        return Err(err(
                            &c,
                            "unsupported_joint",
                            "a free joint below the root: only the base is free",
                        ));
                    }
                }
                "geom" => geoms.push(c),
                "body" => kids.push(c),
                t if SKIP_BODY.contains(&t) => self.skipped.add(t),
                t => {
                    return Err(err(
                        &c,
                        "unsupported",
                        format!("<{t}> in a body is not read: refused rather than ignored"),
                    ))
                }
            }
        }
        let mut joint = None;
        for j in &joints {
            let kind = self
                .attr(j, &class, "type", true)?
                .unwrap_or_else(|| "hinge".to_owned());
            if kind == "free" {
                if parent.is_some() {
                    return Err(err(
                        j,
                        "unsupported_joint",
                        "a free joint below the root: only the base is free",
                    ));
                }
                continue;
            }
            let kind = match kind.as_str() {
                "hinge" => ModelJointKind::Hinge,
                "slide" => ModelJointKind::Slide,
                "ball" => ModelJointKind::Ball,
                t => {
                    return Err(err(
                        j,
                        "unsupported_joint",
                        format!("joint type {t:?} (hinge, slide, ball, free at the root)"),
                    ))
                }
            };
            if parent.is_none() {
                return Err(err(
                    j,
                    "root_joint",
                    "the root is the free base: it cannot have a prescribed joint",
                ));
            }
            if joint.is_some() {
                return Err(err(j, "two_joints", "a second joint in one body: one joint per body (put the next in a child body with a mass)"));
            }
            if let Some(r) = self.class_numbers(j, &class, "ref", Some(1), true)? {
                if r[0] != 0.0 {
                    return Err(err(j, "unsupported", format!("ref = {}: a joint's reference must be 0 (the body's frame is the joint at 0)", r[0])));
                }
            }
            let name = j.attribute("name").ok_or_else(|| {
                err(
                    j,
                    "missing_attribute",
                    "a joint needs a name for the schedule to prescribe it",
                )
            })?;
            let point = self
                .class_numbers(j, &class, "pos", Some(3), true)?
                .map_or(Vector3::zeros(), |p| Vector3::new(p[0], p[1], p[2]));
            let axis = self
                .class_numbers(j, &class, "axis", Some(3), true)?
                .unwrap_or_else(|| vec![0.0, 0.0, 1.0]);
            let axis = crate::body::unit_vector(&[axis[0], axis[1], axis[2]])
                .ok_or_else(|| err(j, "zero_axis", "axis of zero length"))?;
            joint = Some(ModelJoint {
                name: name.to_owned(),
                line: line_of(j),
                kind,
                point,
                axis,
            });
        }
        let explicit = match (&inertial_node, self.compiler.inertia_from_geom.as_str()) {
            (Some(n), "auto" | "false") => Some(self.inertial(n)?),
            _ => None,
        };
        if inertial_node.is_some() && explicit.is_none() {
            self.skipped.add("inertial (inertiafromgeom=true)");
        }
        let inertial = match explicit {
            Some(i) => Some(i),
            None if self.compiler.inertia_from_geom == "false" => None,
            None => self.geoms_inertial(b, &geoms, &class)?,
        };
        if explicit.is_some() {
            for _ in &geoms {
                self.skipped.add("geom");
            }
        }
        let index = out.len();
        out.push(ModelBody {
            name,
            line,
            parent,
            position,
            rotation,
            joint,
            inertial,
        });
        for k in kids {
            self.body(&k, Some(index), &class, out)?;
        }
        Ok(())
    }

    fn inertial(&self, n: &roxmltree::Node) -> Result<ModelInertial, ImportError> {
        let (center, turn) = self.frame(n, None)?;
        if n.attribute("pos").is_none() {
            return Err(err(n, "missing_attribute", "an <inertial> needs pos"));
        }
        let mass = numbers(n, "mass", Some(1))?
            .ok_or_else(|| err(n, "missing_attribute", "an <inertial> needs mass"))?[0];
        let local = match (
            numbers(n, "diaginertia", Some(3))?,
            numbers(n, "fullinertia", Some(6))?,
        ) {
            (Some(d), None) => Matrix3::from_diagonal(&Vector3::new(d[0], d[1], d[2])),
            (None, Some(f)) => {
                crate::rigid::inertia_from_six(&[f[0], f[1], f[2], f[3], f[4], f[5]])
            }
            _ => {
                return Err(err(
                    n,
                    "missing_attribute",
                    "an <inertial> needs diaginertia or fullinertia (one of them)",
                ))
            }
        };
        let out = ModelInertial {
            mass,
            center,
            tensor: turn.matrix() * local * turn.matrix().transpose(),
        };
        check_inertial(n, &out)?;
        Ok(out)
    }

    /// The mass of a body's geoms (none: a massless body).
    fn geoms_inertial(
        &mut self,
        b: &roxmltree::Node,
        geoms: &[roxmltree::Node],
        class: &str,
    ) -> Result<Option<ModelInertial>, ImportError> {
        let mut parts: Vec<(f64, Vector3<f64>, Matrix3<f64>)> = Vec::new();
        for g in geoms {
            if self.attr(g, class, "shellinertia", false)?.as_deref() == Some("true") {
                return Err(err(
                    g,
                    "unsupported",
                    "shellinertia: only solid geoms are read",
                ));
            }
            // A geom of mass 0 (given, or density 0) carries nothing, whatever its type (a
            // visual mesh): skipped before its shape is read.
            let given_mass = self
                .class_numbers(g, class, "mass", Some(1), false)?
                .map(|m| m[0]);
            let density = self
                .class_numbers(g, class, "density", Some(1), false)?
                .map_or(1000.0, |d| d[0]);
            if given_mass.map_or(density, |m| m) < 0.0 {
                return Err(err(
                    g,
                    "negative_mass",
                    format!("mass {given_mass:?} or density {density} is negative"),
                ));
            }
            if given_mass == Some(0.0) || (given_mass.is_none() && density == 0.0) {
                self.skipped.add("massless geom");
                continue;
            }
            let kind = self
                .attr(g, class, "type", false)?
                .unwrap_or_else(|| "sphere".to_owned());
            let size = self
                .class_numbers(g, class, "size", None, false)?
                .unwrap_or_default();
            let fromto = self.class_numbers(g, class, "fromto", Some(6), false)?;
            let need = |n: usize| -> Result<(), ImportError> {
                if size.len() < n || size[..n].iter().any(|s| s.is_nan() || *s <= 0.0) {
                    Err(err(
                        g,
                        "bad_value",
                        format!("a {kind} geom needs {n} positive size number(s), has {size:?}"),
                    ))
                } else {
                    Ok(())
                }
            };
            let (mut pos, mut rot) = self.frame(g, Some((self, class, false)))?;
            let (r0, half) = match (kind.as_str(), &fromto) {
                ("capsule" | "cylinder", Some(ft)) => {
                    need(1)?;
                    let (a, c) = (
                        Vector3::new(ft[0], ft[1], ft[2]),
                        Vector3::new(ft[3], ft[4], ft[5]),
                    );
                    let axis = c - a;
                    if axis.norm() <= 1e-12 * (a.norm() + c.norm()).max(1.0) {
                        return Err(err(g, "bad_value", "fromto of zero length"));
                    }
                    pos = 0.5 * (a + c);
                    rot = Rotation3::rotation_between(&Vector3::z(), &axis).unwrap_or_else(|| {
                        Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
                    });
                    (size[0], 0.5 * axis.norm())
                }
                (_, Some(_)) => {
                    return Err(err(
                        g,
                        "unsupported",
                        format!("fromto on a {kind} geom: read for capsules and cylinders"),
                    ))
                }
                ("capsule" | "cylinder", None) => {
                    need(2)?;
                    (size[0], size[1])
                }
                _ => (0.0, 0.0),
            };
            let pi = std::f64::consts::PI;
            // Volume and the inertia per unit mass about the geom's centre, in its frame.
            let (volume, per_mass) = match kind.as_str() {
                "sphere" => {
                    need(1)?;
                    let r = size[0];
                    (4.0 / 3.0 * pi * r.powi(3), Vector3::repeat(0.4 * r * r))
                }
                "ellipsoid" => {
                    need(3)?;
                    let (a, bb, c) = (size[0], size[1], size[2]);
                    (4.0 / 3.0 * pi * a * bb * c, Vector3::new(bb * bb + c * c, a * a + c * c, a * a + bb * bb) / 5.0)
                }
                "box" => {
                    need(3)?;
                    let (a, bb, c) = (size[0], size[1], size[2]);
                    (8.0 * a * bb * c, Vector3::new(bb * bb + c * c, a * a + c * c, a * a + bb * bb) / 3.0)
                }
                "cylinder" => {
                    let (r, h) = (r0, half);
                    (2.0 * pi * r * r * h, Vector3::new((3.0 * r * r + 4.0 * h * h) / 12.0, (3.0 * r * r + 4.0 * h * h) / 12.0, 0.5 * r * r))
                }
                "capsule" => {
                    // MuJoCo's solid capsule: a cylinder of length h = 2·half and two half balls.
                    let (r, h) = (r0, 2.0 * half);
                    let v_cyl = pi * r * r * h;
                    let v_sph = 4.0 / 3.0 * pi * r.powi(3);
                    let (mc, ms) = (v_cyl / (v_cyl + v_sph), v_sph / (v_cyl + v_sph));
                    let ixx = mc * (3.0 * r * r + h * h) / 12.0 + ms * (0.4 * r * r + h * (3.0 * r + 2.0 * h) / 8.0);
                    let izz = mc * 0.5 * r * r + ms * 0.4 * r * r;
                    (v_cyl + v_sph, Vector3::new(ixx, ixx, izz))
                }
                t => {
                    return Err(err(g, "unsupported", format!("a {t} geom carries mass here (the body has no <inertial>): give the body an <inertial>")))
                }
            };
            let mass = given_mass.unwrap_or(density * volume);
            let t = rot.matrix()
                * Matrix3::from_diagonal(&(per_mass * mass))
                * rot.matrix().transpose();
            parts.push((mass, pos, t));
        }
        if parts.is_empty() {
            return Ok(None);
        }
        let m: f64 = parts.iter().map(|p| p.0).sum();
        let c = parts.iter().map(|p| p.1 * p.0).sum::<Vector3<f64>>() / m;
        let t = parts
            .iter()
            .map(|(pm, p, t)| {
                let r = p - c;
                t + (Matrix3::identity() * r.norm_squared() - r * r.transpose()) * *pm
            })
            .sum::<Matrix3<f64>>();
        let out = ModelInertial {
            mass: m,
            center: c,
            tensor: t,
        };
        check_inertial(b, &out)?;
        Ok(Some(out))
    }
}
