//! The body file: a TOML description of a base rigid body with internal parts moving in a
//! prescribed way, or an abstract body given by A(τ), B(τ), C(τ), f(τ) directly; plus the
//! experiment defaults (ε, |G|, initial point, horizon K).
//!
//! Parsing (serde, unknown fields rejected) is split from validation ([`BodySpec::validate`]),
//! which checks every number and names the offending field; [`load`] does both and attaches
//! the file path to any error. The format is documented in `docs/body-files.md`, with
//! examples in `bodies/`.
//!
//! Units: any consistent set (e.g. kg, m, s). ε is a pure number, so slow time τ = εt is in
//! the time unit, like t ([`crate::output::units`]); every prescribed motion is a function of
//! τ, so relative velocities are ε·d/dτ.

mod error;
mod exact;
pub mod import;
pub mod profile;
pub mod table;

pub use error::{BodyError, Problem, SpecError};
pub use profile::{Profile, Sample};
use serde::Deserialize;
use std::path::Path;

/// A whole body file.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodySpec {
    /// Short name used in output files (defaults to the file stem).
    #[serde(default)]
    pub name: Option<String>,
    /// Free text.
    #[serde(default)]
    pub description: Option<String>,
    /// The base rigid body (multibody kind). Exactly one of `base` and `abstract` is given.
    #[serde(default)]
    pub base: Option<Base>,
    /// Point masses moving along prescribed paths in base axes.
    #[serde(default)]
    pub point_mass: Vec<PointMass>,
    /// Axisymmetric rotors spinning at a prescribed angle φ(τ) about a fixed axis.
    #[serde(default)]
    pub rotor: Vec<Rotor>,
    /// Rigid links hanging from the base or from each other by joints with prescribed
    /// coordinates (a tree).
    #[serde(default)]
    pub link: Vec<LinkSpec>,
    /// The abstract kind: principal moments and f given directly (the paper's own setting).
    #[serde(default, rename = "abstract")]
    pub abstract_body: Option<AbstractBody>,
    /// A URDF or MJCF model giving the base (its root) and links, with a motion schedule;
    /// [`parse`] reads it into `base` and `link` (before the file's own links).
    #[serde(default)]
    pub model: Option<import::ModelSpec>,
    /// Experiment defaults.
    pub experiment: Experiment,
    /// The model's loop closures (MJCF `connect` and `weld` equalities), which the schedule
    /// must keep: checked by the mass geometry over [0, K].
    #[serde(skip)]
    pub closures: Vec<import::Closure>,
}

/// The base rigid body: a shape with a density, or explicit mass properties.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Base {
    /// A parry shape centred at the base origin.
    #[serde(default)]
    pub shape: Option<Shape>,
    /// Density of the shape (mass per unit volume).
    #[serde(default)]
    pub density: Option<f64>,
    /// Explicit mass properties, instead of shape + density.
    #[serde(default)]
    pub mass_properties: Option<MassPropertiesSpec>,
}

/// A base shape (parry's conventions: cylinder and capsule along their `axis`, default +y).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Shape {
    /// Box with the given half extents along base x, y, z.
    Cuboid {
        /// Half extents.
        #[serde(deserialize_with = "exact::half_extents")]
        half_extents: [f64; 3],
    },
    /// Solid ball.
    Ball {
        /// Radius.
        radius: f64,
    },
    /// Solid circular cylinder.
    Cylinder {
        /// Half of the length along the axis.
        half_height: f64,
        /// Radius.
        radius: f64,
        /// Axis direction in base axes (normalised), default +y.
        #[serde(default = "default_axis", deserialize_with = "exact::axis")]
        axis: [f64; 3],
    },
    /// Capsule: a cylinder of half length `half_height` capped by two half balls.
    Capsule {
        /// Half of the length of the cylindrical part.
        half_height: f64,
        /// Radius.
        radius: f64,
        /// Axis direction in base axes (normalised), default +y.
        #[serde(default = "default_axis", deserialize_with = "exact::axis")]
        axis: [f64; 3],
    },
}

fn default_axis() -> [f64; 3] {
    [0.0, 1.0, 0.0]
}

/// Explicit mass properties of the base in base axes.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MassPropertiesSpec {
    /// Mass.
    pub mass: f64,
    /// Centre of mass in base axes.
    #[serde(default, deserialize_with = "exact::center")]
    pub center: [f64; 3],
    /// Inertia tensor about the centre of mass in base axes, as
    /// [Ixx, Iyy, Izz, Ixy, Ixz, Iyz] (products of inertia with the tensor's sign, i.e.
    /// Ixy = −Σ m x y).
    #[serde(deserialize_with = "exact::inertia")]
    pub inertia: [f64; 6],
}

/// A point mass: a small solid ball moving (without turning) along a path in base axes.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointMass {
    /// Name used in outputs.
    #[serde(default)]
    pub name: Option<String>,
    /// Mass.
    pub mass: f64,
    /// Radius of the ball (its own inertia 2/5 m r² is included; also used for overlap checks).
    pub radius: f64,
    /// The prescribed path r(τ).
    pub path: PathSpec,
}

/// A prescribed path r(τ) in base axes.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum PathSpec {
    /// Along a line: r(τ) = offset + direction·s(τ), `direction` normalised.
    Line {
        /// A point of the line.
        #[serde(deserialize_with = "exact::offset")]
        offset: [f64; 3],
        /// Direction of the line (normalised on use).
        #[serde(deserialize_with = "exact::direction")]
        direction: [f64; 3],
        /// Signed distance along the line.
        s: Profile,
    },
    /// A full 3-D path r(τ) = (x(τ), y(τ), z(τ)).
    Curve {
        /// x(τ).
        x: Profile,
        /// y(τ).
        y: Profile,
        /// z(τ).
        z: Profile,
    },
}

