//! The exact solution of the frozen Euler–Poinsot problem (free rigid body, ε = 0) in principal
//! axes, through Jacobi elliptic functions: the reference for integrator tests.
//!
//! ## Model
//! dG/dt = G × ω, ω = I⁻¹G = (G1/A, G2/B, G3/C), A > B > C > 0 (x major, y intermediate,
//! z minor), as in `docs/physics.md`, § Conventions. With p = 1/B − 1/A, q = 1/C − 1/B and
//! r = p + q = 1/C − 1/A (formed from differences of the moments: [`Moments::p`],
//! [`Moments::q`]) the components read
//!
//! dG1/dt = q G2 G3, dG2/dt = −r G1 G3, dG3/dt = p G1 G2.
//!
//! G² and H0 = ½(G1²/A + G2²/B + G3²/C) are conserved; E = H0 − G²/2B.
//!
//! ## Solution
//! Let n = G/|G| and e = 2E/G² = q n3² − p n1². The level is described by two non-negative
//! quantities computed from the components without cancellation,
//! P = p(n2² + n3²) + q n3² = p + e and Q = q(n1² + n2²) + p n1² = q − e.
//! With u = ν t + u0 and (sn, cn, dn) = (sn, cn, dn)(u | m):
//!
//! - rotation about the major axis x (E < 0; D2 if G1 > 0, D3 if G1 < 0), σ = sign G1:
//!   G1 = σ G √(Q/r) dn, G2 = −σ G √(P/p) sn, G3 = G √(P/r) cn,
//!   m = qP/(pQ), 1 − m = −e r/(pQ), ν = G √(pQ);
//! - rotation about the minor axis z (E > 0; D1 if G3 > 0, D4 if G3 < 0), σ = sign G3:
//!   G1 = G √(Q/r) cn, G2 = −σ G √(Q/q) sn, G3 = σ G √(P/r) dn,
//!   m = pQ/(qP), 1 − m = e r/(qP), ν = G √(qP)
//!
//! (the second is the first with x ↔ z, p ↔ q, P ↔ Q). Both m and 1 − m are formed directly,
//! so 1 − m keeps its relative accuracy next to the separatrix, where it vanishes like |E|.
//!
//! With P G² = 2H0 − G²/A and Q G² = G²/C − 2H0 these are the formulas of Landau & Lifshitz
//! §37 with their I1 < I2 < I3 mapped to our C < B < A (I1 = C on z, I2 = B on y, I3 = A on x):
//! for 2H0 < G²/B,
//! ν = √((A−B)(G² − 2H0C)/(ABC)), m = (B−C)(2H0A − G²)/((A−B)(G² − 2H0C)),
//! G_x = ±√(A(G² − 2H0C)/(A−C)) dn, G_y ∝ √(B(2H0A − G²)/(A−B)) sn,
//! G_z ∝ √(C(2H0A − G²)/(A−C)) cn, and for 2H0 > G²/B the same with x and z (A and C)
//! exchanged. Their index order (z, y, x) is a left-handed relabelling of (x, y, z), which is
//! why one sign is negative here (G2 = −σ … sn). The signs were derived from the component
//! equations above, not taken from the book, and are checked by the tests: finite differences
//! of the solution against the ODE, and an independent RK4 integration.
//!
//! The initial phase: sn u0 = sin φ0 = −σ G2/|G2|max and cn u0 = cos φ0 = G3/|G3|max (about x)
//! or G1/|G1|max (about z) are normalised together, which fixes the amplitude φ0 ∈ (−π, π] as an
//! atan2 would; then u0 = F(φ0 | m), with F(φ | m) = sin φ · R_F(cos²φ, cos²φ + (1 − m) sin²φ, 1)
//! for |φ| ≤ π/2 (DLMF 19.25.5) and F(φ) = ±2K − F(π − φ) beyond. G(t) has the period
//! 4K(m)/ν in body axes (sn and cn have the period 4K, dn 2K).
//!
//! The motion is periodic only off the separatrix E = 0: [`EulerPoinsot::new`] refuses
//! |E| ≤ [`SEPARATRIX_REL_TOL`] · G²/2B. At the centres (G exactly along ±x or ±z) the solution
//! is the steady rotation, m = 0, and [`EulerPoinsot::period`] is that of the small
//! oscillations, 2π/ν.
//!
//! ## Jacobi elliptic functions
//! [`jacobi`] iterates the descending Landen transformation (DLMF §22.7(i), A&S 16.12)
//! k_{n+1} = (1 − k'_n)/(1 + k'_n), k'_{n+1} = 2√k'_n/(1 + k'_n) until k_N ≤ 1e-9, where
//! sn = sin, cn = cos, dn = 1 − ½ m_N sin² to f64 accuracy (DLMF §22.20(iii)). The same sequence
//! gives K(m) = (π/2) ∏ (1 + k_n) (DLMF §19.8(ii)), which equals π/(2·AGM(1, k')) (DLMF 19.8.5,
//! A&S 17.6; a test compares the two). Two choices keep every step free of cancellation for all
//! m ∈ [0, 1]:
//! - u is first reduced to |r| ≤ K/2 by the quarter-period shifts sn(r + K) = cn/dn,
//!   cn(r + K) = −k' sn/dn, dn(r + K) = k'/dn (DLMF Table 22.4.3), so |v| ≤ π/4 at the base;
//! - the functions are carried up the levels as w = sn/cn and dn:
//!   w_n = (1 + k) w/d, d_n = (1 + (1 − k) w²)/(1 + (1 + k) w²), with k = k_{n+1} and
//!   1 − k = 2k'_n/(1 + k'_n) — sums and products of positive numbers.
//!
//! The textbook forms lose accuracy as m → 1 (measured at 1 − m = 1e-30 while writing this):
//! the arcsine recursion of A&S 16.4 / DLMF §22.20(ii) by 1e-9 absolute, the Landen formulas
//! written in sn, cn, dn (the relative error of dn doubles per level) by 2e-14.
//! The error of [`jacobi`] is a few ulps times (1 + |u|), the factor coming from the reduction
//! of u by multiples of K: against mpmath, at 960 points with 1 − m from 1 down to 1e-300 and
//! |u| up to 1000, the worst was 2.1 ulps·(1 + |u|) (4.8 ulps for |u| < 5).
//!
//! ## Accuracy of [`EulerPoinsot::at`]
//! The absolute error of G(t) is a few ulps of |G| times (1 + ν|t|): the phase ν t carries the
//! rounding of ν. Measured (tests below): at(0) = g0 to 1.6e-15 |G|; |G| and H0 conserved to
//! 1.8e-15; agreement with RK4 to 2e-12 |G| over three periods. Close to the separatrix the
//! problem itself is ill-conditioned — the period grows like ln(1/|E|), so a relative change
//! δE/E moves the phase — and a numerical integration there departs from this solution by its
//! own energy error divided by |E|, however exact the reference.
//!
//! ## References
//! - L. D. Landau, E. M. Lifshitz, *Mechanics*, 3rd ed., §37.
//! - M. Abramowitz, I. A. Stegun, *Handbook of Mathematical Functions*, 16.4 (AGM method),
//!   16.12 (descending Landen transformation), 17.6 (AGM for K).
//! - DLMF §22.4 (periods, quarter-period shifts), §22.5 (special values), §22.7 (Landen
//!   transformations), §22.10 (limiting forms), §22.20 (computation), §19.8 (AGM and Landen
//!   for K), §19.25 (F through R_F).
//! - B. C. Carlson, "Numerical computation of real or complex elliptic integrals",
//!   Numer. Algorithms 10 (1995) 13–26 (R_F, computed by the `ellip` crate).

