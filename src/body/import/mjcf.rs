//! The MJCF reader, as MuJoCo 4.2 compiles a model (its XML reference is the specification).
//!
//! - The document: `<include file>` expanded first (each file at most once, the included
//!   `<mujoco>`'s children in the include's place), then the whole of it checked against
//!   MuJoCo's schema ([`super::schema`]): an element or attribute MuJoCo does not know is refused
//!   with its line and the closest known name, wherever it is.
//! - `<compiler>`: `angle` (degrees by default), `eulerseq`, `inertiafromgeom` (auto, true,
//!   false), `inertiagrouprange`, `meshdir`, `assetdir`; settings that would change the compiled
//!   masses in ways not read here (`settotalmass`, `boundmass`, `boundinertia`,
//!   `balanceinertia`, `fitaabb`) are refused when set; the rest change no mass and are listed.
//! - `<default>` classes as MuJoCo resolves them: a nested class starts as a copy of its parent;
//!   an element takes its own `class`, else the `childclass` of the nearest enclosing body or
//!   frame, else `main`; its own attributes win over its class's.
//! - Bodies: nested `<body>` (pos; quat, euler with the compiler's `eulerseq`, axisangle,
//!   xyaxes, zaxis) and `<frame>`s (their children placed in the frame's pose); `<inertial>` or
//!   the geoms' mass (sphere, box, capsule, cylinder, ellipsoid, `fromto`, density or mass);
//!   any number of hinge, slide and ball joints, applied in the order listed, each at its own
//!   `pos` and `axis`, with its `ref`; a free joint at the root only.
//! - `<equality><joint>`: joint1 follows joint2 by `polycoef` (default `0 1 0 0 0`), when
//!   `active`; tendon and flex equalities are skipped; `connect` and `weld` are refused (not yet
//!   checked against the schedule).
//! - Skipped and listed: options, visuals, assets but meshes, contacts, tendons, actuators,
//!   sensors, keyframes, custom data, sites, cameras, lights, world geoms, the geoms of a body
//!   whose mass is its `<inertial>`.

use super::mesh;
use super::schema;
use super::xml::{elide, Element, Sources};
use super::{
    check_inertial, err, numbers, parse_numbers, Coupling, ImportError, Model, ModelBody,
    ModelInertial, ModelJoint, ModelJointKind, Skipped,
};
use nalgebra::{Matrix3, Rotation3, Unit, UnitQuaternion, Vector3};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// The compiler's settings that change what the numbers mean.
#[derive(Debug, Clone)]
struct Compiler {
    /// Radians per unit of a written angle.
    angle: f64,
    /// The euler sequence.
    eulerseq: Vec<char>,
    /// `auto`, `true` or `false`.
    inertia_from_geom: String,
    /// The geom groups whose geoms carry mass (inclusive).
    group_range: [i64; 2],
    /// `meshdir`, `assetdir`: where mesh files are, relative to the model file's folder.
    meshdir: Option<String>,
    assetdir: Option<String>,
}

/// A default class: the attributes it sets, per element kind.
#[derive(Debug, Default, Clone)]
struct Class {
    joint: HashMap<String, String>,
    geom: HashMap<String, String>,
    equality: HashMap<String, String>,
    mesh: HashMap<String, String>,
}

/// Which element kind an attribute lookup is for.
#[derive(Debug, Clone, Copy)]
enum Of {
    Joint,
    Geom,
    Equality,
    Mesh,
}

/// One geom's mass, centre and tensor about its centre, in its body's frame.
type Part = (f64, Vector3<f64>, Matrix3<f64>);

/// A pose: where an element's frame sits and how it is turned, in its body's frame.
type Pose = (Vector3<f64>, Rotation3<f64>);

/// An element of a body, with the pose of the frames it sits in and its class.
struct Placed<'e> {
    el: &'e Element,
    frame: Pose,
    class: String,
}

/// What a body holds, its frames opened.
#[derive(Default)]
struct Parts<'e> {
    inertial: Option<Placed<'e>>,
    joints: Vec<Placed<'e>>,
    geoms: Vec<Placed<'e>>,
    bodies: Vec<Placed<'e>>,
}

struct Reader<'a> {
    compiler: Compiler,
    classes: HashMap<String, Class>,
    skipped: &'a mut Skipped,
    /// The `<mesh>` assets by name.
    meshes: HashMap<String, &'a Element>,
    /// Meshes read so far (by name and whether the geom collides), with their mass properties.
    mesh_cache: HashMap<(String, bool), mesh::MeshInertia>,
    /// The model file's folder (mesh files are found from it).
    folder: PathBuf,
    /// Every file read.
    sources: &'a mut Sources,
}

/// The top class of the defaults.
const MAIN: &str = "main";

/// Top-level elements that do not change a prescribed body's mass geometry.
const SKIP_TOP: [&str; 10] = [
    "option",
    "size",
    "visual",
    "statistic",
    "contact",
    "tendon",
    "actuator",
    "sensor",
    "keyframe",
    "custom",
];
/// Elements of a body (or the world) that do not change the mass geometry.
const SKIP_BODY: [&str; 4] = ["site", "camera", "light", "plugin"];

/// How many `<include>`s one model may expand (each file at most once, as MuJoCo; the bound
/// only stops a runaway).
const MAX_INCLUDES: usize = 1000;

/// The model's bodies in tree order, the root first, and its joint couplings.
pub fn read(
    root: Element,
    path: &Path,
    base: Option<&str>,
    sources: &mut Sources,
    skipped: &mut Skipped,
) -> Result<Model, ImportError> {
    if !root.is("mujoco") {
        return Err(err(
            &root,
            "not_mjcf",
            "an MJCF file's root element is <mujoco>",
        ));
    }
    let folder = path.parent().unwrap_or_else(|| Path::new("")).to_path_buf();
    let root = expand_includes(root, &folder, sources)?;
    schema::check(&root)?;
    read_checked(&root, folder, base, sources, skipped)
}

