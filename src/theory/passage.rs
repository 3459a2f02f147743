//! The separatrix-passage map of docs/crossings.md: a point near the separatrices, at a saddle
//! of the frozen portrait, passes near the outgoing boundary of its domain (C1, C2), its energy
//! E = H₀ − G²/2B changes by the pass's Δ (C3, the paper's eq. p_delta for either sign of Θ),
//! and the sign of the new E says on which side of that separatrix it is (C5). Started on the
//! last round before its crossing, with E uniform over one round's change (§ The last round),
//! the map splits that interval into the pieces captured by each domain: the probabilities of
//! the next domains for any start domain and either sign of Θ*, and the domains passed through
//! on the way (C14).
//!
//! The map is a translation of E on each piece, so the lengths are carried exactly (in f64:
//! to rounding). This is the general method; the closed forms of (C8)–(C9) are tested against
//! it.
//!
//! ## References
//! - Bao & Neishtadt, Sect. 4.2, eq. (p_delta); Sect. 4.3 (the last round, Cases I and II).
//! - docs/crossings.md, (C1)–(C6), (C9), (C14).

use super::capture::{CaptureError, X_RESOLVED_MAX};
use crate::rigid_body::Domain;

/// A saddle of the frozen portrait: s₀ (l = 0, G2 = +G) or s_π (l = π, G2 = −G).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Saddle {
    Zero,
    Pi,
}

/// A separatrix Γ_ij between an upper (E > 0) and a lower (E < 0) domain.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Separatrix {
    G12,
    G13,
    G42,
    G43,
}

impl Separatrix {
    /// Where a pass along it ends (C1): Γ13, Γ42 run s_π → s₀; Γ12, Γ43 run s₀ → s_π.
    fn end(self) -> Saddle {
        match self {
            Separatrix::G13 | Separatrix::G42 => Saddle::Zero,
            Separatrix::G12 | Separatrix::G43 => Saddle::Pi,
        }
    }

    /// (the domain with E > 0, the one with E < 0) on its two sides.
    fn sides(self) -> (Domain, Domain) {
        match self {
            Separatrix::G12 => (Domain::D1, Domain::D2),
            Separatrix::G13 => (Domain::D1, Domain::D3),
            Separatrix::G42 => (Domain::D4, Domain::D2),
            Separatrix::G43 => (Domain::D4, Domain::D3),
        }
    }

    /// The change of E over a pass, in units of ε (C3).
    fn delta(self, theta: f64, rho: f64) -> f64 {
        match self {
            Separatrix::G12 | Separatrix::G43 => -theta - 2.0 * rho,
            Separatrix::G13 | Separatrix::G42 => -theta + 2.0 * rho,
        }
    }
}

/// The outgoing boundary of `d` at `s` (C2).
fn outgoing(d: Domain, s: Saddle) -> Separatrix {
    match (d, s) {
        (Domain::D1, Saddle::Pi) | (Domain::D3, Saddle::Pi) => Separatrix::G13,
        (Domain::D1, Saddle::Zero) | (Domain::D2, Saddle::Zero) => Separatrix::G12,
        (Domain::D2, Saddle::Pi) | (Domain::D4, Saddle::Pi) => Separatrix::G42,
        (Domain::D3, Saddle::Zero) | (Domain::D4, Saddle::Zero) => Separatrix::G43,
    }
}

/// Whether a start in `d` must leave it when Θ* has the sign of `theta` (C6): the domains
/// whose E moves towards 0 by −2εΘ per round (C4).
pub fn must_leave(d: Domain, theta: f64) -> bool {
    if d.above_separatrix() {
        theta > 0.0
    } else {
        theta < 0.0
    }
}

/// One outcome of a crossing: the domain that captures the point, the number of domain
/// changes on the way (1 in Case I, 2k ± 1 in Case II, C14) and its probability.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Outcome {
    /// The capturing domain.
    pub into: Domain,
    /// Domain changes from the start domain to it (2k ± 1 reaches 2³³ at the largest k).
    pub transitions: u64,
    /// Probability.
    pub probability: f64,
}

/// Above this 2|ρ*|/|Θ*| the map is run at x reduced by a multiple of 4 into [12, 16): the
/// map costs O(x) passes, and x → x + 4 changes only the transitions, by 4 (capture's module
/// doc). 16 keeps every shipped body (x < 7) on the unreduced map.
const REDUCE_ABOVE: f64 = 16.0;