use crate::rigid_body::{BadMoments, Moments};
use std::f64::consts::FRAC_PI_2;

/// Relative distance |E|/H_B below which a starting point counts as on the separatrix: E is a
/// difference of terms of size G²/B, so its sign is not determined by f64 data much below this.
pub const SEPARATRIX_REL_TOL: f64 = 1e-14;

/// The Landen iteration stops once the modulus k_N is below this: then m_N ≤ 1e-18 and the
/// trigonometric base values are exact to far below an ulp.
const K_BASE: f64 = 1e-9;

/// Bound on the number of Landen levels: 1 − m = 5e-324 (the smallest f64) takes 12.
const MAX_LEVELS: usize = 24;

/// The elliptic functions sn, cn, dn(u | m) for a parameter m = k² ∈ [0, 1].
///
/// Returns `(sn, cn, dn)`. m = 0 gives (sin u, cos u, 1), m = 1 gives
/// (tanh u, sech u, sech u). NaN for m outside [0, 1] or a non-finite u. The absolute error is
/// a few ulps times (1 + |u|) (see the module docs for the method).
pub fn jacobi(u: f64, m: f64) -> (f64, f64, f64) {
    if !(0.0..=1.0).contains(&m) {
        return (f64::NAN, f64::NAN, f64::NAN);
    }
    Landen::new(m, 1.0 - m).eval(u)
}

/// The complete elliptic integral of the first kind K(m) = F(π/2 | m) for m ∈ [0, 1].
///
/// K(0) = π/2, K(1) = ∞, NaN outside [0, 1]. Computed by the descending Landen transformation
/// K(m) = (π/2) ∏ (1 + k_n), equivalent to π/(2·AGM(1, √(1 − m))); a few ulps.
pub fn ellip_k(m: f64) -> f64 {
    if !(0.0..=1.0).contains(&m) {
        return f64::NAN;
    }
    Landen::new(m, 1.0 - m).k
}

/// The descending Landen sequence of one parameter, computed once and reused for every u.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Landen {
    /// m = k².
    m: f64,
    /// 1 − m, given separately so that it keeps its relative accuracy near m = 1.
    m1: f64,
    /// k' = √(1 − m).
    kp: f64,
    /// K(m); ∞ for m = 1.
    k: f64,
    /// ∏ (1 + k_n) = 2K/π: the base-level argument is v = r/scale.
    scale: f64,
    /// k_n, n = 1..=levels.
    k_n: [f64; MAX_LEVELS],
    /// 1 − k_n, formed without cancellation as 2k'_{n−1}/(1 + k'_{n−1}).
    one_minus_k_n: [f64; MAX_LEVELS],
    /// Parameter m_N = k_N² of the base level.
    m_base: f64,
    /// Number of levels N.
    levels: usize,
}

impl Landen {
    /// The sequence for the parameter pair (m, m1 = 1 − m), both in [0, 1].
    fn new(m: f64, m1: f64) -> Self {
        let mut out = Self {
            m,
            m1,
            kp: m1.sqrt(),
            k: f64::INFINITY,
            scale: f64::INFINITY,
            k_n: [0.0; MAX_LEVELS],
            one_minus_k_n: [0.0; MAX_LEVELS],
            m_base: m,
            levels: 0,
        };
        if m1 == 0.0 {
            return out;
        }
        let (mut k, mut kp) = (m.sqrt(), out.kp);
        let mut scale = 1.0;
        while k > K_BASE && out.levels < MAX_LEVELS {
            let s = 1.0 + kp;
            // (1 − k')/(1 + k') is accurate while k' < 1/2; beyond, 1 − k' cancels and
            // k²/(1 + k')² is used instead (it doubles the relative error of k, which by then
            // is small and enters only through 1 + k).
            k = if kp < 0.5 {
                (1.0 - kp) / s
            } else {
                k * k / (s * s)
            };
            out.one_minus_k_n[out.levels] = 2.0 * kp / s;
            kp = 2.0 * kp.sqrt() / s;
            out.k_n[out.levels] = k;
            scale *= 1.0 + k;
            out.levels += 1;
        }
        out.m_base = k * k;
        out.scale = scale;
        out.k = FRAC_PI_2 * scale;
        out
    }

    /// (sn, cn, dn)(r) for |r| ≤ K/2, carried up the levels as w = sn/cn and dn.
    fn base(&self, r: f64) -> (f64, f64, f64) {
        let (s, c) = (r / self.scale).sin_cos();
        let mut w = s / c;
        let mut d = 1.0 - 0.5 * self.m_base * s * s;
        for n in (0..self.levels).rev() {
            let k = self.k_n[n];
            let w2 = w * w;
            w *= (1.0 + k) / d;
            d = (1.0 + self.one_minus_k_n[n] * w2) / (1.0 + (1.0 + k) * w2);
        }
        let h = 1.0_f64.hypot(w);
        (w / h, 1.0 / h, d)
    }

    /// (sn, cn, dn)(u | m).
    fn eval(&self, u: f64) -> (f64, f64, f64) {
        if !u.is_finite() {
            return (f64::NAN, f64::NAN, f64::NAN);
        }
        if self.m1 == 0.0 {
            let sech = 1.0 / u.cosh();
            return (u.tanh(), sech, sech);
        }
        if self.m == 0.0 {
            let (s, c) = u.sin_cos();
            return (s, c, 1.0);
        }
        let quarters = (u / self.k).round();
        let r = (-quarters).mul_add(self.k, u);
        let (s, c, d) = self.base(r);
        let kp = self.kp;
        match quarters.rem_euclid(4.0) as u8 {
            0 => (s, c, d),
            1 => (c / d, -kp * s / d, kp / d),
            2 => (-s, -c, d),
            _ => (-c / d, kp * s / d, kp / d),
        }
    }