/// [`read`] of a document whose includes are expanded and whose schema is checked.
fn read_checked<'a>(
    root: &'a Element,
    folder: PathBuf,
    base: Option<&str>,
    sources: &'a mut Sources,
    skipped: &'a mut Skipped,
) -> Result<Model, ImportError> {
    let mut r = Reader {
        compiler: Compiler {
            angle: std::f64::consts::PI / 180.0,
            eulerseq: "xyz".chars().collect(),
            inertia_from_geom: "auto".to_owned(),
            group_range: [0, 5],
            meshdir: None,
            assetdir: None,
        },
        classes: HashMap::new(),
        skipped,
        meshes: HashMap::new(),
        mesh_cache: HashMap::new(),
        folder,
        sources,
    };
    r.classes.insert(MAIN.to_owned(), Class::default());
    // MuJoCo reads the sections in its own order, whatever their order in the file: the
    // compiler, the defaults, then the bodies and the constraints.
    for c in root.children.iter().filter(|c| c.is("compiler")) {
        r.compiler(c)?;
    }
    for c in root.children.iter().filter(|c| c.is("default")) {
        r.defaults(c, None)?;
    }
    for a in root.children.iter().filter(|c| c.is("asset")) {
        r.assets(a)?;
    }
    let mut worlds = Vec::new();
    let mut couplings = Vec::new();
    let mut closures = Vec::new();
    for c in &root.children {
        match c.tag.as_str() {
            "compiler" | "default" | "asset" => {}
            "worldbody" => worlds.push(c),
            "equality" => r.equalities(c, &mut couplings, &mut closures)?,
            t if SKIP_TOP.contains(&t) => r.skipped.add(t),
            t => {
                return Err(err(
                    c,
                    "unsupported",
                    format!("<{t}> adds parts or forces we do not model: not read"),
                ))
            }
        }
    }
    let top = r.world(&worlds, root, base)?;
    let mut bodies = Vec::new();
    r.bodies(top, &mut bodies)?;
    Ok(Model {
        bodies,
        couplings,
        closures,
    })
}

/// `root` with every `<include file>` replaced by the included `<mujoco>`'s children (paths
/// relative to the main file's folder, as MuJoCo resolves them; each file included once).
fn expand_includes(
    mut root: Element,
    folder: &Path,
    sources: &mut Sources,
) -> Result<Element, ImportError> {
    let mut seen: Vec<PathBuf> = Vec::new();
    let mut expanded = 0usize;
    expand(&mut root, folder, sources, &mut seen, &mut expanded, 0)?;
    Ok(root)
}

/// Expands the includes below `e` (depth bounded by the document's nesting, itself bounded).
fn expand(
    e: &mut Element,
    folder: &Path,
    sources: &mut Sources,
    seen: &mut Vec<PathBuf>,
    expanded: &mut usize,
    depth: usize,
) -> Result<(), ImportError> {
    if depth > super::xml::MAX_DEPTH {
        return Err(err(
            e,
            "too_deep",
            "includes nested deeper than MuJoCo's XML reader reads",
        ));
    }
    let mut out = Vec::with_capacity(e.children.len());
    for mut c in std::mem::take(&mut e.children) {
        if !c.is("include") {
            expand(&mut c, folder, sources, seen, expanded, depth + 1)?;
            out.push(c);
            continue;
        }
        *expanded += 1;
        if *expanded > MAX_INCLUDES {
            return Err(err(
                &c,
                "too_many_includes",
                format!("more than {MAX_INCLUDES} includes"),
            ));
        }
        for (name, _) in &c.attrs {
            if name != "file" {
                return Err(err(
                    &c,
                    "unknown_attribute",
                    format!(
                        "`{}` is not an attribute of <include>, which takes file only",
                        elide(name)
                    ),
                ));
            }
        }
        if !c.children.is_empty() {
            return Err(err(
                &c,
                "bad_include",
                "an <include> cannot have children (MuJoCo refuses them)",
            ));
        }
        let file = c
            .attr("file")
            .ok_or_else(|| err(&c, "missing_attribute", "an <include> needs file"))?;
        // MuJoCo looks in the main file's folder first, then in the including file's.
        let beside = c.file.parent().unwrap_or_else(|| Path::new("")).join(file);
        let main = folder.join(file);
        let path = if main.exists() || !beside.exists() {
            main
        } else {
            beside
        };
        let key = std::fs::canonicalize(&path).unwrap_or_else(|_| path.clone());
        if seen.contains(&key) {
            return Err(err(
                &c,
                "included_twice",
                format!(
                    "{} is included a second time: MuJoCo includes a file at most once",
                    path.display()
                ),
            ));
        }
        seen.push(key);
        let mut included = sources.parse(&path).map_err(|e| {
            if e.kind == "unreadable" {
                err(
                    &c,
                    "unreadable",
                    format!("cannot read the included {}: {}", path.display(), e.message),
                )
            } else {
                e
            }
        })?;
        // MuJoCo does not look at the included root's tag; it needs children.
        if included.children.is_empty() {
            return Err(err(
                &c,
                "bad_include",
                format!(
                    "{} is empty: its root has no elements to include",
                    path.display()
                ),
            ));
        }
        expand(&mut included, folder, sources, seen, expanded, depth + 1)?;
        out.extend(included.children);
    }
    e.children = out;
    Ok(())
}

