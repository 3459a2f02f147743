//! Prescribed-motion profiles p(τ) of slow time, with exact first and second derivatives.
//!
//! # Model
//!
//! A moving part of the body (a point mass sliding along a path, a rotor spinning up, …)
//! follows a *prescribed* scalar coordinate p(τ). The argument τ = εt is the dimensionless
//! **slow time** (t the fast time, ε ≪ 1 the slowness parameter), so a profile changes by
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
//! ## References
//!
//! None needed beyond the formulas above; the spline is the textbook cubic interpolating
//! spline written in terms of its moments.

use serde::{Deserialize, Serialize};
use std::f64::consts::{PI, TAU};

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
            } => {
                let omega = TAU / period;
                let (s, c) = (omega * tau + phase).sin_cos();
                Sample {
                    value: mean + amplitude * s,
                    d1: amplitude * omega * c,
                    d2: -amplitude * omega * omega * s,
                }
            }
            Profile::Tanh {
                from,
                to,
                center,
                width,
            } => {
                let u = (tau - center) / width;
                // e = exp(−2|u|) ∈ (0, 1]: no overflow and no cancellation for any u.
                let e = (-2.0 * u.abs()).exp();
                // σ = (1 + tanh u)/2 = 1/(1 + exp(−2u)), written so it never cancels.
                let sigma = if u >= 0.0 {
                    1.0 / (1.0 + e)
                } else {
                    e / (1.0 + e)
                };
                // sech² u = 4e/(1 + e)², accurate where 1 − tanh² would cancel.
                let sech2 = 4.0 * e / ((1.0 + e) * (1.0 + e));
                let delta = to - from;
                Sample {
                    value: from + delta * sigma,
                    d1: delta * sech2 / (2.0 * width),
                    d2: -delta * u.tanh() * sech2 / (width * width),
                }
            }
            Profile::Spline(ref spline) => spline.sample(tau),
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
        let finite = |what: &'static str, value: f64| {
            if value.is_finite() {
                Ok(())
            } else {
                Err(ProfileError::NonFinite {
                    field: field.to_owned(),
                    what,
                    value,
                })
            }
        };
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
            Profile::Constant { value } => finite("value", value),
            Profile::Linear { value, rate } => {
                finite("value", value)?;
                finite("rate", rate)
            }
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
            } => {
                finite("from", from)?;
                finite("to", to)?;
                finite("start", start)?;
                finite("end", end)?;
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
            Profile::Sine {
                mean,
                amplitude,
                period,
                phase,
            } => {
                finite("mean", mean)?;
                finite("amplitude", amplitude)?;
                finite("period", period)?;
                finite("phase", phase)?;
                positive("period", period)
            }
            Profile::Tanh {
                from,
                to,
                center,
                width,
            } => {
                finite("from", from)?;
                finite("to", to)?;
                finite("center", center)?;
                finite("width", width)?;
                positive("width", width)
            }
            Profile::Spline(ref spline) => {
                let first = spline.tau[0];
                let last = spline.tau[spline.tau.len() - 1];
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
                if spline.tau.len() > 2 {
                    2
                } else {
                    C_INF
                }
            }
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
            Profile::Spline(spline) => spline.tau.windows(2).map(|w| w[1] - w[0]).reduce(f64::min),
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
                let n = spline.tau.len();
                spline.tau[1..n - 1]
                    .iter()
                    .copied()
                    .filter(inside)
                    .collect()
            }
        }
    }
}

/// Which polynomial or trigonometric shape a ramp uses.
#[derive(Clone, Copy)]
enum RampShape {
    Cubic,
    Quintic,
    Cosine,
}

/// Shared evaluation of the three ramps; right-continuous derivatives at start and end.
fn ramp(shape: RampShape, from: f64, to: f64, start: f64, end: f64, tau: f64) -> Sample {
    if tau < start {
        return Sample {
            value: from,
            d1: 0.0,
            d2: 0.0,
        };
    }
    if tau >= end {
        return Sample {
            value: to,
            d1: 0.0,
            d2: 0.0,
        };
    }
    if tau.is_nan() {
        return Sample {
            value: f64::NAN,
            d1: f64::NAN,
            d2: f64::NAN,
        };
    }
    // start ≤ τ < end here, so x ∈ [0, 1] (rounding cannot push it outside).
    let length = end - start;
    let x = (tau - start) / length;
    // (s, ds/dx, d²s/dx²) of the unit shape s: [0, 1] → [0, 1].
    let (s, s1, s2) = match shape {
        RampShape::Cubic => (x * x * (3.0 - 2.0 * x), 6.0 * x * (1.0 - x), 6.0 - 12.0 * x),
        RampShape::Quintic => {
            let y = 1.0 - x;
            (
                x * x * x * (x * (6.0 * x - 15.0) + 10.0),
                30.0 * x * x * y * y,
                60.0 * x * y * (1.0 - 2.0 * x),
            )
        }
        RampShape::Cosine => {
            let (sn, cs) = (PI * x).sin_cos();
            (0.5 * (1.0 - cs), 0.5 * PI * sn, 0.5 * PI * PI * cs)
        }
    };
    let delta = to - from;
    Sample {
        value: from + delta * s,
        d1: delta * s1 / length,
        d2: delta * s2 / (length * length),
    }
}

/// End conditions of a cubic [`Spline`].
///
/// In TOML: `boundary = { kind = "natural" }` (the default when `boundary` is omitted) or
/// `boundary = { kind = "clamped", start_slope = 0.0, end_slope = 1.0 }`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Deserialize, Serialize)]
#[serde(from = "BoundarySpec", into = "BoundarySpec")]
pub enum SplineBoundary {
    /// p'' = 0 at the first and last knot.
    #[default]
    Natural,
    /// p' prescribed at the first and last knot.
    Clamped {
        /// dp/dτ at the first knot.
        start_slope: f64,
        /// dp/dτ at the last knot.
        end_slope: f64,
    },
}

/// Serde mirror of [`SplineBoundary`]: `Natural {}` is a struct variant so that
/// `deny_unknown_fields` also rejects extra keys next to `kind = "natural"`.
#[derive(Deserialize, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
enum BoundarySpec {
    Natural {},
    Clamped { start_slope: f64, end_slope: f64 },
}

impl From<BoundarySpec> for SplineBoundary {
    fn from(spec: BoundarySpec) -> Self {
        match spec {
            BoundarySpec::Natural {} => SplineBoundary::Natural,
            BoundarySpec::Clamped {
                start_slope,
                end_slope,
            } => SplineBoundary::Clamped {
                start_slope,
                end_slope,
            },
        }
    }
}