    /// The incomplete integral F(φ | m) for the amplitude φ ∈ (−π, π] given by (sin φ, cos φ).
    fn incomplete_f(&self, s: f64, c: f64) -> f64 {
        // F(φ) = sin φ R_F(cos²φ, 1 − m sin²φ, 1) for |φ| ≤ π/2 (DLMF 19.25.5), with
        // 1 − m sin²φ = cos²φ + (1 − m) sin²φ free of cancellation.
        let c2 = c * c;
        let rf = ellip::elliprf(c2, c2 + self.m1 * s * s, 1.0).unwrap_or(f64::NAN);
        if c >= 0.0 {
            s * rf
        } else {
            // φ beyond ±π/2: F(φ) = ±2K − F(π − φ), and π − φ has the same sine, cosine −c.
            let half = if s >= 0.0 {
                2.0 * self.k
            } else {
                -2.0 * self.k
            };
            half - s * rf
        }
    }
}

/// Why an [`EulerPoinsot`] solution cannot be built.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum EulerPoinsotError {
    /// The moments are not finite, positive and strictly ordered A > B > C.
    #[error(transparent)]
    Moments(#[from] BadMoments),
    /// The initial angular momentum is zero or not finite.
    #[error(
        "initial angular momentum G = ({}, {}, {}) must be finite and non-zero",
        crate::text::short(*g1),
        crate::text::short(*g2),
        crate::text::short(*g3)
    )]
    BadMomentum {
        /// G1 as given.
        g1: f64,
        /// G2 as given.
        g2: f64,
        /// G3 as given.
        g3: f64,
    },
    /// The initial point lies on the separatrix, where the motion is not periodic.
    #[error(
        "initial angular momentum G = ({}, {}, {}) lies on the separatrix: \
         |E|/H_B = {} ≤ {}, the motion is not periodic",
        crate::text::short(*g1),
        crate::text::short(*g2),
        crate::text::short(*g3),
        crate::text::short(*rel_energy),
        crate::text::short(SEPARATRIX_REL_TOL)
    )]
    OnSeparatrix {
        /// G1 as given.
        g1: f64,
        /// G2 as given.
        g2: f64,
        /// G3 as given.
        g3: f64,
        /// |E|/H_B = 2B|E|/G², computed from the components.
        rel_energy: f64,
    },
}

/// Which axis the body rotates about, i.e. which component carries dn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Axis {
    /// E < 0: G1 ∝ dn, G3 ∝ cn (D2/D3).
    Major,
    /// E > 0: G3 ∝ dn, G1 ∝ cn (D1/D4).
    Minor,
}

/// The exact motion G(t) in principal axes of a free rigid body from G(0) = g0 (see the module
/// docs for the formulas).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EulerPoinsot {
    /// The elliptic functions of the level's parameter.
    fns: Landen,
    /// Which component carries dn.
    axis: Axis,
    /// Signed amplitude of the component carrying dn (G1 about x, G3 about z).
    amp_dn: f64,
    /// Signed amplitude of G2, which carries sn.
    amp_sn: f64,
    /// Amplitude of the component carrying cn (G3 about x, G1 about z).
    amp_cn: f64,
    /// ν: du/dt.
    nu: f64,
    /// u at t = 0.
    u0: f64,
}

impl EulerPoinsot {
    /// The solution for the moments A > B > C (about x, y, z) from G(0) = `g0`.
    ///
    /// Errors: moments not finite, positive and strictly ordered; `g0` zero or not finite;
    /// `g0` on the separatrix, |E| ≤ [`SEPARATRIX_REL_TOL`] · G²/2B.
    pub fn new(a: f64, b: f64, c: f64, g0: [f64; 3]) -> Result<Self, EulerPoinsotError> {
        let mom = Moments::new(a, b, c)?;
        let [g1, g2, g3] = g0;
        let bad = EulerPoinsotError::BadMomentum { g1, g2, g3 };
        if !g0.iter().all(|x| x.is_finite()) {
            return Err(bad);
        }
        // |G| and the unit vector n without overflow or underflow of G².
        let big = g0.iter().fold(0.0_f64, |acc, x| acc.max(x.abs()));
        if big == 0.0 {
            return Err(bad);
        }
        let h = g0.map(|x| x / big);
        let h_norm = (h[0] * h[0] + h[1] * h[1] + h[2] * h[2]).sqrt();
        let g_norm = big * h_norm;
        let n = h.map(|x| x / h_norm);
        let (n1s, n2s, n3s) = (n[0] * n[0], n[1] * n[1], n[2] * n[2]);

        let (p, q) = (mom.p(), mom.q());
        let r = p + q;
        // e = 2E/G², P = p + e, Q = q − e, each from the components without cancellation.
        let e = q * n3s - p * n1s;
        let big_p = p * (n2s + n3s) + q * n3s;
        let big_q = q * (n1s + n2s) + p * n1s;
        let rel_energy = e.abs() * b;
        if rel_energy <= SEPARATRIX_REL_TOL {
            return Err(EulerPoinsotError::OnSeparatrix {
                g1,
                g2,
                g3,
                rel_energy,
            });
        }

        // σ, and the component that carries cn.
        let (axis, sigma, n_cn) = if e < 0.0 {
            (Axis::Major, n[0].signum(), n[2])
        } else {
            (Axis::Minor, n[2].signum(), n[0])
        };
        // Amplitudes of the dn, sn and cn components per unit |G|, m, 1 − m and ν/|G|.
        let (a_dn, a_sn, a_cn, m, m1, nu_unit) = match axis {
            Axis::Major => (
                (big_q / r).sqrt(),
                (big_p / p).sqrt(),
                (big_p / r).sqrt(),
                q * big_p / (p * big_q),
                -e * r / (p * big_q),
                (p * big_q).sqrt(),
            ),
            Axis::Minor => (
                (big_p / r).sqrt(),
                (big_q / q).sqrt(),
                (big_q / r).sqrt(),
                p * big_q / (q * big_p),
                e * r / (q * big_p),
                (q * big_p).sqrt(),
            ),
        };
        let fns = Landen::new(m, m1);

        // Amplitude φ0 of u0: sin φ0 = −σ n2/a_sn, cos φ0 = n_cn/a_cn, normalised together.
        // At a centre both amplitudes vanish and any phase will do.
        let (ys, xc) = if a_sn > 0.0 && a_cn > 0.0 {
            (-sigma * n[1] / a_sn, n_cn / a_cn)
        } else {
            (0.0, 1.0)
        };
        let hyp = ys.hypot(xc);
        let u0 = fns.incomplete_f(ys / hyp, xc / hyp);

        Ok(Self {
            fns,
            axis,
            amp_dn: sigma * g_norm * a_dn,
            amp_sn: -sigma * g_norm * a_sn,
            amp_cn: g_norm * a_cn,
            nu: g_norm * nu_unit,
            u0,
        })
    }

