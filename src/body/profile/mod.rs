//! Prescribed-motion profiles p(τ) of slow time, with exact first and second derivatives.
//!
//! # Model
//!
//! A moving part of the body (a point mass sliding along a path, a rotor spinning up, …)
//! follows a *prescribed* scalar coordinate p(τ). The argument τ = εt is the **slow time**
//! (t the fast time, ε ≪ 1 the slowness parameter, a pure number), so a profile changes by
//! O(1) over τ = O(1). The value carries whatever unit the owning coordinate has; the
//! derivatives [`Sample::d1`] = dp/dτ and [`Sample::d2`] = d²p/dτ² are taken **with respect
//! to τ** (not t): a caller wanting dp/dt multiplies by ε, and d²p/dt² by ε².
//!
//! Every profile is evaluated by [`Profile::sample`], which returns the value and both
//! derivatives from closed-form expressions (no finite differences), and never panics.
//!
//! # Kinds
//!
//! In the ramp kinds x = (τ − start)/(end − start) clamped to \[0, 1\] and Δ = to − from.
//! The smoothness class is the number of continuous derivatives on the whole real line
//! (∞ = analytic), see [`Profile::smoothness`].
//!
//! | `kind` | fields (TOML) | p(τ) | class |
//! |---|---|---|---|
//! | `constant` | `value` | value | C^∞ |
//! | `linear` | `value`, `rate` | value + rate·τ | C^∞ |
//! | `smoothstep` | `from`, `to`, `start`, `end` | from + Δ·(3x² − 2x³) | C¹ (d2 jumps at start, end) |
//! | `smootherstep` | `from`, `to`, `start`, `end` | from + Δ·(6x⁵ − 15x⁴ + 10x³) | C² (d3 jumps at start, end) |
//! | `cosine_ramp` | `from`, `to`, `start`, `end` | from + Δ·(1 − cos πx)/2 | C¹ (d2 jumps at start, end) |
//! | `sine` | `mean` (default 0), `amplitude`, `period`, `phase` (radians, default 0) | mean + amplitude·sin(2πτ/period + phase) | C^∞ |
//! | `tanh` | `from`, `to`, `center`, `width` | from + Δ·(1 + tanh((τ − center)/width))/2 | C^∞ |
//! | `spline` | `tau` (knots), `value`, `boundary` | cubic interpolating spline through (tau\[i\], value\[i\]) | C² (d3 jumps at interior knots); C^∞ with 2 knots |
//!
//! Example (a body file would hold such tables at dotted paths like `point_mass[0].path.s`):
//!
//! ```toml
//! s = { kind = "smootherstep", from = 0.0, to = 1.5, start = 0.0, end = 2.0 }
//! w = { kind = "sine", amplitude = 0.1, period = 3.0 }            # mean = 0, phase = 0
//! r = { kind = "spline", tau = [0, 1, 2], value = [0, 1, 0] }     # natural boundary
//! q = { kind = "spline", tau = [0, 1, 2], value = [0, 1, 0],
//!       boundary = { kind = "clamped", start_slope = 0.0, end_slope = 0.0 } }
//! ```
//!
//! Unknown fields and unknown kinds are rejected at deserialisation.
//!
//! ## Conventions
//!
//! * **Breakpoints.** At a τ where a piecewise profile switches formula (ramp `start`/`end`,
//!   interior spline knots), [`Profile::sample`] returns the one-sided derivatives **from the
//!   right** (τ → τ₀⁺). E.g. smoothstep at τ = start gives d2 = 6Δ/(end − start)², and at
//!   τ = end gives d1 = d2 = 0. Values are continuous, so only derivatives are affected.
//! * **Spline boundary.** `natural` sets p'' = 0 at both end knots (the default when
//!   `boundary` is omitted); `clamped` prescribes p' at the end knots (`start_slope`,
//!   `end_slope`).
//! * **Spline extrapolation.** Outside \[tau₀, tau_n\] the spline is continued by the cubic
//!   polynomial of its end piece (so it stays C^∞ there and the end knots are not
//!   breakpoints). [`Profile::validate`] rejects a spline whose knots do not cover
//!   \[0, horizon\], so extrapolation only happens when a caller samples outside the horizon.
//! * **Spline construction.** The spline moments (second derivatives at the knots) are
//!   obtained once, when the spline is built (from TOML through [`Spline::new`]), by solving
//!   the tridiagonal system with the Thomas algorithm (the matrix is strictly diagonally
//!   dominant, so no pivoting is needed). Structural errors (fewer than 2 knots, length
//!   mismatch, non-increasing or non-finite knots) therefore surface at deserialisation as a
//!   [`SplineError`] message; the horizon check happens in [`Profile::validate`].
//!
//! ## Files
//!
//! This file holds [`Profile`], [`Sample`], [`ProfileError`] and the dispatch over the kinds;
//! the formulas of each family are in their own file: `ramp.rs` (smoothstep, smootherstep,
//! cosine_ramp), `sine.rs`, `tanh.rs` and `spline.rs` ([`Spline`], its boundary and errors).
//!
//! ## References
//!
//! None needed beyond the formulas above; the spline is the textbook cubic interpolating
//! spline written in terms of its moments.