impl From<SplineBoundary> for BoundarySpec {
    fn from(boundary: SplineBoundary) -> Self {
        match boundary {
            SplineBoundary::Natural => BoundarySpec::Natural {},
            SplineBoundary::Clamped {
                start_slope,
                end_slope,
            } => BoundarySpec::Clamped {
                start_slope,
                end_slope,
            },
        }
    }
}

/// TOML/serde form of a [`Spline`]: the data only.
#[derive(Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct SplineSpec {
    tau: Vec<f64>,
    value: Vec<f64>,
    #[serde(default)]
    boundary: SplineBoundary,
}

/// A cubic interpolating spline with its moments precomputed.
///
/// Invariants (enforced by [`Spline::new`], the only constructor, which deserialisation
/// also goes through): at least 2 knots, `tau` and `value` of equal length, all entries
/// finite, `tau` strictly increasing. Outside \[tau₀, tau_n\] the end cubic pieces are
/// extended.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(try_from = "SplineSpec", into = "SplineSpec")]
pub struct Spline {
    tau: Vec<f64>,
    value: Vec<f64>,
    boundary: SplineBoundary,
    /// Second derivatives at the knots.
    moments: Vec<f64>,
}

impl TryFrom<SplineSpec> for Spline {
    type Error = SplineError;
    fn try_from(spec: SplineSpec) -> Result<Self, SplineError> {
        Spline::new(spec.tau, spec.value, spec.boundary)
    }
}

impl From<Spline> for SplineSpec {
    fn from(spline: Spline) -> Self {
        SplineSpec {
            tau: spline.tau,
            value: spline.value,
            boundary: spline.boundary,
        }
    }
}

impl Spline {
    /// The spline through the same knots with every value (and clamped slope) times `k`: the
    /// spline is linear in its data, so its moments scale too.
    pub fn scaled(&self, k: f64) -> Spline {
        Spline {
            tau: self.tau.clone(),
            value: self.value.iter().map(|v| k * v).collect(),
            boundary: match self.boundary {
                SplineBoundary::Natural => SplineBoundary::Natural,
                SplineBoundary::Clamped {
                    start_slope,
                    end_slope,
                } => SplineBoundary::Clamped {
                    start_slope: k * start_slope,
                    end_slope: k * end_slope,
                },
            },
            moments: self.moments.iter().map(|m| k * m).collect(),
        }
    }

    /// Builds the spline through (`tau[i]`, `value[i]`) and solves for its moments.
    ///
    /// Errors if there are fewer than 2 knots, the lengths differ, an entry (or a clamped
    /// slope) is not finite, or `tau` is not strictly increasing.
    pub fn new(
        tau: Vec<f64>,
        value: Vec<f64>,
        boundary: SplineBoundary,
    ) -> Result<Self, SplineError> {
        if tau.len() != value.len() {
            return Err(SplineError::LengthMismatch {
                tau_len: tau.len(),
                value_len: value.len(),
            });
        }
        if tau.len() < 2 {
            return Err(SplineError::TooFewKnots { count: tau.len() });
        }
        for (what, data) in [("tau", &tau), ("value", &value)] {
            if let Some((index, &v)) = data.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                return Err(SplineError::NonFiniteKnot {
                    what,
                    index,
                    value: v,
                });
            }
        }
        if let SplineBoundary::Clamped {
            start_slope,
            end_slope,
        } = boundary
        {
            for (what, v) in [("start_slope", start_slope), ("end_slope", end_slope)] {
                if !v.is_finite() {
                    return Err(SplineError::NonFiniteSlope { what, value: v });
                }
            }
        }
        if let Some(i) = (1..tau.len()).find(|&i| tau[i] <= tau[i - 1]) {
            return Err(SplineError::NotIncreasing {
                index: i,
                previous: tau[i - 1],
                current: tau[i],
            });
        }
        let moments = solve_moments(&tau, &value, boundary);
        Ok(Spline {
            tau,
            value,
            boundary,
            moments,
        })
    }

    /// The knots τ₀ < … < τ_n.
    pub fn tau(&self) -> &[f64] {
        &self.tau
    }

    /// The values at the knots.
    pub fn values(&self) -> &[f64] {
        &self.value
    }

    /// The end conditions.
    pub fn boundary(&self) -> SplineBoundary {
        self.boundary
    }

    /// The moments: p'' at each knot.
    pub fn moments(&self) -> &[f64] {
        &self.moments
    }

    /// Value and exact derivatives at `tau`; right-continuous at interior knots, end
    /// pieces extended outside the knot range. Never panics (NaN in, NaN out).
    pub fn sample(&self, tau: f64) -> Sample {
        let pieces = self.tau.len() - 1;
        // Number of knots ≤ τ, minus one, clamped to a valid piece: piece i covers
        // [tau_i, tau_{i+1}); the first and last pieces also cover the extrapolation.
        let i = self
            .tau
            .partition_point(|&t| t <= tau)
            .saturating_sub(1)
            .min(pieces - 1);
        let (t0, t1) = (self.tau[i], self.tau[i + 1]);
        let (y0, y1) = (self.value[i], self.value[i + 1]);
        let (m0, m1) = (self.moments[i], self.moments[i + 1]);
        let h = t1 - t0;
        let a = (t1 - tau) / h;
        let b = (tau - t0) / h;
        Sample {
            value: a * y0 + b * y1 + ((a * a * a - a) * m0 + (b * b * b - b) * m1) * (h * h / 6.0),
            d1: (y1 - y0) / h + ((1.0 - 3.0 * a * a) * m0 + (3.0 * b * b - 1.0) * m1) * (h / 6.0),
            d2: a * m0 + b * m1,
        }
    }
}