    /// G(t) in principal axes, G(0) = g0, for any real t (negative t runs the motion
    /// backwards). The absolute error is a few ulps of |G| times (1 + ν|t|) with ν = 4K/period;
    /// NaN for a non-finite t.
    pub fn at(&self, t: f64) -> [f64; 3] {
        let (sn, cn, dn) = self.fns.eval(self.nu.mul_add(t, self.u0));
        let (along_dn, g2, along_cn) = (self.amp_dn * dn, self.amp_sn * sn, self.amp_cn * cn);
        match self.axis {
            Axis::Major => [along_dn, g2, along_cn],
            Axis::Minor => [along_cn, g2, along_dn],
        }
    }

    /// The period 4K(m)/ν of G(t) in body axes (at a centre, where G is constant, the period of
    /// the small oscillations about it).
    pub fn period(&self) -> f64 {
        4.0 * self.fns.k / self.nu
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rigid_body::classify;
    use nalgebra::Vector3;
    use std::f64::consts::PI;

    const EPS: f64 = f64::EPSILON;

    /// sn, cn, dn are each accurate to a few ulps·(1 + |u|) (measured ≤ 2.1 against mpmath);
    /// a sum of squares or a comparison of two evaluations doubles that: 8 ulps·(1 + |u|).
    const FN_ULPS: f64 = 8.0;

    /// Step in u of the central differences of sn, cn, dn. The truncation error is
    /// h²/6·|f'''| ≤ 1.5 h² (|sn'''|, |cn'''|, |dn'''| ≤ 1 + 7m ≤ 8).
    const FN_FD_STEP: f64 = 1e-5;

    /// K(m) against mpmath or the Γ(1/4) closed form: a product of ≤ 15 rounded factors.
    const K_ULPS: f64 = 8.0;

    /// K(m) against an independent AGM in the test: both a few ulps, K up to ~20 near m = 1.
    const K_AGM_ULPS: f64 = 16.0;

    /// G(t) is accurate to a few ulps of |G|·(1 + ν|t|) (the phase carries ν's rounding);
    /// 32 ulps leaves room for the amplitudes' square roots and the Carlson phase.
    const AT_ULPS: f64 = 32.0;

    /// at(0) = g0 relative to |G|: u0 from R_F and the inversion are a few ulps each.
    const START_TOL: f64 = 1e-14;

    /// |G| and H0 along at(t), relative: squares of a few-ulp components, summed.
    const CONSERVATION_TOL: f64 = 1e-14;

    /// Central-difference step δ of the ODE check, as δ·Ω with Ω = |G|/C ≥ |ω|.
    const FD_STEP_OMEGA: f64 = 3e-4;

    /// ODE check: |d³G/dt³| ≤ 6|G|Ω³ (G' = G × I⁻¹G, |I⁻¹| = 1/C), so the truncation error
    /// of the central difference is ≤ δ²|G|Ω³, i.e. (δΩ)² relative to |G|Ω.
    const FD_TRUNCATION: f64 = FD_STEP_OMEGA * FD_STEP_OMEGA;

    /// Classical RK4 step, in units of the elliptic argument: ν h. The global error scales as
    /// (ν h)⁴ · ν t; 5e-4 over three periods keeps it below 1e-12 |G| (measured).
    const RK4_DU: f64 = 5e-4;

    /// The comparison over three whole periods is made for |E|/H_B above this; closer to the
    /// separatrix the problem itself is ill-conditioned (the RK4 error in E shifts the period
    /// by δE/E): at 1e-6 the two differ by up to 4e-9, at 1e-10 by 5e-8 (measured).
    const RK4_LONG_MIN_REL_ENERGY: f64 = 1e-3;

    /// RK4 against the exact solution, relative to |G|.
    const RK4_TOL: f64 = 1e-10;

    /// Relative amplitude a of the small oscillations about x and z. The period differs from
    /// the linearised one by K(m)/(π/2) − 1 ≈ m/4 and the change of ν, O(a²), with
    /// m ≤ 2a²(1 + q/p + p/q): the test allows 2a²(1 + q/p + p/q), 1e-9 to 2e-5 here.
    const SMALL_OSC_AMPLITUDE: f64 = 1e-4;

    /// Closed-form limit formulas (DLMF 22.10) whose remainders are below 1e-19 here.
    const LIMIT_ULPS: f64 = 8.0;

    /// Parameters from 0 to 1, the ends and both near-ends included.
    fn parameters() -> Vec<f64> {
        vec![
            0.0,
            1e-300,
            1e-12,
            0.1,
            0.3,
            0.5,
            0.7,
            0.9,
            0.99,
            1.0 - 2f64.powi(-20),
            1.0 - 2f64.powi(-40),
            1.0 - 2f64.powi(-52),
            1.0,
        ]
    }

    /// Arguments over ±3K (±30 for m = 1), irregularly spaced, with 0 and ±K-multiples near.
    fn arguments(m: f64) -> Vec<f64> {
        let span = if m < 1.0 { 3.0 * ellip_k(m) } else { 30.0 };
        (-50..=50)
            .map(|i| span * (i as f64 / 50.0 + 0.003 * (i as f64).sin()))
            .collect()
    }

    fn ulps(err: f64, u: f64) -> f64 {
        err / (EPS * (1.0 + u.abs()))
    }

    #[test]
    fn jacobi_identities() {
        let mut worst: f64 = 0.0;
        for m in parameters() {
            for u in arguments(m) {
                let (sn, cn, dn) = jacobi(u, m);
                let e1 = (sn * sn + cn * cn - 1.0).abs();
                // dn² + m sn² = 1, written as dn² − cn² − (1 − m) sn² = 0 to keep 1 − m exact.
                let e2 = (dn * dn - cn * cn - (1.0 - m) * sn * sn).abs();
                let e3 = (dn * dn + m * sn * sn - 1.0).abs();
                worst = worst.max(ulps(e1.max(e2).max(e3), u));
                assert!(ulps(e1.max(e2).max(e3), u) <= FN_ULPS, "m = {m}, u = {u}");
            }
        }
        eprintln!("jacobi identities: worst {worst:.2} ulps·(1+|u|)");
    }

    #[test]
    fn jacobi_derivatives_by_central_differences() {
        let h = FN_FD_STEP;
        let mut worst: f64 = 0.0;
        for m in parameters() {
            for u in arguments(m) {
                let (sn, cn, dn) = jacobi(u, m);
                let (s_p, c_p, d_p) = jacobi(u + h, m);
                let (s_m, c_m, d_m) = jacobi(u - h, m);
                let fd = [
                    (s_p - s_m) / (2.0 * h),
                    (c_p - c_m) / (2.0 * h),
                    (d_p - d_m) / (2.0 * h),
                ];
                let exact = [cn * dn, -sn * dn, -m * sn * cn];
                let tol = 1.5 * h * h + FN_ULPS * EPS * (1.0 + u.abs() + h) / h;
                for (f, e) in fd.iter().zip(exact) {
                    worst = worst.max((f - e).abs() / tol);
                    assert!((f - e).abs() <= tol, "m = {m}, u = {u}: {f} vs {e}");
                }
            }
        }
        eprintln!("jacobi derivatives: worst {worst:.3} of tolerance");
    }

    #[test]
    fn jacobi_limits_m0_and_m1() {
        for u in arguments(0.0) {
            // The exact ends are the elementary functions themselves.
            assert_eq!(jacobi(u, 0.0), (u.sin(), u.cos(), 1.0));
            let sech = 1.0 / u.cosh();
            assert_eq!(jacobi(u, 1.0), (u.tanh(), sech, sech));
        }
        // Near the ends: the first-order expansions DLMF 22.10.1–3 (m = 1e-10) and 22.10.4–6
        // (1 − m = 2⁻⁴⁰), whose remainders (checked with mpmath) are below 1e-19 for |u| ≤ 10, 5.
        let m = 1e-10;
        for i in -40..=40 {
            let u = 0.25 * i as f64 + 0.01;
            let (s, c) = u.sin_cos();
            let a = 0.25 * m * (u - s * c);
            let (sn, cn, dn) = jacobi(u, m);
            let tol = LIMIT_ULPS * EPS * (1.0 + u.abs());
            assert!((sn - (s - a * c)).abs() <= tol, "sn, m = {m}, u = {u}");
            assert!((cn - (c + a * s)).abs() <= tol, "cn, m = {m}, u = {u}");
            assert!(
                (dn - (1.0 - 0.5 * m * s * s)).abs() <= tol,
                "dn, m = {m}, u = {u}"
            );
        }
        let m1 = 2f64.powi(-40);
        for i in -20..=20 {
            let u = 0.25 * i as f64 + 0.01;
            let (th, sech) = (u.tanh(), 1.0 / u.cosh());
            let (sh, ch) = (u.sinh(), u.cosh());
            let (sn, cn, dn) = jacobi(u, 1.0 - m1);
            let tol = LIMIT_ULPS * EPS * (1.0 + u.abs());
            let sn_x = th + 0.25 * m1 * (sh * ch - u) * sech * sech;
            let cn_x = sech - 0.25 * m1 * (sh * ch - u) * th * sech;
            let dn_x = sech + 0.25 * m1 * (sh * ch + u) * th * sech;
            assert!((sn - sn_x).abs() <= tol, "sn, 1 − m = {m1}, u = {u}");
            assert!((cn - cn_x).abs() <= tol, "cn, 1 − m = {m1}, u = {u}");
            assert!((dn - dn_x).abs() <= tol, "dn, 1 − m = {m1}, u = {u}");
        }
    }

    #[test]
    fn jacobi_quarter_and_half_quarter_period() {
        for m in parameters().into_iter().filter(|&m| m < 1.0) {
            let k = ellip_k(m);
            let kp = (1.0 - m).sqrt();
            let tol = FN_ULPS * EPS * (1.0 + k);
            let (sn, cn, dn) = jacobi(k, m);
            assert!((sn - 1.0).abs() <= tol && cn.abs() <= tol, "m = {m}");
            assert!((dn - kp).abs() <= tol, "m = {m}");
            // DLMF 22.5.2: sn(K/2) = 1/√(1 + k'), cn(K/2) = √(k'/(1 + k')), dn(K/2) = √k'.
            let (sn, cn, dn) = jacobi(0.5 * k, m);
            assert!((sn - 1.0 / (1.0 + kp).sqrt()).abs() <= tol, "m = {m}");
            assert!((cn - (kp / (1.0 + kp)).sqrt()).abs() <= tol, "m = {m}");
            assert!((dn - kp.sqrt()).abs() <= tol, "m = {m}");
        }
    }

    #[test]
    fn jacobi_periodicity() {
        for m in parameters().into_iter().filter(|&m| m < 1.0) {
            let k = ellip_k(m);
            for u in arguments(m) {
                let (sn, cn, dn) = jacobi(u, m);
                let (s4, c4, _) = jacobi(u + 4.0 * k, m);
                let (s2, c2, d2) = jacobi(u + 2.0 * k, m);
                let tol = FN_ULPS * EPS * (1.0 + u.abs() + 4.0 * k);
                assert!(
                    (s4 - sn).abs() <= tol && (c4 - cn).abs() <= tol,
                    "m = {m}, u = {u}"
                );
                assert!(
                    (s2 + sn).abs() <= tol && (c2 + cn).abs() <= tol,
                    "m = {m}, u = {u}"
                );
                assert!((d2 - dn).abs() <= tol, "m = {m}, u = {u}");
            }
        }
    }

    /// (u, m, sn, cn, dn) from mpmath 1.3.0 at 60 digits, rounded to the nearest f64:
    /// `[mp.ellipfun(f, mp.mpf(u), m=mp.mpf(m)) for f in ('sn', 'cn', 'dn')]`, with u and m the
    /// exact f64 values below (1 − 2⁻⁴⁰ and 1 − 2⁻⁵² are exact in f64).
    const JACOBI_REFERENCE: [(f64, f64, f64, f64, f64); 11] = [
        (
            0.3,
            0.5,
            0.2934127331684554,
            0.9559858618277871,
            0.9782405041743613,
        ),
        (
            1.7,
            0.5,
            0.9940477007408606,
            0.10894571424250056,
            0.7112907874603075,
        ),
        (
            -2.9,
            0.9,
            -0.9946607832063695,
            -0.1031984803729762,
            0.331036151675557,
        ),
        (
            0.8,
            0.1,
            0.7121154225515612,
            0.7020624081691109,
            0.9743147142973985,
        ),
        (
            5.0,
            0.99,
            0.985572808289661,
            -0.16925200016552566,
            0.19585652188382902,
        ),
        (
            -7.1,
            0.7,
            0.8676804980781413,
            0.49712227193605857,
            0.6877436930124536,
        ),
        (
            2.0,
            1e-06,
            0.9092976742666089,
            -0.41614629587842794,
            0.9999995865887843,
        ),
        (
            -3.3,
            1.0 - 9.094947017729282e-13,
            -0.9972829600993648,
            0.07366612176196616,
            0.07366612176810575,
        ),
        (
            12.5,
            1.0 - 9.094947017729282e-13,
            0.999999999972451,
            7.422799926528996e-06,
            7.483812761621023e-06,
        ),
        (
            20.0,
            1.0 - 2.220446049250313e-16,
            1.0,
            -9.343732022390679e-09,
            1.758834651214492e-08,
        ),
        (
            -31.0,
            1.0 - 2.220446049250313e-16,
            -0.9999996749663771,
            -0.0008062674123299303,
            0.0008062674124676294,
        ),
    ];

    #[test]
    fn val_jacobi_mpmath() {
        let mut worst: f64 = 0.0;
        for (u, m, sn, cn, dn) in JACOBI_REFERENCE {
            let got = jacobi(u, m);
            let err = (got.0 - sn)
                .abs()
                .max((got.1 - cn).abs())
                .max((got.2 - dn).abs());
            worst = worst.max(ulps(err, u));
            assert!(ulps(err, u) <= FN_ULPS / 2.0, "u = {u}, m = {m}: {got:?}");
        }
        eprintln!("jacobi vs mpmath: worst {worst:.2} ulps·(1+|u|)");
    }

    /// (m, K(m)) from mpmath 1.3.0 `mp.ellipk(mp.mpf(m))` at 60 digits, rounded to f64.
    const K_REFERENCE: [(f64, f64); 7] = [
        (0.1, 1.6124413487202194),
        (0.5, 1.8540746773013719),
        (0.9, 2.5780921133481733),
        (0.99, 3.695637362989874),
        (1e-10, 1.5707963268341665),
        (1.0 - 9.094947017729282e-13, 15.249237972322037),
        (1.0 - 2.220446049250313e-16, 19.40812105567847),
    ];

    #[test]
    fn val_ellip_k() {
        assert_eq!(ellip_k(0.0), FRAC_PI_2);
        assert_eq!(ellip_k(1.0), f64::INFINITY);
        // K(1/2) = Γ(1/4)²/(4√π) (DLMF 19.6.2 with 19.20.2), 1.854074677301371918433850…
        let k_half = 1.854_074_677_301_372;
        assert!((ellip_k(0.5) - k_half).abs() <= K_ULPS * EPS * k_half);
        for (m, k) in K_REFERENCE {
            assert!((ellip_k(m) - k).abs() <= K_ULPS * EPS * k, "m = {m}");
        }
        // π/(2 AGM(1, √(1 − m))) by a plain AGM loop, independent of the Landen product.
        for m in parameters().into_iter().filter(|&m| m < 1.0) {
            let (mut a, mut b) = (1.0_f64, (1.0 - m).sqrt());
            while (a - b).abs() > EPS * a {
                (a, b) = (0.5 * (a + b), (a * b).sqrt());
            }
            let k_agm = FRAC_PI_2 / a;
            assert!(
                (ellip_k(m) - k_agm).abs() <= K_AGM_ULPS * EPS * k_agm,
                "m = {m}"
            );
        }
    }

    #[test]
    fn jacobi_out_of_domain_is_nan() {
        for m in [-0.1, 1.1, f64::NAN] {
            let (s, c, d) = jacobi(0.5, m);
            assert!(s.is_nan() && c.is_nan() && d.is_nan(), "m = {m}");
            assert!(ellip_k(m).is_nan(), "m = {m}");
        }
        for u in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let (s, c, d) = jacobi(u, 0.5);
            assert!(s.is_nan() && c.is_nan() && d.is_nan(), "u = {u}");
        }
        // The smallest positive 1 − m still takes a finite number of Landen levels.
        let l = Landen::new(1.0, f64::MIN_POSITIVE * EPS);
        assert!(
            l.levels < MAX_LEVELS && l.k.is_finite(),
            "{} levels",
            l.levels
        );
        eprintln!("Landen levels at 1 − m = 5e-324: {}, K = {}", l.levels, l.k);
    }