/// An axisymmetric rotor (a solid or hollow cylinder) at a fixed place in the base,
/// spinning about its axis at a prescribed angle φ(τ) (radians).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Rotor {
    /// Name used in outputs.
    #[serde(default)]
    pub name: Option<String>,
    /// Mass.
    pub mass: f64,
    /// Outer radius.
    pub radius: f64,
    /// Inner radius (0 for a solid disc).
    #[serde(default)]
    pub inner_radius: f64,
    /// Half of the length along the axis.
    pub half_length: f64,
    /// Spin axis in base axes (normalised on use).
    #[serde(deserialize_with = "exact::axis")]
    pub axis: [f64; 3],
    /// Centre in base axes.
    #[serde(default, deserialize_with = "exact::position")]
    pub position: [f64; 3],
    /// Spin angle φ(τ) in radians; the spin rate in physical time is ε·φ'(τ).
    pub spin: Profile,
}

/// A rigid link: its mass (a shape with a density centred at `offset`, or explicit mass
/// properties, both in the link frame), its parent (`base` or another link's name) and the
/// joint to it. At zero joint coordinates the link frame is the joint frame: origin at the
/// joint's `anchor` in the parent frame, axes the parent's.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinkSpec {
    /// Its name (unique, not `base`): how children name it as parent, and in outputs.
    pub name: String,
    /// `base` or a link's name.
    #[serde(default = "base_name")]
    pub parent: String,
    /// The joint to the parent.
    pub joint: JointSpec,
    /// A parry shape (cylinder and capsule along their `axis`, default +y, link frame).
    #[serde(default)]
    pub shape: Option<Shape>,
    /// The shape's centre in the link frame. Only with a shape: explicit mass properties place
    /// their centre by their own `center`, and an offset beside them is refused (it was
    /// silently ignored).
    #[serde(default, deserialize_with = "exact::offset")]
    pub offset: [f64; 3],
    /// Density of the shape.
    #[serde(default)]
    pub density: Option<f64>,
    /// Explicit mass properties in the link frame, instead of shape + density.
    #[serde(default)]
    pub mass_properties: Option<MassPropertiesSpec>,
}

/// The name of the base as a parent.
pub const BASE_NAME: &str = "base";

fn base_name() -> String {
    BASE_NAME.to_owned()
}

/// A joint with its prescribed coordinates, in the parent's frame.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum JointSpec {
    /// A hinge: the link turns by `angle`(τ) (radians) about `axis` through `anchor`.
    Revolute {
        /// The joint frame's origin.
        #[serde(default, deserialize_with = "exact::anchor")]
        anchor: [f64; 3],
        /// The hinge axis (normalised on use).
        #[serde(deserialize_with = "exact::axis")]
        axis: [f64; 3],
        /// The angle.
        angle: Profile,
    },
    /// A slide: the link moves by `displacement`(τ) along `axis`.
    Prismatic {
        /// The joint frame's origin.
        #[serde(default, deserialize_with = "exact::anchor")]
        anchor: [f64; 3],
        /// The slide's direction (normalised on use).
        #[serde(deserialize_with = "exact::axis")]
        axis: [f64; 3],
        /// The displacement.
        displacement: Profile,
    },
    /// A ball joint: the link turns by exp([θ]×), θ(τ) = `rotation` the rotation vector.
    Spherical {
        /// The joint frame's origin (the ball's centre).
        #[serde(default, deserialize_with = "exact::anchor")]
        anchor: [f64; 3],
        /// θx, θy, θz (radians), parent axes.
        #[serde(deserialize_with = "exact::rotation")]
        rotation: [Profile; 3],
    },
    /// Rigidly attached.
    Fixed {
        /// The link frame's origin.
        #[serde(default, deserialize_with = "exact::anchor")]
        anchor: [f64; 3],
    },
}

/// The abstract kind: A(τ) > B(τ) > C(τ) and f(τ) (principal axes) given directly, or an
/// inertia history read from a table (`table`, a CSV path relative to the body file: τ, the
/// tensor in a body-fixed frame, h; [`table`]).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AbstractBody {
    /// Major moment A(τ).
    #[serde(default)]
    pub a: Option<Profile>,
    /// Intermediate moment B(τ).
    #[serde(default)]
    pub b: Option<Profile>,
    /// Minor moment C(τ).
    #[serde(default)]
    pub c: Option<Profile>,
    /// f(τ) in principal axes (the paper's f; the equation uses εf).
    #[serde(default, deserialize_with = "exact::f")]
    pub f: Option<[Profile; 3]>,
    /// An inertia-history table instead of `a`, `b`, `c`, `f`.
    #[serde(default)]
    pub table: Option<std::path::PathBuf>,
    /// The table, read by [`parse`] (relative to the body file's folder).
    #[serde(skip)]
    pub history: Option<std::sync::Arc<table::InertiaTable>>,
}

/// What an abstract body gives: its moments and f as profiles, or a table.
#[derive(Debug, Clone, Copy)]
pub enum AbstractSource<'a> {
    /// A, B, C and f.
    Moments {
        /// A(τ).
        a: &'a Profile,
        /// B(τ).
        b: &'a Profile,
        /// C(τ).
        c: &'a Profile,
        /// f(τ).
        f: &'a [Profile; 3],
    },
    /// The inertia history.
    Table(&'a table::InertiaTable),
}