mod ramp;
mod sine;
mod spline;
mod tanh;

pub use spline::{Spline, SplineBoundary, SplineError};

use ramp::{ramp, RampShape};
use serde::{Deserialize, Serialize};
use sine::sine;
use tanh::tanh;

/// Value and exact τ-derivatives of a profile at one τ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// p(τ).
    pub value: f64,
    /// dp/dτ.
    pub d1: f64,
    /// d²p/dτ².
    pub d2: f64,
}

/// A prescribed profile p(τ) of slow time τ; see the [module docs](self) for the formulas.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Profile {
    /// p = value.
    Constant {
        /// The constant value.
        value: f64,
    },
    /// p = value + rate·τ.
    Linear {
        /// Value at τ = 0.
        value: f64,
        /// dp/dτ.
        rate: f64,
    },
    /// Cubic ramp from + (to − from)(3x² − 2x³), x = (τ − start)/(end − start) clamped; C¹.
    Smoothstep {
        /// Value for τ ≤ start.
        from: f64,
        /// Value for τ ≥ end.
        to: f64,
        /// Start of the ramp.
        start: f64,
        /// End of the ramp (must exceed `start`).
        end: f64,
    },
    /// Quintic ramp from + (to − from)(6x⁵ − 15x⁴ + 10x³), x clamped; C².
    Smootherstep {
        /// Value for τ ≤ start.
        from: f64,
        /// Value for τ ≥ end.
        to: f64,
        /// Start of the ramp.
        start: f64,
        /// End of the ramp (must exceed `start`).
        end: f64,
    },
    /// Half-cosine ramp from + (to − from)(1 − cos πx)/2, x clamped; C¹.
    CosineRamp {
        /// Value for τ ≤ start.
        from: f64,
        /// Value for τ ≥ end.
        to: f64,
        /// Start of the ramp.
        start: f64,
        /// End of the ramp (must exceed `start`).
        end: f64,
    },
    /// p = mean + amplitude·sin(2πτ/period + phase).
    Sine {
        /// Mean value (default 0).
        #[serde(default)]
        mean: f64,
        /// Amplitude.
        amplitude: f64,
        /// Period in τ (must be positive).
        period: f64,
        /// Phase in radians (default 0).
        #[serde(default)]
        phase: f64,
    },
    /// p = from + (to − from)(1 + tanh((τ − center)/width))/2.
    Tanh {
        /// Limit as τ → −∞.
        from: f64,
        /// Limit as τ → +∞.
        to: f64,
        /// τ of the midpoint.
        center: f64,
        /// Width in τ (must be positive).
        width: f64,
    },
    /// Cubic interpolating spline through knots; see [`Spline`].
    Spline(Spline),
    /// A polynomial of another profile: p = Σ c_k·q(τ)^k, k = 0, 1, …, with q = `of`. How a
    /// coupled joint follows its master (an MJCF joint equality's `polycoef`, a URDF mimic's
    /// offset and multiplier).
    Polynomial {
        /// c_0, c_1, … (at least one).
        coefficients: Vec<f64>,
        /// q(τ).
        of: Box<Profile>,
    },
    /// A weighted sum of profiles: p = Σ wₖ·pₖ(τ). How a ball joint's rotation vector, given in
    /// a turned body's frame, reads in the link's axes.
    Sum {
        /// The terms (at least one).
        terms: Vec<Term>,
    },
}