    // ----- Euler–Poinsot -----

    /// Moment sets: generic, close A ≈ B, close B ≈ C, and a flat body.
    const MOMENTS: [(f64, f64, f64); 5] = [
        (3.0, 2.0, 1.0),
        (1.3, 1.0, 0.4),
        (10.0, 9.9, 1.0),
        (2.0, 1.01, 1.0),
        (1.0, 0.5, 0.01),
    ];

    /// Starting points: first-octant directions (both regimes for every moment set, the
    /// centres, points with zero components) under all eight sign flips, scaled to |G| = 2.5,
    /// and points at relative energy ±1e-6 and ±1e-10 from the separatrix.
    fn cases() -> Vec<((f64, f64, f64), [f64; 3])> {
        let dirs: [[f64; 3]; 11] = [
            [1.0, 0.2, 0.1],
            [0.7, 0.6, 0.3],
            [0.5, 0.8, 0.4],
            [0.3, 0.6, 0.8],
            [0.1, 0.3, 1.0],
            [0.6, 0.75, 0.5],
            [1.0, 0.0, 0.0],
            [0.0, 0.0, 1.0],
            [0.6, 0.0, 0.8],
            [0.0, 0.9, 0.2],
            [0.2, 0.9, 0.0],
        ];
        let mut out = Vec::new();
        for &(a, b, c) in &MOMENTS {
            let mom = Moments::new(a, b, c).unwrap();
            let (p, q) = (mom.p(), mom.q());
            let mut firsts: Vec<[f64; 3]> = dirs
                .iter()
                .map(|d| {
                    let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
                    d.map(|x| 2.5 * x / n)
                })
                .collect();
            for rel in [1e-6, -1e-6, 1e-10, -1e-10] {
                // n2 = 0.5, and q n3² − p n1² = 2E/G² = rel/B on the unit sphere.
                let n3s = (rel / b + 0.75 * p) / (p + q);
                firsts.push([(0.75 - n3s).sqrt(), 0.5, n3s.sqrt()].map(|x| 2.5 * x));
            }
            for g in firsts {
                for flips in 0..8 {
                    let s = |i: usize| if flips & (1 << i) != 0 { -1.0 } else { 1.0 };
                    out.push(((a, b, c), [s(0) * g[0], s(1) * g[1], s(2) * g[2]]));
                }
            }
        }
        out
    }

