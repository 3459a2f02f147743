//! Capture probabilities at a separatrix crossing (the paper's Sect. 4.3).
//!
//! A point that starts in D1 reaches the separatrices at τ ≈ τ*, where Θ* = ½ dS/dτ and
//! ρ* = f₂ G. Over one pass near Γ₁,₂ the energy E changes by ε(−Θ − 2ρ), near Γ₁,₃ by
//! ε(−Θ + 2ρ) (eq. 11). With x = 2ρ*/Θ*:
//! - Case I (|x| < 1): P₁,₂ = (1 + x)/2, P₁,₃ = (1 − x)/2 (this form also covers ρ < 0, which
//!   the paper obtains by exchanging D2 and D3);
//! - Case II (x > 1, (2k−1) < x < (2k+1)): k odd: P₁,₂ = ((2k+1) − x)/2; k even:
//!   P₁,₂ = (x − (2k−1))/2; P₁,₃ = 1 − P₁,₂. For x < −1, D2 and D3 exchange.
//!
//! The probabilities are a triangle wave of x with period 4, continuous at x = 2k ± 1.
//! Starts in D4: replace 1 by 4 and exchange 2 and 3 (the paper's last paragraph).
//!
//! ## Every k at once, and k → ∞
//! Write x = 2k + u with u ∈ [−1, 1] (k = 0 is Case I). The paper's eqs. (13), (14) become
//! P₁,₂ = (1 − u)/2 for odd k and (1 + u)/2 for even k, that is, for every k ≥ 0,
//!
//!   P₁,₂ = (1 + (−1)ᵏ (x − 2k))/2,   P₁,₃ = (1 − (−1)ᵏ (x − 2k))/2,   k = round(x/2),
//!
//! which costs the same at every k: k enters only through its parity and through x − 2k, both
//! exact in f64 (x − 2k is a multiple of x's ulp below 2). It is periodic: x → x + 4 leaves both
//! probabilities unchanged and moves k by 2, so the passage map ([`super::passage`]) at a large
//! x is the map at x − 4m with 4m more domain changes on every outcome (C14: 2k ± 1).
//! As k → ∞ the probabilities have no pointwise limit; their mean over any range of x of
//! width w is 1/2 to within 1/(2w) (the wave's lobes have area ±1/2), which is the limit of
//! every average over a spread of x that grows with x. A single x is resolved only while one
//! rounding of it moves P by little: beyond [`X_RESOLVED_MAX`] the probabilities are refused
//! ([`CaptureError::Unresolved`]) instead of computed from rounding noise.
//!
//! ## References
//! - Bao & Neishtadt, Sect. 4.3, eqs. (12)–(14).

use crate::rigid_body::Domain;
use crate::text::short;

/// The largest 2|ρ*|/Θ* whose capture probabilities are computed: 2·u32::MAX + 1, the end of
/// Case II with k = u32::MAX. Below it one ulp of x is at most 2⁻²⁰ ≈ 9.5e-7, which moves P by
/// at most 4.8e-7, under the 1e-6 that `predict` prints; four times further one rounding would
/// move P by the printed digit.
pub const X_RESOLVED_MAX: f64 = 2.0 * u32::MAX as f64 + 1.0;

/// The regime of the crossing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum Case {
    /// Θ* > 2|ρ*|.
    I,
    /// (2k−1)Θ* < 2|ρ*| < (2k+1)Θ* with k ≥ 1.
    II {
        /// The number k ≥ 1.
        k: u32,
    },
}

impl Case {
    /// "I" or "II".
    pub fn label(&self) -> &'static str {
        match self {
            Case::I => "I",
            Case::II { .. } => "II",
        }
    }

    /// k for Case II, 0 for Case I.
    pub fn k(&self) -> u32 {
        match self {
            Case::I => 0,
            Case::II { k } => *k,
        }
    }
}

/// Probabilities of capture into D2 and D3 for one start domain.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Capture {
    /// The domain the points start in (D1 or D4).
    pub from: Domain,
    /// The regime.
    pub case: Case,
    /// Probability of ending in D2.
    pub into_d2: f64,
    /// Probability of ending in D3.
    pub into_d3: f64,
}