/// Solves the (n+1)×(n+1) tridiagonal system for the moments M_i = p''(tau_i).
///
/// Interior rows: h_{i−1}M_{i−1} + 2(h_{i−1} + h_i)M_i + h_iM_{i+1} = 6(δ_i − δ_{i−1}),
/// δ_i = (y_{i+1} − y_i)/h_i. Natural: M_0 = M_n = 0. Clamped: 2h_0M_0 + h_0M_1 =
/// 6(δ_0 − s_0) and h_{n−1}M_{n−1} + 2h_{n−1}M_n = 6(s_n − δ_{n−1}). Strictly diagonally
/// dominant, so the Thomas algorithm without pivoting is stable.
fn solve_moments(tau: &[f64], value: &[f64], boundary: SplineBoundary) -> Vec<f64> {
    let n = tau.len() - 1;
    let h: Vec<f64> = tau.windows(2).map(|w| w[1] - w[0]).collect();
    let slope: Vec<f64> = (0..n).map(|i| (value[i + 1] - value[i]) / h[i]).collect();
    let mut sub = vec![0.0; n + 1];
    let mut diag = vec![0.0; n + 1];
    let mut sup = vec![0.0; n + 1];
    let mut rhs = vec![0.0; n + 1];
    for i in 1..n {
        sub[i] = h[i - 1];
        diag[i] = 2.0 * (h[i - 1] + h[i]);
        sup[i] = h[i];
        rhs[i] = 6.0 * (slope[i] - slope[i - 1]);
    }
    match boundary {
        SplineBoundary::Natural => {
            diag[0] = 1.0;
            diag[n] = 1.0;
        }
        SplineBoundary::Clamped {
            start_slope,
            end_slope,
        } => {
            diag[0] = 2.0 * h[0];
            sup[0] = h[0];
            rhs[0] = 6.0 * (slope[0] - start_slope);
            sub[n] = h[n - 1];
            diag[n] = 2.0 * h[n - 1];
            rhs[n] = 6.0 * (end_slope - slope[n - 1]);
        }
    }
    // Forward elimination.
    for i in 1..=n {
        let w = sub[i] / diag[i - 1];
        diag[i] -= w * sup[i - 1];
        rhs[i] -= w * rhs[i - 1];
    }
    // Back substitution.
    let mut m = vec![0.0; n + 1];
    m[n] = rhs[n] / diag[n];
    for i in (0..n).rev() {
        m[i] = (rhs[i] - sup[i] * m[i + 1]) / diag[i];
    }
    m
}

/// A spline that cannot be built (reported at deserialisation, or by [`Spline::new`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SplineError {
    /// Fewer than 2 knots.
    #[error("spline needs at least 2 knots, but tau has {count}")]
    TooFewKnots {
        /// Number of knots given.
        count: usize,
    },
    /// `tau` and `value` have different lengths.
    #[error("spline tau has {tau_len} entries but value has {value_len}")]
    LengthMismatch {
        /// Length of `tau`.
        tau_len: usize,
        /// Length of `value`.
        value_len: usize,
    },
    /// A knot or knot value is NaN or infinite.
    #[error("spline {what}[{index}] = {value} is not finite")]
    NonFiniteKnot {
        /// `"tau"` or `"value"`.
        what: &'static str,
        /// Index of the entry.
        index: usize,
        /// The entry.
        value: f64,
    },
    /// A clamped boundary slope is NaN or infinite.
    #[error("spline boundary.{what} = {value} is not finite")]
    NonFiniteSlope {
        /// `"start_slope"` or `"end_slope"`.
        what: &'static str,
        /// The slope.
        value: f64,
    },
    /// `tau[index] <= tau[index - 1]`.
    #[error(
        "spline knots must be strictly increasing, but tau[{index}] = {current} \
         is not greater than the previous knot {previous}"
    )]
    NotIncreasing {
        /// Index of the offending knot.
        index: usize,
        /// `tau[index - 1]`.
        previous: f64,
        /// `tau[index]`.
        current: f64,
    },
}

impl SplineError {
    /// Attaches the dotted path of the profile, for callers building splines in code.
    pub fn at(self, field: &str) -> ProfileError {
        ProfileError::Spline {
            field: field.to_owned(),
            source: self,
        }
    }
}

/// A profile whose parameters are unusable, found by [`Profile::validate`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ProfileError {
    /// A parameter is NaN or infinite.
    #[error("{field}: {what} = {value} is not finite")]
    NonFinite {
        /// Dotted path of the profile.
        field: String,
        /// Parameter name.
        what: &'static str,
        /// Its value.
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
        /// Its value.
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
            | ProfileError::InvalidHorizon { field, .. } => field,
        }
    }
}

#[cfg(test)]
mod scaled_tests {
    use super::*;

    /// Scaling changes only the roundings: the spline's second derivative sums terms ~100× its
    /// value (its moments), so a few roundings of those: 1e-13 relative.
    const SCALE_TOL: f64 = 1e-13;