    fn v(g: [f64; 3]) -> Vector3<f64> {
        Vector3::new(g[0], g[1], g[2])
    }

    /// The right-hand side G × I⁻¹G.
    fn rhs(mom: &Moments, g: &Vector3<f64>) -> Vector3<f64> {
        g.cross(&mom.omega(g))
    }

    #[test]
    fn cases_cover_both_regimes_and_all_domains() {
        let mut seen = [0usize; 4];
        for ((a, b, c), g0) in cases() {
            let mom = Moments::new(a, b, c).unwrap();
            let d = classify(&mom, &v(g0)).expect("no case on a separatrix");
            seen[d.index() as usize - 1] += 1;
        }
        assert!(seen.iter().all(|&n| n >= 40), "{seen:?}");
    }

    #[test]
    fn starts_at_g0() {
        let mut worst: f64 = 0.0;
        for ((a, b, c), g0) in cases() {
            let ep = EulerPoinsot::new(a, b, c, g0).unwrap();
            let err = (v(ep.at(0.0)) - v(g0)).norm() / v(g0).norm();
            worst = worst.max(err);
            assert!(
                err <= START_TOL,
                "{:?} {g0:?}: at(0) = {:?}",
                (a, b, c),
                ep.at(0.0)
            );
        }
        eprintln!("at(0) vs g0: worst {worst:.2e} relative");
    }

