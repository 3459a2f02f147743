//! Adiabatic predictions: areas S(τ), S̃(τ), Θ(τ) = ½ dS/dτ, ρ(τ) = f₂G, the predicted crossing
//! τ* (root of S(τ) = 2πI₀ closest to 0) and the capture probabilities at τ*.
//!
//! Θ comes from the exact τ-derivatives of the principal moments: with p = 1/B − 1/A,
//! q = 1/C − 1/B, S = 4G arcsin √(p/(p+q)) gives
//! dS/dτ = 2G (p′q − pq′) / ((p + q)√(pq)), p′ = A′/A² − B′/B², q′ = B′/B² − C′/C²
//! (the paper's expression for Θ, Sect. 4.2, rewritten in p and q).
//!
//! ## References
//! - Bao & Neishtadt, Sect. 3 (τ*), Sect. 4.2 (Θ, ρ), Sect. 4.3 (probabilities).

use super::action::action_at;
use super::capture::{probabilities, Capture};
use super::TheoryError;
use crate::mass_geometry::{GeometryError, GeometrySample, MassModel};
use crate::rigid_body::{classify, Domain, Moments};
use nalgebra::Vector3;
use std::f64::consts::PI;

/// Intervals of the scan of [0, K] for sign changes of S(τ) − 2πI₀ (roots closer than
/// K/SCAN_INTERVALS apart can be missed; S is monotone in every shipped body).
pub const SCAN_INTERVALS: usize = 4096;

/// Bisection stops when the bracket is below this fraction of K: ~4 ulps of K.
const ROOT_REL_TOL: f64 = 4.0 * f64::EPSILON;

/// Θ = ½ dS/dτ from the moments and their τ-derivatives.
pub fn theta(m: &Moments, d_moments: &Vector3<f64>, g_norm: f64) -> f64 {
    let (p, q) = (m.p(), m.q());
    let (ia2, ib2, ic2) = (1.0 / (m.a * m.a), 1.0 / (m.b * m.b), 1.0 / (m.c * m.c));
    let dp = d_moments.x * ia2 - d_moments.y * ib2;
    let dq = d_moments.y * ib2 - d_moments.z * ic2;
    g_norm * (dp * q - p * dq) / ((p + q) * (p * q).sqrt())
}

/// ρ = f₂ G.
pub fn rho(f: &Vector3<f64>, g_norm: f64) -> f64 {
    f.y * g_norm
}

/// One row of the slow-parameter table.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SlowRow {
    /// Slow time τ.
    pub tau: f64,
    /// Major moment A.
    pub a: f64,
    /// Intermediate moment B.
    pub b: f64,
    /// Minor moment C.
    pub c: f64,
    /// Area S of D2 (and D3).
    pub s: f64,
    /// Area S̃ of D1 (and D4).
    pub s_tilde: f64,
    /// Θ = ½ dS/dτ.
    pub theta: f64,
    /// ρ = f₂G.
    pub rho: f64,
    /// f₁.
    pub f1: f64,
    /// f₂.
    pub f2: f64,
    /// f₃.
    pub f3: f64,
}

impl SlowRow {
    /// The row for a geometry sample.
    pub fn new(s: &GeometrySample, g_norm: f64) -> Self {
        let m = &s.moments;
        Self {
            tau: s.tau,
            a: m.a,
            b: m.b,
            c: m.c,
            s: m.area_s(g_norm),
            s_tilde: m.area_s_tilde(g_norm),
            theta: theta(m, &s.d_moments, g_norm),
            rho: rho(&s.f, g_norm),
            f1: s.f.x,
            f2: s.f.y,
            f3: s.f.z,
        }
    }
}

/// The slow parameters on `n + 1` equally spaced τ in [0, K].
pub fn slow_table(model: &MassModel, g_norm: f64, n: usize) -> Result<Vec<SlowRow>, GeometryError> {
    let k = model.horizon();
    (0..=n)
        .map(|i| {
            let tau = k * i as f64 / n as f64;
            model.sample(tau).map(|s| SlowRow::new(&s, g_norm))
        })
        .collect()
}

