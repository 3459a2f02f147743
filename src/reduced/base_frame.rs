//! The Liouville equation in base axes, for checking the principal-frame model: with the full
//! inertia tensor I_b(τ) about the centre of mass and the parts' momentum h = g/ε relative to
//! the base, both in base axes,
//!
//! dG_b/dt = G_b × ω_b,   ω_b = I_b⁻¹(G_b − εh),
//!
//! needs no principal axes at all; G in principal axes is then Rᵀ(τ)G_b. Agreement with the
//! principal-frame equation (whose f carries the turning rate of the principal axes) checks
//! that term. Integrated by DOP853 on the exact geometry (no table).

use crate::geometry::MultibodyGeometry;
use differential_equations::methods::ExplicitRungeKutta;
use differential_equations::ode::{solve_ode, ODE};
use differential_equations::prelude::{ControlFlag, Interpolation, Solout};
use differential_equations::solution::Solution;
use nalgebra::Vector3;

struct BaseFrame<'a> {
    geometry: &'a MultibodyGeometry,
    eps: f64,
}

impl ODE<f64, [f64; 3]> for BaseFrame<'_> {
    fn diff(&self, t: f64, y: &[f64; 3], dydt: &mut [f64; 3]) {
        // The geometry was validated on [0, K]; a failure here (outside it) poisons the state.
        let Some(fr) = self
            .geometry
            .sample(self.eps * t)
            .ok()
            .and_then(|s| s.frame)
        else {
            *dydt = [f64::NAN; 3];
            return;
        };
        let g = Vector3::from(*y);
        let w = fr
            .inertia
            .try_inverse()
            .map_or(Vector3::repeat(f64::NAN), |inv| inv * (g - fr.h * self.eps));
        *dydt = [
            g.y * w.z - g.z * w.y,
            g.z * w.x - g.x * w.z,
            g.x * w.y - g.y * w.x,
        ];
    }
}

struct Samples<'a> {
    geometry: &'a MultibodyGeometry,
    eps: f64,
    times: &'a [f64],
    next: usize,
    out: Vec<[f64; 3]>,
}

impl Samples<'_> {
    fn push(&mut self, t: f64, g_b: &[f64; 3]) {
        let axes = self
            .geometry
            .sample(self.eps * t)
            .ok()
            .and_then(|s| s.frame)
            .map(|f| f.axes);
        let g_p = axes.map_or([f64::NAN; 3], |r| {
            let v = r.transpose() * Vector3::from(*g_b);
            [v.x, v.y, v.z]
        });
        self.out.push(g_p);
    }
}

impl Solout<f64, [f64; 3]> for Samples<'_> {
    fn solout<I>(
        &mut self,
        t_curr: f64,
        t_prev: f64,
        y_curr: &[f64; 3],
        _y_prev: &[f64; 3],
        interpolator: &mut I,
        _solution: &mut Solution<f64, [f64; 3]>,
    ) -> ControlFlag<f64, [f64; 3]>
    where
        I: Interpolation<f64, [f64; 3]> + ?Sized,
    {
        while self.next < self.times.len() && self.times[self.next] <= t_curr {
            let ts = self.times[self.next];
            let y = if ts == t_curr || t_curr <= t_prev {
                *y_curr
            } else {
                interpolator.interpolate(ts).unwrap_or([f64::NAN; 3])
            };
            self.push(ts, &y);
            self.next += 1;
        }
        ControlFlag::Continue
    }
}

/// G in principal axes at the increasing `times` (first ≥ 0), integrating in base axes from
/// the principal-axes initial state `g0_principal` at t = 0.
pub fn principal_g_via_base_frame(
    geometry: &MultibodyGeometry,
    eps: f64,
    g0_principal: &Vector3<f64>,
    times: &[f64],
    rtol: f64,
) -> Result<Vec<[f64; 3]>, String> {
    let s0 = geometry.sample(0.0).map_err(|e| e.to_string())?;
    let axes = s0.frame.ok_or("no frame")?.axes;
    let gb = axes * g0_principal;
    let ode = BaseFrame { geometry, eps };
    let mut method = ExplicitRungeKutta::dop853()
        .rtol(rtol)
        .atol(rtol * g0_principal.norm())
        .max_steps(10_000_000);
    let mut samples = Samples {
        geometry,
        eps,
        times,
        next: 0,
        out: Vec::new(),
    };
    let t_end = *times.last().ok_or("no times")?;
    solve_ode(
        &mut method,
        &ode,
        0.0,
        t_end,
        &[gb.x, gb.y, gb.z],
        &mut samples,
    )
    .map_err(|e| super::dop853_error(e).to_string())?;
    Ok(samples.out)
}