    #[test]
    fn val_ode_by_central_differences() {
        let mut worst: f64 = 0.0;
        for ((a, b, c), g0) in cases() {
            let mom = Moments::new(a, b, c).unwrap();
            let ep = EulerPoinsot::new(a, b, c, g0).unwrap();
            let g_norm = v(g0).norm();
            let omega_max = g_norm / c;
            let delta = FD_STEP_OMEGA / omega_max;
            let period = ep.period();
            for i in 0..=26 {
                let t = period * i as f64 / 13.0 + 0.1 * delta;
                let fd = (v(ep.at(t + delta)) - v(ep.at(t - delta))) / (2.0 * delta);
                let exact = rhs(&mom, &v(ep.at(t)));
                let rounding = AT_ULPS * EPS * (1.0 + ep.nu * (t + delta)) / FD_STEP_OMEGA;
                let err = (fd - exact).norm() / (g_norm * omega_max);
                worst = worst.max(err / (FD_TRUNCATION + rounding));
                assert!(
                    err <= FD_TRUNCATION + rounding,
                    "{:?} {g0:?} t = {t}: {err:e}",
                    (a, b, c)
                );
            }
        }
        eprintln!("ODE by central differences: worst {worst:.3} of the bound");
    }

    #[test]
    fn conserves_norm_and_energy() {
        let mut worst: f64 = 0.0;
        for ((a, b, c), g0) in cases() {
            let mom = Moments::new(a, b, c).unwrap();
            let ep = EulerPoinsot::new(a, b, c, g0).unwrap();
            let (g_norm, h0) = (v(g0).norm(), mom.energy(&v(g0)));
            let period = ep.period();
            for i in 0..200 {
                let g = v(ep.at(period * (3.0 * i as f64 / 200.0)));
                let e_norm = (g.norm() - g_norm).abs() / g_norm;
                let e_energy = (mom.energy(&g) - h0).abs() / h0;
                worst = worst.max(e_norm).max(e_energy);
                assert!(
                    e_norm <= CONSERVATION_TOL,
                    "{:?} {g0:?}: |G| {e_norm:e}",
                    (a, b, c)
                );
                assert!(
                    e_energy <= CONSERVATION_TOL,
                    "{:?} {g0:?}: H0 {e_energy:e}",
                    (a, b, c)
                );
            }
        }
        eprintln!("conservation: worst {worst:.2e} relative");
    }

    #[test]
    fn periodic_with_period() {
        let mut worst: f64 = 0.0;
        for ((a, b, c), g0) in cases() {
            let ep = EulerPoinsot::new(a, b, c, g0).unwrap();
            let (g_norm, period) = (v(g0).norm(), ep.period());
            for i in 0..20 {
                let t = period * (i as f64 / 7.0 - 1.0);
                for n in [1.0, 2.0, 1000.0] {
                    let later = t + n * period;
                    let err = (v(ep.at(later)) - v(ep.at(t))).norm() / g_norm;
                    let tol = AT_ULPS * EPS * (1.0 + ep.nu * later.abs().max(t.abs()));
                    worst = worst.max(err / tol);
                    assert!(
                        err <= tol,
                        "{:?} {g0:?} t = {t}, n = {n}: {err:e}",
                        (a, b, c)
                    );
                }
            }
        }
        eprintln!("periodicity: worst {worst:.3} of the tolerance");
    }

    #[test]
    fn stays_in_its_domain() {
        for ((a, b, c), g0) in cases() {
            let mom = Moments::new(a, b, c).unwrap();
            let ep = EulerPoinsot::new(a, b, c, g0).unwrap();
            let d0 = classify(&mom, &v(g0));
            for i in 0..50 {
                let g = v(ep.at(ep.period() * i as f64 / 37.0));
                assert_eq!(classify(&mom, &g), d0, "{:?} {g0:?}", (a, b, c));
            }
        }
    }

    /// Classical RK4 for dG/dt = G × I⁻¹G.
    fn rk4_step(mom: &Moments, g: &Vector3<f64>, h: f64) -> Vector3<f64> {
        let k1 = rhs(mom, g);
        let k2 = rhs(mom, &(g + 0.5 * h * k1));
        let k3 = rhs(mom, &(g + 0.5 * h * k2));
        let k4 = rhs(mom, &(g + h * k3));
        g + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    }

    /// |E|/H_B = 2B|E|/G² of a starting point.
    fn rel_energy(mom: &Moments, g: &Vector3<f64>) -> f64 {
        (2.0 * mom.b * mom.energy_offset(g) / g.norm_squared()).abs()
    }

    #[test]
    fn val_rk4_over_three_periods() {
        let mut worst: f64 = 0.0;
        let mut checked = 0;
        for ((a, b, c), g0) in cases() {
            let mom = Moments::new(a, b, c).unwrap();
            if rel_energy(&mom, &v(g0)) < RK4_LONG_MIN_REL_ENERGY {
                continue;
            }
            checked += 1;
            let ep = EulerPoinsot::new(a, b, c, g0).unwrap();
            let g_norm = v(g0).norm();
            let per_period = (4.0 * ep.fns.k / RK4_DU).ceil() as usize;
            let h = ep.period() / per_period as f64;
            let mut g = v(g0);
            for step in 1..=3 * per_period {
                g = rk4_step(&mom, &g, h);
                if step % (per_period / 8).max(1) == 0 {
                    let err = (g - v(ep.at(step as f64 * h))).norm() / g_norm;
                    worst = worst.max(err);
                    assert!(
                        err <= RK4_TOL,
                        "{:?} {g0:?} step {step}: {err:e}",
                        (a, b, c)
                    );
                }
            }
        }
        assert!(checked >= 300, "{checked} cases");
        eprintln!("RK4 vs exact over three periods: worst {worst:.2e} relative");
    }

