//! The Liouville equation in base axes, integrated by DOP853 on the exact geometry (no table):
//! an independent check of the principal-frame model ([`principal_g_via_base_frame`]).
//!
//! With the full inertia tensor I_b(τ) about the centre of mass and the parts' momentum
//! h = g/ε relative to the base, both in base axes, the equation
//!
//! dG_b/dt = G_b × ω_b,   ω_b = I_b⁻¹(G_b − εh),
//!
//! needs no principal axes at all; G in principal axes is then Rᵀ(τ)G_b. Agreement with the
//! principal-frame equation (whose f carries the turning rate of the principal axes) checks
//! that term.

use super::dop853::{Dop853, Step};
use crate::mass_geometry::MultibodyGeometry;
use nalgebra::Vector3;

/// dG_b/dt in base axes; NaN outside the validated geometry (it poisons the state, which the
/// integrator reports).
fn rhs(geometry: &MultibodyGeometry, eps: f64, t: f64, y: &[f64; 3]) -> [f64; 3] {
    let Some(fr) = geometry.sample(eps * t).ok().and_then(|s| s.frame) else {
        return [f64::NAN; 3];
    };
    let g = Vector3::from(*y);
    let w = fr
        .inertia
        .try_inverse()
        .map_or(Vector3::repeat(f64::NAN), |inv| inv * (g - fr.h * eps));
    [
        g.y * w.z - g.z * w.y,
        g.z * w.x - g.x * w.z,
        g.x * w.y - g.y * w.x,
    ]
}

/// G in principal axes at the increasing `times` (first ≥ 0), integrating in base axes from
/// the principal-axes initial state `g0_principal` at t = 0.
pub fn principal_g_via_base_frame(
    geometry: &MultibodyGeometry,
    eps: f64,
    g0_principal: &Vector3<f64>,
    times: &[f64],
    rtol: f64,
) -> Result<Vec<[f64; 3]>, super::ReducedError> {
    let to_principal = |t: f64, g_b: &[f64; 3]| -> [f64; 3] {
        match geometry.sample(eps * t).ok().and_then(|s| s.frame) {
            Some(f) => {
                let v = f.axes.transpose() * Vector3::from(*g_b);
                [v.x, v.y, v.z]
            }
            None => [f64::NAN; 3],
        }
    };
    let s0 = geometry.sample(0.0)?;
    // A multibody sample always carries its frame.
    let axes = s0
        .frame
        .map_or_else(nalgebra::Matrix3::identity, |f| f.axes);
    let gb = axes * g0_principal;
    let Some(&t_end) = times.last() else {
        return Ok(Vec::new());
    };
    let solver = Dop853 {
        rtol,
        atol: rtol * g0_principal.norm(),
        h_max: f64::INFINITY,
        max_steps: 10_000_000,
    };
    let mut out = Vec::with_capacity(times.len());
    let mut next = 0;
    while next < times.len() && times[next] <= 0.0 {
        out.push(to_principal(0.0, &[gb.x, gb.y, gb.z]));
        next += 1;
    }
    let f = |t: f64, y: &[f64; 3]| rhs(geometry, eps, t, y);
    solver
        .integrate(&f, 0.0, [gb.x, gb.y, gb.z], t_end, &mut |st: &Step| {
            while next < times.len() && times[next] <= st.t1 {
                let ts = times[next];
                let y = if ts == st.t1 { st.y1 } else { st.dense(ts) };
                out.push(to_principal(ts, &y));
                next += 1;
            }
            false
        })
        .map_err(|e| super::dop853_error(e, t_end, solver.max_steps))?;
    Ok(out)
}