/// A term of a [`Profile::Sum`].
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Term {
    /// wₖ.
    pub weight: f64,
    /// pₖ.
    pub profile: Profile,
}

/// Smoothness class returned by [`Profile::smoothness`] for analytic (C^∞) profiles.
pub const C_INF: u8 = u8::MAX;

impl Profile {
    /// Smoothness class of analytic profiles (same as the module-level [`C_INF`]).
    pub const C_INF: u8 = C_INF;

    /// The profile multiplied by `k` (every profile kind is linear in its values).
    pub fn scaled(&self, k: f64) -> Profile {
        match self {
            Profile::Constant { value } => Profile::Constant { value: k * value },
            Profile::Linear { value, rate } => Profile::Linear {
                value: k * value,
                rate: k * rate,
            },
            Profile::Smoothstep {
                from,
                to,
                start,
                end,
            } => Profile::Smoothstep {
                from: k * from,
                to: k * to,
                start: *start,
                end: *end,
            },
            Profile::Smootherstep {
                from,
                to,
                start,
                end,
            } => Profile::Smootherstep {
                from: k * from,
                to: k * to,
                start: *start,
                end: *end,
            },
            Profile::CosineRamp {
                from,
                to,
                start,
                end,
            } => Profile::CosineRamp {
                from: k * from,
                to: k * to,
                start: *start,
                end: *end,
            },
            Profile::Sine {
                mean,
                amplitude,
                period,
                phase,
            } => Profile::Sine {
                mean: k * mean,
                amplitude: k * amplitude,
                period: *period,
                phase: *phase,
            },
            Profile::Tanh {
                from,
                to,
                center,
                width,
            } => Profile::Tanh {
                from: k * from,
                to: k * to,
                center: *center,
                width: *width,
            },
            Profile::Spline(sp) => Profile::Spline(sp.scaled(k)),
            Profile::Polynomial { coefficients, of } => Profile::Polynomial {
                coefficients: coefficients.iter().map(|c| k * c).collect(),
                of: of.clone(),
            },
            Profile::Sum { terms } => Profile::Sum {
                terms: terms
                    .iter()
                    .map(|t| Term {
                        weight: k * t.weight,
                        profile: t.profile.clone(),
                    })
                    .collect(),
            },
        }
    }

    /// Value and exact first and second τ-derivatives at `tau`.
    ///
    /// Never panics. At a breakpoint the derivatives are the one-sided limits from the
    /// right. Non-finite input gives the limit where one exists (e.g. a ramp at τ = +∞ is
    /// `to`) and NaN otherwise.
    pub fn sample(&self, tau: f64) -> Sample {
        match *self {
            Profile::Constant { value } => Sample {
                value,
                d1: 0.0,
                d2: 0.0,
            },
            Profile::Linear { value, rate } => Sample {
                value: value + rate * tau,
                d1: rate,
                d2: 0.0,
            },
            Profile::Smoothstep {
                from,
                to,
                start,
                end,
            } => ramp(RampShape::Cubic, from, to, start, end, tau),
            Profile::Smootherstep {
                from,
                to,
                start,
                end,
            } => ramp(RampShape::Quintic, from, to, start, end, tau),
            Profile::CosineRamp {
                from,
                to,
                start,
                end,
            } => ramp(RampShape::Cosine, from, to, start, end, tau),
            Profile::Sine {
                mean,
                amplitude,
                period,
                phase,
            } => sine(mean, amplitude, period, phase, tau),
            Profile::Tanh {
                from,
                to,
                center,
                width,
            } => tanh(from, to, center, width, tau),
            Profile::Spline(ref spline) => spline.sample(tau),
            Profile::Polynomial {
                ref coefficients,
                ref of,
            } => polynomial(coefficients, of.sample(tau)),
            Profile::Sum { ref terms } => terms.iter().fold(
                Sample {
                    value: 0.0,
                    d1: 0.0,
                    d2: 0.0,
                },
                |acc, t| {
                    let s = t.profile.sample(tau);
                    Sample {
                        value: acc.value + t.weight * s.value,
                        d1: acc.d1 + t.weight * s.d1,
                        d2: acc.d2 + t.weight * s.d2,
                    }
                },
            ),
        }
    }

