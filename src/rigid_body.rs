//! The rigid-body vocabulary every stage shares: principal moments, the Andoyer–Deprit
//! variables, the energy levels and the domains D1–D4 of the Euler–Poinsot phase portrait.
//!
//! Conventions (`docs/physics.md`, § Conventions and § Domains): principal axes ordered
//! A > B > C (x major, y intermediate, z minor); G = |G|; G1 = √(G²−L²) sin l,
//! G2 = √(G²−L²) cos l, G3 = L; H0 = ½(G1²/A + G2²/B + G3²/C); separatrix energy H_B = G²/2B;
//! E = H0 − H_B.
//!
//! Domains (the mapping implied by the paper's formulas, its Fig. 4 being missing):
//! - D1: E > 0, G3 > 0 (rotation about +z, the minor axis); D4: E > 0, G3 < 0;
//! - D2: E < 0, G1 > 0 (around l = π/2, rotation about +x); D3: E < 0, G1 < 0.
//!
//! Near the separatrix E is a small difference of O(G²/B) terms. [`Level::from_components`]
//! computes it as ½(q G3² − p G1²) with p = 1/B − 1/A = (A−B)/AB and q = 1/C − 1/B = (B−C)/BC
//! formed from the differences of the moments, so that the absolute error of E is a few ulps of
//! G²/B whatever the size of E: the best that the components allow.
//!
//! ## References
//! - Bao & Neishtadt, "Separatrix crossing in rotation of a body with changing geometry of
//!   masses", Sect. 2, eqs. (5)–(7).
//! - A. Deprit, "Free rotation of a rigid body studied in the phase plane", Am. J. Phys. 35
//!   (1967) 424–428.

use nalgebra::{Matrix3, Vector3};
use std::f64::consts::PI;
use std::fmt;

/// Inertia tensor from [Ixx, Iyy, Izz, Ixy, Ixz, Iyz].
pub fn inertia_from_six(i: &[f64; 6]) -> Matrix3<f64> {
    Matrix3::new(i[0], i[3], i[4], i[3], i[1], i[5], i[4], i[5], i[2])
}

/// Relative slack of the triangle inequality of an inertia tensor (each principal moment at most
/// the sum of the others) against round-off in its eigenvalues.
pub const INERTIA_TRIANGLE_SLACK: f64 = 1e-12;

/// The principal moments of `t`, ascending, when it is a body's inertia tensor: positive
/// definite, each moment at most the sum of the others (up to [`INERTIA_TRIANGLE_SLACK`]);
/// `Err` with the moments otherwise (NaN entries included).
pub fn physical_moments(t: &Matrix3<f64>) -> Result<[f64; 3], [f64; 3]> {
    let v = t.symmetric_eigenvalues();
    let mut e = [v[0], v[1], v[2]];
    e.sort_by(f64::total_cmp);
    if e[0] > 0.0 && e[2] <= e[0] + e[1] + INERTIA_TRIANGLE_SLACK * e[2].abs() {
        Ok(e)
    } else {
        Err(e)
    }
}

/// Principal moments of inertia A > B > C > 0 (kg·m² in SI, or any consistent unit).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Moments {
    /// Major moment A (about the body x axis).
    pub a: f64,
    /// Intermediate moment B (about y).
    pub b: f64,
    /// Minor moment C (about z).
    pub c: f64,
}

/// Moments that are not finite, not positive, or not strictly ordered A > B > C.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("principal moments (A, B, C) = ({a}, {b}, {c}) must be finite, positive and strictly ordered A > B > C")]
pub struct BadMoments {
    /// A as given.
    pub a: f64,
    /// B as given.
    pub b: f64,
    /// C as given.
    pub c: f64,
}

impl Moments {
    /// Checked constructor: finite, positive, strictly ordered A > B > C.
    pub fn new(a: f64, b: f64, c: f64) -> Result<Self, BadMoments> {
        let ok = [a, b, c].iter().all(|x| x.is_finite() && *x > 0.0) && a > b && b > c;
        if ok {
            Ok(Self { a, b, c })
        } else {
            Err(BadMoments { a, b, c })
        }
    }