/// The predicted separatrix crossing.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Crossing {
    /// τ*, the root of S(τ) = 2πI₀ closest to 0.
    pub tau_star: f64,
    /// Θ* = Θ(τ*).
    pub theta: f64,
    /// ρ* = ρ(τ*).
    pub rho: f64,
    /// Capture probabilities (starts in D1, D4 with Θ* > 0; `None` otherwise, where the paper
    /// gives none).
    pub capture: Option<Capture>,
}

/// What the adiabatic theory predicts for one initial point.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Prediction {
    /// |G|.
    pub g_norm: f64,
    /// The start domain at τ = 0.
    pub start: Domain,
    /// Initial action I₀.
    pub i0: f64,
    /// S(0).
    pub s0: f64,
    /// Slow-time horizon K.
    pub horizon: f64,
    /// The crossing, or `None` when S(τ) = 2πI₀ has no root in [0, K].
    pub crossing: Option<Crossing>,
}

/// Predicts τ*, Θ*, ρ* and the capture probabilities for the initial point `g0` (principal axes
/// at τ = 0).
pub fn predict(model: &MassModel, g0: &Vector3<f64>) -> Result<Prediction, TheoryError> {
    let g_norm = g0.norm();
    let s0 = model.sample(0.0)?;
    let (start, i0) = start_and_action(&s0.moments, g0)?;
    let k = model.horizon();
    let gap = gap_fn(model, g_norm, i0);
    let roots = scan_roots(
        k,
        &|i| gap(node(k, i)),
        &|lo, hi, g_lo, _| bisect(&gap, lo, hi, g_lo),
        true,
    )?;
    let crossing = match roots.first() {
        Some(&tau_star) => Some(crossing_at(model, tau_star, start, g_norm)?),
        None => None,
    };
    Ok(Prediction {
        g_norm,
        start,
        i0,
        s0: s0.moments.area_s(g_norm),
        horizon: k,
        crossing,
    })
}

/// The start domain of `g0` and its action I₀ in the portrait of `moments0` (τ = 0).
pub(super) fn start_and_action(
    moments0: &Moments,
    g0: &Vector3<f64>,
) -> Result<(Domain, f64), TheoryError> {
    let start = classify(moments0, g0).ok_or(TheoryError::OnSeparatrix {
        g1: g0.x,
        g2: g0.y,
        g3: g0.z,
    })?;
    let i0 = action_at(moments0, g0);
    if !i0.is_finite() {
        return Err(TheoryError::NotFinite {
            what: "initial action I0",
            value: i0,
        });
    }
    Ok((start, i0))
}

/// τ of node `i` of the scan grid of [0, K].
pub(super) fn node(k: f64, i: usize) -> f64 {
    k * i as f64 / SCAN_INTERVALS as f64
}

/// The gap S(τ) − 2πI₀ whose roots are the crossings.
pub(super) fn gap_fn(
    model: &MassModel,
    g_norm: f64,
    i0: f64,
) -> impl Fn(f64) -> Result<f64, GeometryError> + '_ {
    let target = 2.0 * PI * i0;
    move |tau| Ok(model.sample(tau)?.moments.area_s(g_norm) - target)
}

