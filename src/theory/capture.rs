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
//! ## References
//! - Bao & Neishtadt, Sect. 4.3, eqs. (12)–(14).

use crate::rigid_body::Domain;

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
    #[error("Θ* = {theta} must be finite and positive (the areas of D2, D3 must grow)")]
    ThetaNotPositive {
        /// Θ* as given.
        theta: f64,
    },
    /// A crossing needs the areas to change.
    #[error(
        "Θ* = {theta} must be finite and non-zero (at a crossing the areas of the domains change)"
    )]
    ThetaZero {
        /// Θ* as given.
        theta: f64,
    },
    /// The passage map did not settle (2ρ*/Θ* too large for its bound on the passes).
    #[error("the separatrix passage at Θ* = {theta}, ρ* = {rho} did not settle")]
    NotSettled {
        /// Θ*.
        theta: f64,
        /// ρ*.
        rho: f64,
    },
    /// ρ* not finite.
    #[error("ρ* = {rho} is not finite")]
    RhoNotFinite {
        /// ρ* as given.
        rho: f64,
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