    /// p = 1/B − 1/A = (A − B)/(AB) > 0, formed from the difference of the moments.
    pub fn p(&self) -> f64 {
        (self.a - self.b) / (self.a * self.b)
    }

    /// q = 1/C − 1/B = (B − C)/(BC) > 0, formed from the difference of the moments.
    pub fn q(&self) -> f64 {
        (self.b - self.c) / (self.b * self.c)
    }

    /// k² = (1/B − 1/A)/(1/C − 1/A) = p/(p + q), the paper's eq. (8).
    pub fn k2(&self) -> f64 {
        let (p, q) = (self.p(), self.q());
        p / (p + q)
    }

    /// Kinetic energy H0 = ½(G1²/A + G2²/B + G3²/C).
    pub fn energy(&self, g: &Vector3<f64>) -> f64 {
        0.5 * (g.x * g.x / self.a + g.y * g.y / self.b + g.z * g.z / self.c)
    }

    /// Angular velocity ω = I⁻¹G in principal axes.
    pub fn omega(&self, g: &Vector3<f64>) -> Vector3<f64> {
        Vector3::new(g.x / self.a, g.y / self.b, g.z / self.c)
    }

    /// Separatrix energy H_B = G²/2B.
    pub fn separatrix_energy(&self, g_norm: f64) -> f64 {
        0.5 * g_norm * g_norm / self.b
    }

    /// E = H0 − H_B computed from the components without cancellation of the large terms:
    /// E = ½(q G3² − p G1²).
    pub fn energy_offset(&self, g: &Vector3<f64>) -> f64 {
        0.5 * (self.q() * g.z * g.z - self.p() * g.x * g.x)
    }

    /// Area S = 4G arcsin k of each of D2, D3 on the Deprit cylinder (eq. 8), evaluated as
    /// 4G atan(√(p/q)) (the same angle, well conditioned also as k → 1).
    pub fn area_s(&self, g_norm: f64) -> f64 {
        4.0 * g_norm * self.p().sqrt().atan2(self.q().sqrt())
    }

    /// Area S̃ = 2πG − S of each of D1, D4 (eq. 9).
    pub fn area_s_tilde(&self, g_norm: f64) -> f64 {
        2.0 * PI * g_norm - self.area_s(g_norm)
    }

    /// Upper separatrix branch L(l) ≥ 0 (eq. 7), for l in [0, 2π]: the boundary of D1.
    /// The lower branch is −L(l).
    pub fn separatrix_l(&self, g_norm: f64, l: f64) -> f64 {
        let (p, q) = (self.p(), self.q());
        let s2 = l.sin().powi(2);
        // L² = G² p s² / (q + p s²), from E = 0 in the level-curve equation.
        g_norm * (p * s2 / (q + p * s2)).sqrt()
    }
}

/// The four domains of the Euler–Poinsot phase portrait bounded by the separatrices.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize,
)]
pub enum Domain {
    /// E > 0, G3 > 0: rotation about the +z (minor) axis.
    D1,
    /// E < 0, G1 > 0: rotation about the +x (major) axis.
    D2,
    /// E < 0, G1 < 0: rotation about the −x axis.
    D3,
    /// E > 0, G3 < 0: rotation about the −z axis.
    D4,
}

impl Domain {
    /// Whether the domain lies above the separatrix energy (D1, D4: rotation about the minor axis).
    pub fn above_separatrix(self) -> bool {
        matches!(self, Domain::D1 | Domain::D4)
    }

    /// The domain's index 1..=4.
    pub fn index(self) -> u8 {
        match self {
            Domain::D1 => 1,
            Domain::D2 => 2,
            Domain::D3 => 3,
            Domain::D4 => 4,
        }
    }
}

impl fmt::Display for Domain {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "D{}", self.index())
    }
}