    /// p(τ), i.e. `self.sample(tau).value`.
    pub fn value(&self, tau: f64) -> f64 {
        self.sample(tau).value
    }

    /// Checks the parameters for use on τ ∈ \[0, `horizon`\].
    ///
    /// `field` is the dotted path of this profile in the body file (e.g.
    /// `"point_mass[0].path.s"`); it is copied into the error. Checks, in order: `horizon`
    /// finite and ≥ 0; every parameter finite; ramp `end > start`; sine `period > 0`; tanh
    /// `width > 0`; spline knots covering \[0, horizon\] (its other invariants were enforced
    /// when it was built, see [`Spline::new`]).
    pub fn validate(&self, field: &str, horizon: f64) -> Result<(), ProfileError> {
        if !(horizon.is_finite() && horizon >= 0.0) {
            return Err(ProfileError::InvalidHorizon {
                field: field.to_owned(),
                horizon,
            });
        }
        for (what, value) in self.scalar_parameters() {
            if !value.is_finite() {
                return Err(ProfileError::NonFinite {
                    field: field.to_owned(),
                    what,
                    value,
                });
            }
        }
        let positive = |what: &'static str, value: f64| {
            if value > 0.0 {
                Ok(())
            } else {
                Err(ProfileError::NonPositive {
                    field: field.to_owned(),
                    what,
                    value,
                })
            }
        };
        match *self {
            Profile::Constant { .. } | Profile::Linear { .. } => Ok(()),
            Profile::Smoothstep { start, end, .. }
            | Profile::Smootherstep { start, end, .. }
            | Profile::CosineRamp { start, end, .. } => {
                if end > start {
                    Ok(())
                } else {
                    Err(ProfileError::EmptyRamp {
                        field: field.to_owned(),
                        start,
                        end,
                    })
                }
            }
            Profile::Sine { period, .. } => positive("period", period),
            Profile::Tanh { width, .. } => positive("width", width),
            Profile::Polynomial {
                ref coefficients,
                ref of,
            } => {
                if coefficients.is_empty() {
                    return Err(ProfileError::NoCoefficients {
                        field: field.to_owned(),
                    });
                }
                of.validate(&format!("{field}.of"), horizon)
            }
            Profile::Sum { ref terms } => {
                if terms.is_empty() {
                    return Err(ProfileError::NoCoefficients {
                        field: field.to_owned(),
                    });
                }
                for (k, t) in terms.iter().enumerate() {
                    if !t.weight.is_finite() {
                        return Err(ProfileError::NonFinite {
                            field: field.to_owned(),
                            what: "weight",
                            value: t.weight,
                        });
                    }
                    t.profile
                        .validate(&format!("{field}.terms[{k}]"), horizon)?;
                }
                Ok(())
            }
            Profile::Spline(ref spline) => {
                let first = spline.tau()[0];
                let last = spline.tau()[spline.tau().len() - 1];
                if first <= 0.0 && last >= horizon {
                    Ok(())
                } else {
                    Err(ProfileError::SplineNotCovering {
                        field: field.to_owned(),
                        first,
                        last,
                        horizon,
                    })
                }
            }
        }
    }

    /// The profile's own numbers by name, in the order [`Profile::validate`] checks them
    /// (none for a sum, whose terms are checked one by one, or a spline, checked when built).
    fn scalar_parameters(&self) -> Vec<(&'static str, f64)> {
        match *self {
            Profile::Constant { value } => vec![("value", value)],
            Profile::Linear { value, rate } => vec![("value", value), ("rate", rate)],
            Profile::Smoothstep {
                from,
                to,
                start,
                end,
            }
            | Profile::Smootherstep {
                from,
                to,
                start,
                end,
            }
            | Profile::CosineRamp {
                from,
                to,
                start,
                end,
            } => vec![("from", from), ("to", to), ("start", start), ("end", end)],
            Profile::Sine {
                mean,
                amplitude,
                period,
                phase,
            } => vec![
                ("mean", mean),
                ("amplitude", amplitude),
                ("period", period),
                ("phase", phase),
            ],
            Profile::Tanh {
                from,
                to,
                center,
                width,
            } => vec![
                ("from", from),
                ("to", to),
                ("center", center),
                ("width", width),
            ],
            Profile::Polynomial {
                ref coefficients, ..
            } => coefficients.iter().map(|&c| ("coefficients", c)).collect(),
            Profile::Sum { .. } | Profile::Spline(_) => Vec::new(),
        }
    }

    /// Smoothness class: the number of continuous τ-derivatives on the whole real line,
    /// [`C_INF`] (= `u8::MAX`) for analytic profiles.
    ///
    /// smoothstep and cosine_ramp: 1; smootherstep: 2; spline: 2 (C^∞ if it has only 2
    /// knots, i.e. a single cubic); constant, linear, sine, tanh: [`C_INF`]. This is the
    /// class of the formula, so it is a lower bound on any interval: on an interval holding
    /// none of [`Profile::breakpoints`] every profile is C^∞. Parameter values that make a
    /// jump vanish (e.g. `from == to`) are not detected.
    pub fn smoothness(&self) -> u8 {
        match self {
            Profile::Constant { .. }
            | Profile::Linear { .. }
            | Profile::Sine { .. }
            | Profile::Tanh { .. } => C_INF,
            Profile::Smoothstep { .. } | Profile::CosineRamp { .. } => 1,
            Profile::Smootherstep { .. } => 2,
            Profile::Spline(spline) => {
                if spline.tau().len() > 2 {
                    2
                } else {
                    C_INF
                }
            }
            Profile::Polynomial { of, .. } => of.smoothness(),
            Profile::Sum { terms } => terms
                .iter()
                .map(|t| t.profile.smoothness())
                .min()
                .unwrap_or(C_INF),
        }
    }

    /// The shortest time scale of the profile in τ (ramp duration, tanh width, sine period,
    /// smallest spline knot spacing), or `None` for constant and linear profiles.
    pub fn time_scale(&self) -> Option<f64> {
        match self {
            Profile::Constant { .. } | Profile::Linear { .. } => None,
            Profile::Smoothstep { start, end, .. }
            | Profile::Smootherstep { start, end, .. }
            | Profile::CosineRamp { start, end, .. } => Some(end - start),
            Profile::Sine { period, .. } => Some(*period),
            Profile::Tanh { width, .. } => Some(*width),
            Profile::Spline(spline) => spline
                .tau()
                .windows(2)
                .map(|w| w[1] - w[0])
                .reduce(f64::min),
            Profile::Polynomial { of, .. } => of.time_scale(),
            Profile::Sum { terms } => terms
                .iter()
                .filter_map(|t| t.profile.time_scale())
                .reduce(f64::min),
        }
    }

    /// The τ ∈ \[0, `horizon`\] (closed) where the profile switches formula, sorted
    /// ascending, without duplicates.
    ///
    /// At these points the derivative of order [`Profile::smoothness`]` + 1` jumps: d2 for
    /// smoothstep and cosine_ramp (`start`, `end`), d3 for smootherstep (`start`, `end`)
    /// and for a spline (its interior knots; the end knots are not breakpoints because the
    /// end pieces are extrapolated). Empty for analytic kinds. A caller that only cares
    /// about jumps of d1 or d2 keeps these when `smoothness() < 2`.
    pub fn breakpoints(&self, horizon: f64) -> Vec<f64> {
        let inside = |t: &f64| (0.0..=horizon).contains(t);
        match self {
            Profile::Constant { .. }
            | Profile::Linear { .. }
            | Profile::Sine { .. }
            | Profile::Tanh { .. } => Vec::new(),
            Profile::Smoothstep { start, end, .. }
            | Profile::Smootherstep { start, end, .. }
            | Profile::CosineRamp { start, end, .. } => {
                let mut points: Vec<f64> = [*start, *end].into_iter().filter(inside).collect();
                points.dedup();
                points
            }
            Profile::Spline(spline) => {
                let n = spline.tau().len();
                spline.tau()[1..n - 1]
                    .iter()
                    .copied()
                    .filter(inside)
                    .collect()
            }
            Profile::Polynomial { of, .. } => of.breakpoints(horizon),
            Profile::Sum { terms } => {
                let mut points: Vec<f64> = terms
                    .iter()
                    .flat_map(|t| t.profile.breakpoints(horizon))
                    .collect();
                points.sort_by(f64::total_cmp);
                points.dedup();
                points
            }
        }
    }
}