/// The outcomes of the crossing of a start in `from` at Θ*, ρ*, by the map (C5), in order of
/// their transitions (probabilities summing to 1); `None` when the start does not cross in
/// this direction (C6). The work is bounded at every x: past [`REDUCE_ABOVE`] the map runs at
/// x − 4m and adds 4m domain changes; past [`X_RESOLVED_MAX`] the probabilities are refused.
pub fn outcomes(from: Domain, theta: f64, rho: f64) -> Result<Option<Vec<Outcome>>, CaptureError> {
    if !(theta.is_finite() && theta != 0.0) {
        return Err(CaptureError::ThetaZero { theta });
    }
    if !rho.is_finite() {
        return Err(CaptureError::RhoNotFinite { rho });
    }
    if !must_leave(from, theta) {
        return Ok(None);
    }
    let x = 2.0 * rho.abs() / theta.abs();
    if x > X_RESOLVED_MAX {
        return Err(CaptureError::Unresolved { x });
    }
    if x <= REDUCE_ABOVE {
        return map(from, theta, rho);
    }
    // x − 4m is exact: below 2⁵³ the integer 4m is a multiple of x's ulp.
    let m = ((x - (REDUCE_ABOVE - 4.0)) / 4.0).floor();
    let reduced = x - 4.0 * m;
    let shift = 4 * m as u64;
    let mut os = map(from, theta.signum(), rho.signum() * reduced / 2.0)?;
    for o in os.iter_mut().flatten() {
        o.transitions += shift;
    }
    Ok(os)
}