impl<'a> Reader<'a> {
    /// The `<mesh>` assets of an `<asset>`, by name (default: the file's name without its
    /// folder and extension, as MuJoCo names them); the other assets change no mass.
    fn assets(&mut self, a: &'a Element) -> Result<(), ImportError> {
        for m in &a.children {
            if !m.is("mesh") {
                self.skipped.add(format!("asset {}", m.tag));
                continue;
            }
            let name = match (m.attr("name"), m.attr("file")) {
                (Some(n), _) => n.to_owned(),
                (None, Some(f)) => Path::new(f)
                    .file_stem()
                    .map(|s| s.to_string_lossy().into_owned())
                    .unwrap_or_default(),
                (None, None) => {
                    return Err(err(
                        m,
                        "missing_attribute",
                        "a <mesh> needs a name or a file",
                    ))
                }
            };
            // MuJoCo reads every mesh asset, a visual one of no mass too: a missing file is
            // refused whether or not a geom gives it mass.
            if let Some(f) = m.attr("file") {
                let path = mesh::resolve_mesh_path(
                    &self.folder,
                    self.compiler.meshdir.as_deref(),
                    self.compiler.assetdir.as_deref(),
                    f,
                    false,
                );
                if !path.is_file() {
                    return Err(err(m, "unreadable", format!("the mesh file {} does not exist (MuJoCo refuses a model whose mesh asset is missing, whether or not it carries mass)", path.display())));
                }
            }
            if self.meshes.insert(name.clone(), m).is_some() {
                return Err(err(
                    m,
                    "duplicate_name",
                    format!(
                        "a second mesh \"{}\": MuJoCo refuses a repeated name",
                        elide(&name)
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The mass properties per unit density of mesh `name` (for a geom that collides or not),
    /// read once.
    fn mesh(
        &mut self,
        g: &Element,
        name: &str,
        collision: bool,
    ) -> Result<mesh::MeshInertia, ImportError> {
        if let Some(m) = self.mesh_cache.get(&(name.to_owned(), collision)) {
            return Ok(m.clone());
        }
        let Some(&m) = self.meshes.get(name) else {
            let mut known: Vec<&str> = self.meshes.keys().map(String::as_str).collect();
            known.sort_unstable();
            return Err(err(
                g,
                "unknown_mesh",
                format!(
                    "mesh \"{}\" is no <mesh> of the model's assets{}",
                    elide(name),
                    super::xml::did_you_mean(name, known.iter().copied())
                ),
            ));
        };
        for a in ["builtin", "params", "plugin"] {
            if m.attr(a).is_some() || m.children.iter().any(|c| c.is(a)) {
                return Err(err(
                    m,
                    "unsupported",
                    format!("a mesh made by {a}: not read"),
                ));
            }
        }
        let class = m.attr("class").unwrap_or(MAIN);
        let bad = |e: mesh::MeshError, at: &Element| err(at, "bad_mesh", e.to_string());
        let data = match (m.attr("file"), m.attr("vertex")) {
            (Some(f), None) => {
                let path = mesh::resolve_mesh_path(
                    &self.folder,
                    self.compiler.meshdir.as_deref(),
                    self.compiler.assetdir.as_deref(),
                    f,
                    false,
                );
                let bytes = self.sources.read(&path).map_err(|e| {
                    err(
                        m,
                        "unreadable",
                        format!("cannot read the mesh file {}: {e}", path.display()),
                    )
                })?;
                mesh::mesh_from_bytes(&path, &bytes).map_err(|e| {
                    ImportError::new(None, "mesh", "bad_mesh", e.to_string()).in_file(&path)
                })?
            }
            (None, Some(v)) => mesh::parse_inline(v, m.attr("face")).map_err(|e| bad(e, m))?,
            _ => {
                return Err(err(
                    m,
                    "bad_value",
                    "a <mesh> takes a file or vertex data (one of them)",
                ))
            }
        };
        let mut asset = mesh::MeshAsset::new(data);
        if let Some(sc) = self.class_numbers(m, class, "scale", Some(3), Of::Mesh)? {
            asset.scale = [sc[0], sc[1], sc[2]];
        }
        if let Some(p) = numbers(m, "refpos", Some(3))? {
            asset.refpos = [p[0], p[1], p[2]];
        }
        if let Some(q) = numbers(m, "refquat", Some(4))? {
            asset.refquat = [q[0], q[1], q[2], q[3]];
        }
        if let Some(mode) = self.attr(m, class, "inertia", Of::Mesh)? {
            asset.inertia = mesh::InertiaMode::from_keyword(&mode).ok_or_else(|| {
                err(
                    m,
                    "bad_value",
                    format!(
                        "inertia=\"{}\": MuJoCo's are convex, exact, legacy, shell",
                        elide(&mode)
                    ),
                )
            })?;
        }
        let mi = mesh::mesh_inertia(&asset, collision).map_err(|e| bad(e, m))?;
        self.mesh_cache
            .insert((name.to_owned(), collision), mi.clone());
        Ok(mi)
    }

    fn compiler(&mut self, c: &Element) -> Result<(), ImportError> {
        for (name, value) in &c.attrs {
            let v = value.as_str();
            match name.as_str() {
                "angle" => {
                    self.compiler.angle = match v {
                        "degree" => std::f64::consts::PI / 180.0,
                        "radian" => 1.0,
                        _ => {
                            return Err(err(
                                c,
                                "bad_value",
                                format!("angle=\"{}\": degree or radian", elide(v)),
                            ))
                        }
                    }
                }
                "eulerseq" => {
                    let s: Vec<char> = v.chars().collect();
                    if s.len() != 3 || !s.iter().all(|ch| "xyzXYZ".contains(*ch)) {
                        return Err(err(
                            c,
                            "bad_value",
                            format!("eulerseq=\"{}\": three of x, y, z, X, Y, Z", elide(v)),
                        ));
                    }
                    self.compiler.eulerseq = s;
                }
                "inertiafromgeom" => {
                    if !["auto", "true", "false"].contains(&v) {
                        return Err(err(
                            c,
                            "bad_value",
                            format!("inertiafromgeom=\"{}\": auto, true or false", elide(v)),
                        ));
                    }
                    self.compiler.inertia_from_geom = v.to_owned();
                }
                "meshdir" => self.compiler.meshdir = Some(v.to_owned()),
                "assetdir" => self.compiler.assetdir = Some(v.to_owned()),
                "inertiagrouprange" => {
                    let g = parse_numbers(c, name, v, Some(2))?;
                    if g.iter().any(|x| x.fract() != 0.0) {
                        return Err(err(c, "bad_value", "inertiagrouprange takes two integers"));
                    }
                    self.compiler.group_range = [g[0] as i64, g[1] as i64];
                }
                "coordinate" if v != "local" => {
                    return Err(err(
                        c,
                        "unsupported",
                        "coordinate=\"global\": MuJoCo 4 reads local coordinates only",
                    ))
                }
                "settotalmass" | "boundmass" | "boundinertia" => {
                    let x = parse_numbers(c, name, v, Some(1))?[0];
                    let idle = if name == "settotalmass" {
                        x <= 0.0
                    } else {
                        x == 0.0
                    };
                    if !idle {
                        return Err(err(
                            c,
                            "unsupported",
                            format!(
                                "{name}=\"{}\" changes the masses MuJoCo compiles: not read",
                                elide(v)
                            ),
                        ));
                    }
                }
                "balanceinertia" | "fitaabb" if v == "true" => {
                    return Err(err(
                        c,
                        "unsupported",
                        format!("{name}=\"true\" changes the inertias MuJoCo compiles: not read"),
                    ))
                }
                other => self.skipped.add(format!("compiler {other}")),
            }
        }
        Ok(())
    }

    /// A `<default>` and its nested classes: each starts as a copy of its parent.
    fn defaults(&mut self, d: &Element, parent: Option<&str>) -> Result<(), ImportError> {
        let name = match (parent, d.attr("class")) {
            (None, None) => MAIN.to_owned(),
            (None, Some(c)) if c != MAIN => {
                return Err(err(d, "bad_value", format!("a top-level <default> is class main: MuJoCo refuses to rename it (class=\"{}\")", elide(c))))
            }
            (_, Some(c)) => c.to_owned(),
            (Some(_), None) => {
                return Err(err(d, "missing_attribute", "a nested <default> needs a class"))
            }
        };
        let mut class = match parent {
            Some(p) => {
                if self.classes.contains_key(&name) {
                    return Err(err(
                        d,
                        "duplicate_name",
                        format!("class \"{}\" is defined twice: MuJoCo refuses a repeated default class", elide(&name)),
                    ));
                }
                self.classes[p].clone()
            }
            None => self.classes.get(&name).cloned().unwrap_or_default(),
        };
        for c in &d.children {
            let map = match c.tag.as_str() {
                "default" => continue,
                "joint" => &mut class.joint,
                "geom" => &mut class.geom,
                "equality" => &mut class.equality,
                "mesh" => &mut class.mesh,
                t => {
                    self.skipped.add(format!("default {t}"));
                    continue;
                }
            };
            for (k, v) in &c.attrs {
                map.insert(k.clone(), v.clone());
            }
        }
        self.classes.insert(name.clone(), class);
        for c in d.children.iter().filter(|c| c.is("default")) {
            self.defaults(c, Some(&name))?;
        }
        Ok(())
    }

    /// The attribute `attr` of `node` after its class `class`: its own value, else its class's.
    fn attr(
        &self,
        node: &Element,
        class: &str,
        attr: &str,
        of: Of,
    ) -> Result<Option<String>, ImportError> {
        if let Some(v) = node.attr(attr) {
            return Ok(Some(v.to_owned()));
        }
        let c = node.attr("class").unwrap_or(class);
        let Some(cl) = self.classes.get(c) else {
            let mut known: Vec<&str> = self.classes.keys().map(String::as_str).collect();
            known.sort_unstable();
            return Err(err(
                node,
                "unknown_class",
                format!(
                    "class \"{}\" is not defined{} (known: {})",
                    elide(c),
                    super::xml::did_you_mean(c, known.iter().copied()),
                    known.join(", ")
                ),
            ));
        };
        let map = match of {
            Of::Joint => &cl.joint,
            Of::Geom => &cl.geom,
            Of::Equality => &cl.equality,
            Of::Mesh => &cl.mesh,
        };
        Ok(map.get(attr).cloned())
    }

    /// Numbers of an attribute after the class.
    fn class_numbers(
        &self,
        node: &Element,
        class: &str,
        attr: &str,
        n: Option<usize>,
        of: Of,
    ) -> Result<Option<Vec<f64>>, ImportError> {
        self.attr(node, class, attr, of)?
            .map(|text| parse_numbers(node, attr, &text, n))
            .transpose()
    }

    /// The pose an element's pos and orientation attributes give, in its parent's frame (for a
    /// joint or geom, after its class).
    fn pose(&self, node: &Element, class: Option<(&str, Of)>) -> Result<Pose, ImportError> {
        let get = |a: &str, n: Option<usize>| match class {
            Some((c, of)) => self.class_numbers(node, c, a, n, of),
            None => numbers(node, a, n),
        };
        let pos = get("pos", Some(3))?.map_or(Vector3::zeros(), |p| Vector3::new(p[0], p[1], p[2]));
        const TURNS: [&str; 5] = ["quat", "axisangle", "euler", "xyaxes", "zaxis"];
        // The element's own orientation wins over its class's (MuJoCo's rule); only one may be
        // given at either level.
        let own: Vec<&str> = TURNS
            .into_iter()
            .filter(|a| node.attr(a).is_some())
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
                format!(
                    "two orientations given ({}): MuJoCo takes one",
                    given.join(", ")
                ),
            ));
        }
        let rot = match given.first().copied() {
            None => Rotation3::identity(),
            Some(which) => self.turn(node, which, get(which, None)?.unwrap_or_default())?,
        };
        Ok((pos, rot))
    }

    /// The turn the orientation attribute `which` with numbers `v` gives.
    fn turn(
        &self,
        node: &Element,
        which: &str,
        v: Vec<f64>,
    ) -> Result<Rotation3<f64>, ImportError> {
        let need = |n: usize| {
            if v.len() == n {
                Ok(())
            } else {
                Err(err(
                    node,
                    "bad_number",
                    format!("{which} needs {n} numbers, has {}", v.len()),
                ))
            }
        };
        let zero = |what: &str| err(node, "zero_axis", format!("{which}: {what} of zero length"));
        Ok(match which {
            "quat" => {
                need(4)?;
                let q = nalgebra::Quaternion::new(v[0], v[1], v[2], v[3]);
                if q.norm() < 1e-12 {
                    return Err(zero("quat"));
                }
                UnitQuaternion::from_quaternion(q).to_rotation_matrix()
            }
            "axisangle" => {
                need(4)?;
                let axis = crate::body::unit_vector(&[v[0], v[1], v[2]])
                    .ok_or_else(|| zero("the axis"))?;
                Rotation3::from_axis_angle(&Unit::new_unchecked(axis), v[3] * self.compiler.angle)
            }
            "euler" => {
                need(3)?;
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
            "xyaxes" => {
                need(6)?;
                let x = crate::body::unit_vector(&[v[0], v[1], v[2]]).ok_or_else(|| zero("x"))?;
                let y0 = Vector3::new(v[3], v[4], v[5]);
                let y = crate::body::unit_vector(&(y0 - x * x.dot(&y0)).into())
                    .ok_or_else(|| err(node, "zero_axis", "xyaxes: y along x"))?;
                Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, x.cross(&y)]))
            }
            _ => {
                need(3)?;
                let z =
                    crate::body::unit_vector(&[v[0], v[1], v[2]]).ok_or_else(|| zero("zaxis"))?;
                Rotation3::rotation_between(&Vector3::z(), &z).unwrap_or_else(|| {
                    Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
                })
            }
        })
    }

    /// The one body of the worlds (several `<worldbody>`s are one world; its frames opened).
    fn world<'e>(
        &mut self,
        worlds: &[&'e Element],
        root: &Element,
        base: Option<&str>,
    ) -> Result<Placed<'e>, ImportError> {
        let mut top: Option<Placed<'e>> = None;
        let mut names: Vec<String> = Vec::new();
        for w in worlds {
            let parts = self.parts(w, MAIN)?;
            if let Some(j) = parts.joints.first() {
                return Err(err(
                    j.el,
                    "unsupported",
                    "a joint in the world: the world does not move",
                ));
            }
            if let Some(i) = &parts.inertial {
                return Err(err(
                    i.el,
                    "unsupported",
                    "an <inertial> in the world: the world has no mass",
                ));
            }
            for _ in &parts.geoms {
                self.skipped.add("world geom");
            }
            for b in parts.bodies {
                let name = b.el.attr("name").unwrap_or_default().to_owned();
                names.push(name.clone());
                if let Some(chosen) = base {
                    if name == chosen {
                        top = Some(b);
                    } else {
                        self.skipped
                            .add("another world body (not the [model] root)");
                    }
                    continue;
                }
                if top.is_some() {
                    return Err(err(
                        b.el,
                        "two_roots",
                        "a second body in the world: the model is one body; name the one that is the base with root = \"…\" in [model] (or `overturn model --root`)",
                    ));
                }
                top = Some(b);
            }
        }
        top.ok_or_else(|| {
            let at = worlds.first().copied().unwrap_or(root);
            match base {
                Some(chosen) => err(
                    at,
                    "unknown_body",
                    format!(
                        "the [model] root \"{}\" is no body of the world{} (its bodies: {})",
                        elide(chosen),
                        super::xml::did_you_mean(chosen, names.iter().map(String::as_str)),
                        elide(&names.join(", "))
                    ),
                ),
                None => err(at, "no_bodies", "has no <body> in <worldbody>"),
            }
        })
    }