/// Σ c_k q^k with its first two τ-derivatives, from q's sample (Horner's scheme on the
/// polynomial and its first two derivatives in q; then the chain rule).
fn polynomial(c: &[f64], q: Sample) -> Sample {
    let (mut p, mut dp, mut ddp) = (0.0, 0.0, 0.0);
    for &ck in c.iter().rev() {
        ddp = ddp * q.value + 2.0 * dp;
        dp = dp * q.value + p;
        p = p * q.value + ck;
    }
    Sample {
        value: p,
        d1: dp * q.d1,
        d2: ddp * q.d1 * q.d1 + dp * q.d2,
    }
}

/// A profile whose parameters are unusable, found by [`Profile::validate`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ProfileError {
    /// A polynomial without coefficients, a sum without terms.
    #[error("{field}: a polynomial needs at least one coefficient, a sum one term")]
    NoCoefficients {
        /// Dotted path of the profile.
        field: String,
    },
    /// A parameter is NaN or infinite.
    #[error("{field}: {what} = {value} is not finite")]
    NonFinite {
        /// Dotted path of the profile.
        field: String,
        /// Parameter name.
        what: &'static str,
        /// The parameter's value.
        value: f64,
    },
    /// A ramp with `end <= start`.
    #[error("{field}: ramp end = {end} must be greater than start = {start}")]
    EmptyRamp {
        /// Dotted path of the profile.
        field: String,
        /// `start`.
        start: f64,
        /// `end`.
        end: f64,
    },
    /// A sine `period` or tanh `width` that is zero or negative.
    #[error("{field}: {what} = {value} must be positive")]
    NonPositive {
        /// Dotted path of the profile.
        field: String,
        /// Parameter name (`"period"` or `"width"`).
        what: &'static str,
        /// The parameter's value.
        value: f64,
    },
    /// Spline knots that do not contain \[0, horizon\].
    #[error(
        "{field}: spline knots span [{first}, {last}], which does not cover [0, horizon = {horizon}]"
    )]
    SplineNotCovering {
        /// Dotted path of the profile.
        field: String,
        /// First knot `tau[0]`.
        first: f64,
        /// Last knot.
        last: f64,
        /// The horizon.
        horizon: f64,
    },
    /// A spline that cannot be built (see [`SplineError::at`]).
    #[error("{field}: {source}")]
    Spline {
        /// Dotted path of the profile.
        field: String,
        /// What is wrong with the knots.
        source: SplineError,
    },
    /// The `horizon` passed to [`Profile::validate`] is negative or not finite.
    #[error("{field}: horizon = {horizon} must be finite and non-negative")]
    InvalidHorizon {
        /// Dotted path of the profile.
        field: String,
        /// The horizon.
        horizon: f64,
    },
}

impl ProfileError {
    /// Dotted path of the profile in the body file.
    pub fn field(&self) -> &str {
        match self {
            ProfileError::NonFinite { field, .. }
            | ProfileError::EmptyRamp { field, .. }
            | ProfileError::NonPositive { field, .. }
            | ProfileError::SplineNotCovering { field, .. }
            | ProfileError::Spline { field, .. }
            | ProfileError::InvalidHorizon { field, .. }
            | ProfileError::NoCoefficients { field } => field,
        }
    }
}