/// The roots of the gap S(τ) − 2πI₀ in [0, K], in order: every interval of the scan grid whose
/// end values (`gap_at(i)` at node i) differ in sign is refined by `refine(lo, hi, g_lo,
/// g_hi)`; a gap of exactly 0 at a node counts as positive, so a crossing on a node is found
/// once, and a touch of 0 from below (a tangency: no crossing) not at all. Roots closer than
/// K/[`SCAN_INTERVALS`] can be missed. With `first_only`, the scan stops at the first.
pub(super) fn scan_roots(
    k: f64,
    gap_at: &dyn Fn(usize) -> Result<f64, GeometryError>,
    refine: &dyn Fn(f64, f64, f64, f64) -> Result<f64, GeometryError>,
    first_only: bool,
) -> Result<Vec<f64>, GeometryError> {
    let mut out = Vec::new();
    let mut g_lo = gap_at(0)?;
    for i in 1..=SCAN_INTERVALS {
        let g_hi = gap_at(i)?;
        if (g_lo < 0.0) != (g_hi < 0.0) {
            let (lo, hi) = (node(k, i - 1), node(k, i));
            let root = if g_hi == 0.0 {
                hi
            } else if g_lo == 0.0 {
                lo
            } else {
                refine(lo, hi, g_lo, g_hi)?
            };
            // A gap that touches 0 on a node from below (−, 0, −) closes one interval and
            // opens the next at the same node: one root, a tangency, not two.
            if out.last() == Some(&root) {
                out.pop();
                g_lo = g_hi;
                continue;
            }
            out.push(root);
            if first_only {
                break;
            }
        }
        g_lo = g_hi;
    }
    Ok(out)
}

/// The prediction for many starts of the same |G| on one body: S(τ) on the scan grid is the
/// same for all of them, so it is computed once, and each start costs its action, a scan of the
/// stored values and a root refinement by the Illinois method (a few evaluations instead of the
/// ~50 of bisection). Gives [`predict`]'s τ* to its root tolerance.
pub struct Predictor<'a> {
    model: &'a MassModel,
    g_norm: f64,
    s_nodes: Vec<f64>,
    /// min and max of `s_nodes[..=i]`: the first node across a target is found by bisection
    /// of these (monotone) instead of a scan of all nodes (`None` when a node is not finite,
    /// where the scan's comparisons are not those of a min or max).
    prefix: Option<(Vec<f64>, Vec<f64>)>,
    moments0: crate::rigid_body::Moments,
}

impl<'a> Predictor<'a> {
    /// Tabulates S(τ) on the scan grid for |G| = `g_norm`.
    pub fn new(model: &'a MassModel, g_norm: f64) -> Result<Self, TheoryError> {
        let k = model.horizon();
        let s_nodes = (0..=SCAN_INTERVALS)
            .map(|i| Ok(model.sample(node(k, i))?.moments.area_s(g_norm)))
            .collect::<Result<Vec<f64>, GeometryError>>()?;
        let prefix = s_nodes.iter().all(|x| x.is_finite()).then(|| {
            let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
            s_nodes
                .iter()
                .map(|&x| {
                    (lo, hi) = (lo.min(x), hi.max(x));
                    (lo, hi)
                })
                .unzip()
        });
        Ok(Self {
            model,
            g_norm,
            s_nodes,
            prefix,
            moments0: model.sample(0.0)?.moments,
        })
    }

    /// The prediction for `g0` (|g0| must be the table's |G|, to rounding).
    pub fn predict(&self, g0: &Vector3<f64>) -> Result<Prediction, TheoryError> {
        let (start, i0) = start_and_action(&self.moments0, g0)?;
        let crossing = match self.roots_of(i0, true)?.first() {
            Some(&tau_star) => Some(crossing_at(self.model, tau_star, start, self.g_norm)?),
            None => None,
        };
        Ok(Prediction {
            g_norm: self.g_norm,
            start,
            i0,
            s0: self.s_nodes[0],
            horizon: self.model.horizon(),
            crossing,
        })
    }

    /// The start domain of `g0` and its action I₀.
    pub fn start_and_action(&self, g0: &Vector3<f64>) -> Result<(Domain, f64), TheoryError> {
        start_and_action(&self.moments0, g0)
    }

