//! The split gyroscopic term ([`Gyro::Strang`](super::Gyro::Strang)): half-step kicks of every
//! body's Euler equations with the attitude frozen, around rapier's step.

use super::convert::from_rapier_vector;
use super::RapierModel;
use rapier3d_f64::math::Vector;

impl RapierModel {
    /// Advances the gyroscopic flow of every body of system `sys` with the attitude frozen for
    /// a time `s`: the body-frame L (principal axes of the body) follows dL/dt = L × I⁻¹L:
    /// exactly for an axisymmetric body, by one classical RK4 step otherwise (error O((sω)⁵),
    /// below rounding at the default dt).
    pub(super) fn gyro_kick(&mut self, sys: usize, s: f64) {
        let (systems, bodies) = (&self.systems, &mut self.bodies);
        for h in systems[sys].handles() {
            let rb = &mut bodies[h];
            let mp = rb.mass_properties().local_mprops;
            let pi = from_rapier_vector(mp.principal_inertia());
            if (pi.x - pi.y).abs() <= f64::EPSILON * pi.x
                && (pi.y - pi.z).abs() <= f64::EPSILON * pi.y
            {
                continue; // isotropic: no gyroscopic term
            }
            let q = *rb.rotation() * mp.principal_inertia_local_frame;
            let w = q.inverse() * rb.angvel();
            let mut l = [pi.x * w.x, pi.y * w.y, pi.z * w.z];
            let m = [pi.x, pi.y, pi.z];
            let close = |a: f64, b: f64| (a - b).abs() <= 1e-14 * a.max(b);
            // An axisymmetric body (a rotor): L turns about the symmetry axis e_k at the constant
            // rate (1/I_k − 1/I_t) L_k, exactly.
            let axis = (0..3).find(|&k| close(m[(k + 1) % 3], m[(k + 2) % 3]));
            if let Some(k) = axis {
                axisymmetric_flow(&mut l, m, k, s);
                let w_new = q * Vector::new(l[0] / m[0], l[1] / m[1], l[2] / m[2]);
                rb.set_angvel(w_new, true);
                continue;
            }
            euler_rk4(&mut l, [1.0 / m[0], 1.0 / m[1], 1.0 / m[2]], s);
            let w_new = q * Vector::new(l[0] / pi.x, l[1] / pi.y, l[2] / pi.z);
            rb.set_angvel(w_new, true);
        }
    }
}

/// The exact flow of dL/dt = L × I⁻¹L over a time `s` for moments `m` with m[k+1] = m[k+2]
/// (indices mod 3): I⁻¹L = L/m_t + (1/m_k − 1/m_t) L_k e_k, so L turns about e_k at the
/// constant rate (1/m_k − 1/m_t) L_k.
fn axisymmetric_flow(l: &mut [f64; 3], m: [f64; 3], k: usize, s: f64) {
    let (i, j) = ((k + 1) % 3, (k + 2) % 3);
    let c = (1.0 / m[k] - 1.0 / m[i]) * l[k] * s;
    let (sn, cs) = c.sin_cos();
    let (li, lj) = (l[i], l[j]);
    l[i] = li * cs + lj * sn;
    l[j] = -li * sn + lj * cs;
}

/// One classical Runge–Kutta step of dL/dt = L × I⁻¹L over `s` (`inv` = 1/I): 4th order, and at
/// the kick's sω ≤ 1e-3 its local error ~ (sω)⁵/120 is below rounding; it costs a tenth of a
/// Lie–Poisson composition, which matters at one call per rapier step.
fn euler_rk4(l: &mut [f64; 3], inv: [f64; 3], s: f64) {
    let f = |l: [f64; 3]| {
        let w = [l[0] * inv[0], l[1] * inv[1], l[2] * inv[2]];
        [
            l[1] * w[2] - l[2] * w[1],
            l[2] * w[0] - l[0] * w[2],
            l[0] * w[1] - l[1] * w[0],
        ]
    };
    let add =
        |a: [f64; 3], b: [f64; 3], c: f64| [a[0] + c * b[0], a[1] + c * b[1], a[2] + c * b[2]];
    let k1 = f(*l);
    let k2 = f(add(*l, k1, 0.5 * s));
    let k3 = f(add(*l, k2, 0.5 * s));
    let k4 = f(add(*l, k3, s));
    for i in 0..3 {
        l[i] += s / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reduced::Frozen;

    /// The closed-form axisymmetric flow against the 4th-order Lie–Poisson splitting in 10⁴
    /// steps (truncation ~ (hω)⁴ ≈ 1e-16 per step; the rounding of 10⁴ steps measured 3e-12):
    /// a wrong sign or rate would give O(1).
    const FLOW_TOL: f64 = 1e-10;

    #[test]
    fn axisymmetric_flow_matches_the_splitting_integrator() {
        let weights = crate::reduced::Composition::Suzuki4.weights();
        for k in 0..3 {
            let mut m = [0.9, 0.9, 0.9];
            m[k] = 0.35;
            let l0 = [0.3, -0.7, 0.5];
            let mut exact = l0;
            axisymmetric_flow(&mut exact, m, k, 2.0);
            let fr = Frozen {
                moments: crate::rigid_body::Moments {
                    a: m[0],
                    b: m[1],
                    c: m[2],
                },
                inv: [1.0 / m[0], 1.0 / m[1], 1.0 / m[2]],
                f: [0.0; 3],
            };
            let mut num = l0;
            let n = 10_000;
            for i in 0..n {
                let t = 2.0 * i as f64 / n as f64;
                crate::reduced::splitting::step(
                    &mut num,
                    t,
                    2.0 / n as f64,
                    0.0,
                    &weights,
                    &|_| fr,
                );
            }
            let err = (0..3)
                .map(|a| (exact[a] - num[a]).abs())
                .fold(0.0, f64::max);
            assert!(err <= FLOW_TOL, "axis {k}: {err:e}");
        }
    }
}