/// The map itself (C5), passes one by one: O(2|ρ*|/|Θ*|) of them. Its arguments are checked by
/// [`outcomes`].
fn map(from: Domain, theta: f64, rho: f64) -> Result<Option<Vec<Outcome>>, CaptureError> {
    let round = 2.0 * theta.abs();
    // The largest change of one pass bounds every partial sum of a round: a piece this far
    // from 0 in a domain it does not have to leave stays there.
    let reach = 2.0 * (theta.abs() + 2.0 * rho.abs());
    // The start: one round's interval far enough from 0 that its first round crosses nothing;
    // the map brings it to its last round itself.
    let far = (reach / round).ceil() + 2.0;
    let sign = if from.above_separatrix() { 1.0 } else { -1.0 };
    let (a0, b0) = if sign > 0.0 {
        (far * round, (far + 1.0) * round)
    } else {
        (-(far + 1.0) * round, -far * round)
    };
    // (lower end, upper end, domain, saddle, transitions)
    let mut live = vec![(a0, b0, from, Saddle::Pi, 0u64)];
    let mut done: Vec<Outcome> = Vec::new();
    // Every round moves a piece by 2|Θ|: it settles within (far + 2·reach/round + 2) rounds
    // of two passes, and Case II adds 2 passes per k (k < reach/round).
    let max_passes = 8 * (far as usize + 2 * (reach / round).ceil() as usize + 8);
    for _ in 0..max_passes {
        if live.is_empty() {
            break;
        }
        let mut next = Vec::with_capacity(live.len() + 1);
        for (a, b, d, s, n) in live {
            let g = outgoing(d, s);
            let dx = g.delta(theta, rho);
            let (a, b) = (a + dx, b + dx);
            let (up, down) = g.sides();
            let mut push = |lo: f64, hi: f64, to: Domain| {
                if hi > lo {
                    next.push((lo, hi, to, g.end(), n + u64::from(to != d)));
                }
            };
            if b <= 0.0 {
                push(a, b, down);
            } else if a >= 0.0 {
                push(a, b, up);
            } else {
                push(a, 0.0, down);
                push(0.0, b, up);
            }
        }
        live = Vec::new();
        for piece @ (a, b, d, _, n) in next {
            let settled = !must_leave(d, theta) && a.abs().min(b.abs()) > reach;
            if settled {
                let p = (b - a) / round;
                match done.iter_mut().find(|o| o.into == d && o.transitions == n) {
                    Some(o) => o.probability += p,
                    None => done.push(Outcome {
                        into: d,
                        transitions: n,
                        probability: p,
                    }),
                }
            } else {
                live.push(piece);
            }
        }
    }
    if !live.is_empty() {
        return Err(CaptureError::NotSettled { theta, rho });
    }
    done.sort_by_key(|o| (o.transitions, o.into));
    Ok(Some(done))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::theory::capture::probabilities;

    /// The map moves interval ends by sums of O(1) numbers over O(10) passes: a few ulps.
    const MAP_TOL: f64 = 1e-12;

    /// The probability of `into` among `outcomes`.
    fn p(outcomes: &[Outcome], into: Domain) -> f64 {
        outcomes
            .iter()
            .filter(|o| o.into == into)
            .map(|o| o.probability)
            .sum()
    }

    #[test]
    fn the_map_gives_the_papers_formulas_for_starts_above_the_separatrix() {
        for i in -60..=60 {
            let x = 0.1037 * f64::from(i); // 2ρ*/Θ* from −6.2 to 6.2, off the kinks
            let (theta, rho) = (0.8, 0.4 * x);
            for from in [Domain::D1, Domain::D4] {
                let paper = probabilities(theta, rho, from).unwrap();
                let map = outcomes(from, theta, rho).unwrap().unwrap();
                assert!(
                    (p(&map, Domain::D2) - paper.into_d2).abs() < MAP_TOL,
                    "x = {x}"
                );
                assert!(
                    (p(&map, Domain::D3) - paper.into_d3).abs() < MAP_TOL,
                    "x = {x}"
                );
            }
        }
    }

    #[test]
    fn starts_below_the_separatrix_leave_as_docs_crossings_c9_says() {
        // (C9): from D2 with Θ* < 0, into D4 with f(x̄) and D1 with 1 − f(x̄), x̄ = 2ρ*/|Θ*|;
        // from D3, D1 and D4 exchanged. f is the paper's P₁,₂ at x̄.
        for i in -60..=60 {
            let x = 0.1037 * f64::from(i);
            let (theta, rho) = (-0.8, 0.4 * x);
            let f = probabilities(0.8, rho, Domain::D1).unwrap().into_d2;
            let d2 = outcomes(Domain::D2, theta, rho).unwrap().unwrap();
            assert!((p(&d2, Domain::D4) - f).abs() < MAP_TOL, "x = {x}");
            assert!((p(&d2, Domain::D1) - (1.0 - f)).abs() < MAP_TOL, "x = {x}");
            let d3 = outcomes(Domain::D3, theta, rho).unwrap().unwrap();
            assert!((p(&d3, Domain::D1) - f).abs() < MAP_TOL, "x = {x}");
            assert!((p(&d3, Domain::D4) - (1.0 - f)).abs() < MAP_TOL, "x = {x}");
        }
    }

    #[test]
    fn transitions_are_one_in_case_i_and_2k_plus_minus_1_in_case_ii() {
        // (C14) at x = 0.4, 1.5 (k = 1) and 4.4 (k = 2), from D1 with Θ* > 0.
        let t = |x: f64| -> Vec<(Domain, u64)> {
            outcomes(Domain::D1, 1.0, x / 2.0)
                .unwrap()
                .unwrap()
                .iter()
                .map(|o| (o.into, o.transitions))
                .collect()
        };
        assert_eq!(t(0.4), [(Domain::D2, 1), (Domain::D3, 1)]);
        assert_eq!(t(1.5), [(Domain::D2, 1), (Domain::D3, 3)]);
        assert_eq!(t(4.4), [(Domain::D3, 3), (Domain::D2, 5)]);
        let o = outcomes(Domain::D1, 1.0, 2.2).unwrap().unwrap();
        assert!((o[1].probability - (4.4 - 3.0) / 2.0).abs() < MAP_TOL);
    }

    #[test]
    fn the_reduced_map_is_the_full_map_at_large_finite_k() {
        // The full map at x up to ~2e4 (k ~ 1e4, some 1e5 passes) against the reduction by
        // a multiple of 4: the same domains, the same 2k ± 1 changes, the same probabilities
        // (to the rounding of x, which the full map carries through its passes).
        for x in [
            16.3, 17.9, 41.27, 402.6, 2001.37, 2002.81, 19999.13, 20000.5,
        ] {
            for (from, sign) in [
                (Domain::D1, 1.0),
                (Domain::D4, 1.0),
                (Domain::D2, -1.0),
                (Domain::D3, -1.0),
            ] {
                for rho_sign in [1.0, -1.0] {
                    let (theta, rho) = (0.7 * sign, rho_sign * 0.35 * x);
                    let full = map(from, theta, rho).unwrap().unwrap();
                    let fast = outcomes(from, theta, rho).unwrap().unwrap();
                    // ~6x passes, each rounding ends of size ~3x|Θ|: at worst 2e-15·x².
                    let tol = MAP_TOL + 1e-14 * x * x;
                    assert_eq!(full.len(), fast.len(), "x = {x}");
                    for (a, b) in full.iter().zip(&fast) {
                        assert_eq!((a.into, a.transitions), (b.into, b.transitions), "x = {x}");
                        assert!((a.probability - b.probability).abs() < tol, "x = {x}");
                    }
                    // (C14): 2k ± 1 changes, k = round(x/2).
                    let k = (x / 2.0).round() as u64;
                    let mut n: Vec<u64> = fast.iter().map(|o| o.transitions).collect();
                    n.sort_unstable();
                    assert_eq!(n, [2 * k - 1, 2 * k + 1], "x = {x}");
                }
            }
        }
    }

    #[test]
    fn the_map_at_the_largest_resolved_k_is_immediate_and_beyond_it_refused() {
        let x = X_RESOLVED_MAX - 0.5;
        let o = outcomes(Domain::D1, 1.0, x / 2.0).unwrap().unwrap();
        let paper = probabilities(1.0, x / 2.0, Domain::D1).unwrap();
        assert!((p(&o, Domain::D2) - paper.into_d2).abs() < 1e-5);
        assert_eq!(
            o.iter().map(|o| o.transitions).max(),
            Some(2 * u64::from(u32::MAX) + 1)
        );
        assert!(matches!(
            outcomes(Domain::D1, 1.0, 1e18),
            Err(CaptureError::Unresolved { .. })
        ));
    }

    #[test]
    fn starts_that_move_away_from_the_separatrix_do_not_cross() {
        assert_eq!(outcomes(Domain::D2, 1.0, 0.1).unwrap(), None);
        assert_eq!(outcomes(Domain::D1, -1.0, 0.1).unwrap(), None);
        assert!(matches!(
            outcomes(Domain::D1, 0.0, 0.1),
            Err(CaptureError::ThetaZero { .. })
        ));
        assert!(outcomes(Domain::D1, 1.0, f64::NAN).is_err());
    }
}