    /// The roots of S(τ) = 2πI₀ in [0, K] from the table (refined by the Illinois method), or
    /// the first only.
    pub fn roots_of(&self, i0: f64, first_only: bool) -> Result<Vec<f64>, TheoryError> {
        let target = 2.0 * PI * i0;
        let k = self.model.horizon();
        let gap = gap_fn(self.model, self.g_norm, i0);
        let f_tol = 2.0 * f64::EPSILON * target.abs();
        if let (true, Some((lo, hi))) = (first_only, &self.prefix) {
            // The scan's first interval whose end gaps differ in sign (a gap of 0 counts as
            // positive): the first node where min(s[..=i]) − target < 0 when the gap starts
            // non-negative, where max(s[..=i]) − target ≥ 0 when it starts negative (x − target
            // is monotone in x, so these are the scan's comparisons of the extreme node). The
            // root is then the scan's own, bit for bit.
            let g0 = self.s_nodes[0] - target;
            let i = if g0 < 0.0 {
                hi.partition_point(|&m| m - target < 0.0)
            } else {
                lo.partition_point(|&m| m - target >= 0.0)
            };
            if i > SCAN_INTERVALS {
                return Ok(Vec::new());
            }
            let (g_lo, g_hi) = (self.s_nodes[i - 1] - target, self.s_nodes[i] - target);
            let (a, b) = (node(k, i - 1), node(k, i));
            let root = if g_hi == 0.0 {
                b
            } else if g_lo == 0.0 {
                a
            } else {
                illinois(&gap, a, b, g_lo, g_hi, f_tol).map_err(TheoryError::from)?
            };
            return Ok(vec![root]);
        }
        Ok(scan_roots(
            k,
            &|i| Ok(self.s_nodes[i] - target),
            &|lo, hi, g_lo, g_hi| illinois(&gap, lo, hi, g_lo, g_hi, f_tol),
            first_only,
        )?)
    }

    /// The mass model of the table.
    pub fn model(&self) -> &MassModel {
        self.model
    }

    /// |G| of the table.
    pub fn g_norm(&self) -> f64 {
        self.g_norm
    }
}

/// The Illinois variant of regula falsi on a bracket with f(lo)·f(hi) < 0: superlinear, and it
/// never leaves the bracket; stops at the same width as [`bisect`], or once |f| ≤ `f_tol` (the
/// rounding of f's evaluation: no point can do better).
fn illinois(
    f: &dyn Fn(f64) -> Result<f64, GeometryError>,
    mut lo: f64,
    mut hi: f64,
    mut f_lo: f64,
    mut f_hi: f64,
    f_tol: f64,
) -> Result<f64, GeometryError> {
    let tol = ROOT_REL_TOL * hi.abs().max(1.0);
    let mut side = 0i8;
    for _ in 0..200 {
        if hi - lo <= tol {
            break;
        }
        let mut x = (lo * f_hi - hi * f_lo) / (f_hi - f_lo);
        if !(x > lo && x < hi) {
            x = 0.5 * (lo + hi);
        }
        let fx = f(x)?;
        if fx == 0.0 {
            return Ok(x);
        }
        if (fx < 0.0) == (f_lo < 0.0) {
            lo = x;
            f_lo = fx;
            if side == -1 {
                f_hi *= 0.5;
            }
            side = -1;
        } else {
            hi = x;
            f_hi = fx;
            if side == 1 {
                f_lo *= 0.5;
            }
            side = 1;
        }
        if fx.abs() <= f_tol {
            return Ok(x);
        }
    }
    Ok(if f_lo.abs() < f_hi.abs() { lo } else { hi })
}

/// Θ*, ρ* and the capture probabilities (for starts above the separatrix with Θ* > 0) at τ*.
fn crossing_at(
    model: &MassModel,
    tau_star: f64,
    start: Domain,
    g_norm: f64,
) -> Result<Crossing, TheoryError> {
    let s = model.sample(tau_star)?;
    let th = theta(&s.moments, &s.d_moments, g_norm);
    let r = rho(&s.f, g_norm);
    let cap = if start.above_separatrix() && th > 0.0 {
        Some(probabilities(th, r, start)?)
    } else {
        None
    };
    Ok(Crossing {
        tau_star,
        theta: th,
        rho: r,
        capture: cap,
    })
}