impl AbstractBody {
    /// The moments and f, or the table, of a validated body (`None` for a table not yet read).
    pub fn source(&self) -> Option<AbstractSource<'_>> {
        match (&self.a, &self.b, &self.c, &self.f, &self.history) {
            (Some(a), Some(b), Some(c), Some(f), None) => {
                Some(AbstractSource::Moments { a, b, c, f })
            }
            (None, None, None, None, Some(t)) => Some(AbstractSource::Table(t)),
            _ => None,
        }
    }
}

/// The initial point at τ = 0, in the principal axes of the body at τ = 0. In the file:
/// `initial = { l = .., L = .. }` or `initial = { unit = [.., .., ..] }`.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(try_from = "InitialSpec")]
pub enum InitialPoint {
    /// Andoyer–Deprit (l, L): l in radians, L = G3 in the units of |G|, |L| < |G|.
    Deprit {
        /// Angle l.
        l: f64,
        /// L = G3.
        big_l: f64,
    },
    /// A unit vector along G in principal axes (normalised on use).
    Unit {
        /// Direction of G.
        unit: [f64; 3],
    },
    /// The start on the line `l` (in D1) whose predicted overturn time τ* is `tau`; placed by
    /// the theory when the body is loaded ([`parse_with`]), which replaces it by the
    /// Andoyer–Deprit point it finds.
    CrossingAt {
        /// Angle l (default π).
        l: f64,
        /// The τ* asked for, in (0, K].
        tau: f64,
    },
}

/// The file form of [`InitialPoint`]: one of the two forms, with a clear message otherwise.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
struct InitialSpec {
    l: Option<f64>,
    #[serde(rename = "L")]
    big_l: Option<f64>,
    #[serde(default, deserialize_with = "exact::unit")]
    unit: Option<[f64; 3]>,
    crossing_at: Option<f64>,
}

impl TryFrom<InitialSpec> for InitialPoint {
    type Error = String;
    fn try_from(s: InitialSpec) -> Result<Self, String> {
        match (s.l, s.big_l, s.unit, s.crossing_at) {
            (Some(l), Some(big_l), None, None) => Ok(InitialPoint::Deprit { l, big_l }),
            (None, None, Some(unit), None) => Ok(InitialPoint::Unit { unit }),
            (l, None, None, Some(tau)) => Ok(InitialPoint::CrossingAt {
                l: l.unwrap_or(std::f64::consts::PI),
                tau,
            }),
            _ => Err("experiment.initial: give { l = .., L = .. } (Andoyer–Deprit), { unit = [x, y, z] } (principal axes) or { crossing_at = τ } (with l, default π: the start on that line whose τ* is τ)".to_owned()),
        }
    }
}

/// Experiment defaults.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Experiment {
    /// Small parameter ε in (0, 1): the speed of the parts' motion, τ = εt.
    pub epsilon: f64,
    /// |G|, the magnitude of the angular momentum (conserved).
    pub g_norm: f64,
    /// Horizon K of slow time: runs cover τ ∈ [0, K].
    pub horizon: f64,
    /// Initial point.
    pub initial: InitialPoint,
}

/// The two kinds of body, after validation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// Base + parts: theory, reduced and rapier models.
    Multibody,
    /// A(τ), B(τ), C(τ), f(τ) given directly: theory and reduced model only.
    Abstract,
}

fn check_finite(field: &str, value: f64) -> Result<(), SpecError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(SpecError::new(field, value, Problem::NotFinite))
    }
}

fn check_positive(field: &str, value: f64) -> Result<(), SpecError> {
    check_finite(field, value)?;
    if value > 0.0 {
        Ok(())
    } else {
        Err(SpecError::new(field, value, Problem::NotPositive))
    }
}

fn check_vector(field: &str, v: &[f64; 3]) -> Result<(), SpecError> {
    for (i, x) in v.iter().enumerate() {
        check_finite(&format!("{field}[{i}]"), *x)?;
    }
    Ok(())
}

/// Smallest length accepted for a direction vector before normalising it.
const MIN_DIRECTION_NORM: f64 = 1e-12;

fn check_direction(field: &str, v: &[f64; 3]) -> Result<(), SpecError> {
    check_vector(field, v)?;
    if unit_vector(v).is_some() {
        Ok(())
    } else {
        Err(SpecError::new(
            field,
            crate::text::short_list(v),
            Problem::ZeroDirection,
        ))
    }
}

/// The unit vector along `v`, scaled first by its largest component so that neither tiny nor
/// huge components under- or overflow; `None` for a (near) zero or non-finite vector.
pub fn unit_vector(v: &[f64; 3]) -> Option<nalgebra::Vector3<f64>> {
    let scale = v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    if !(scale.is_finite() && scale > 0.0) {
        return None;
    }
    let w = nalgebra::Vector3::new(v[0] / scale, v[1] / scale, v[2] / scale);
    let n = w.norm();
    (n > MIN_DIRECTION_NORM).then(|| w / n)
}

/// Shortest time scale accepted in a profile, as a fraction of the horizon K: four intervals of
/// the grid on which the mass geometry is checked, so that the grid resolves every motion (a
/// faster one is not slow in the sense of the theory either).
pub const MIN_PROFILE_TIME_SCALE: f64 = 4.0 / GRID_INTERVALS as f64;

/// Intervals of the grid over [0, K] on which the mass geometry is validated and the principal
/// axes followed ([`crate::mass_geometry`]): fine enough that the axes turn by far less than 60°
/// between nodes for any body whose moments keep a visible gap. Profiles must be slower than
/// [`MIN_PROFILE_TIME_SCALE`] so that this grid resolves them.
pub const GRID_INTERVALS: usize = 2048;