/// Domain of the point G, or `None` exactly on a separatrix (E = 0 to the last bit). The sign
/// of E is taken on G/|G|, so that no |G| under- or overflows.
pub fn classify(m: &Moments, g: &Vector3<f64>) -> Option<Domain> {
    let n = g.norm();
    let e = if n > 0.0 && n.is_finite() {
        m.energy_offset(&(g / n))
    } else {
        m.energy_offset(g)
    };
    if e > 0.0 {
        // E > 0 forces G3 ≠ 0.
        Some(if g.z > 0.0 { Domain::D1 } else { Domain::D4 })
    } else if e < 0.0 {
        // E < 0 forces G1 ≠ 0.
        Some(if g.x > 0.0 { Domain::D2 } else { Domain::D3 })
    } else {
        None
    }
}

/// Andoyer–Deprit coordinates (l, L) of a point on the angular-momentum sphere.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Deprit {
    /// Angle l in [0, 2π).
    pub l: f64,
    /// L = G3 in [−G, G].
    pub big_l: f64,
}

impl Deprit {
    /// (l, L) from principal-axes components: G1 = √(G²−L²) sin l, G2 = √(G²−L²) cos l.
    pub fn from_components(g: &Vector3<f64>) -> Self {
        let l = g.x.atan2(g.y).rem_euclid(2.0 * PI);
        Self { l, big_l: g.z }
    }

    /// Principal-axes components of the point (l, L) on the sphere of radius `g_norm`.
    pub fn to_components(self, g_norm: f64) -> Vector3<f64> {
        let s = (g_norm * g_norm - self.big_l * self.big_l).max(0.0).sqrt();
        Vector3::new(s * self.l.sin(), s * self.l.cos(), self.big_l)
    }
}

/// An energy level described by two small, separately accurate, non-negative numbers:
/// its distance to the separatrix and its distance to the centre of its domain (the stable
/// rotation about x for D2/D3, the rotation about z for D1/D4), both in units of G².
///
/// Computing both from the components keeps each accurate to a few ulps of its own size at
/// either end of the domain, where the closed forms of the action need them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Level {
    /// |2E|/G², zero on the separatrix.
    pub to_separatrix: f64,
    /// For D1/D4: q − 2E/G² (zero for a pure rotation about z); for D2/D3: p + 2E/G²
    /// (zero for a pure rotation about x).
    pub to_centre: f64,
    /// Whether the level lies above the separatrix (D1/D4).
    pub above: bool,
}

impl Level {
    /// The level through the point G, computed from its components.
    pub fn from_components(m: &Moments, g: &Vector3<f64>) -> Self {
        // On the unit vector: the level is homogeneous in |G|.
        let g = &(g / g.norm());
        let g2 = 1.0;
        let (p, q) = (m.p(), m.q());
        let e2 = q * g.z * g.z - p * g.x * g.x; // 2E
        if e2 > 0.0 {
            // q G² − 2E = q(G1² + G2²) + p G1².
            Self {
                to_separatrix: e2 / g2,
                to_centre: (q * (g.x * g.x + g.y * g.y) + p * g.x * g.x) / g2,
                above: true,
            }
        } else {
            // p G² + 2E = p(G2² + G3²) + q G3².
            Self {
                to_separatrix: -e2 / g2,
                to_centre: (p * (g.y * g.y + g.z * g.z) + q * g.z * g.z) / g2,
                above: false,
            }
        }
    }

    /// The level with energy offset E = H0 − H_B on the sphere of radius `g_norm`. The distance
    /// to the centre is formed by subtraction, so it is accurate only away from the centre.
    pub fn from_energy_offset(m: &Moments, g_norm: f64, e: f64) -> Self {
        let e_rel = 2.0 * e / (g_norm * g_norm);
        if e > 0.0 {
            Self {
                to_separatrix: e_rel,
                to_centre: m.q() - e_rel,
                above: true,
            }
        } else {
            Self {
                to_separatrix: -e_rel,
                to_centre: m.p() + e_rel,
                above: false,
            }
        }
    }

