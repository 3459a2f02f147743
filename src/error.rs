//! Typed errors, one enum per stage, wrapped by [`Error`].
//!
//! Every error that comes from input names where the input came from (file), which field,
//! and the value found there.

use std::fmt;
use std::path::PathBuf;

pub use crate::body::profile::ProfileError;

/// What is wrong with a field's value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Problem {
    /// NaN or infinite.
    #[error("is not finite")]
    NotFinite,
    /// Zero or negative where a positive number is needed.
    #[error("must be positive")]
    NotPositive,
    /// Outside the allowed range.
    #[error("must lie in {0}")]
    OutOfRange(&'static str),
    /// A direction of (near) zero length.
    #[error("is a direction of zero length")]
    ZeroDirection,
    /// Neither `base` nor `abstract` given.
    #[error("a body needs a [base] (with parts) or an [abstract] section")]
    NoBody,
    /// Both `base` and `abstract` given.
    #[error("give either [base] or [abstract], not both")]
    TwoBodies,
    /// Parts listed on an abstract body.
    #[error("an abstract body has no parts: remove them or give a [base]")]
    PartsOnAbstract,
    /// The base has no mass description.
    #[error("the base needs `shape` and `density`, or `mass_properties`")]
    NoMass,
    /// The base has two mass descriptions.
    #[error("give `shape` + `density` or `mass_properties`, not both")]
    TwoMasses,
    /// An inertia tensor that is not positive definite or breaks the triangle inequality.
    #[error(
        "is not the inertia tensor of a body (positive definite, each moment ≤ sum of the others)"
    )]
    NotAnInertia,
    /// A profile faster than the mass-geometry grid resolves.
    #[error("is faster than the slowest accepted motion: the profile's time scale must be at least {min} in τ (4 intervals of the geometry grid over [0, K])")]
    TooFast {
        /// The smallest time scale accepted.
        min: f64,
    },
    /// A name unusable in file names.
    #[error(
        "must be letters, digits, '_', '-' or '.', not starting with '.' (it names output files)"
    )]
    BadName,
    /// A profile's own problem.
    #[error("{0}")]
    Profile(ProfileError),
}

/// A field of a body description with a bad value.
#[derive(Debug, Clone, PartialEq)]
pub struct SpecError {
    /// Dotted path of the field, e.g. `point_mass[0].mass`.
    pub field: String,
    /// The value found, as text.
    pub value: String,
    /// What is wrong with it.
    pub problem: Problem,
}

impl SpecError {
    /// A new error for `field` holding `value`.
    pub fn new(field: impl Into<String>, value: impl fmt::Display, problem: Problem) -> Self {
        Self {
            field: field.into(),
            value: value.to_string(),
            problem,
        }
    }
}

impl fmt::Display for SpecError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.problem {
            // The profile's message already names its field and value.
            Problem::Profile(p) => write!(f, "{p}"),
            p => write!(f, "{} = {}: {}", self.field, self.value, p),
        }
    }
}

impl std::error::Error for SpecError {}

impl From<ProfileError> for SpecError {
    fn from(e: ProfileError) -> Self {
        let field = e.field().to_owned();
        Self {
            field,
            value: String::new(),
            problem: Problem::Profile(e),
        }
    }
}

/// Reading a body file.
#[derive(Debug, thiserror::Error)]
pub enum BodyError {
    /// The file could not be read.
    #[error("{}: cannot read: {error}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        error: std::io::Error,
    },
    /// TOML syntax, a missing or unknown field, or a wrong type (toml's message names the
    /// field and line).
    #[error("{}: {message}", path.display())]
    Syntax {
        /// The file.
        path: PathBuf,
        /// The parser's message.
        message: String,
    },
    /// A field with a bad value.
    #[error("{}: {error}", path.display())]
    Invalid {
        /// The file.
        path: PathBuf,
        /// The field and its problem.
        error: Box<SpecError>,
    },
    /// The body's mass geometry over [0, K] is unusable (see [`GeometryError`]).
    #[error("{}: {error}", path.display())]
    Geometry {
        /// The file.
        path: PathBuf,
        /// What fails, and at which τ.
        error: GeometryError,
    },
}