/// Accepted range of |G|: its square must neither overflow nor underflow in f64.
pub const G_NORM_RANGE: (f64, f64) = (1e-100, 1e100);

fn check_profile(field: &str, p: &Profile, horizon: f64) -> Result<(), SpecError> {
    p.validate(field, horizon).map_err(SpecError::from)?;
    if let Some(scale) = p.time_scale() {
        if scale.is_nan() || scale < MIN_PROFILE_TIME_SCALE * horizon {
            return Err(SpecError::new(
                field,
                format!("time scale {}", crate::text::short(scale)),
                Problem::TooFast {
                    min: MIN_PROFILE_TIME_SCALE * horizon,
                },
            ));
        }
    }
    Ok(())
}

/// Names become parts of output file names: letters, digits, `_`, `-`, `.`, not starting
/// with `.`.
pub(crate) fn valid_name(name: &str) -> bool {
    !name.is_empty()
        && !name.starts_with('.')
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.'))
}

impl BodySpec {
    /// Parses a body from TOML text (no validation).
    pub fn from_toml(text: &str) -> Result<Self, toml::de::Error> {
        toml::from_str(text)
    }

    /// The kind of body, or an error when neither or both of `base` and `abstract` are given,
    /// or when an abstract body also lists parts.
    pub fn kind(&self) -> Result<Kind, SpecError> {
        match (&self.base, &self.abstract_body) {
            (Some(_), None) => Ok(Kind::Multibody),
            (None, Some(_)) => {
                if !self.point_mass.is_empty() {
                    Err(SpecError::new(
                        "point_mass",
                        "[..]",
                        Problem::PartsOnAbstract,
                    ))
                } else if !self.rotor.is_empty() {
                    Err(SpecError::new("rotor", "[..]", Problem::PartsOnAbstract))
                } else if !self.link.is_empty() {
                    Err(SpecError::new("link", "[..]", Problem::PartsOnAbstract))
                } else {
                    Ok(Kind::Abstract)
                }
            }
            (None, None) => Err(SpecError::new("base", "missing", Problem::NoBody)),
            (Some(_), Some(_)) => Err(SpecError::new("abstract", "given", Problem::TwoBodies)),
        }
    }

    /// Checks every number of the description. Geometric checks over τ (principal moments
    /// ordered, parts not overlapping) are done by [`crate::mass_geometry`].
    pub fn validate(&self) -> Result<Kind, SpecError> {
        if let Some(name) = &self.name {
            if !valid_name(name) {
                return Err(SpecError::new("name", quoted(name), Problem::BadName));
            }
        }
        validate_experiment(&self.experiment)?;
        let horizon = self.experiment.horizon;
        let kind = self.kind()?;
        if let Some(base) = &self.base {
            validate_base(base)?;
        }
        validate_point_masses(&self.point_mass, horizon)?;
        validate_rotors(&self.rotor, horizon)?;
        validate_links(&self.link, horizon)?;
        if let Some(ab) = &self.abstract_body {
            validate_abstract(ab, horizon)?;
        }
        Ok(kind)
    }
}

/// The experiment's numbers: ε, |G|, the horizon and the initial point.
fn validate_experiment(ex: &Experiment) -> Result<(), SpecError> {
    check_finite("experiment.epsilon", ex.epsilon)?;
    if !crate::setting::valid_epsilon(ex.epsilon) {
        return Err(SpecError::new(
            "experiment.epsilon",
            ex.epsilon,
            Problem::OutOfRange("(0, 1)"),
        ));
    }
    check_positive("experiment.g_norm", ex.g_norm)?;
    if !(G_NORM_RANGE.0..=G_NORM_RANGE.1).contains(&ex.g_norm) {
        return Err(SpecError::new(
            "experiment.g_norm",
            ex.g_norm,
            Problem::OutOfRange("[1e-100, 1e100]"),
        ));
    }
    check_positive("experiment.horizon", ex.horizon)?;
    match ex.initial {
        InitialPoint::Deprit { l, big_l } => {
            check_finite("experiment.initial.l", l)?;
            check_finite("experiment.initial.L", big_l)?;
            if big_l.abs() >= ex.g_norm {
                return Err(SpecError::new(
                    "experiment.initial.L",
                    big_l,
                    Problem::OutOfRange("(−g_norm, g_norm)"),
                ));
            }
        }
        InitialPoint::Unit { unit } => check_direction("experiment.initial.unit", &unit)?,
        InitialPoint::CrossingAt { l, tau } => {
            check_finite("experiment.initial.l", l)?;
            check_finite("experiment.initial.crossing_at", tau)?;
            let inside = tau > 0.0 && tau <= ex.horizon;
            if !inside {
                return Err(SpecError::new(
                    "experiment.initial.crossing_at",
                    tau,
                    Problem::OutOfRange("(0, horizon]"),
                ));
            }
        }
    }
    Ok(())
}

/// Every point mass's mass, radius and path.
fn validate_point_masses(point_masses: &[PointMass], horizon: f64) -> Result<(), SpecError> {
    for (i, pm) in point_masses.iter().enumerate() {
        let f = format!("point_mass[{i}]");
        check_positive(&format!("{f}.mass"), pm.mass)?;
        check_positive(&format!("{f}.radius"), pm.radius)?;
        match &pm.path {
            PathSpec::Line {
                offset,
                direction,
                s,
            } => {
                check_vector(&format!("{f}.path.offset"), offset)?;
                check_direction(&format!("{f}.path.direction"), direction)?;
                check_profile(&format!("{f}.path.s"), s, horizon)?;
            }
            PathSpec::Curve { x, y, z } => {
                check_profile(&format!("{f}.path.x"), x, horizon)?;
                check_profile(&format!("{f}.path.y"), y, horizon)?;
                check_profile(&format!("{f}.path.z"), z, horizon)?;
            }
        }
    }
    Ok(())
}

