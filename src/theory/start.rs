//! Starts placed by their overturn time: the point of D1 on a line l of the Andoyer–Deprit
//! plane whose predicted τ* is a given τ (a body file's `initial = { crossing_at = τ }`).
//!
//! A start of action I₀ first meets the separatrix at the first root of S(τ) = 2πI₀ (the
//! paper's τ*), so the start crossing at τ has I₀ = S(τ)/2π, provided S stays below S(τ)
//! before τ (else it meets the separatrix earlier) and S(τ) > S(0) (a start in D1 lies outside
//! the separatrix at τ = 0). On the line l the action grows with L from S(0)/2π at the
//! separatrix to its largest value near L = |G| (the energy grows with L for L > 0, since
//! 1/C is the largest inverse moment), so L is found by bisection; the prediction of the start
//! found is then checked to give τ.

use super::action::action_at;
use super::adiabatic::Predictor;
use crate::mass_geometry::MassModel;
use crate::rigid_body::Deprit;
use std::f64::consts::PI;

/// Largest |τ* − τ| accepted (relative to max(1, K)) for the start found: the bisection finds
/// L to a few ulps, and τ* moves by (dτ*/dI₀)·δI₀ ~ 1e-13; 1e-9 leaves the root finder's
/// own tolerance room.
const PLACED_TAU_TOL: f64 = 1e-9;

/// Bisection steps on L (64 halve any interval of doubles below an ulp).
const STEPS: usize = 200;

/// The L of the start in D1 on the line `l` whose predicted τ* is `tau`, or why there is none.
pub fn crossing_start(model: &MassModel, g_norm: f64, l: f64, tau: f64) -> Result<f64, String> {
    let short = crate::text::short;
    let m0 = model.sample(0.0).map_err(|e| e.to_string())?.moments;
    let s0 = m0.area_s(g_norm);
    let target = model
        .sample(tau)
        .map_err(|e| e.to_string())?
        .moments
        .area_s(g_norm);
    let grown = target > s0;
    if !grown {
        return Err(format!(
            "the area S of D2 and D3 at τ = {} ({}) is not above S(0) = {}: no start in D1 meets the separatrix then",
            short(tau),
            short(target),
            short(s0)
        ));
    }
    let i0 = target / (2.0 * PI);
    let action = |big_l: f64| action_at(&m0, &Deprit { l, big_l }.to_components(g_norm));
    let mut lo = m0.separatrix_l(g_norm, l);
    let mut hi = g_norm * (1.0 - 1e-12);
    let top = action(hi);
    let reaches = top > i0;
    if !reaches {
        return Err(format!(
            "the largest action on the line l = {} is {}, below S(τ)/2π = {}: every start there crosses before τ = {}",
            short(l),
            short(top),
            short(i0),
            short(tau)
        ));
    }
    for _ in 0..STEPS {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if action(mid) < i0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let big_l = hi;
    let p = Predictor::new(model, g_norm)
        .and_then(|p| p.predict(&Deprit { l, big_l }.to_components(g_norm)))
        .map_err(|e| e.to_string())?;
    let found = p.crossing.map(|c| c.tau_star);
    match found {
        Some(t) if (t - tau).abs() <= PLACED_TAU_TOL * model.horizon().max(1.0) => Ok(big_l),
        Some(t) => Err(format!(
            "S(τ) reaches S({}) = {} earlier, at τ = {}: a start meeting the separatrix at τ = {} meets it first there",
            short(tau),
            short(target),
            short(t),
            short(tau)
        )),
        None => Err(format!(
            "the start found (L = {}) does not cross in [0, K]",
            short(big_l)
        )),
    }
}
