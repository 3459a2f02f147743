//! The cubic interpolating spline ([`Spline`]): its end conditions ([`SplineBoundary`]), its
//! construction (moments by the Thomas algorithm), evaluation and errors ([`SplineError`]).

use super::{ProfileError, Sample};
use serde::{Deserialize, Serialize};

/// End conditions of a cubic [`Spline`].
///
/// In TOML: `boundary = { kind = "natural" }` (the default when `boundary` is omitted) or
/// `boundary = { kind = "clamped", start_slope = 0.0, end_slope = 1.0 }` or
/// `boundary = { kind = "not_a_knot" }`.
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
    /// p''' continuous at the second and the second-to-last knot (the first two and the last
    /// two pieces are one cubic each): needs no end data and reproduces any cubic exactly, so
    /// the interpolation error stays O(h⁴) up to the ends (natural ends force p'' = 0 there,
    /// an O(h²) error wherever the data's p'' is not 0). With 3 knots it is the parabola
    /// through them, with 2 the line.
    NotAKnot,
}

/// Serde mirror of [`SplineBoundary`]: `Natural {}` is a struct variant so that
/// `deny_unknown_fields` also rejects extra keys next to `kind = "natural"`.
#[derive(Deserialize, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
enum BoundarySpec {
    Natural {},
    Clamped { start_slope: f64, end_slope: f64 },
    NotAKnot {},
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
            BoundarySpec::NotAKnot {} => SplineBoundary::NotAKnot,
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
            SplineBoundary::NotAKnot => BoundarySpec::NotAKnot {},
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
                SplineBoundary::NotAKnot => SplineBoundary::NotAKnot,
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
    if boundary == SplineBoundary::NotAKnot {
        return not_a_knot_moments(&h, &slope);
    }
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
        // Solved by `not_a_knot_moments` above.
        SplineBoundary::NotAKnot => {}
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
    thomas(&sub, diag, &sup, rhs)
}

/// Solves a tridiagonal system (sub-, main and super-diagonal, right-hand side) by the Thomas
/// algorithm; the callers' systems are strictly diagonally dominant.
fn thomas(sub: &[f64], mut diag: Vec<f64>, sup: &[f64], mut rhs: Vec<f64>) -> Vec<f64> {
    let n = diag.len() - 1;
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

/// The moments of the not-a-knot spline (pieces of widths `h`, chord slopes `slope`).
///
/// Not-a-knot at τ₁: (M₁ − M₀)/h₀ = (M₂ − M₁)/h₁, so M₀ = ((h₀ + h₁)M₁ − h₀M₂)/h₁; put into
/// the interior row of τ₁ it leaves M₁(h₀ + h₁)(h₀ + 2h₁)/h₁ + M₂(h₁² − h₀²)/h₁ = 6(δ₁ − δ₀),
/// and the same at the other end. The reduced system for M₁ … M_{n−1} is strictly diagonally
/// dominant ((h₀ + h₁)(h₀ + 2h₁) > |h₁² − h₀²|). Three knots: the parabola (one M for all);
/// two: the line (M = 0).
fn not_a_knot_moments(h: &[f64], slope: &[f64]) -> Vec<f64> {
    let n = h.len();
    match n {
        1 => return vec![0.0; 2],
        2 => return vec![2.0 * (slope[1] - slope[0]) / (h[0] + h[1]); 3],
        _ => {}
    }
    // Unknowns M_1 … M_{n-1}, row k for knot k + 1.
    let m = n - 1;
    let mut sub = vec![0.0; m];
    let mut diag = vec![0.0; m];
    let mut sup = vec![0.0; m];
    let mut rhs = vec![0.0; m];
    for k in 0..m {
        let i = k + 1;
        sub[k] = h[i - 1];
        diag[k] = 2.0 * (h[i - 1] + h[i]);
        sup[k] = h[i];
        rhs[k] = 6.0 * (slope[i] - slope[i - 1]);
    }
    let (h0, h1) = (h[0], h[1]);
    diag[0] = (h0 + h1) * (h0 + 2.0 * h1) / h1;
    let (a, b) = (h[n - 1], h[n - 2]);
    // Last interior row: b M_{n−2} + 2(b + a) M_{n−1} + a M_n, M_n = ((a + b)M_{n−1} − aM_{n−2})/b.
    sup[0] = (h1 * h1 - h0 * h0) / h1;
    diag[m - 1] = (a + b) * (a + 2.0 * b) / b;
    sub[m - 1] = (b * b - a * a) / b;
    let inner = thomas(&sub, diag, &sup, rhs);
    let mut out = Vec::with_capacity(n + 1);
    // n ≥ 3, so there are at least two unknowns.
    out.push(((h0 + h1) * inner[0] - h0 * inner[1]) / h1);
    out.extend_from_slice(&inner);
    out.push(((a + b) * inner[m - 1] - a * inner[m - 2]) / b);
    out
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