/// Every rotor's mass, radii, axis, position and spin.
fn validate_rotors(rotors: &[Rotor], horizon: f64) -> Result<(), SpecError> {
    for (i, r) in rotors.iter().enumerate() {
        let f = format!("rotor[{i}]");
        check_positive(&format!("{f}.mass"), r.mass)?;
        check_positive(&format!("{f}.radius"), r.radius)?;
        check_finite(&format!("{f}.inner_radius"), r.inner_radius)?;
        if !(r.inner_radius >= 0.0 && r.inner_radius < r.radius) {
            return Err(SpecError::new(
                format!("{f}.inner_radius"),
                r.inner_radius,
                Problem::OutOfRange("[0, radius)"),
            ));
        }
        check_positive(&format!("{f}.half_length"), r.half_length)?;
        check_direction(&format!("{f}.axis"), &r.axis)?;
        check_vector(&format!("{f}.position"), &r.position)?;
        check_profile(&format!("{f}.spin"), &r.spin, horizon)?;
    }
    Ok(())
}

/// The abstract kind: A, B, C and f as profiles, or a table, never both.
fn validate_abstract(ab: &AbstractBody, horizon: f64) -> Result<(), SpecError> {
    match (&ab.a, &ab.b, &ab.c, &ab.f, &ab.table) {
        (Some(a), Some(b), Some(c), Some(f), None) => {
            check_profile("abstract.a", a, horizon)?;
            check_profile("abstract.b", b, horizon)?;
            check_profile("abstract.c", c, horizon)?;
            for (i, p) in f.iter().enumerate() {
                check_profile(&format!("abstract.f[{i}]"), p, horizon)?;
            }
        }
        (None, None, None, None, Some(_)) => {}
        (_, _, _, _, Some(_)) => {
            return Err(SpecError::new(
                "abstract.table",
                "given with a, b, c or f",
                Problem::TableAndMoments,
            ))
        }
        _ => {
            let missing = [
                ("a", ab.a.is_none()),
                ("b", ab.b.is_none()),
                ("c", ab.c.is_none()),
                ("f", ab.f.is_none()),
            ]
            .iter()
            .find(|m| m.1)
            .map_or("a", |m| m.0);
            return Err(SpecError::new(
                format!("abstract.{missing}"),
                "missing",
                Problem::NoMoments,
            ));
        }
    }
    Ok(())
}

/// Every link's fields, unique names, parents that exist and no loop of parents.
fn validate_links(links: &[LinkSpec], horizon: f64) -> Result<(), SpecError> {
    let mut names = std::collections::HashSet::with_capacity(links.len());
    for (i, l) in links.iter().enumerate() {
        let f = format!("link[{i}]");
        if !valid_name(&l.name) {
            return Err(SpecError::new(
                format!("{f}.name"),
                quoted(&l.name),
                Problem::BadName,
            ));
        }
        if l.name == BASE_NAME || !names.insert(l.name.as_str()) {
            return Err(SpecError::new(
                format!("{f}.name"),
                quoted(&l.name),
                Problem::DuplicateName,
            ));
        }
        validate_mass(&f, &l.shape, l.density, &l.mass_properties, true)?;
        check_vector(&format!("{f}.offset"), &l.offset)?;
        // `offset` places the shape's centre in the link frame; explicit mass properties
        // place theirs by `center` (link frame), so an offset beside them would be ignored.
        if l.mass_properties.is_some() && l.offset != [0.0; 3] {
            return Err(SpecError::new(
                format!("{f}.offset"),
                crate::text::short_list(&l.offset),
                Problem::NotApplicable(
                    "places a shape's centre, and this link gives mass_properties instead: their `center` is the centre of mass in the link frame (move the offset there, or remove it)",
                ),
            ));
        }
        let j = format!("{f}.joint");
        match &l.joint {
            JointSpec::Revolute {
                anchor,
                axis,
                angle,
            } => {
                check_vector(&format!("{j}.anchor"), anchor)?;
                check_direction(&format!("{j}.axis"), axis)?;
                check_profile(&format!("{j}.angle"), angle, horizon)?;
            }
            JointSpec::Prismatic {
                anchor,
                axis,
                displacement,
            } => {
                check_vector(&format!("{j}.anchor"), anchor)?;
                check_direction(&format!("{j}.axis"), axis)?;
                check_profile(&format!("{j}.displacement"), displacement, horizon)?;
            }
            JointSpec::Spherical { anchor, rotation } => {
                check_vector(&format!("{j}.anchor"), anchor)?;
                for (k, p) in rotation.iter().enumerate() {
                    check_profile(&format!("{j}.rotation[{k}]"), p, horizon)?;
                }
            }
            JointSpec::Fixed { anchor } => check_vector(&format!("{j}.anchor"), anchor)?,
        }
    }
    let parents = parent_indices(links);
    for (i, l) in links.iter().enumerate() {
        if parents[i].is_none() {
            let known: Vec<&str> = std::iter::once(BASE_NAME)
                .chain(links.iter().map(|l| l.name.as_str()))
                .collect();
            return Err(SpecError::new(
                format!("link[{i}].parent"),
                quoted(&l.parent),
                Problem::UnknownParent {
                    known: crate::text::elide(&known.join(", ")),
                },
            ));
        }
    }
    if let Some(cycle) = first_cycle(&parents) {
        let c = cycle[0];
        let names: Vec<&str> = cycle
            .iter()
            .chain(std::iter::once(&c))
            .map(|&k| links[k].name.as_str())
            .collect();
        return Err(SpecError::new(
            format!("link[{c}].parent"),
            quoted(&links[c].parent),
            Problem::Cycle {
                cycle: crate::text::elide(&names.join(" → ")),
            },
        ));
    }
    Ok(())
}