/// The mass geometry at some τ violates the theory's assumptions.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GeometryError {
    /// Principal moments coincide (closer than the named relative gap) at τ.
    #[error("principal moments (A, B, C) = ({a}, {b}, {c}) at τ = {tau} are not distinct (relative gap {gap:e} < {min_gap:e}); the theory needs A > B > C throughout [0, K]")]
    MomentsCoincide {
        /// Slow time.
        tau: f64,
        /// A.
        a: f64,
        /// B.
        b: f64,
        /// C.
        c: f64,
        /// The smallest relative gap found.
        gap: f64,
        /// The threshold.
        min_gap: f64,
    },
    /// Principal axes exchange their order between two grid points (the moments crossed).
    #[error("principal axes change order between τ = {tau0} and τ = {tau1} (moments cross); the theory needs A > B > C throughout [0, K]")]
    MomentsCross {
        /// Last good τ.
        tau0: f64,
        /// First τ with the axes exchanged.
        tau1: f64,
    },
    /// Abstract moments not ordered A > B > C > 0.
    #[error("abstract moments (A, B, C) = ({a}, {b}, {c}) at τ = {tau} must be positive and ordered A > B > C")]
    AbstractOrder {
        /// Slow time.
        tau: f64,
        /// A.
        a: f64,
        /// B.
        b: f64,
        /// C.
        c: f64,
    },
    /// A value that is not finite.
    #[error("{what} is not finite at τ = {tau}")]
    NotFinite {
        /// The quantity.
        what: String,
        /// Slow time.
        tau: f64,
    },
    /// Two parts overlap.
    #[error("{first} and {second} overlap at τ = {tau} (distance {distance} < {needed})")]
    Overlap {
        /// Field of the first part.
        first: String,
        /// Field of the second part.
        second: String,
        /// Slow time.
        tau: f64,
        /// Distance found (between centres, or ball centre to rotor surface).
        distance: f64,
        /// Distance needed.
        needed: f64,
    },
}

/// Theory predictions that cannot be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TheoryError {
    /// The initial point lies on a separatrix.
    #[error("initial point G = ({g1}, {g2}, {g3}) lies on a separatrix")]
    OnSeparatrix {
        /// G1.
        g1: f64,
        /// G2.
        g2: f64,
        /// G3.
        g3: f64,
    },
    /// A theory quantity that is not finite.
    #[error("{what} = {value} is not finite")]
    NotFinite {
        /// The quantity.
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// Mass geometry failure while evaluating the theory.
    #[error(transparent)]
    Geometry(#[from] GeometryError),
    /// The capture formulas do not apply.
    #[error(transparent)]
    Capture(#[from] crate::theory::capture::CaptureError),
}

/// Writing outputs.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// I/O on an output file.
    #[error("{}: {error}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        error: std::io::Error,
    },
    /// CSV encoding.
    #[error("{}: {error}", path.display())]
    Csv {
        /// The file.
        path: PathBuf,
        /// The CSV error.
        error: csv::Error,
    },
}

/// Any error of the library.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// Body file.
    #[error(transparent)]
    Body(#[from] BodyError),
    /// Mass geometry.
    #[error(transparent)]
    Geometry(#[from] GeometryError),
    /// Theory.
    #[error(transparent)]
    Theory(#[from] TheoryError),
    /// Output.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// Ensemble set-up.
    #[error(transparent)]
    Experiment(#[from] crate::experiment::ExperimentError),
    /// Full (rapier) model.
    #[error(transparent)]
    Full(#[from] crate::full::FullError),
    /// Reduced-model integration.
    #[error(transparent)]
    Reduced(#[from] crate::reduced::ReducedError),
}

/// `CamelCase` of a `Debug` rendering's leading variant name, as `snake_case`.
fn variant_kind(debug: &str) -> String {
    let name: String = debug
        .chars()
        .take_while(|c| c.is_ascii_alphanumeric())
        .collect();
    let mut out = String::new();
    for (i, c) in name.chars().enumerate() {
        if c.is_ascii_uppercase() {
            if i > 0 {
                out.push('_');
            }
            out.push(c.to_ascii_lowercase());
        } else {
            out.push(c);
        }
    }
    out
}

impl Problem {
    /// A stable identifier of the problem, e.g. `not_positive`.
    pub fn kind(&self) -> String {
        variant_kind(&format!("{self:?}"))
    }
}

impl GeometryError {
    /// A stable identifier, e.g. `geometry.moments_cross`.
    pub fn kind(&self) -> String {
        format!("geometry.{}", variant_kind(&format!("{self:?}")))
    }
}

impl Error {
    /// A stable identifier of the kind of error, for scripts and tests: `body.read`,
    /// `body.syntax` (TOML syntax, unknown or missing fields, wrong types),
    /// `body.invalid.<problem>` (with the field in the message), `geometry.<what>`,
    /// `theory.<what>`, `experiment.<what>`, `full.<what>`, `reduced.<what>`, `output.<what>`.
    pub fn kind(&self) -> String {
        match self {
            Error::Body(BodyError::Read { .. }) => "body.read".to_owned(),
            Error::Body(BodyError::Syntax { .. }) => "body.syntax".to_owned(),
            Error::Body(BodyError::Invalid { error, .. }) => {
                format!("body.invalid.{}", error.problem.kind())
            }
            Error::Body(BodyError::Geometry { error, .. }) | Error::Geometry(error) => error.kind(),
            Error::Theory(TheoryError::Geometry(g)) => g.kind(),
            Error::Theory(t) => format!("theory.{}", variant_kind(&format!("{t:?}"))),
            Error::Output(o) => format!("output.{}", variant_kind(&format!("{o:?}"))),
            Error::Experiment(e) => format!("experiment.{}", variant_kind(&format!("{e:?}"))),
            Error::Full(crate::full::FullError::Geometry(g)) => g.kind(),
            Error::Full(f) => format!("full.{}", variant_kind(&format!("{f:?}"))),
            Error::Reduced(r) => format!("reduced.{}", variant_kind(&format!("{r:?}"))),
        }
    }
}