    #[test]
    fn val_rk4_restarted_each_unit_of_u() {
        // Near the separatrix G(t) is ill-conditioned (the period varies as ln(1/|E|)), so the
        // long comparison above cannot hold at 1e-10. Restarting RK4 from the exact solution
        // after every Δu = 1 (the e-folding time of the saddle) compares the solution with the
        // ODE at the same tolerance over three whole periods, in every case.
        let mut worst: f64 = 0.0;
        for ((a, b, c), g0) in cases() {
            let mom = Moments::new(a, b, c).unwrap();
            let ep = EulerPoinsot::new(a, b, c, g0).unwrap();
            let g_norm = v(g0).norm();
            let per_unit = (1.0 / RK4_DU).ceil() as usize;
            let h = 1.0 / (ep.nu * per_unit as f64);
            let units = (3.0 * ep.period() * ep.nu).ceil() as usize;
            for unit in 0..units {
                let t0 = unit as f64 / ep.nu;
                let mut g = v(ep.at(t0));
                for _ in 0..per_unit {
                    g = rk4_step(&mom, &g, h);
                }
                let err = (g - v(ep.at(t0 + per_unit as f64 * h))).norm() / g_norm;
                worst = worst.max(err);
                assert!(
                    err <= RK4_TOL,
                    "{:?} {g0:?} unit {unit}: {err:e}",
                    (a, b, c)
                );
            }
        }
        eprintln!("RK4 restarted each unit of u: worst {worst:.2e} relative");
    }

    #[test]
    fn val_period_small_oscillations() {
        for &(a, b, c) in &MOMENTS {
            let g = 1.7;
            // About x: Ω² = (A−B)(A−C)/(BC) · (G/A)²; about z: Ω² = (A−C)(B−C)/(AB) · (G/C)².
            let omega_x = g / a * ((a - b) * (a - c) / (b * c)).sqrt();
            let omega_z = g / c * ((a - c) * (b - c) / (a * b)).sqrt();
            for (g0, omega) in [
                ([g, 0.0, 0.0], omega_x),
                ([-g, 0.0, 0.0], omega_x),
                ([0.0, 0.0, g], omega_z),
                ([0.0, 0.0, -g], omega_z),
            ] {
                let ep = EulerPoinsot::new(a, b, c, g0).unwrap();
                let want = 2.0 * PI / omega;
                assert!((ep.period() - want).abs() <= K_ULPS * EPS * want, "{g0:?}");
                assert_eq!(ep.at(12.3), g0, "a centre is a fixed point");
            }
            let s = SMALL_OSC_AMPLITUDE * g;
            let near_x = EulerPoinsot::new(a, b, c, [g, s, s]).unwrap();
            let near_z = EulerPoinsot::new(a, b, c, [s, s, g]).unwrap();
            let (px, pz) = (2.0 * PI / omega_x, 2.0 * PI / omega_z);
            let mom = Moments::new(a, b, c).unwrap();
            let (p, q) = (mom.p(), mom.q());
            let tol = 2.0 * SMALL_OSC_AMPLITUDE.powi(2) * (1.0 + q / p + p / q);
            let (ex, ez) = ((near_x.period() - px) / px, (near_z.period() - pz) / pz);
            eprintln!(
                "small oscillations {:?}: {ex:.2e}, {ez:.2e} (tolerance {tol:.1e})",
                (a, b, c)
            );
            assert!(ex.abs() <= tol && ez.abs() <= tol);
        }
    }

    #[test]
    fn rejects_bad_input() {
        let g0 = [1.0, 0.5, 0.2];
        for (a, b, c) in [
            (2.0, 3.0, 1.0),
            (3.0, 2.0, 2.0),
            (3.0, 2.0, 0.0),
            (f64::NAN, 2.0, 1.0),
        ] {
            assert!(
                matches!(
                    EulerPoinsot::new(a, b, c, g0),
                    Err(EulerPoinsotError::Moments(_))
                ),
                "{:?}",
                (a, b, c)
            );
        }
        for g in [[0.0; 3], [f64::NAN, 1.0, 0.0], [1.0, f64::INFINITY, 0.0]] {
            assert!(
                matches!(
                    EulerPoinsot::new(3.0, 2.0, 1.0, g),
                    Err(EulerPoinsotError::BadMomentum { .. })
                ),
                "{g:?}"
            );
        }
        // The intermediate axis and a separatrix point (q n3² = p n1² for (3, 2, 1):
        // n3²/n1² = 1/3), exact up to the rounding of √3.
        for g in [[0.0, 1.0, 0.0], [0.0, -2.0, 0.0], [3f64.sqrt(), 0.7, 1.0]] {
            let err = EulerPoinsot::new(3.0, 2.0, 1.0, g).unwrap_err();
            assert!(
                matches!(err, EulerPoinsotError::OnSeparatrix { .. }),
                "{g:?}: {err}"
            );
            assert!(err.to_string().contains("separatrix"));
        }
        // Just off it (|E|/H_B ≈ 1e-12) the motion is periodic and accepted.
        let n3s: f64 = (1e-12 / 2.0 + 0.75 / 6.0) / (1.0 / 6.0 + 0.5);
        assert!(EulerPoinsot::new(3.0, 2.0, 1.0, [(0.75 - n3s).sqrt(), 0.5, n3s.sqrt()]).is_ok());
    }

    #[test]
    fn scale_invariance_of_the_magnitude() {
        // G(t) for λ g0 is λ G(λ t): checks the normalisation, also at extreme magnitudes.
        let ep = EulerPoinsot::new(3.0, 2.0, 1.0, [0.7, 0.6, 0.3]).unwrap();
        for lambda in [1e-150, 1e150] {
            let big = EulerPoinsot::new(3.0, 2.0, 1.0, [0.7 * lambda, 0.6 * lambda, 0.3 * lambda])
                .unwrap();
            for t in [0.0, 0.37, 5.1] {
                let want = v(ep.at(t)) * lambda;
                let got = v(big.at(t / lambda));
                assert!(
                    (got - want).norm() <= START_TOL * want.norm(),
                    "λ = {lambda}, t = {t}"
                );
            }
        }
    }
}