/// A user's string in a message: quoted, elided when long.
fn quoted(text: &str) -> String {
    format!("\"{}\"", crate::text::elide(text))
}

/// A loop of parents, if any: its links from the one of lowest index, each followed by its
/// parent. Each link is visited once (no walk repeated per link: a chain of n links costs n).
fn first_cycle(parents: &[Option<Option<usize>>]) -> Option<Vec<usize>> {
    // 0: not visited, 1: on the walk in progress, 2: known to reach the base (or an unknown
    // parent, refused before).
    let mut state = vec![0u8; parents.len()];
    let mut found: Option<Vec<usize>> = None;
    for start in 0..parents.len() {
        let mut walk = Vec::new();
        let mut at = start;
        while state[at] == 0 {
            state[at] = 1;
            walk.push(at);
            match parents[at] {
                Some(Some(p)) => at = p,
                _ => break,
            }
        }
        if state[at] == 1 && matches!(parents[at], Some(Some(_))) {
            // `at` is on this walk and its parents lead back to it.
            let from = walk.iter().position(|&k| k == at).unwrap_or(0);
            let mut cycle = walk[from..].to_vec();
            let low = (0..cycle.len()).min_by_key(|&k| cycle[k]).unwrap_or(0);
            cycle.rotate_left(low);
            if found.as_ref().is_none_or(|f| cycle[0] < f[0]) {
                found = Some(cycle);
            }
        }
        for k in walk {
            state[k] = 2;
        }
    }
    found
}

/// Each link's parent as an index into `links`: `Some(None)` for the base, `None` for a name
/// that is no link's (names are unique in a valid file).
fn parent_indices(links: &[LinkSpec]) -> Vec<Option<Option<usize>>> {
    let by_name: std::collections::HashMap<&str, usize> = links
        .iter()
        .enumerate()
        .map(|(i, l)| (l.name.as_str(), i))
        .collect();
    links
        .iter()
        .map(|l| {
            if l.parent == BASE_NAME {
                Some(None)
            } else {
                by_name.get(l.parent.as_str()).map(|&p| Some(p))
            }
        })
        .collect()
}

/// The links in an order with every parent before its children (the file's order where it
/// already is), as indices into `links`; `None` for a link whose parent is the base. Valid
/// links only ([`BodySpec::validate`]).
pub fn link_order(links: &[LinkSpec]) -> Vec<(usize, Option<usize>)> {
    // The order of repeated sweeps over the file, each placing every link whose parent is
    // placed (earlier in the sweep or before it), computed in one pass: a link is placed in its
    // parent's sweep if it comes after the parent in the file, else in the next one.
    let parents = parent_indices(links);
    let n = links.len();
    let mut sweep: Vec<Option<usize>> = vec![None; n];
    let mut seen = vec![false; n];
    for start in 0..n {
        let mut walk = Vec::new();
        let mut at = Some(start);
        while let Some(i) = at {
            if sweep[i].is_some() || seen[i] {
                break;
            }
            seen[i] = true;
            walk.push(i);
            at = match parents[i] {
                Some(Some(p)) => Some(p),
                _ => None,
            };
        }
        // Unwind from the top of the walk; a link on a loop or under an unknown name stays
        // unplaced (refused by validation).
        for &i in walk.iter().rev() {
            sweep[i] = match parents[i] {
                Some(None) => Some(0),
                Some(Some(p)) => sweep[p].map(|s| s + usize::from(p > i)),
                None => None,
            };
        }
    }
    let mut placed: Vec<usize> = (0..n).filter(|&i| sweep[i].is_some()).collect();
    placed.sort_by_key(|&i| (sweep[i], i));
    let mut position = vec![usize::MAX; n];
    for (k, &i) in placed.iter().enumerate() {
        position[i] = k;
    }
    placed
        .iter()
        .map(|&i| {
            let parent = match parents[i] {
                Some(Some(p)) => Some(position[p]),
                _ => None,
            };
            (i, parent)
        })
        .collect()
}

fn validate_base(base: &Base) -> Result<(), SpecError> {
    validate_mass(
        "base",
        &base.shape,
        base.density,
        &base.mass_properties,
        false,
    )
}