    /// Whether the level is physically possible: both distances non-negative and finite.
    pub fn is_valid(&self) -> bool {
        self.to_separatrix.is_finite()
            && self.to_centre.is_finite()
            && self.to_separatrix >= 0.0
            && self.to_centre >= 0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Round trip (l, L) → G → (l, L) loses a few ulps of G: the tolerance allows 8.
    const ROUND_TRIP_TOL: f64 = 8.0 * f64::EPSILON;

    /// The direct difference H0 − H_B cancels: its error is a few ulps of H0 (~1e-16·H0); the
    /// component form agrees with it to that.
    const ENERGY_OFFSET_TOL: f64 = 1e-14;

    /// On the separatrix branch E vanishes up to the rounding of L(l) and of the components.
    const SEPARATRIX_E_TOL: f64 = 1e-15;

    #[test]
    fn deprit_round_trip_and_energy_formula() {
        let m = Moments::new(3.0, 2.0, 1.0).unwrap();
        let g_norm = 1.7;
        for i in 0..37 {
            for j in 1..20 {
                let d = Deprit {
                    l: 2.0 * PI * (i as f64 + 0.3) / 37.0,
                    big_l: g_norm * (2.0 * j as f64 / 20.0 - 1.0),
                };
                let g = d.to_components(g_norm);
                assert!((g.norm() - g_norm).abs() <= ROUND_TRIP_TOL * g_norm);
                let back = Deprit::from_components(&g);
                assert!((back.l - d.l).abs() <= ROUND_TRIP_TOL * 2.0 * PI);
                assert!((back.big_l - d.big_l).abs() <= ROUND_TRIP_TOL * g_norm);
                // Eq. (6): H0 in Deprit variables.
                let (s, c) = d.l.sin_cos();
                let h_dep = 0.5 * (s * s / m.a + c * c / m.b) * (g_norm * g_norm - d.big_l.powi(2))
                    + d.big_l.powi(2) / (2.0 * m.c);
                assert!((m.energy(&g) - h_dep).abs() <= ROUND_TRIP_TOL * h_dep * 4.0);
                let e_direct = m.energy(&g) - m.separatrix_energy(g_norm);
                assert!((m.energy_offset(&g) - e_direct).abs() <= ENERGY_OFFSET_TOL * h_dep);
            }
        }
    }

    #[test]
    fn domains_of_the_stationary_rotations() {
        let m = Moments::new(3.0, 2.0, 1.0).unwrap();
        let near = 1e-3;
        assert_eq!(
            classify(&m, &Vector3::new(near, near, 1.0)),
            Some(Domain::D1)
        );
        assert_eq!(
            classify(&m, &Vector3::new(near, near, -1.0)),
            Some(Domain::D4)
        );
        assert_eq!(
            classify(&m, &Vector3::new(1.0, near, near)),
            Some(Domain::D2)
        );
        assert_eq!(
            classify(&m, &Vector3::new(-1.0, near, near)),
            Some(Domain::D3)
        );
        // The saddle (rotation about y) lies on the separatrix.
        assert_eq!(classify(&m, &Vector3::new(0.0, 1.0, 0.0)), None);
    }

    #[test]
    fn separatrix_branch_has_separatrix_energy() {
        let m = Moments::new(4.0, 1.5, 1.25).unwrap();
        let g_norm = 0.75;
        for i in 0..50 {
            let l = 2.0 * PI * i as f64 / 50.0;
            let big_l = m.separatrix_l(g_norm, l);
            let g = Deprit { l, big_l }.to_components(g_norm);
            let e = m.energy_offset(&g);
            assert!(
                e.abs() <= SEPARATRIX_E_TOL * m.separatrix_energy(g_norm),
                "E = {e} at l = {l}"
            );
        }
    }

    #[test]
    fn moments_must_be_ordered() {
        assert!(Moments::new(2.0, 2.0, 1.0).is_err());
        assert!(Moments::new(1.0, 2.0, 3.0).is_err());
        assert!(Moments::new(3.0, 2.0, f64::NAN).is_err());
        assert!(Moments::new(3.0, 2.0, -1.0).is_err());
    }
}