/// Inputs outside the theory's assumptions.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum CaptureError {
    /// The theory needs dS/dτ > 0 at the crossing.
    #[error(
        "Θ* = {} must be finite and positive (the areas of D2, D3 must grow)",
        short(*theta)
    )]
    ThetaNotPositive {
        /// Θ* as given.
        theta: f64,
    },
    /// A crossing needs the areas to change.
    #[error(
        "Θ* = {} must be finite and non-zero (at a crossing the areas of the domains change)",
        short(*theta)
    )]
    ThetaZero {
        /// Θ* as given.
        theta: f64,
    },
    /// The passage map did not settle (2ρ*/Θ* too large for its bound on the passes).
    #[error(
        "the separatrix passage at Θ* = {}, ρ* = {} did not settle",
        short(*theta),
        short(*rho)
    )]
    NotSettled {
        /// Θ*.
        theta: f64,
        /// ρ*.
        rho: f64,
    },
    /// ρ* not finite.
    #[error("ρ* = {} is not finite", short(*rho))]
    RhoNotFinite {
        /// ρ* as given.
        rho: f64,
    },
    /// 2|ρ*|/Θ* past [`X_RESOLVED_MAX`]: the probabilities are not determined in f64.
    #[error(
        "2|ρ*|/Θ* = {} is past {} (Case II with k above {}): one rounding of it moves the \
         capture probabilities by more than 1e-6, so they are not determined (over any range \
         of 2ρ*/Θ* of width 4 they average 1/2 each); the rotor or link rates make ρ* too \
         large against Θ*",
        short(*x),
        short(X_RESOLVED_MAX),
        u32::MAX
    )]
    Unresolved {
        /// 2|ρ*|/|Θ*|.
        x: f64,
    },
    /// Only starts above the separatrix are covered by the paper.
    #[error("capture probabilities are derived for starts in D1 or D4, not {from}")]
    StartBelowSeparatrix {
        /// The start domain given.
        from: Domain,
    },
}