/// Bisection on a bracket [lo, hi] with a sign change; `f_lo` = f(lo) ≠ 0.
pub(super) fn bisect(
    f: &dyn Fn(f64) -> Result<f64, GeometryError>,
    mut lo: f64,
    mut hi: f64,
    mut f_lo: f64,
) -> Result<f64, GeometryError> {
    let tol = ROOT_REL_TOL * hi.abs().max(1.0);
    while hi - lo > tol {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        let f_mid = f(mid)?;
        if f_mid == 0.0 {
            return Ok(mid);
        }
        if (f_mid < 0.0) == (f_lo < 0.0) {
            lo = mid;
            f_lo = f_mid;
        } else {
            hi = mid;
        }
    }
    Ok(0.5 * (lo + hi))
}

/// The unit of every column of this module's tables.
mod columns {
    use super::*;
    use crate::output::units::*;

    impl crate::output::Row for SlowRow {
        const UNITS: &'static [(&'static str, &'static str)] = &[
            ("tau", SLOW_TIME),
            ("a", MOMENT_OF_INERTIA),
            ("b", MOMENT_OF_INERTIA),
            ("c", MOMENT_OF_INERTIA),
            ("s", ANGULAR_MOMENTUM),
            ("s_tilde", ANGULAR_MOMENTUM),
            ("theta", THETA_RHO),
            ("rho", THETA_RHO),
            ("f1", RATE),
            ("f2", RATE),
            ("f3", RATE),
        ];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The predictor's first root (bisection of the prefix extrema) is the scan's, bit for bit:
    /// at targets across S's range and beyond it, and at the nodes' own values (a gap of exactly
    /// 0 on a node, where the scan's conventions decide).
    #[test]
    fn the_first_root_by_bisection_is_the_scans() {
        for name in [
            "rotor_case1.toml",
            "rotor_case2_even.toml",
            "symmetric.toml",
        ] {
            let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("bodies")
                .join(name);
            let body = crate::body::load(&path).unwrap();
            let model = MassModel::new(&body).unwrap();
            let g_norm = body.initial_g().norm();
            let p = Predictor::new(&model, g_norm).unwrap();
            assert!(p.prefix.is_some());
            let scan = |i0: f64| {
                let target = 2.0 * PI * i0;
                let gap = gap_fn(&model, g_norm, i0);
                let f_tol = 2.0 * f64::EPSILON * target.abs();
                scan_roots(
                    model.horizon(),
                    &|i| Ok(p.s_nodes[i] - target),
                    &|lo, hi, g_lo, g_hi| illinois(&gap, lo, hi, g_lo, g_hi, f_tol),
                    true,
                )
                .unwrap()
            };
            let (lo, hi) = p
                .s_nodes
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                    (a.min(x), b.max(x))
                });
            let mut i0s: Vec<f64> = (0..=200)
                .map(|j| (lo + (hi - lo) * (f64::from(j) / 100.0 - 0.5)) / (2.0 * PI))
                .collect();
            // Targets on nodes: i0 from the node's value, and its neighbours in the last bit.
            for j in (0..=SCAN_INTERVALS).step_by(97) {
                let i0 = p.s_nodes[j] / (2.0 * PI);
                i0s.extend([i0, i0.next_up(), i0.next_down()]);
            }
            let mut on_node = 0;
            let mut found = 0;
            for i0 in i0s {
                if p.s_nodes.contains(&(2.0 * PI * i0)) {
                    on_node += 1;
                }
                let (a, b) = (p.roots_of(i0, true).unwrap(), scan(i0));
                assert_eq!(
                    a.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
                    b.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
                    "{name}: I0 = {i0:e}"
                );
                found += usize::from(!a.is_empty());
            }
            // Both kinds of answer were compared, and some targets fell on a node exactly.
            assert!(found > 0 && found < 201 + 3 * 43, "{name}: {found}");
            assert!(on_node > 0, "{name}: no target on a node");
        }
    }
}
