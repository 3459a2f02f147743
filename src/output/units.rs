//! Units of the columns of our tables: every row type names the unit of each of its columns
//! ([`Row`]), and the provenance sidecar lists them.
//!
//! M, L and T are the body file's units of mass, length and time (SI when the body file is in
//! SI); ε is a pure number, so the slow time τ = εt is in T as well.

use serde::Serialize;

/// A row type of a table the tool writes: its columns (by serde) and the unit of each.
pub trait Row: Serialize {
    /// `(column, unit)` for every column, in the order of the CSV header.
    const UNITS: &'static [(&'static str, &'static str)];

    /// The unit of `column`, or `None` for a column this row type does not have.
    fn unit(column: &str) -> Option<&'static str> {
        Self::UNITS
            .iter()
            .find(|(c, _)| *c == column)
            .map(|(_, u)| *u)
    }
}

/// Time t.
pub const TIME: &str = "T";
/// Slow time τ = εt.
pub const SLOW_TIME: &str = "T (slow time τ = εt)";
/// A slow time in units of ε (an offset of the overturn time τ, divided by ε).
pub const SLOW_TIME_IN_EPS: &str = "T (a slow-time offset Δτ over ε, i.e. in fast time)";
/// Angular momentum, the action and the areas S, S̃ of the phase portrait.
pub const ANGULAR_MOMENTUM: &str = "M·L²/T";
/// Energy.
pub const ENERGY: &str = "M·L²/T²";
/// Θ = ½ dS/dτ and ρ = f₂G.
pub const THETA_RHO: &str = "M·L²/T² (Θ = ½ dS/dτ, ρ = f₂G)";
/// Moments of inertia.
pub const MOMENT_OF_INERTIA: &str = "M·L²";
/// The internal angular momentum of the moving parts over ε (their momentum per unit rate of τ).
pub const INTERNAL_MOMENTUM: &str = "M·L²/T (internal angular momentum over ε)";
/// A rate (the components of f).
pub const RATE: &str = "1/T";
/// An angle.
pub const ANGLE: &str = "rad";
/// The radius δ of the start disc.
pub const DISC_RADIUS: &str =
    "rad in l, M·L²/T in L (radius of the start disc in the (l, L) plane)";
/// An integrator's step or relative tolerance.
pub const STEP_OR_TOLERANCE: &str = "T for a fixed step, dimensionless for a relative tolerance";
/// A length.
pub const LENGTH: &str = "L";
/// A relative difference or drift.
pub const RELATIVE: &str = "dimensionless (relative)";
/// A probability or a fraction.
pub const PROBABILITY: &str = "dimensionless (probability)";
/// A z-score.
pub const STANDARD_ERRORS: &str = "dimensionless (standard errors)";
/// A pure number.
pub const DIMENSIONLESS: &str = "dimensionless";
/// A count.
pub const COUNT: &str = "count";
/// A label.
pub const LABEL: &str = "label";
/// The random seed.
pub const SEED: &str = "label (the random seed)";
/// A column holding values of several quantities (the dt study).
pub const OF_THE_QUANTITY: &str = "the unit of the row's quantity";
/// Wall-clock seconds.
pub const WALL_CLOCK: &str = "s (wall clock)";