    #[test]
    fn scaled_profiles_are_k_times_the_profile_with_derivatives() {
        let spline = Spline::new(
            vec![0.0, 0.3, 0.7, 1.0],
            vec![1.0, -0.5, 2.0, 0.25],
            SplineBoundary::Clamped {
                start_slope: 0.5,
                end_slope: -1.0,
            },
        )
        .unwrap();
        let profiles = [
            Profile::Constant { value: 1.5 },
            Profile::Linear {
                value: 0.3,
                rate: -2.0,
            },
            Profile::Smoothstep {
                from: 1.0,
                to: 3.0,
                start: 0.2,
                end: 0.8,
            },
            Profile::Smootherstep {
                from: 1.0,
                to: -3.0,
                start: 0.2,
                end: 0.8,
            },
            Profile::CosineRamp {
                from: 2.0,
                to: 3.0,
                start: 0.1,
                end: 0.9,
            },
            Profile::Sine {
                mean: 0.5,
                amplitude: 1.5,
                period: 0.7,
                phase: 0.3,
            },
            Profile::Tanh {
                from: -1.0,
                to: 2.0,
                center: 0.5,
                width: 0.1,
            },
            Profile::Spline(spline),
        ];
        for p in &profiles {
            for k in [0.0, -1.0, 2.5] {
                let q = p.scaled(k);
                for i in 0..=50 {
                    let tau = i as f64 / 50.0;
                    let (a, b) = (p.sample(tau), q.sample(tau));
                    for (x, y) in [(a.value, b.value), (a.d1, b.d1), (a.d2, b.d2)] {
                        let tol = SCALE_TOL * (1.0 + (k * x).abs());
                        assert!(
                            (k * x - y).abs() <= tol,
                            "{p:?} × {k} at τ = {tau}: {} vs {y}",
                            k * x
                        );
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    /// One closed-form evaluation: a few ulps.
    const EXACT_REL: f64 = 1e-15;
    /// A few evaluations combined (sums of terms, products): ten ulps or so.
    const FEW_ULPS: f64 = 1e-14;
    /// tanh tails (exponentials of large arguments) and spline solves: ~1000 ulps.
    const TAIL_REL: f64 = 1e-13;
    /// A cubic reproduced by a spline through a tridiagonal solve: round-off amplified ~10⁴.
    const SOLVE_REL: f64 = 1e-12;
    /// Smootherstep d2 just inside its end: d2 ~ 60x(1−x)(1−2x)/L², x within 1e-9 of 1.
    const END_D2_REL: f64 = 1e-9;
    /// Values 1e-10 or 1e-9 off a breakpoint: first-order changes of d·1e-10 with |d| ≤ 10³.
    const OFFSET_TOL: f64 = 1e-7;
    /// Continuity of value and d1 across a breakpoint at 1e-10 offset (|d1|, |d2| ≤ 10²).
    const CONTINUITY_TOL: f64 = 1e-8;

    use super::*;
    use approx::assert_relative_eq;

    /// Finite-difference step: for the unit-scale test profiles it balances the O(h²)
    /// truncation error against the O(ε/h) rounding error (optimum ≈ ε^(1/3) ≈ 6e-6).
    const FD_STEP: f64 = 1e-5;
    /// FD tolerance, applied as |fd − exact| ≤ FD_TOL·(1 + |exact|): truncation is
    /// h²/6·|f'''| ≤ 1.7e-11·|f'''| with |f'''| ≲ 1e3 in the test profiles (≤ 2e-8), rounding
    /// is ≈ ε·|f|/h ≈ 2e-11·|f|; 1e-6 leaves a margin of ≥ 50 while still catching any
    /// wrong factor in a derivative formula.
    const FD_TOL: f64 = 1e-6;
    /// FD samples keep this distance from breakpoints so the stencil never straddles one.
    const BREAK_GAP: f64 = 10.0 * FD_STEP;

    fn spline(tau: &[f64], value: &[f64], boundary: SplineBoundary) -> Profile {
        Profile::Spline(Spline::new(tau.to_vec(), value.to_vec(), boundary).unwrap())
    }

    /// One of every kind, with non-trivial parameters, and its breakpoints on [−2, 6].
    fn all_kinds() -> Vec<(&'static str, Profile)> {
        vec![
            ("constant", Profile::Constant { value: 2.5 }),
            (
                "linear",
                Profile::Linear {
                    value: -1.0,
                    rate: 0.75,
                },
            ),
            (
                "smoothstep",
                Profile::Smoothstep {
                    from: 1.0,
                    to: -2.0,
                    start: 0.5,
                    end: 2.0,
                },
            ),
            (
                "smootherstep",
                Profile::Smootherstep {
                    from: 0.2,
                    to: 3.0,
                    start: 1.0,
                    end: 1.8,
                },
            ),
            (
                "cosine_ramp",
                Profile::CosineRamp {
                    from: -0.5,
                    to: 1.5,
                    start: 0.25,
                    end: 3.0,
                },
            ),
            (
                "sine",
                Profile::Sine {
                    mean: 0.3,
                    amplitude: 1.7,
                    period: 1.3,
                    phase: 0.4,
                },
            ),
            (
                "tanh",
                Profile::Tanh {
                    from: 1.0,
                    to: 4.0,
                    center: 1.2,
                    width: 0.3,
                },
            ),
            (
                "spline_natural",
                spline(
                    &[-0.5, 0.3, 1.0, 1.1, 2.5, 4.0],
                    &[0.0, 1.0, -0.5, -0.3, 2.0, 1.0],
                    SplineBoundary::Natural,
                ),
            ),
            (
                "spline_clamped",
                spline(
                    &[0.0, 0.7, 1.5, 3.0],
                    &[1.0, 0.2, 0.9, -1.0],
                    SplineBoundary::Clamped {
                        start_slope: 2.0,
                        end_slope: -0.5,
                    },
                ),
            ),
        ]
    }

    fn fd_close(fd: f64, exact: f64) -> bool {
        (fd - exact).abs() <= FD_TOL * (1.0 + exact.abs())
    }

    /// τ grid on [−2, 6] plus points just either side of every breakpoint.
    fn fd_points(p: &Profile) -> Vec<f64> {
        let breaks: Vec<f64> = match p {
            // breakpoints() only reports τ ≥ 0; the natural test spline has a knot below.
            Profile::Spline(s) => s.tau()[1..s.tau().len() - 1].to_vec(),
            _ => p.breakpoints(f64::MAX),
        };
        let mut points: Vec<f64> = (0..=800).map(|k| -2.0 + 0.01 * k as f64 + 1e-3).collect();
        for &b in &breaks {
            for off in [2.0 * BREAK_GAP, 1e-3, 0.05] {
                points.push(b - off);
                points.push(b + off);
            }
        }
        points.retain(|t| breaks.iter().all(|b| (t - b).abs() >= BREAK_GAP));
        points
    }

    #[test]
    fn derivatives_match_finite_differences() {
        for (name, p) in all_kinds() {
            let points = fd_points(&p);
            assert!(points.len() > 800, "{name}: only {} points", points.len());
            for tau in points {
                let s = p.sample(tau);
                let (lo, hi) = (p.sample(tau - FD_STEP), p.sample(tau + FD_STEP));
                let fd1 = (hi.value - lo.value) / (2.0 * FD_STEP);
                let fd2 = (hi.d1 - lo.d1) / (2.0 * FD_STEP);
                assert!(
                    fd_close(fd1, s.d1),
                    "{name} at τ = {tau}: d1 = {}, FD of value = {fd1}",
                    s.d1
                );
                assert!(
                    fd_close(fd2, s.d2),
                    "{name} at τ = {tau}: d2 = {}, FD of d1 = {fd2}",
                    s.d2
                );
                assert_eq!(s.value, p.value(tau), "{name}: value() != sample().value");
            }
        }
    }

    #[test]
    fn second_derivative_matches_second_difference_of_value() {
        // Independent of d1: (p(τ+H) − 2p(τ) + p(τ−H))/H², with H = 1e-4 because the
        // rounding error ε|p|/H² needs a larger step (≈ 2e-8·|p|; truncation H²/12·|p''''|).
        const H: f64 = 1e-4;
        const TOL: f64 = 1e-4;
        for (name, p) in all_kinds() {
            for tau in fd_points(&p) {
                let near_break = p
                    .breakpoints(f64::MAX)
                    .iter()
                    .chain(match &p {
                        Profile::Spline(s) => s.tau(),
                        _ => &[],
                    })
                    .any(|b| (tau - b).abs() < 2.0 * H);
                if near_break {
                    continue;
                }
                let fd2 = (p.value(tau + H) - 2.0 * p.value(tau) + p.value(tau - H)) / (H * H);
                let d2 = p.sample(tau).d2;
                assert!(
                    (fd2 - d2).abs() <= TOL * (1.0 + d2.abs()),
                    "{name} at τ = {tau}: d2 = {d2}, second difference = {fd2}"
                );
            }
        }
    }

    #[test]
    fn constant_and_linear_exact() {
        let c = Profile::Constant { value: 2.5 };
        assert_eq!(
            c.sample(-7.0),
            Sample {
                value: 2.5,
                d1: 0.0,
                d2: 0.0
            }
        );
        let l = Profile::Linear {
            value: -1.0,
            rate: 0.75,
        };
        assert_eq!(
            l.sample(2.0),
            Sample {
                value: 0.5,
                d1: 0.75,
                d2: 0.0
            }
        );
    }

    #[test]
    fn ramps_hit_endpoints_and_midpoint() {
        let (from, to, start, end) = (1.25, -3.5, 0.5, 2.5);
        let ramps = [
            Profile::Smoothstep {
                from,
                to,
                start,
                end,
            },
            Profile::Smootherstep {
                from,
                to,
                start,
                end,
            },
            Profile::CosineRamp {
                from,
                to,
                start,
                end,
            },
        ];
        for p in &ramps {
            assert_eq!(p.value(start), from, "{p:?} at start");
            assert_eq!(p.value(end), to, "{p:?} at end");
            assert_eq!(p.value(start - 1.0), from, "{p:?} before start");
            assert_eq!(p.value(end + 1.0), to, "{p:?} after end");
            assert_eq!(p.value(f64::INFINITY), to);
            assert_eq!(p.value(f64::NEG_INFINITY), from);
            assert_relative_eq!(
                p.value(0.5 * (start + end)),
                0.5 * (from + to),
                max_relative = EXACT_REL
            );
            let mid = p.sample(0.5 * (start + end));
            assert!(mid.d2.abs() < FEW_ULPS, "{p:?}: d2 at midpoint {}", mid.d2);
            // Slopes vanish at both ends (C¹ at least).
            assert_eq!(p.sample(start).d1, 0.0);
            assert_eq!(p.sample(end).d1, 0.0);
            // Monotone between: value stays within [to, from].
            for k in 0..=100 {
                let v = p.value(start + (end - start) * k as f64 / 100.0);
                assert!(
                    (to..=from).contains(&v),
                    "{p:?}: {v} outside [{to}, {from}]"
                );
            }
        }
        // Peak slopes at the midpoint: 1.5Δ/L, 1.875Δ/L, (π/2)Δ/L.
        let (delta, length) = (to - from, end - start);
        for (p, factor) in ramps.iter().zip([1.5, 1.875, 0.5 * PI]) {
            assert_relative_eq!(
                p.sample(0.5 * (start + end)).d1,
                factor * delta / length,
                max_relative = FEW_ULPS
            );
        }
    }

    #[test]
    fn ramp_breakpoint_derivatives_are_right_limits() {
        let (from, to, start, end) = (0.0, 2.0, 1.0, 3.0);
        let (delta, l2) = (to - from, (end - start) * (end - start));
        let smooth = Profile::Smoothstep {
            from,
            to,
            start,
            end,
        };
        assert_eq!(smooth.sample(start).d2, 6.0 * delta / l2);
        assert_eq!(smooth.sample(end).d2, 0.0);
        // Left limit just before end: −6Δ/L².
        assert_relative_eq!(
            smooth.sample(end - 1e-12).d2,
            -6.0 * delta / l2,
            max_relative = END_D2_REL
        );
        let cosine = Profile::CosineRamp {
            from,
            to,
            start,
            end,
        };
        assert_relative_eq!(
            cosine.sample(start).d2,
            0.5 * PI * PI * delta / l2,
            max_relative = EXACT_REL
        );
        assert_eq!(cosine.sample(end).d2, 0.0);
        let smoother = Profile::Smootherstep {
            from,
            to,
            start,
            end,
        };
        assert_eq!(smoother.sample(start).d2, 0.0);
        assert_eq!(smoother.sample(end).d2, 0.0);
        assert!(smoother.sample(end - 1e-9).d2.abs() < OFFSET_TOL);
    }

    #[test]
    fn sine_exact_values() {
        let p = Profile::Sine {
            mean: 0.5,
            amplitude: 2.0,
            period: 4.0,
            phase: 0.0,
        };
        let s0 = p.sample(0.0);
        assert_eq!(s0.value, 0.5);
        assert_relative_eq!(s0.d1, 2.0 * TAU / 4.0, max_relative = EXACT_REL);
        assert_eq!(s0.d2, 0.0);
        let s1 = p.sample(1.0); // quarter period: peak
        assert_relative_eq!(s1.value, 2.5, max_relative = EXACT_REL);
        assert_relative_eq!(
            s1.d2,
            -2.0 * (TAU / 4.0) * (TAU / 4.0),
            max_relative = EXACT_REL
        );
        let shifted = Profile::Sine {
            mean: 0.0,
            amplitude: 1.0,
            period: 4.0,
            phase: 0.5 * PI,
        };
        assert_relative_eq!(shifted.value(0.0), 1.0, max_relative = EXACT_REL);
    }

    #[test]
    fn tanh_exact_values_and_tails() {
        let p = Profile::Tanh {
            from: 1.0,
            to: 4.0,
            center: 1.2,
            width: 0.3,
        };
        let c = p.sample(1.2);
        assert_eq!(c.value, 2.5);
        assert_eq!(c.d1, 3.0 / (2.0 * 0.3));
        assert_eq!(c.d2, 0.0);
        // Far tails: exact limits, derivatives underflow gracefully to 0 (no NaN).
        assert_eq!(
            p.sample(1e6),
            Sample {
                value: 4.0,
                d1: 0.0,
                d2: 0.0
            }
        );
        assert_eq!(p.sample(-1e6).value, 1.0);
        assert_eq!(p.sample(-1e6).d1, 0.0);
        // Moderately far tail: sech² keeps full relative accuracy where 1 − tanh² = 0.
        let u: f64 = 25.0;
        let far = p.sample(1.2 + u * 0.3);
        let sech2 = 4.0 * (-2.0 * u).exp(); // (1 + e)² = 1 to double precision
        assert_relative_eq!(far.d1, 3.0 * sech2 / 0.6, max_relative = TAIL_REL);
        assert!(1.0 - u.tanh().powi(2) == 0.0 && far.d1 > 0.0);
        let far_left = p.sample(1.2 - u * 0.3);
        assert_relative_eq!(far_left.d1, far.d1, max_relative = TAIL_REL);
        assert_relative_eq!(far_left.d2, -far.d2, max_relative = TAIL_REL);
        assert!(far.d2 < 0.0);
    }

    #[test]
    fn spline_interpolates_knots() {
        for (name, p) in all_kinds() {
            let Profile::Spline(s) = &p else { continue };
            for (&t, &y) in s.tau().iter().zip(s.values()) {
                let v = p.value(t);
                assert!(
                    (v - y).abs() <= FEW_ULPS * y.abs().max(f64::MIN_POSITIVE),
                    "{name}: p({t}) = {v}, knot value {y}"
                );
            }
        }
    }

    #[test]
    fn spline_is_c2_at_interior_knots() {
        for (name, p) in all_kinds() {
            let Profile::Spline(s) = &p else { continue };
            for &t in &s.tau()[1..s.tau().len() - 1] {
                let (left, right) = (p.sample(t - 1e-10), p.sample(t));
                assert_relative_eq!(left.value, right.value, epsilon = CONTINUITY_TOL);
                assert_relative_eq!(left.d1, right.d1, epsilon = CONTINUITY_TOL);
                assert!(
                    (left.d2 - right.d2).abs() < OFFSET_TOL,
                    "{name} d2 jump at {t}"
                );
            }
        }
    }

    #[test]
    fn clamped_spline_reproduces_cubic() {
        let f = |t: f64| 1.0 - 2.0 * t + 0.5 * t * t + 0.3 * t * t * t;
        let df = |t: f64| -2.0 + t + 0.9 * t * t;
        let d2f = |t: f64| 1.0 + 1.8 * t;
        let tau = [-0.3, 0.4, 0.5, 1.7, 2.0, 3.1];
        let value: Vec<f64> = tau.iter().map(|&t| f(t)).collect();
        let p = spline(
            &tau,
            &value,
            SplineBoundary::Clamped {
                start_slope: df(tau[0]),
                end_slope: df(tau[5]),
            },
        );
        // Includes extrapolation on both sides: the end pieces are the cubic itself.
        for k in 0..=100 {
            let t = -1.0 + 5.0 * k as f64 / 100.0;
            let s = p.sample(t);
            assert_relative_eq!(s.value, f(t), epsilon = SOLVE_REL, max_relative = SOLVE_REL);
            assert_relative_eq!(s.d1, df(t), epsilon = SOLVE_REL, max_relative = SOLVE_REL);
            assert_relative_eq!(s.d2, d2f(t), epsilon = SOLVE_REL, max_relative = SOLVE_REL);
        }
    }

    #[test]
    fn natural_spline_reproduces_linear_and_has_zero_end_curvature() {
        let tau = [0.0, 0.5, 0.6, 2.0, 3.5];
        let value: Vec<f64> = tau.iter().map(|&t| 0.25 - 1.5 * t).collect();
        let p = spline(&tau, &value, SplineBoundary::Natural);
        for k in 0..=100 {
            let t = -1.0 + 5.5 * k as f64 / 100.0;
            let s = p.sample(t);
            assert_relative_eq!(s.value, 0.25 - 1.5 * t, epsilon = TAIL_REL);
            assert_relative_eq!(s.d1, -1.5, epsilon = TAIL_REL);
            assert!(s.d2.abs() <= SOLVE_REL, "d2 = {} at {t}", s.d2);
        }
        let (_, curved) = all_kinds().swap_remove(7);
        let Profile::Spline(s) = &curved else {
            panic!("not a spline")
        };
        let (first, last) = (s.tau()[0], s.tau()[s.tau().len() - 1]);
        assert_eq!(curved.sample(first).d2, 0.0);
        assert_eq!(curved.sample(last).d2, 0.0);
        assert_eq!(s.moments()[0], 0.0);
        // An interior moment is genuinely non-zero for this data.
        assert!(s.moments()[2].abs() > 1.0, "moments {:?}", s.moments());
    }

    #[test]
    fn two_knot_splines() {
        let natural = spline(&[0.0, 2.0], &[1.0, 5.0], SplineBoundary::Natural);
        assert_eq!(natural.sample(1.0).value, 3.0);
        assert_eq!(natural.sample(1.0).d1, 2.0);
        assert_eq!(natural.smoothness(), C_INF);
        assert!(natural.breakpoints(2.0).is_empty());
        // Clamped with zero end slopes through (0,0), (1,1) is the smoothstep 3τ² − 2τ³.
        let clamped = spline(
            &[0.0, 1.0],
            &[0.0, 1.0],
            SplineBoundary::Clamped {
                start_slope: 0.0,
                end_slope: 0.0,
            },
        );
        let step = Profile::Smoothstep {
            from: 0.0,
            to: 1.0,
            start: 0.0,
            end: 1.0,
        };
        for t in [0.1, 0.37, 0.5, 0.9] {
            let (a, b) = (clamped.sample(t), step.sample(t));
            assert_relative_eq!(a.value, b.value, max_relative = FEW_ULPS);
            assert_relative_eq!(a.d1, b.d1, max_relative = FEW_ULPS);
            assert_relative_eq!(a.d2, b.d2, epsilon = FEW_ULPS, max_relative = FEW_ULPS);
        }
    }

    #[test]
    fn sample_never_panics_on_odd_input() {
        for (name, p) in all_kinds() {
            let s = p.sample(f64::NAN);
            let constant = matches!(p, Profile::Constant { .. });
            assert_eq!(s.value.is_nan(), !constant, "{name}: value at NaN");
        }
    }

    #[test]
    fn smoothness_and_breakpoints() {
        let kinds = all_kinds();
        let classes: Vec<u8> = kinds.iter().map(|(_, p)| p.smoothness()).collect();
        assert_eq!(classes, vec![C_INF, C_INF, 1, 2, 1, C_INF, C_INF, 2, 2]);
        let breaks: Vec<Vec<f64>> = kinds.iter().map(|(_, p)| p.breakpoints(2.6)).collect();
        let empty: Vec<f64> = Vec::new();
        assert_eq!(
            breaks,
            vec![
                empty.clone(),
                empty.clone(),
                vec![0.5, 2.0],
                vec![1.0, 1.8],
                vec![0.25], // end = 3.0 is past the horizon
                empty.clone(),
                empty.clone(),
                vec![0.3, 1.0, 1.1, 2.5], // −0.5 and 4.0 are end knots
                vec![0.7, 1.5],
            ]
        );
        // A ramp degenerate at one point and boundary inclusion.
        let p = Profile::Smoothstep {
            from: 0.0,
            to: 1.0,
            start: 0.0,
            end: 2.6,
        };
        assert_eq!(p.breakpoints(2.6), vec![0.0, 2.6]);
        assert_eq!(p.breakpoints(f64::NAN), empty);
    }

    #[derive(Debug, Deserialize, Serialize, PartialEq)]
    #[serde(deny_unknown_fields)]
    struct Wrapper {
        p: Profile,
    }

    fn parse(text: &str) -> Result<Profile, String> {
        toml::from_str::<Wrapper>(text)
            .map(|w| w.p)
            .map_err(|e| e.to_string())
    }

    #[test]
    fn every_kind_parses_from_toml() {
        let cases = [
            (
                r#"p = { kind = "constant", value = 2.5 }"#,
                Profile::Constant { value: 2.5 },
            ),
            (
                r#"p = { kind = "linear", value = -1, rate = 0.75 }"#,
                Profile::Linear {
                    value: -1.0,
                    rate: 0.75,
                },
            ),
            (
                "[p]\nkind = \"smoothstep\"\nfrom = 1.0\nto = -2.0\nstart = 0.5\nend = 2\n",
                Profile::Smoothstep {
                    from: 1.0,
                    to: -2.0,
                    start: 0.5,
                    end: 2.0,
                },
            ),
            (
                r#"p = { kind = "smootherstep", from = 0.2, to = 3.0, start = 1.0, end = 1.8 }"#,
                Profile::Smootherstep {
                    from: 0.2,
                    to: 3.0,
                    start: 1.0,
                    end: 1.8,
                },
            ),
            (
                r#"p = { kind = "cosine_ramp", from = -0.5, to = 1.5, start = 0.25, end = 3.0 }"#,
                Profile::CosineRamp {
                    from: -0.5,
                    to: 1.5,
                    start: 0.25,
                    end: 3.0,
                },
            ),
            (
                r#"p = { kind = "sine", mean = 0.3, amplitude = 1.7, period = 1.3, phase = 0.4 }"#,
                Profile::Sine {
                    mean: 0.3,
                    amplitude: 1.7,
                    period: 1.3,
                    phase: 0.4,
                },
            ),
            (
                r#"p = { kind = "sine", amplitude = 1.7, period = 1.3 }"#,
                Profile::Sine {
                    mean: 0.0,
                    amplitude: 1.7,
                    period: 1.3,
                    phase: 0.0,
                },
            ),
            (
                r#"p = { kind = "tanh", from = 1.0, to = 4.0, center = 1.2, width = 0.3 }"#,
                Profile::Tanh {
                    from: 1.0,
                    to: 4.0,
                    center: 1.2,
                    width: 0.3,
                },
            ),
            (
                r#"p = { kind = "spline", tau = [0, 1, 2.5], value = [0.0, 1.0, -1.0] }"#,
                spline(&[0.0, 1.0, 2.5], &[0.0, 1.0, -1.0], SplineBoundary::Natural),
            ),
            (
                r#"p = { kind = "spline", tau = [0, 1, 2.5], value = [0.0, 1.0, -1.0], boundary = { kind = "natural" } }"#,
                spline(&[0.0, 1.0, 2.5], &[0.0, 1.0, -1.0], SplineBoundary::Natural),
            ),
            (
                "[p]\nkind = \"spline\"\ntau = [0, 1, 2.5]\nvalue = [0.0, 1.0, -1.0]\n\
                 [p.boundary]\nkind = \"clamped\"\nstart_slope = 0.5\nend_slope = -2\n",
                spline(
                    &[0.0, 1.0, 2.5],
                    &[0.0, 1.0, -1.0],
                    SplineBoundary::Clamped {
                        start_slope: 0.5,
                        end_slope: -2.0,
                    },
                ),
            ),
        ];
        for (text, expected) in cases {
            assert_eq!(parse(text), Ok(expected), "parsing {text}");
        }
    }

    #[test]
    fn toml_round_trip() {
        for (name, p) in all_kinds() {
            let w = Wrapper { p };
            let text = toml::to_string(&w).unwrap();
            let back: Wrapper = toml::from_str(&text).unwrap();
            assert_eq!(back, w, "{name} round trip via\n{text}");
        }
    }

    #[test]
    fn unknown_fields_are_rejected() {
        let cases = [
            (
                r#"p = { kind = "linear", value = 1.0, rate = 2.0, slope = 3.0 }"#,
                "slope",
            ),
            (
                r#"p = { kind = "smoothstep", from = 0, to = 1, start = 0, end = 1, duration = 1 }"#,
                "duration",
            ),
            (
                r#"p = { kind = "sine", amplitude = 1, period = 1, frequency = 2 }"#,
                "frequency",
            ),
            (
                r#"p = { kind = "spline", tau = [0, 1], value = [0, 1], values = [0, 1] }"#,
                "values",
            ),
            (
                r#"p = { kind = "spline", tau = [0, 1], value = [0, 1], boundary = { kind = "natural", start_slope = 1 } }"#,
                "start_slope",
            ),
            (
                r#"p = { kind = "spline", tau = [0, 1], value = [0, 1], boundary = { kind = "clamped", start_slope = 1, end_slope = 0, slope = 2 } }"#,
                "slope",
            ),
        ];
        for (text, field) in cases {
            let err = parse(text).unwrap_err();
            assert!(
                err.contains(&format!("unknown field `{field}`")),
                "{text}\n  gave: {err}"
            );
        }
    }

    #[test]
    fn unknown_kind_and_missing_fields_are_rejected() {
        let err = parse(r#"p = { kind = "parabola", value = 1.0 }"#).unwrap_err();
        assert!(err.contains("unknown variant `parabola`"), "{err}");
        let err = parse(
            r#"p = { kind = "spline", tau = [0, 1], value = [0, 1], boundary = { kind = "periodic" } }"#,
        )
        .unwrap_err();
        assert!(err.contains("unknown variant `periodic`"), "{err}");
        let err = parse(r#"p = { kind = "tanh", from = 0, to = 1, center = 0 }"#).unwrap_err();
        assert!(err.contains("missing field `width`"), "{err}");
        let err = parse(r#"p = { value = 1.0 }"#).unwrap_err();
        assert!(err.contains("missing field `kind`"), "{err}");
    }

    #[test]
    fn bad_splines_are_rejected_at_deserialisation() {
        let cases = [
            (
                r#"p = { kind = "spline", tau = [0], value = [1] }"#,
                "at least 2 knots, but tau has 1",
            ),
            (
                r#"p = { kind = "spline", tau = [0, 1, 2], value = [1, 2] }"#,
                "tau has 3 entries but value has 2",
            ),
            (
                r#"p = { kind = "spline", tau = [0, 1, 1, 2], value = [1, 2, 3, 4] }"#,
                "tau[2] = 1 is not greater than the previous knot 1",
            ),
            (
                r#"p = { kind = "spline", tau = [0, 1, nan], value = [1, 2, 3] }"#,
                "tau[2] = NaN is not finite",
            ),
            (
                r#"p = { kind = "spline", tau = [0, 1], value = [1, inf] }"#,
                "value[1] = inf is not finite",
            ),
            (
                r#"p = { kind = "spline", tau = [0, 1], value = [1, 2], boundary = { kind = "clamped", start_slope = 0, end_slope = -inf } }"#,
                "boundary.end_slope = -inf is not finite",
            ),
        ];
        for (text, message) in cases {
            let err = parse(text).unwrap_err();
            assert!(err.contains(message), "{text}\n  gave: {err}");
        }
    }

    #[test]
    fn spline_new_reports_each_problem() {
        let b = SplineBoundary::Natural;
        assert_eq!(
            Spline::new(vec![], vec![], b),
            Err(SplineError::TooFewKnots { count: 0 })
        );
        assert_eq!(
            Spline::new(vec![0.0, 1.0], vec![0.0], b),
            Err(SplineError::LengthMismatch {
                tau_len: 2,
                value_len: 1
            })
        );
        assert_eq!(
            Spline::new(vec![0.0, 2.0, 1.0], vec![0.0; 3], b),
            Err(SplineError::NotIncreasing {
                index: 2,
                previous: 2.0,
                current: 1.0
            })
        );
        assert_eq!(
            Spline::new(vec![0.0, f64::INFINITY], vec![0.0; 2], b),
            Err(SplineError::NonFiniteKnot {
                what: "tau",
                index: 1,
                value: f64::INFINITY
            })
        );
        let clamped = SplineBoundary::Clamped {
            start_slope: f64::NEG_INFINITY,
            end_slope: 0.0,
        };
        assert_eq!(
            Spline::new(vec![0.0, 1.0], vec![0.0; 2], clamped),
            Err(SplineError::NonFiniteSlope {
                what: "start_slope",
                value: f64::NEG_INFINITY
            })
        );
        let err = SplineError::TooFewKnots { count: 1 }.at("rotor.speed");
        assert_eq!(
            err,
            ProfileError::Spline {
                field: "rotor.speed".into(),
                source: SplineError::TooFewKnots { count: 1 }
            }
        );
        assert_eq!(
            err.to_string(),
            "rotor.speed: spline needs at least 2 knots, but tau has 1"
        );
    }

    #[test]
    fn validate_accepts_good_profiles() {
        for (name, p) in all_kinds() {
            let horizon = match &p {
                Profile::Spline(s) => s.tau()[s.tau().len() - 1],
                _ => 10.0,
            };
            assert_eq!(p.validate(name, horizon), Ok(()), "{name}");
        }
    }

    #[test]
    fn validate_rejects_each_bad_case() {
        const F: &str = "point_mass[0].path.s";
        let nan = f64::NAN;
        let ramp = |from, to, start, end| Profile::CosineRamp {
            from,
            to,
            start,
            end,
        };
        // NaN != NaN, so non-finite cases are compared field by field.
        let non_finite = |p: Profile, what: &str| match p.validate(F, 1.0) {
            Err(ProfileError::NonFinite {
                field,
                what: w,
                value,
            }) => {
                assert_eq!((field.as_str(), w), (F, what));
                assert!(!value.is_finite());
            }
            other => panic!("{p:?}: expected NonFinite {what}, got {other:?}"),
        };
        non_finite(Profile::Constant { value: nan }, "value");
        non_finite(
            Profile::Linear {
                value: 0.0,
                rate: f64::INFINITY,
            },
            "rate",
        );
        non_finite(ramp(nan, 1.0, 0.0, 1.0), "from");
        non_finite(ramp(0.0, nan, 0.0, 1.0), "to");
        non_finite(ramp(0.0, 1.0, f64::NEG_INFINITY, 1.0), "start");
        non_finite(
            Profile::Smoothstep {
                from: 0.0,
                to: 1.0,
                start: 0.0,
                end: nan,
            },
            "end",
        );
        non_finite(
            Profile::Sine {
                mean: 0.0,
                amplitude: 1.0,
                period: 1.0,
                phase: nan,
            },
            "phase",
        );
        non_finite(
            Profile::Tanh {
                from: 0.0,
                to: 1.0,
                center: 0.0,
                width: f64::INFINITY,
            },
            "width",
        );

        for p in [
            ramp(0.0, 1.0, 2.0, 2.0),
            Profile::Smootherstep {
                from: 0.0,
                to: 1.0,
                start: 2.0,
                end: 1.0,
            },
        ] {
            let err = p.validate(F, 1.0).unwrap_err();
            let (start, end) = match p {
                Profile::CosineRamp { start, end, .. }
                | Profile::Smootherstep { start, end, .. } => (start, end),
                _ => unreachable!(),
            };
            assert_eq!(
                err,
                ProfileError::EmptyRamp {
                    field: F.into(),
                    start,
                    end
                }
            );
        }
        let err = Profile::Sine {
            mean: 0.0,
            amplitude: 1.0,
            period: 0.0,
            phase: 0.0,
        }
        .validate(F, 1.0)
        .unwrap_err();
        assert_eq!(
            err,
            ProfileError::NonPositive {
                field: F.into(),
                what: "period",
                value: 0.0
            }
        );
        let err = Profile::Tanh {
            from: 0.0,
            to: 1.0,
            center: 0.0,
            width: -0.1,
        }
        .validate(F, 1.0)
        .unwrap_err();
        assert_eq!(
            err,
            ProfileError::NonPositive {
                field: F.into(),
                what: "width",
                value: -0.1
            }
        );

        let s = spline(&[0.1, 1.0, 2.0], &[0.0; 3], SplineBoundary::Natural);
        assert_eq!(
            s.validate(F, 2.0),
            Err(ProfileError::SplineNotCovering {
                field: F.into(),
                first: 0.1,
                last: 2.0,
                horizon: 2.0
            })
        );
        let s = spline(&[0.0, 1.0, 2.0], &[0.0; 3], SplineBoundary::Natural);
        assert_eq!(s.validate(F, 2.0), Ok(()));
        assert_eq!(
            s.validate(F, 2.5),
            Err(ProfileError::SplineNotCovering {
                field: F.into(),
                first: 0.0,
                last: 2.0,
                horizon: 2.5
            })
        );

        let c = Profile::Constant { value: 1.0 };
        assert_eq!(
            c.validate(F, -1.0),
            Err(ProfileError::InvalidHorizon {
                field: F.into(),
                horizon: -1.0
            })
        );
        assert!(matches!(
            c.validate(F, nan),
            Err(ProfileError::InvalidHorizon { ref field, horizon }) if field == F && horizon.is_nan()
        ));
    }

    #[test]
    fn error_messages_name_field_parameter_and_value() {
        const F: &str = "rotor[1].speed";
        let cases = [
            (
                Profile::Linear {
                    value: 0.0,
                    rate: f64::INFINITY,
                }
                .validate(F, 1.0),
                "rotor[1].speed: rate = inf is not finite",
            ),
            (
                Profile::Smoothstep {
                    from: 0.0,
                    to: 1.0,
                    start: 1.5,
                    end: 0.5,
                }
                .validate(F, 1.0),
                "rotor[1].speed: ramp end = 0.5 must be greater than start = 1.5",
            ),
            (
                Profile::Sine {
                    mean: 0.0,
                    amplitude: 1.0,
                    period: -2.0,
                    phase: 0.0,
                }
                .validate(F, 1.0),
                "rotor[1].speed: period = -2 must be positive",
            ),
            (
                spline(&[0.0, 1.0], &[0.0; 2], SplineBoundary::Natural).validate(F, 3.0),
                "rotor[1].speed: spline knots span [0, 1], which does not cover [0, horizon = 3]",
            ),
            (
                Profile::Constant { value: 0.0 }.validate(F, -2.0),
                "rotor[1].speed: horizon = -2 must be finite and non-negative",
            ),
        ];
        for (result, message) in cases {
            assert_eq!(result.unwrap_err().to_string(), message);
        }
    }
}