    /// The bodies from `top` down, in tree order (depth first, children in file order), without
    /// recursion.
    fn bodies(&mut self, top: Placed, out: &mut Vec<ModelBody>) -> Result<(), ImportError> {
        let mut todo: Vec<(Placed, Option<usize>)> = vec![(top, None)];
        while let Some((b, parent)) = todo.pop() {
            let class = b.el.attr("childclass").unwrap_or(&b.class).to_owned();
            self.known_class(b.el, &class)?;
            let parts = self.parts(b.el, &class)?;
            let body = self.body(&b, parent, &parts)?;
            let index = out.len();
            out.push(body);
            for k in parts.bodies.into_iter().rev() {
                todo.push((k, Some(index)));
            }
        }
        Ok(())
    }

    fn known_class(&self, node: &Element, class: &str) -> Result<(), ImportError> {
        if self.classes.contains_key(class) {
            return Ok(());
        }
        let mut known: Vec<&str> = self.classes.keys().map(String::as_str).collect();
        known.sort_unstable();
        Err(err(
            node,
            "unknown_class",
            format!(
                "childclass \"{}\" is not defined{} (known: {})",
                elide(class),
                super::xml::did_you_mean(class, known.iter().copied()),
                known.join(", ")
            ),
        ))
    }

    /// A body's children, its frames opened (each child placed in the frames around it, with
    /// the childclass in effect).
    fn parts<'e>(&mut self, b: &'e Element, class: &str) -> Result<Parts<'e>, ImportError> {
        let mut parts = Parts::default();
        let mut todo: Vec<(&'e Element, Pose, String)> = b
            .children
            .iter()
            .rev()
            .map(|c| {
                (
                    c,
                    (Vector3::zeros(), Rotation3::identity()),
                    class.to_owned(),
                )
            })
            .collect();
        while let Some((c, frame, class)) = todo.pop() {
            let placed = |class: &str| Placed {
                el: c,
                frame,
                class: class.to_owned(),
            };
            match c.tag.as_str() {
                "frame" => {
                    if let Some(a) = ["scale", "massscale", "scaling"]
                        .into_iter()
                        .find(|a| c.attr(a).is_some())
                    {
                        return Err(err(
                            c,
                            "unsupported",
                            format!("{a}= on a frame scales what it holds (MuJoCo 4.2): not read"),
                        ));
                    }
                    let (p, r) = self.pose(c, None)?;
                    let inner = (frame.0 + frame.1 * p, frame.1 * r);
                    // A frame's `class` acts as a childclass (MuJoCo 4.2); `childclass` wins.
                    let class = c
                        .attr("childclass")
                        .or_else(|| c.attr("class"))
                        .unwrap_or(&class)
                        .to_owned();
                    self.known_class(c, &class)?;
                    for k in c.children.iter().rev() {
                        todo.push((k, inner, class.clone()));
                    }
                }
                "inertial" => {
                    if parts.inertial.is_some() {
                        return Err(err(
                            c,
                            "duplicate_element",
                            "a second <inertial> in one body",
                        ));
                    }
                    parts.inertial = Some(placed(&class));
                }
                "joint" => parts.joints.push(placed(&class)),
                "freejoint" => {
                    parts.joints.push(placed(&class));
                }
                "geom" => parts.geoms.push(placed(&class)),
                "body" => parts.bodies.push(placed(&class)),
                t if SKIP_BODY.contains(&t) => self.skipped.add(t),
                t => {
                    return Err(err(
                        c,
                        "unsupported",
                        format!("<{t}> in a body adds parts we do not model: not read"),
                    ))
                }
            }
        }
        Ok(parts)
    }

    /// One body: its pose in its parent, its joints and its mass.
    fn body(
        &mut self,
        b: &Placed,
        parent: Option<usize>,
        parts: &Parts,
    ) -> Result<ModelBody, ImportError> {
        let el = b.el;
        if el.attr("mocap") == Some("true") {
            return Err(err(
                el,
                "unsupported",
                "a mocap body is moved by the user, not by the dynamics",
            ));
        }
        let (p, r) = self.pose(el, None)?;
        let name = el
            .attr("name")
            .map_or_else(|| format!("body_line{}", el.line), str::to_owned);
        let mut joints = Vec::new();
        for j in &parts.joints {
            match self.joint(j, parent.is_none())? {
                Some(joint) => joints.push(joint),
                None if !j.el.is("freejoint")
                    && self.attr(j.el, &j.class, "type", Of::Joint)?.as_deref() != Some("free") =>
                {
                    self.skipped
                        .add("root joint to the world (the base is free)");
                }
                None => {}
            }
        }
        check_joints(el, &name, &joints)?;
        let explicit = match (&parts.inertial, self.compiler.inertia_from_geom.as_str()) {
            (Some(n), "auto" | "false") => Some(self.inertial(n)?),
            _ => None,
        };
        if parts.inertial.is_some() && explicit.is_none() {
            self.skipped.add("inertial (inertiafromgeom=true)");
        }
        let inertial = match explicit {
            Some(i) => Some(i),
            None if self.compiler.inertia_from_geom == "false" => None,
            None => self.geoms_inertial(el, &parts.geoms)?,
        };
        if explicit.is_some() {
            for _ in &parts.geoms {
                self.skipped.add("geom");
            }
        }
        Ok(ModelBody {
            name,
            line: el.line,
            parent,
            position: b.frame.0 + b.frame.1 * p,
            rotation: b.frame.1 * r,
            joints,
            inertial,
        })
    }

    /// A joint of a body (`None`: the root's free joint).
    fn joint(&self, j: &Placed, root: bool) -> Result<Option<ModelJoint>, ImportError> {
        let el = j.el;
        let kind = if el.is("freejoint") {
            "free".to_owned()
        } else {
            self.attr(el, &j.class, "type", Of::Joint)?
                .unwrap_or_else(|| "hinge".to_owned())
        };
        let kind = match kind.as_str() {
            "free" if root => return Ok(None),
            "free" => {
                return Err(err(
                    el,
                    "unsupported_joint",
                    "a free joint below the root: only the base is free",
                ))
            }
            "hinge" => ModelJointKind::Hinge,
            "slide" => ModelJointKind::Slide,
            "ball" => ModelJointKind::Ball,
            t => {
                return Err(err(
                    el,
                    "bad_value",
                    format!(
                        "joint type \"{}\": MuJoCo's are free, ball, slide, hinge",
                        elide(t)
                    ),
                ))
            }
        };
        if root {
            // The root's joints tie it to the world (a planar walker's slides, a pendulum's
            // hinge): the base is free instead, as with a free joint.
            return Ok(None);
        }
        let name = el.attr("name").ok_or_else(|| {
            err(
                el,
                "missing_attribute",
                "a joint needs a name for the schedule to prescribe it",
            )
        })?;
        let reference = self
            .class_numbers(el, &j.class, "ref", Some(1), Of::Joint)?
            .map_or(0.0, |r| r[0]);
        let point = self
            .class_numbers(el, &j.class, "pos", Some(3), Of::Joint)?
            .map_or(Vector3::zeros(), |p| Vector3::new(p[0], p[1], p[2]));
        let axis = self
            .class_numbers(el, &j.class, "axis", Some(3), Of::Joint)?
            .unwrap_or_else(|| vec![0.0, 0.0, 1.0]);
        let axis = crate::body::unit_vector(&[axis[0], axis[1], axis[2]])
            .ok_or_else(|| err(el, "zero_axis", "axis of zero length"))?;
        let angular = kind == ModelJointKind::Hinge;
        let scale = if angular { self.compiler.angle } else { 1.0 };
        let range = self
            .class_numbers(el, &j.class, "range", Some(2), Of::Joint)?
            .map(|r| [r[0] * scale, r[1] * scale]);
        let (fp, fr) = j.frame;
        Ok(Some(ModelJoint {
            name: name.to_owned(),
            line: el.line,
            kind,
            point: fp + fr * point,
            axis: fr * axis,
            reference: reference * scale,
            range,
        }))
    }

    fn inertial(&self, n: &Placed) -> Result<ModelInertial, ImportError> {
        let el = n.el;
        let (center, turn) = self.pose(el, None)?;
        if el.attr("pos").is_none() {
            return Err(err(el, "missing_attribute", "an <inertial> needs pos"));
        }
        let mass = numbers(el, "mass", Some(1))?
            .ok_or_else(|| err(el, "missing_attribute", "an <inertial> needs mass"))?[0];
        let diagonal = numbers(el, "diaginertia", Some(3))?;
        let zero_ok = diagonal.is_some();
        let local = match (diagonal, numbers(el, "fullinertia", Some(6))?) {
            (Some(d), None) => Matrix3::from_diagonal(&Vector3::new(d[0], d[1], d[2])),
            (None, Some(f)) => {
                crate::rigid_body::inertia_from_six(&[f[0], f[1], f[2], f[3], f[4], f[5]])
            }
            _ => {
                return Err(err(
                    el,
                    "missing_attribute",
                    "an <inertial> needs diaginertia or fullinertia (one of them)",
                ))
            }
        };
        let (fp, fr) = n.frame;
        let turn = fr * turn;
        let out = ModelInertial {
            mass,
            center: fp + fr * center,
            tensor: turn.matrix() * local * turn.matrix().transpose(),
        };
        check_inertial(el, &out, zero_ok)?;
        Ok(out)
    }

    /// The mass of a body's geoms (none: a massless body).
    fn geoms_inertial(
        &mut self,
        b: &Element,
        geoms: &[Placed],
    ) -> Result<Option<ModelInertial>, ImportError> {
        let mut parts: Vec<Part> = Vec::new();
        for g in geoms {
            if let Some(part) = self.geom(g)? {
                parts.push(part);
            }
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
        check_inertial(b, &out, false)?;
        Ok(Some(out))
    }

    /// One geom's mass, centre and tensor about its centre in the body's frame (`None`: it
    /// carries no mass).
    fn geom(&mut self, p: &Placed) -> Result<Option<Part>, ImportError> {
        let g = p.el;
        let class = p.class.as_str();
        let get = |a: &str, n| self.class_numbers(g, class, a, n, Of::Geom);
        if self.attr(g, class, "shellinertia", Of::Geom)?.as_deref() == Some("true") {
            return Err(err(
                g,
                "unsupported",
                "shellinertia=\"true\": only solid geoms are read",
            ));
        }
        let group = get("group", Some(1))?.map_or(0.0, |v| v[0]);
        let [lo, hi] = self.compiler.group_range;
        if group < lo as f64 || group > hi as f64 {
            self.skipped.add("geom outside inertiagrouprange");
            return Ok(None);
        }
        // A geom of mass 0 (given, or density 0) carries nothing, whatever its type (a visual
        // mesh): skipped before its shape is read.
        let given_mass = get("mass", Some(1))?.map(|m| m[0]);
        let density = get("density", Some(1))?.map_or(1000.0, |d| d[0]);
        if let Some(m) = given_mass.filter(|m| *m < 0.0) {
            return Err(err(
                g,
                "negative_mass",
                format!("mass {} is negative", super::xml::short(m)),
            ));
        }
        if given_mass.is_none() && density < 0.0 {
            return Err(err(
                g,
                "negative_mass",
                format!("density {} is negative", super::xml::short(density)),
            ));
        }
        if given_mass == Some(0.0) || (given_mass.is_none() && density == 0.0) {
            self.skipped.add("massless geom");
            return Ok(None);
        }
        let kind = self
            .attr(g, class, "type", Of::Geom)?
            .unwrap_or_else(|| "sphere".to_owned());
        let size = get("size", None)?.unwrap_or_default();
        let fromto = get("fromto", Some(6))?;
        let (mut pos, mut rot) = self.pose(g, Some((class, Of::Geom)))?;
        let mut size = size;
        if let Some(ft) = &fromto {
            if g.attr("pos").is_some() {
                return Err(err(
                    g,
                    "bad_value",
                    "both pos and fromto given: MuJoCo refuses them together",
                ));
            }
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
            let half = 0.5 * axis.norm();
            match kind.as_str() {
                "capsule" | "cylinder" => {
                    size.resize(size.len().max(2), 0.0);
                    size[1] = half;
                }
                "box" | "ellipsoid" => {
                    // MuJoCo: a square or round section of size[0], half the length along z.
                    size.resize(size.len().max(3), 0.0);
                    size[1] = size[0];
                    size[2] = half;
                }
                t => {
                    return Err(err(g, "bad_value", format!("fromto on a {t} geom: MuJoCo takes it for capsules, cylinders, boxes and ellipsoids")))
                }
            }
        }
        if kind == "plane" {
            return Err(err(
                g,
                "bad_value",
                "a plane in a moving body: MuJoCo allows planes only in static bodies",
            ));
        }
        let mesh_name = self.attr(g, class, "mesh", Of::Geom)?;
        if kind == "mesh" {
            let name =
                mesh_name.ok_or_else(|| err(g, "missing_attribute", "a mesh geom needs mesh"))?;
            return self
                .mesh_geom(p, &name, given_mass, density, (pos, rot))
                .map(Some);
        }
        if mesh_name.is_some() {
            return Err(err(
                g,
                "unsupported",
                format!("a {kind} geom with a mesh is fitted to the mesh by MuJoCo: not read"),
            ));
        }
        let (volume, per_mass) = solid(g, &kind, &size)?;
        let mass = given_mass.unwrap_or(density * volume);
        let (fp, fr) = p.frame;
        let rot = fr * rot;
        let t =
            rot.matrix() * Matrix3::from_diagonal(&(per_mass * mass)) * rot.matrix().transpose();
        Ok(Some((mass, fp + fr * pos, t)))
    }

    /// A mesh geom's mass, centre and tensor in its body's frame, as MuJoCo 4.2 compiles it
    /// ([`mesh::body_inertial`]: the mesh's volume and principal frame, the geom's frame moved
    /// to them).
    fn mesh_geom(
        &mut self,
        p: &Placed,
        name: &str,
        given_mass: Option<f64>,
        density: f64,
        (pos, rot): Pose,
    ) -> Result<Part, ImportError> {
        let g = p.el;
        let class = p.class.as_str();
        let int = |a: &str, default: f64| -> Result<f64, ImportError> {
            Ok(self
                .class_numbers(g, class, a, Some(1), Of::Geom)?
                .map_or(default, |v| v[0]))
        };
        let collision = !(int("contype", 1.0)? == 0.0 && int("conaffinity", 1.0)? == 0.0);
        let mi = self.mesh(g, name, collision)?;
        let (fp, fr) = p.frame;
        let (pos, rot) = (fp + fr * pos, fr * rot);
        let q = UnitQuaternion::from_rotation_matrix(&rot);
        let geom = mesh::GeomSpec {
            pos: [pos.x, pos.y, pos.z],
            quat: [q.w, q.i, q.j, q.k],
            mass: given_mass.map_or(mesh::MassSpec::Density(density), mesh::MassSpec::Mass),
            collision,
        };
        let b = mesh::place(&mi, &geom).map_err(|e| err(g, "bad_mesh", e.to_string()))?;
        Ok((b.mass, b.ipos, b.full_inertia))
    }

    /// `<equality>`: joint couplings into `out`; the rest skipped or refused.
    fn equalities(
        &mut self,
        e: &Element,
        out: &mut Vec<Coupling>,
        closures: &mut Vec<super::ModelClosure>,
    ) -> Result<(), ImportError> {
        for c in &e.children {
            match c.tag.as_str() {
                "joint" => {
                    let active = self.attr(c, MAIN, "active", Of::Equality)?;
                    if active.as_deref() == Some("false") {
                        self.skipped.add("inactive joint equality");
                        continue;
                    }
                    let joint = c.attr("joint1").ok_or_else(|| {
                        err(c, "missing_attribute", "a joint equality needs joint1")
                    })?;
                    // MuJoCo pads a short polycoef with zeros.
                    let mut coefficients = numbers(c, "polycoef", None)?
                        .unwrap_or_else(|| vec![0.0, 1.0, 0.0, 0.0, 0.0]);
                    if coefficients.is_empty() || coefficients.len() > 5 {
                        return Err(err(
                            c,
                            "bad_number",
                            format!(
                                "polycoef has {} numbers: MuJoCo takes up to 5",
                                coefficients.len()
                            ),
                        ));
                    }
                    coefficients.resize(5, 0.0);
                    while coefficients.len() > 2 && coefficients.last() == Some(&0.0) {
                        coefficients.pop();
                    }
                    out.push(Coupling {
                        joint: joint.to_owned(),
                        master: c.attr("joint2").map(str::to_owned),
                        coefficients,
                        element: format!("<equality><joint joint1=\"{}\">", elide(joint)),
                        line: c.line,
                    });
                }
                "tendon" | "flex" | "flexstrain" => self.skipped.add(format!("{} equality", c.tag)),
                t => {
                    if self.attr(c, MAIN, "active", Of::Equality)?.as_deref() == Some("false") {
                        self.skipped.add(format!("inactive {t} equality"));
                        continue;
                    }
                    closures.push(self.closure(c)?);
                }
            }
        }
        Ok(())
    }
}

