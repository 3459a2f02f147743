//! The action (adiabatic invariant) I(h, τ) of the Euler–Poinsot problem in every domain, in
//! closed form through Carlson's symmetric elliptic integrals R_F and R_J.
//!
//! ## Definition
//! On the Deprit cylinder the level curve H0 = h is L² = (2E/G² + p s²)/(q + p s²) · G² with
//! s = sin l, p = 1/B − 1/A, q = 1/C − 1/B and E = h − G²/2B. The action is
//! - D1/D4 (E > 0): the area between the curve and L = 0 over l ∈ [0, 2π], divided by 2π;
//! - D2/D3 (E < 0): the area enclosed by the oval, divided by 2π.
//!
//! By the symmetries of the portrait both are I = (2G/π)·J with
//! J = ∫ √((e + p s²)/(q + p s²)) dl, e = 2E/G², over l ∈ [0, π/2] (D1/D4) or over
//! l ∈ [l₁, π/2] with sin² l₁ = −e/p (D2/D3).
//!
//! ## Closed forms (derived here; the printed Sadov formula has other conventions)
//! With t = sin² l the integrals have the four roots t = 0, 1, −q/p, −e/p. Mapping t = 1/(1 + w)
//! (D1/D4), or 1/(t − t₀) = 1/(1 − t₀) + w (D2/D3), onto w ∈ [0, ∞) and using the homogeneity of
//! the Carlson integrals gives (d = −e, t₀ = d/p, r = 1 − t₀):
//! - D1/D4: J = e·R_F(0, q(e+p), e(q+p)) + (p q e/3)·R_J(0, q(e+p), e(q+p), e q);
//! - D2/D3: J = (t₀ r/3)·√(p/(q+d))·R_J(0, 1, t₀(1 + r p/(q+d)), t₀).
//!
//! Both are sums of positive terms whose small arguments (e, t₀, r) are inputs computed
//! directly from the components ([`Level`]), so nothing cancels near the separatrix (e → 0,
//! where J → arcsin k and I → S/2π from both sides) or near the centres (J → π/2 on L = ±G,
//! J → 0 at the stable rotation about x). The derivation is checked by quadrature in every
//! domain and against arbitrary-precision values near the separatrix (tests).
//!
//! ## References
//! - B. C. Carlson, "Numerical computation of real or complex elliptic integrals",
//!   Numer. Algorithms 10 (1995) 13–26 (R_F, R_J; computed by the `ellip` crate).
//! - DLMF §19.16 (definitions), §19.18 (homogeneity R(λx) = λ^(−1/2) R_F, λ^(−3/2) R_J).
//! - Yu. A. Sadov, "The action-angles variables in the Euler–Poinsot problem", PMM 34 (1970).

use crate::rigid_body::{Level, Moments};
use nalgebra::Vector3;
use std::f64::consts::FRAC_PI_2;

/// Carlson R_F(x, y, z) for arguments the formulas below guarantee valid (non-negative, at
/// most one zero, finite).
fn rf(x: f64, y: f64, z: f64) -> f64 {
    ellip::elliprf(x, y, z).unwrap_or(f64::NAN)
}

/// Carlson R_J(x, y, z, p) for arguments the formulas below guarantee valid (p > 0).
fn rj(x: f64, y: f64, z: f64, p: f64) -> f64 {
    ellip::elliprj(x, y, z, p).unwrap_or(f64::NAN)
}

/// J = (π/2G)·I for the level `lv` (see the module docs). NaN for an invalid level.
pub fn reduced_action(m: &Moments, lv: &Level) -> f64 {
    if !lv.is_valid() {
        return f64::NAN;
    }
    let (p, q) = (m.p(), m.q());
    let k = m.k2().sqrt();
    if lv.to_separatrix == 0.0 {
        return k.asin();
    }
    if lv.above {
        let e = lv.to_separatrix;
        if lv.to_centre == 0.0 {
            return FRAC_PI_2;
        }
        let y = q * (e + p);
        let z = e * (q + p);
        e * rf(0.0, y, z) + p * q * e / 3.0 * rj(0.0, y, z, e * q)
    } else {
        let d = lv.to_separatrix;
        if lv.to_centre == 0.0 {
            return 0.0;
        }
        let t0 = d / p;
        let r = lv.to_centre / p;
        let c = p / (q + d);
        t0 * r / 3.0 * c.sqrt() * rj(0.0, 1.0, t0 * (1.0 + r * c), t0)
    }
}

/// The action I = (2G/π)·J of the level `lv` on the sphere of radius `g_norm`.
pub fn of_level(m: &Moments, g_norm: f64, lv: &Level) -> f64 {
    2.0 * g_norm / std::f64::consts::PI * reduced_action(m, lv)
}

/// The action of the level through the point G (principal axes).
pub fn action_at(m: &Moments, g: &Vector3<f64>) -> f64 {
    of_level(m, g.norm(), &Level::from_components(m, g))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// The limits are single evaluations of R_F/R_J (a few ulps each) scaled by O(1) factors.
    const LIMIT_TOL: f64 = 1e-14;

    /// A hair (1e-15, 1e-300) from a limit the action differs from it by O(distance·log): far
    /// below this; the bound is the accuracy target of `docs/physics.md`, § The action.
    const NEAR_LIMIT_TOL: f64 = 1e-12;

    #[test]
    fn limits_at_the_centres_and_the_separatrix() {
        for (a, b, c) in [(3.0, 2.0, 1.0), (4.0, 1.5, 1.25), (2.0, 1.875, 0.5)] {
            let m = Moments::new(a, b, c).unwrap();
            let g = 1.3;
            // Pure rotation about z: the level curve is L = G, I = G.
            let top = Level {
                to_separatrix: m.q(),
                to_centre: 0.0,
                above: true,
            };
            assert!((of_level(&m, g, &top) - g).abs() <= LIMIT_TOL * g);
            // Same, through the general branch a hair below the top.
            let near_top = Level {
                to_separatrix: m.q() * (1.0 - 1e-15),
                to_centre: m.q() * 1e-15,
                above: true,
            };
            assert!((of_level(&m, g, &near_top) - g).abs() <= NEAR_LIMIT_TOL * g);
            // Separatrix: S/2π.
            let s = m.area_s(g) / (2.0 * PI);
            for above in [true, false] {
                let tiny = Level {
                    to_separatrix: 1e-300,
                    to_centre: if above { m.q() } else { m.p() },
                    above,
                };
                assert!(
                    (of_level(&m, g, &tiny) - s).abs() <= NEAR_LIMIT_TOL * s,
                    "above = {above}"
                );
            }
        }
    }
}