/// Capture probabilities for a start in `from` (D1 or D4) crossing at Θ*, ρ*.
pub fn probabilities(theta: f64, rho: f64, from: Domain) -> Result<Capture, CaptureError> {
    if !(theta.is_finite() && theta > 0.0) {
        return Err(CaptureError::ThetaNotPositive { theta });
    }
    if !rho.is_finite() {
        return Err(CaptureError::RhoNotFinite { rho });
    }
    if !from.above_separatrix() {
        return Err(CaptureError::StartBelowSeparatrix { from });
    }
    let x = 2.0 * rho.abs() / theta;
    if x > X_RESOLVED_MAX {
        return Err(CaptureError::Unresolved { x });
    }
    // (near, far): the probabilities of the domain favoured at ρ > 0 from D1 (D2) and the other.
    let (case, near) = if x <= 1.0 {
        (Case::I, (1.0 + x) / 2.0)
    } else {
        // (2k−1) < x ≤ (2k+1); at a boundary the two formulas agree.
        let k = ((x - 1.0) / 2.0).ceil().max(1.0);
        let near = if k % 2.0 == 1.0 {
            ((2.0 * k + 1.0) - x) / 2.0
        } else {
            (x - (2.0 * k - 1.0)) / 2.0
        };
        // k ≤ u32::MAX: x ≤ X_RESOLVED_MAX = 2·u32::MAX + 1.
        (Case::II { k: k as u32 }, near.clamp(0.0, 1.0))
    };
    let far = 1.0 - near;
    // ρ < 0 exchanges D2 and D3; a start in D4 exchanges them as well.
    let swap = (rho < 0.0) != (from == Domain::D4);
    let (into_d2, into_d3) = if swap { (far, near) } else { (near, far) };
    Ok(Capture {
        from,
        case,
        into_d2,
        into_d3,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Probabilities are sums/differences of O(1) numbers: a few ulps.
    const PROB_TOL: f64 = 1e-14;

    fn p12(x: f64) -> f64 {
        probabilities(1.0, x / 2.0, Domain::D1).unwrap().into_d2
    }

    #[test]
    fn paper_formulas_at_sample_points() {
        // Case I: x = 0.5 → P12 = 0.75.
        assert!((p12(0.5) - 0.75).abs() < PROB_TOL);
        // Case II, k = 1 (odd): x = 2 → P12 = (3 − 2)/2 = 0.5; x = 1.5 → 0.75.
        assert!((p12(1.5) - 0.75).abs() < PROB_TOL);
        assert_eq!(
            probabilities(1.0, 1.0, Domain::D1).unwrap().case,
            Case::II { k: 1 }
        );
        // Case II, k = 2 (even): x = 3.5 → P12 = (3.5 − 3)/2 = 0.25.
        assert!((p12(3.5) - 0.25).abs() < PROB_TOL);
        assert_eq!(
            probabilities(1.0, 1.75, Domain::D1).unwrap().case,
            Case::II { k: 2 }
        );
        // k = 3 (odd): x = 5.5 → P12 = (7 − 5.5)/2 = 0.75.
        assert!((p12(5.5) - 0.75).abs() < PROB_TOL);
    }

    #[test]
    fn sum_to_one_in_unit_interval_and_symmetric() {
        for i in -400..=400 {
            let x = i as f64 * 0.0217;
            for from in [Domain::D1, Domain::D4] {
                let c = probabilities(0.8, 0.4 * x, from).unwrap();
                assert!((c.into_d2 + c.into_d3 - 1.0).abs() < PROB_TOL);
                assert!((0.0..=1.0).contains(&c.into_d2));
                // ρ → −ρ exchanges D2 and D3.
                let m = probabilities(0.8, -0.4 * x, from).unwrap();
                assert!((m.into_d2 - c.into_d3).abs() < PROB_TOL);
            }
            // D4 is D1 with D2, D3 exchanged.
            let c1 = probabilities(0.8, 0.4 * x, Domain::D1).unwrap();
            let c4 = probabilities(0.8, 0.4 * x, Domain::D4).unwrap();
            assert!((c1.into_d2 - c4.into_d3).abs() < PROB_TOL);
        }
    }

    #[test]
    fn continuous_at_every_case_boundary() {
        // Both sides of x = 2k ± 1, k up to 6, approach the same value.
        let h = 1e-9;
        for j in 0..7 {
            let x0 = 2.0 * j as f64 + 1.0;
            let jump = (p12(x0 + h) - p12(x0 - h)).abs();
            assert!(jump < 2.0 * h, "jump {jump} at x = {x0}");
            let jump = (p12(-x0 + h) - p12(-x0 - h)).abs();
            assert!(jump < 2.0 * h, "jump {jump} at x = {}", -x0);
        }
    }

    /// The closed form of the module doc, valid for every k ≥ 0.
    fn closed_form(x: f64) -> f64 {
        let k = (x / 2.0).round();
        let sign = if k % 2.0 == 0.0 { 1.0 } else { -1.0 };
        (1.0 + sign * (x - 2.0 * k)) / 2.0
    }

    #[test]
    fn the_closed_form_is_the_papers_formula_at_every_k_up_to_the_resolved_end() {
        // k from 0 to ~4e9, both parities, u across (−1, 1). The finite formula and the
        // closed form subtract different integers from x: they agree to the rounding of x.
        for base in [
            0.0,
            1.0,
            2.0,
            1e3,
            1e6 + 1.0,
            3.3e7,
            1e9,
            4.2e9,
            X_RESOLVED_MAX - 8.0,
        ] {
            for i in 0..=40 {
                let x = (2.0 * (base / 2.0).round()) - 0.95 + 0.0475 * f64::from(i);
                if x < 0.0 {
                    continue;
                }
                let tol = PROB_TOL + x * f64::EPSILON;
                let (a, b) = (p12(x), closed_form(x));
                assert!((a - b).abs() < tol, "x = {x}: paper {a}, closed form {b}");
            }
        }
        // The period: x → x + 4 changes nothing, x → x + 2 exchanges D2 and D3.
        for x in [0.3, 1.7, 2.9, 5.1] {
            assert!((p12(x + 4e6) - p12(x)).abs() < 1e-9);
            assert!((p12(x + 2e6 + 2.0) - (1.0 - p12(x))).abs() < 1e-9);
        }
    }

    #[test]
    fn the_mean_over_a_wide_range_of_x_is_one_half_at_large_k() {
        // Mean of P₁,₂ over [x0, x0 + w]: within 1/(2w) of 1/2 (module doc), by the midpoint
        // rule on 4096 points per unit of x (its own error ~1e-7).
        for (x0, w) in [(1e6 + 0.37, 3.3), (2.5e8 + 1.9, 10.7), (4e9 + 0.11, 1.5)] {
            let n = (w * 4096.0) as usize;
            let mean: f64 = (0..n)
                .map(|i| p12(x0 + w * (i as f64 + 0.5) / n as f64))
                .sum::<f64>()
                / n as f64;
            assert!(
                (mean - 0.5).abs() <= 1.0 / (2.0 * w) + 1e-6,
                "x0 = {x0}: {mean}"
            );
        }
    }

    #[test]
    fn an_unresolved_x_is_refused_not_saturated() {
        let c = probabilities(1.0, X_RESOLVED_MAX / 2.0, Domain::D1).unwrap();
        assert_eq!(c.case, Case::II { k: u32::MAX });
        for x in [X_RESOLVED_MAX * 1.001, 3.27e16, 1e300] {
            let e = probabilities(1.0, x / 2.0, Domain::D1).unwrap_err();
            assert!(matches!(e, CaptureError::Unresolved { .. }));
            let text = e.to_string();
            assert!(
                text.contains("not determined") && !text.contains("e+"),
                "{text}"
            );
        }
    }

    #[test]
    fn rejects_what_the_theory_does_not_cover() {
        assert!(matches!(
            probabilities(-1.0, 0.1, Domain::D1),
            Err(CaptureError::ThetaNotPositive { .. })
        ));
        assert!(matches!(
            probabilities(1.0, f64::NAN, Domain::D1),
            Err(CaptureError::RhoNotFinite { .. })
        ));
        assert!(matches!(
            probabilities(1.0, 0.1, Domain::D2),
            Err(CaptureError::StartBelowSeparatrix { .. })
        ));
    }
}
