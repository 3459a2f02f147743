//! The exact solution of the frozen Euler–Poinsot problem (free rigid body, ε = 0) in principal
//! axes, through Jacobi elliptic functions: the reference for integrator tests.
//!
//! ## Model
//! dG/dt = G × ω, ω = I⁻¹G = (G1/A, G2/B, G3/C), A > B > C > 0 (x major, y intermediate,
//! z minor), as in `physics.md`. With p = 1/B − 1/A, q = 1/C − 1/B and r = p + q = 1/C − 1/A
//! (each formed from differences of the moments, [`Moments::p`], [`Moments::q`]) the
//! components read
//!
//! dG1/dt = q G2 G3, dG2/dt = −r G1 G3, dG3/dt = p G1 G2.
//!
//! G² and H0 = ½(G1²/A + G2²/B + G3²/C) are conserved; E = H0 − G²/2B.
//!
//! ## Solution
//! The two small, cancellation-free quantities of the level (per unit G², n = G/|G|) are
//! P = p(n2² + n3²) + q n3² = p + 2E/G² and Q = q(n1² + n2²) + p n1² = q − 2E/G², both ≥ 0,
//! with e = 2E/G² = q n3² − p n1². With u = ν t + u0 and (sn, cn, dn) = (sn, cn, dn)(u | m):
//!
//! - Rotation about the major axis x (E < 0, D2 if G1 > 0, D3 if G1 < 0), σ = sign G1:
//!   G1 = σ G √(Q/r) dn, G2 = −σ G √(P/p) sn, G3 = G √(P/r) cn,
//!   m = qP/(pQ), 1 − m = −e r/(pQ), ν = G √(pQ).
//! - Rotation about the minor axis z (E > 0, D1 if G3 > 0, D4 if G3 < 0), σ = sign G3:
//!   G1 = G √(Q/r) cn, G2 = −σ G √(Q/q) sn, G3 = σ G √(P/r) dn,
//!   m = pQ/(qP), 1 − m = e r/(qP), ν = G √(qP).
//!
//! In the classical variables (P G² = 2H0 − G²/A, Q G² = G²/C − 2H0) these are the formulas
//! of Landau & Lifshitz §37 (37.10) with their I1 < I2 < I3 mapped to our C < B < A
//! (I1 = C on z, I2 = B on y, I3 = A on x): for 2H0 < G²/B,
//! ν = √((A−B)(G² − 2H0C)/(ABC)), m = (B−C)(2H0A − G²)/((A−B)(G² − 2H0C)),
//! |G_x| = √(A(G² − 2H0C)/(A−C)) dn, |G_y| = √(B(2H0A − G²)/(A−B)) |sn|,
//! |G_z| = √(C(2H0A − G²)/(A−C)) |cn|; for 2H0 > G²/B
//! exchange x and z (A and C). Their index order (z, y, x) is a left-handed relabelling of
//! (x, y, z): this is why one of our signs is negative (G2 = −σ … sn). The signs were fixed
//! from the equations above, not from the book, and are checked by the tests (finite
//! differences of the solution against the ODE, and an independent RK4 integration).
//!
//! The initial phase u0 comes from g0 through the amplitude φ0: sn u0 = sin φ0 = −σ G2/|G2|max,
//! cn u0 = cos φ0 = (G3 or G1)/max, normalised together (an atan2-style choice over the whole
//! circle), and u0 = F(φ0 | m) with F(φ | m) = sin φ · R_F(cos²φ, cos²φ + (1 − m) sin²φ, 1)
//! for |φ| ≤ π/2 and F(φ) = ±2K − F(π − φ) beyond. G(t) has period 4K(m)/ν in body axes
//! (sn and cn have period 4K, dn 2K).
//!
//! The motion is periodic only off the separatrix E = 0: [`EulerPoinsot::new`] refuses
//! |E| ≤ 1e-14 · G²/2B, where the sign of E is not determined by the data. At the centres
//! (G along x or z exactly) the solution is the constant rotation, m = 0 and the period is
//! that of the small oscillations, 2π/ν.
//!
//! ## Jacobi elliptic functions
//! [`jacobi`] iterates the descending Landen (Gauss) transformation, DLMF 22.7.1–22.7.3,
//! k_{n+1} = (1 − k'_n)/(1 + k'_n), k'_{n+1} = 2√k'_n/(1 + k'_n), until k_N ≤ 1e-9, where
//! sn = sin, cn = cos, dn = 1 − ½ m_N sin² to f64 accuracy (DLMF 22.20(iii)); the same sequence
//! gives K(m) = (π/2) ∏ (1 + k_n) (DLMF 19.8.12), equal to π/(2·AGM(1, k')) (A&S 17.6,
//! DLMF 19.8.5). Two choices keep every step cancellation-free for all m ∈ [0, 1]:
//! - the argument is first reduced to |r| ≤ K/2 by the quarter-period shifts
//!   sn(r + K) = cn/dn, cn(r + K) = −k' sn/dn, dn(r + K) = k'/dn (DLMF 22.4.3), so that the
//!   base level has |v| ≤ π/4;
//! - the functions are carried up the levels as w = sn/cn and dn, with
//!   w_n = (1 + k) w/d and d_n = (1 + (1 − k) w²)/(1 + (1 + k) w²), k = k_{n+1} and
//!   1 − k = 2k'_n/(1 + k'_n): sums and products of positive numbers. (The textbook form in
//!   sn, cn, dn, or the arcsine recursion of A&S 16.4 / DLMF 22.20(ii), doubles the relative
//!   error per level as m → 1 and lost 10⁻⁹ absolute at 1 − m = 10⁻³⁰ in our measurements.)
//!
//! The error is a few ulps times (1 + |u|) (the reduction of u by multiples of K), measured
//! against mpmath for 1 − m from 1 down to 10⁻³⁰⁰ (worst 2.1 ulps·(1 + |u|), 4.8 ulps for
//! |u| < 5). Internally the parameter is carried as the pair (m, 1 − m), so that 1 − m near the
//! separatrix keeps its relative accuracy.
//!
//! ## Accuracy of [`EulerPoinsot::at`]
//! The absolute error of G(t) is a few ulps of |G| times (1 + ν|t|): the phase ν t carries the
//! relative error of ν. The tests measure it at ≤ 1e-14 relative at t = 0 and over a few periods.
//!
//! ## References
//! - L. D. Landau, E. M. Lifshitz, *Mechanics*, 3rd ed., §37 (eqs. 37.7–37.10).
//! - M. Abramowitz, I. A. Stegun, *Handbook of Mathematical Functions*, §16.4 (AGM method),
//!   §16.12–16.14 (Landen transformations), §17.6.
//! - DLMF §22.4 (periods and quarter-period shifts), §22.7 (Landen transformations), §22.20
//!   (computation), §19.8.12 (Landen for K), §19.25.5 (F through R_F).
//! - B. C. Carlson, "Numerical computation of real or complex elliptic integrals",
//!   Numer. Algorithms 10 (1995) 13–26 (R_F, computed by the `ellip` crate).

