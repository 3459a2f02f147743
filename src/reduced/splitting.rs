//! Fixed-step Lie–Poisson splitting for the Liouville equation, conserving |G| to round-off.
//!
//! The equation dG/dt = G × ∇H is Lie–Poisson with the time-dependent Hamiltonian
//! H(G, τ) = Σᵢ Gᵢ²/(2Iᵢ(τ)) − ε f(τ)·G, τ = εt. Its pieces have explicit flows that are
//! rotations:
//! - Hᵢ = Gᵢ²/2Iᵢ keeps Gᵢ and turns G about eᵢ at the rate −Gᵢ/Iᵢ;
//! - H_f = −ε f·G turns G about f at the rate ε|f|.
//!
//! Each rotation is applied as a Cayley rotation (angle 2 atan(θ/2) for the exact θ): an exact
//! orthogonal map, itself the exact flow of a modified piece H̃ᵢ(Gᵢ) or H̃_f(f·G), and symmetric
//! (the step −s inverts the step s). The Strang composition
//! R_f(h/2) R₁(h/2) R₂(h/2) R₃(h) R₂(h/2) R₁(h/2) R_f(h/2), with τ frozen at the step's midpoint
//! (τ itself flows separately, split symmetrically), is therefore a symmetric second-order
//! Poisson integrator; the symmetric compositions of Yoshida (3 stages) and Suzuki (5 stages)
//! raise it to fourth order. No trigonometric function is evaluated; |G| changes only by
//! round-off.
//!
//! ## References
//! - E. Hairer, C. Lubich, G. Wanner, *Geometric Numerical Integration*, 2nd ed., Springer
//!   2006: §II.5 (splitting), §II.4 (composition), §VII.5 (the free rigid body).
//! - H. Yoshida, Phys. Lett. A 150 (1990) 262; M. Suzuki, Phys. Lett. A 146 (1990) 319.
//! - R. McLachlan, "Explicit Lie–Poisson integration and the Euler equations", PRL 71 (1993).

use super::table::Frozen;

/// A symmetric composition of the Strang step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum Composition {
    /// The Strang step itself: order 2, one stage.
    Strang,
    /// Yoshida's triple jump: order 4, three stages.
    Yoshida4,
    /// Suzuki's fractal composition: order 4, five stages, smaller error constant.
    Suzuki4,
}

impl Composition {
    /// Stage weights (summing to 1).
    pub fn weights(self) -> Vec<f64> {
        match self {
            Composition::Strang => vec![1.0],
            Composition::Yoshida4 => {
                let c = 2f64.powf(1.0 / 3.0);
                let w1 = 1.0 / (2.0 - c);
                vec![w1, 1.0 - 2.0 * w1, w1]
            }
            Composition::Suzuki4 => {
                let w = 1.0 / (4.0 - 4f64.powf(1.0 / 3.0));
                vec![w, w, 1.0 - 4.0 * w, w, w]
            }
        }
    }

    /// Order of accuracy.
    pub fn order(self) -> u32 {
        match self {
            Composition::Strang => 2,
            Composition::Yoshida4 | Composition::Suzuki4 => 4,
        }
    }
}

/// Cayley rotation of (x, y) by the angle 2 atan(θ/2) ≈ θ.
#[inline]
fn cayley_pair(x: &mut f64, y: &mut f64, theta: f64) {
    let a = 0.5 * theta;
    let d = 1.0 / (1.0 + a * a);
    let c = (1.0 - a * a) * d;
    let s = 2.0 * a * d;
    let (x0, y0) = (*x, *y);
    *x = c * x0 - s * y0;
    *y = s * x0 + c * y0;
}

/// The flow of Hᵢ = Gᵢ²/2Iᵢ for a time `s`: rotation about eᵢ by −s·Gᵢ/Iᵢ.
#[inline]
fn axis_flow(g: &mut [f64; 3], axis: usize, inv_i: f64, s: f64) {
    let theta = -s * g[axis] * inv_i;
    let [g0, g1, g2] = g;
    match axis {
        0 => cayley_pair(g1, g2, theta),
        1 => cayley_pair(g2, g0, theta),
        _ => cayley_pair(g0, g1, theta),
    }
}

/// The flow of H_f = −ε f·G for a time `s`: rotation about f by s·ε|f| (Cayley form
/// G ← G + 2/(1 + |b|²)(b × G + b × (b × G)), b = ½ s ε f).
#[inline]
fn f_flow(g: &mut [f64; 3], f: &[f64; 3], eps_s: f64) {
    let b = [0.5 * eps_s * f[0], 0.5 * eps_s * f[1], 0.5 * eps_s * f[2]];
    let b2 = b[0] * b[0] + b[1] * b[1] + b[2] * b[2];
    if b2 == 0.0 {
        return;
    }
    let cross = |u: &[f64; 3], v: &[f64; 3]| {
        [
            u[1] * v[2] - u[2] * v[1],
            u[2] * v[0] - u[0] * v[2],
            u[0] * v[1] - u[1] * v[0],
        ]
    };
    let bg = cross(&b, g);
    let bbg = cross(&b, &bg);
    let k = 2.0 / (1.0 + b2);
    for i in 0..3 {
        g[i] += k * (bg[i] + bbg[i]);
    }
}

/// One Strang step of length `h` with the slow parameters frozen at `fr` (taken at the step's
/// midpoint by the caller).
#[inline]
pub fn strang_step(g: &mut [f64; 3], fr: &Frozen, eps: f64, h: f64) {
    let half = 0.5 * h;
    f_flow(g, &fr.f, eps * half);
    axis_flow(g, 0, fr.inv[0], half);
    axis_flow(g, 1, fr.inv[1], half);
    axis_flow(g, 2, fr.inv[2], h);
    axis_flow(g, 1, fr.inv[1], half);
    axis_flow(g, 0, fr.inv[0], half);
    f_flow(g, &fr.f, eps * half);
}

/// One composed step from t to t + h; each stage freezes the slow parameters at its own
/// midpoint τ = ε(t_stage + wᵢh/2).
pub fn step(
    g: &mut [f64; 3],
    t: f64,
    h: f64,
    eps: f64,
    weights: &[f64],
    frozen: &dyn Fn(f64) -> Frozen,
) {
    let mut ts = t;
    for w in weights {
        let hs = w * h;
        let fr = frozen(eps * (ts + 0.5 * hs));
        strang_step(g, &fr, eps, hs);
        ts += hs;
    }
}