/// The mass description at `at` (`base`, `link[i]`): a shape with a density, or explicit mass
/// properties; where `frame_ok` (a link), mass 0 with a tensor 0 is a massless frame between
/// joints (as a model body with several joints is read).
fn validate_mass(
    at: &str,
    shape: &Option<Shape>,
    density: Option<f64>,
    mass_properties: &Option<MassPropertiesSpec>,
    frame_ok: bool,
) -> Result<(), SpecError> {
    match (shape, density, mass_properties) {
        (Some(shape), Some(density), None) => {
            check_positive(&format!("{at}.density"), density)?;
            match shape {
                Shape::Cuboid { half_extents } => {
                    for (i, h) in half_extents.iter().enumerate() {
                        check_positive(&format!("{at}.shape.half_extents[{i}]"), *h)?;
                    }
                }
                Shape::Ball { radius } => check_positive(&format!("{at}.shape.radius"), *radius)?,
                Shape::Cylinder {
                    half_height,
                    radius,
                    axis,
                }
                | Shape::Capsule {
                    half_height,
                    radius,
                    axis,
                } => {
                    check_positive(&format!("{at}.shape.half_height"), *half_height)?;
                    check_positive(&format!("{at}.shape.radius"), *radius)?;
                    check_direction(&format!("{at}.shape.axis"), axis)?;
                }
            }
            Ok(())
        }
        (None, None, Some(mp))
            if frame_ok && mp.mass == 0.0 && mp.center == [0.0; 3] && mp.inertia == [0.0; 6] =>
        {
            Ok(())
        }
        // Mass 0 with a body's tensor (a model's placeholder, read as MuJoCo reads it): a
        // rotational inertia without mass; the parts carry the mass.
        (None, None, Some(mp))
            if mp.mass == 0.0
                && mp.center.iter().chain(&mp.inertia).all(|x| x.is_finite())
                && crate::rigid_body::physical_moments(&crate::rigid_body::inertia_from_six(
                    &mp.inertia,
                ))
                .is_ok() =>
        {
            Ok(())
        }
        (None, None, Some(mp)) => {
            check_positive(&format!("{at}.mass_properties.mass"), mp.mass)?;
            check_vector(&format!("{at}.mass_properties.center"), &mp.center)?;
            for (i, x) in mp.inertia.iter().enumerate() {
                check_finite(&format!("{at}.mass_properties.inertia[{i}]"), *x)?;
            }
            // Positive definiteness and the triangle inequalities are checked on the tensor.
            let t = crate::rigid_body::inertia_from_six(&mp.inertia);
            if crate::rigid_body::physical_moments(&t).is_err() {
                return Err(SpecError::new(
                    format!("{at}.mass_properties.inertia"),
                    crate::text::short_list(&mp.inertia),
                    Problem::NotAnInertia,
                ));
            }
            Ok(())
        }
        (None, _, None) => Err(SpecError::new(
            format!("{at}.shape"),
            "missing",
            Problem::NoMass,
        )),
        (Some(_), None, None) => Err(SpecError::new(
            format!("{at}.density"),
            "missing",
            Problem::NoMass,
        )),
        (_, _, Some(_)) => Err(SpecError::new(
            format!("{at}.mass_properties"),
            "given with shape/density",
            Problem::TwoMasses,
        )),
    }
}

/// A validated body file: the spec, its kind, where it came from and a hash of its text.
#[derive(Debug, Clone)]
pub struct Body {
    /// The parsed description.
    pub spec: BodySpec,
    /// Multibody or abstract.
    pub kind: Kind,
    /// Name for outputs (the file's `name` or its stem).
    pub name: String,
    /// FNV-1a 64-bit hash of the file's bytes (and of the files it names), for provenance.
    pub hash: u64,
    /// The factor applied to every rotor's spin (or to f of the abstract kind) by
    /// [`Body::with_spin_scale`]; 1 for the body as its file gives it.
    pub spin_scale: f64,
    /// The elements of its model file skipped as not changing the mass geometry (with counts).
    pub skipped: Vec<String>,
    /// Where a `crossing_at` start was placed (`l = …, L = …, τ* = …`), for the notes.
    pub placed_start: Option<String>,
}

impl Body {
    /// ε: the one `given`, or the body file's.
    pub fn epsilon_or(&self, given: Option<f64>) -> f64 {
        given.unwrap_or(self.spec.experiment.epsilon)
    }

    /// The body with every rotor's spin angle φ(τ) multiplied by `k` (so its rate, and ρ, scale
    /// by `k`); for the abstract kind, f(τ) is multiplied instead. The name gains `_spin<k>`.
    pub fn with_spin_scale(&self, k: f64) -> Body {
        let mut b = self.clone();
        for r in &mut b.spec.rotor {
            r.spin = r.spin.scaled(k);
        }
        if let Some(a) = &mut b.spec.abstract_body {
            if let Some(fs) = &mut a.f {
                for f in fs {
                    *f = f.scaled(k);
                }
            }
            // A table's h is f's source (f = I⁻¹h in fixed principal axes).
            if let Some(t) = &a.history {
                a.history = Some(std::sync::Arc::new(t.scaled_h(k)));
            }
        }
        b.name = format!("{}_spin{}", self.name, k);
        b.spin_scale = self.spin_scale * k;
        b
    }

    /// The initial G at τ = 0 in principal axes, from the experiment section.
    pub fn initial_g(&self) -> nalgebra::Vector3<f64> {
        let ex = &self.spec.experiment;
        match ex.initial {
            InitialPoint::Deprit { l, big_l } => {
                crate::rigid_body::Deprit { l, big_l }.to_components(ex.g_norm)
            }
            // Validated: a finite, non-zero direction.
            InitialPoint::Unit { unit } => {
                unit_vector(&unit).unwrap_or_else(nalgebra::Vector3::z) * ex.g_norm
            }
            // `parse_with` replaces it by the point it finds; a body built without it has the
            // line's point on L = 0.
            InitialPoint::CrossingAt { l, .. } => {
                crate::rigid_body::Deprit { l, big_l: 0.0 }.to_components(ex.g_norm)
            }
        }
    }
}

/// Places a `crossing_at` start: given the body, the line l and the τ* asked for, the L of the
/// start in D1 on that line whose predicted τ* is that τ, or why there is none.
pub type StartPlacer<'p> = &'p dyn Fn(&Body, f64, f64) -> Result<f64, String>;