impl Reader<'_> {
    /// A `connect` or `weld` between two bodies of the model (by `body1`, `body2` and the
    /// anchor in body1's frame; sites, the world and a `relpose` are not read).
    fn closure(&self, c: &Element) -> Result<super::ModelClosure, ImportError> {
        let weld = c.is("weld");
        for a in ["site1", "site2", "relpose"] {
            if c.attr(a).is_some() {
                return Err(err(
                    c,
                    "unsupported",
                    format!(
                        "a <{}> by {a}: not read (give body1, body2 and anchor)",
                        c.tag
                    ),
                ));
            }
        }
        let body1 = c
            .attr("body1")
            .ok_or_else(|| err(c, "missing_attribute", format!("a <{}> needs body1", c.tag)))?;
        let body2 = c.attr("body2").ok_or_else(|| {
            err(
                c,
                "unsupported",
                format!(
                    "a <{}> to the world pins the body in space: not a free body",
                    c.tag
                ),
            )
        })?;
        let anchor = numbers(c, "anchor", Some(3))?.unwrap_or_else(|| vec![0.0; 3]);
        Ok(super::ModelClosure {
            body1: body1.to_owned(),
            body2: body2.to_owned(),
            anchor: Vector3::new(anchor[0], anchor[1], anchor[2]),
            weld,
            element: format!(
                "{}:{}: <{} body1=\"{}\" body2=\"{}\">",
                c.file.display(),
                c.line,
                c.tag,
                elide(body1),
                elide(body2)
            ),
            line: c.line,
        })
    }
}

