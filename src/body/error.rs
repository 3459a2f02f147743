//! Errors of reading and validating a body file: which file, which field, what value, and
//! what is wrong with it.

use super::profile::ProfileError;
use std::fmt;
use std::path::PathBuf;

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
    /// No start on the line crosses at the τ asked for.
    #[error("no start can be placed there: {0}")]
    NoStart(String),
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
    #[error("needs `shape` and `density`, or `mass_properties`")]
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
    /// Two links with one name, or a link named as the base.
    #[error("is the name of another link or of the base: link names are unique and not `base`")]
    DuplicateName,
    /// A parent that is neither the base nor a link.
    #[error("names no link (known: {known})")]
    UnknownParent {
        /// `base` and the links' names.
        known: String,
    },
    /// Links whose parents lead back to themselves.
    #[error("closes a loop of parents ({cycle}): the links must form a tree on the base")]
    Cycle {
        /// The loop, `a → b → a`.
        cycle: String,
    },
    /// A model file and a base or abstract section.
    #[error("the [model] gives the base (its root): remove this section")]
    ModelAndBase,
    /// An abstract body with a table and moments too.
    #[error("give either `table` or `a`, `b`, `c`, `f`, not both")]
    TableAndMoments,
    /// An abstract body without its moments (and without a table).
    #[error("an abstract body needs `a`, `b`, `c` and `f`, or a `table`")]
    NoMoments,
    /// A field that does not apply beside another one given.
    #[error("{0}")]
    NotApplicable(&'static str),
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
        // A number to at most 7 significant digits (f64's Display writes 1e300 with 301
        // digits), any other value elided when long.
        let text = value.to_string();
        let value = match text.parse::<f64>() {
            Ok(x) => crate::text::short(x),
            Err(_) => crate::text::elide(&text),
        };
        Self {
            field: field.into(),
            value,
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
    /// A file the body file names (an inertia table, a URDF or MJCF model) with a bad element,
    /// row or value: the file, the line, the element and what is wrong.
    #[error("{}{}: {element}: {message}", path.display(), line.map(|l| format!(":{l}")).unwrap_or_default())]
    External {
        /// The file named by the body file.
        path: PathBuf,
        /// The line in it (1-based), where known.
        line: Option<u64>,
        /// The element, column or joint at fault.
        element: String,
        /// What is wrong.
        message: String,
        /// A stable identifier (`body.table.unsorted`, `body.model.unknown_joint`, …).
        kind: String,
    },
}

impl Problem {
    /// A stable identifier of the problem, e.g. `not_positive`.
    pub fn kind(&self) -> &'static str {
        match self {
            Problem::NotFinite => "not_finite",
            Problem::NotPositive => "not_positive",
            Problem::OutOfRange(_) => "out_of_range",
            Problem::NoStart(_) => "no_start",
            Problem::ZeroDirection => "zero_direction",
            Problem::NoBody => "no_body",
            Problem::TwoBodies => "two_bodies",
            Problem::PartsOnAbstract => "parts_on_abstract",
            Problem::NoMass => "no_mass",
            Problem::TwoMasses => "two_masses",
            Problem::NotAnInertia => "not_an_inertia",
            Problem::TooFast { .. } => "too_fast",
            Problem::BadName => "bad_name",
            Problem::DuplicateName => "duplicate_name",
            Problem::UnknownParent { .. } => "unknown_parent",
            Problem::Cycle { .. } => "cycle",
            Problem::ModelAndBase => "model_and_base",
            Problem::TableAndMoments => "table_and_moments",
            Problem::NoMoments => "no_moments",
            Problem::NotApplicable(_) => "not_applicable",
            Problem::Profile(_) => "profile",
        }
    }
}

impl BodyError {
    /// A stable identifier: `body.read`, `body.syntax` (TOML syntax, unknown or missing
    /// fields, wrong types) or `body.invalid.<problem>` (the field is in the message).
    pub fn kind(&self) -> String {
        match self {
            BodyError::Read { .. } => "body.read".to_owned(),
            BodyError::Syntax { .. } => "body.syntax".to_owned(),
            BodyError::Invalid { error, .. } => format!("body.invalid.{}", error.problem.kind()),
            BodyError::External { kind, .. } => kind.clone(),
        }
    }
}