/// Parses and validates body text; `origin` names it in errors and gives the default name. A
/// `crossing_at` start is refused here (placing it needs the theory): use [`parse_with`], as
/// `overturn::runs::load_body` does.
pub fn parse(text: &str, origin: &Path) -> Result<Body, BodyError> {
    parse_with(text, origin, &|_, _, _| {
        Err("a crossing_at start is placed by the theory: load the body with overturn::runs::load_body".to_owned())
    })
}

/// [`parse`], a `crossing_at` start placed by `place`.
pub fn parse_with(text: &str, origin: &Path, place: StartPlacer) -> Result<Body, BodyError> {
    let mut body = parse_unplaced(text, origin)?;
    if let InitialPoint::CrossingAt { l, tau } = body.spec.experiment.initial {
        let big_l = place(&body, l, tau).map_err(|why| BodyError::Invalid {
            path: origin.to_path_buf(),
            error: Box::new(SpecError::new(
                "experiment.initial.crossing_at",
                tau,
                Problem::NoStart(why),
            )),
        })?;
        body.spec.experiment.initial = InitialPoint::Deprit { l, big_l };
        body.placed_start = Some(format!(
            "l = {}, L = {} (τ* = {})",
            crate::text::short(l),
            crate::text::short(big_l),
            crate::text::short(tau)
        ));
    }
    Ok(body)
}

/// [`parse`] without placing a `crossing_at` start.
fn parse_unplaced(text: &str, origin: &Path) -> Result<Body, BodyError> {
    let mut spec = BodySpec::from_toml(text).map_err(|e| BodyError::Syntax {
        path: origin.to_path_buf(),
        message: syntax_message(&e),
    })?;
    // Files the body names: their bytes join the fingerprint (a changed table is another body).
    let mut fingerprint = text.as_bytes().to_vec();
    let folder = origin.parent().unwrap_or_else(|| Path::new(""));
    let mut skipped = Vec::new();
    if let Some(model) = spec.model.clone() {
        for (given, field) in [
            (spec.base.is_some(), "base"),
            (spec.abstract_body.is_some(), "abstract"),
        ] {
            if given {
                return Err(BodyError::Invalid {
                    path: origin.to_path_buf(),
                    error: Box::new(SpecError::new(field, "given", Problem::ModelAndBase)),
                });
            }
        }
        let cx = import::Context {
            body_file: origin,
            horizon: spec.experiment.horizon,
        };
        let (imported, bytes) = import::import(&model, cx)?;
        spec.base = Some(imported.base);
        let own = std::mem::take(&mut spec.link);
        spec.link = imported.links;
        spec.link.extend(own);
        skipped = imported.skipped;
        spec.closures = imported.closures;
        fingerprint.extend_from_slice(&bytes);
    }
    let kind = spec.validate().map_err(|error| BodyError::Invalid {
        path: origin.to_path_buf(),
        error: Box::new(error),
    })?;
    let horizon = spec.experiment.horizon;
    if let Some(ab) = &mut spec.abstract_body {
        if let Some(rel) = &ab.table {
            let (table, bytes) = table::InertiaTable::read(&folder.join(rel), horizon)?;
            ab.history = Some(std::sync::Arc::new(table));
            fingerprint.extend_from_slice(&bytes);
        }
    }
    let name = spec.name.clone().unwrap_or_else(|| {
        let stem: String = origin
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default()
            .chars()
            .map(|c| if valid_name(&c.to_string()) { c } else { '_' })
            .collect();
        if valid_name(&stem) {
            stem
        } else {
            "body".to_owned()
        }
    });
    Ok(Body {
        spec,
        kind,
        name,
        hash: crate::digest::fnv1a64(&fingerprint),
        spin_scale: 1.0,
        skipped,
        placed_start: None,
    })
}

/// Reads, parses and validates a body file, a `crossing_at` start placed by `place`.
pub fn load_with(path: &Path, place: StartPlacer) -> Result<Body, BodyError> {
    parse_with(&read_text(path)?, path, place)
}

/// Reads, parses and validates a body file.
pub fn load(path: &Path) -> Result<Body, BodyError> {
    parse(&read_text(path)?, path)
}

/// The file's text; bytes that are not UTF-8 refused with their line and column.
fn read_text(path: &Path) -> Result<String, BodyError> {
    let bytes = std::fs::read(path).map_err(|error| BodyError::Read {
        path: path.to_path_buf(),
        error,
    })?;
    String::from_utf8(bytes).map_err(|e| {
        let at = e.utf8_error().valid_up_to();
        let before = &e.as_bytes()[..at];
        let line = before.iter().filter(|b| **b == b'\n').count() + 1;
        let column = before.iter().rev().take_while(|b| **b != b'\n').count() + 1;
        BodyError::Syntax {
            path: path.to_path_buf(),
            message: format!(
                "not UTF-8 text: the byte at line {line}, column {column} (byte offset {at}) is not UTF-8"
            ),
        }
    })
}

/// The TOML reader's message with every line cut to a readable length (it quotes the line at
/// fault whole: a 1 MB line gave a 1 MB message).
fn syntax_message(e: &toml::de::Error) -> String {
    e.to_string()
        .lines()
        .map(|line| {
            if line.chars().count() <= SYNTAX_LINE_MAX {
                line.to_owned()
            } else {
                crate::text::elide(line)
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// The longest line of the TOML reader's message kept whole: its own explanations (a line or
/// two of text) fit; a quoted line of the file longer than this is cut.
const SYNTAX_LINE_MAX: usize = 200;