/// A body's joints as MuJoCo takes them: no rotation after a ball, at most 6 degrees of freedom.
fn check_joints(el: &Element, name: &str, joints: &[ModelJoint]) -> Result<(), ImportError> {
    for w in joints.windows(2) {
        if w[0].kind == ModelJointKind::Ball && w[1].kind != ModelJointKind::Slide {
            return Err(err(
                el,
                "ball_then_rotation",
                format!("the ball joint \"{}\" is followed by a rotation (\"{}\") in body \"{}\": MuJoCo refuses a ball followed by a rotation", elide(&w[0].name), elide(&w[1].name), elide(name)),
            ));
        }
    }
    let dofs: usize = joints
        .iter()
        .map(|j| if j.kind == ModelJointKind::Ball { 3 } else { 1 })
        .sum();
    if dofs > 6 {
        return Err(err(
            el,
            "too_many_dofs",
            format!(
                "{dofs} degrees of freedom in body \"{}\": MuJoCo refuses more than 6 in one body",
                elide(name)
            ),
        ));
    }
    Ok(())
}

/// A solid geom's volume and its inertia per unit mass about its centre, in its frame (MuJoCo's
/// formulas; its capsule a cylinder and two half balls).
fn solid(g: &Element, kind: &str, size: &[f64]) -> Result<(f64, Vector3<f64>), ImportError> {
    let need = |n: usize| -> Result<(), ImportError> {
        if size.len() < n || size[..n].iter().any(|s| s.is_nan() || *s <= 0.0) {
            Err(err(
                g,
                "bad_value",
                format!(
                    "a {kind} geom needs {n} positive size number(s), has {}",
                    size.iter()
                        .map(|s| super::xml::short(*s))
                        .collect::<Vec<_>>()
                        .join(" ")
                ),
            ))
        } else {
            Ok(())
        }
    };
    let pi = std::f64::consts::PI;
    Ok(match kind {
        "sphere" => {
            need(1)?;
            let r = size[0];
            (4.0 / 3.0 * pi * r.powi(3), Vector3::repeat(0.4 * r * r))
        }
        "ellipsoid" => {
            need(3)?;
            let (a, b, c) = (size[0], size[1], size[2]);
            (4.0 / 3.0 * pi * a * b * c, Vector3::new(b * b + c * c, a * a + c * c, a * a + b * b) / 5.0)
        }
        "box" => {
            need(3)?;
            let (a, b, c) = (size[0], size[1], size[2]);
            (8.0 * a * b * c, Vector3::new(b * b + c * c, a * a + c * c, a * a + b * b) / 3.0)
        }
        "cylinder" => {
            need(2)?;
            let (r, h) = (size[0], size[1]);
            (
                2.0 * pi * r * r * h,
                Vector3::new((3.0 * r * r + 4.0 * h * h) / 12.0, (3.0 * r * r + 4.0 * h * h) / 12.0, 0.5 * r * r),
            )
        }
        "capsule" => {
            need(2)?;
            let (r, h) = (size[0], 2.0 * size[1]);
            let v_cyl = pi * r * r * h;
            let v_sph = 4.0 / 3.0 * pi * r.powi(3);
            let (mc, ms) = (v_cyl / (v_cyl + v_sph), v_sph / (v_cyl + v_sph));
            let ixx = mc * (3.0 * r * r + h * h) / 12.0 + ms * (0.4 * r * r + h * (3.0 * r + 2.0 * h) / 8.0);
            let izz = mc * 0.5 * r * r + ms * 0.4 * r * r;
            (v_cyl + v_sph, Vector3::new(ixx, ixx, izz))
        }
        t => {
            return Err(err(
                g,
                "unsupported",
                format!("a {t} geom carries mass here (the body has no <inertial>): give the body an <inertial>, or the geom mass 0"),
            ))
        }
    })
}