use super::portrait::{BadMoments, Moments};
use std::f64::consts::FRAC_PI_2;

/// Relative distance |E|/H_B below which a starting point counts as on the separatrix: E is a
/// difference of terms of size G²/B, so its sign is not determined by f64 data much below this.
pub const SEPARATRIX_REL_TOL: f64 = 1e-14;

/// The Landen iteration stops once the modulus k_N is below this: then m_N ≤ 1e-18 and the
/// trigonometric base values are exact to far below an ulp.
const K_BASE: f64 = 1e-9;

/// Bound on the number of Landen levels: 1 − m = 5e-324 (the smallest f64) takes 15.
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
            // (1 − k')/(1 + k') is exact-ish while k' < 1/2; beyond, 1 − k' cancels and
            // k²/(1 + k')² is used (its relative error doubles, but k is small by then).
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
            let half = if s >= 0.0 { 2.0 * self.k } else { -2.0 * self.k };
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
    #[error("initial angular momentum G = ({g1}, {g2}, {g3}) must be finite and non-zero")]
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
        "initial angular momentum G = ({g1}, {g2}, {g3}) lies on the separatrix: \
         |E|/H_B = {rel_energy:e} ≤ {SEPARATRIX_REL_TOL:e}, the motion is not periodic"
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
    /// Signed amplitudes of the dn, sn and cn components (units of G).
    amp_dn: f64,
    amp_sn: f64,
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

        let (axis, sigma, a_dn, a_sn, a_cn, m, m1, nu_unit, n_cn) = if e < 0.0 {
            let sigma = n[0].signum();
            (
                Axis::Major,
                sigma,
                (big_q / r).sqrt(),
                (big_p / p).sqrt(),
                (big_p / r).sqrt(),
                q * big_p / (p * big_q),
                -e * r / (p * big_q),
                (p * big_q).sqrt(),
                n[2],
            )
        } else {
            let sigma = n[2].signum();
            (
                Axis::Minor,
                sigma,
                (big_p / r).sqrt(),
                (big_q / q).sqrt(),
                (big_q / r).sqrt(),
                p * big_q / (q * big_p),
                e * r / (q * big_p),
                (q * big_p).sqrt(),
                n[0],
            )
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

    /// G(t) in principal axes, G(0) = g0.
    pub fn at(&self, t: f64) -> [f64; 3] {
        let (sn, cn, dn) = self.fns.eval(self.nu.mul_add(t, self.u0));
        let (along_dn, g2, along_cn) = (self.amp_dn * dn, self.amp_sn * sn, self.amp_cn * cn);
        match self.axis {
            Axis::Major => [along_dn, g2, along_cn],
            Axis::Minor => [along_cn, g2, along_dn],
        }
    }

    /// The period 4K(m)/ν of G(t) in body axes.
    pub fn period(&self) -> f64 {
        4.0 * self.fns.k / self.nu
    }
}
