//! Writes `bodies/planet_load.csv`, the inertia history of `bodies/planet.toml`: a nearly
//! spherical, slightly triaxial planet (moments A₀ > B₀ > C₀ about its x, y, z axes, mass and
//! radius 1) on which a load grows at colatitude 25° from the x axis (the axis of the largest
//! moment, the planet's spin axis) in the x–z plane: an ice cap, a volcanic province.
//!
//! A point load m at the unit vector r̂ adds m(1 − r̂r̂ᵀ) to the tensor: m·sin²25° to Ixx, m to
//! Iyy, m·cos²25° to Izz and −m·cos25°·sin25° to Ixz. So the intermediate moment B grows
//! towards the largest A (their gap closes to 5 % of A₀ − B₀ at τ = 1: the approach to an
//! inertial interchange; the exchange itself, A = B, is outside the theory, which needs distinct
//! moments), and the principal axes turn in the x–z plane. The load is deposited in place, so
//! the parts carry no internal angular momentum: h = 0, and f = −w comes from the turning axes
//! alone. m(τ) is a smootherstep from 0 to m₁ over [0.05, 0.95]; the table has 2049 rows over
//! [0, 1], breaks (a τ written twice) at the ramp's ends.
//!
//! Run from the repository root: `cargo run --example planet_table`; it prints the smallest
//! relative gap of the moments.

use nalgebra::{Matrix3, Vector3};
use std::fmt::Write as _;

/// The planet's moments about x, y, z (units: its mass × radius²).
const MOMENTS: [f64; 3] = [0.3322, 0.3311, 0.3300];
/// Colatitude of the load from the x axis (radians).
const COLATITUDE: f64 = 25.0 * std::f64::consts::PI / 180.0;
/// The load's growth: smootherstep from 0 to `LOAD` over [`START`, `END`].
const START: f64 = 0.05;
const END: f64 = 0.95;

fn load_mass(tau: f64, m1: f64) -> f64 {
    let x = ((tau - START) / (END - START)).clamp(0.0, 1.0);
    m1 * x * x * x * (10.0 - 15.0 * x + 6.0 * x * x)
}

fn tensor(m: f64) -> Matrix3<f64> {
    let r = Vector3::new(COLATITUDE.cos(), 0.0, COLATITUDE.sin());
    Matrix3::from_diagonal(&Vector3::from(MOMENTS)) + (Matrix3::identity() - r * r.transpose()) * m
}

fn sorted_moments(t: &Matrix3<f64>) -> [f64; 3] {
    let mut e: Vec<f64> = t.symmetric_eigenvalues().iter().copied().collect();
    e.sort_by(|a, b| b.total_cmp(a));
    [e[0], e[1], e[2]]
}

fn main() -> std::io::Result<()> {
    // The final load: the gap A − B at τ = 1 is 5 % of the planet's own, found by bisection on
    // the signed gap between the x–z block's larger moment and Iyy (it falls as m grows; y is a
    // principal axis throughout, so B = Iyy from the moment it passes the x–z block's smaller).
    let gap = |m: f64| {
        let t = tensor(m);
        let (xx, zz, xz) = (t[(0, 0)], t[(2, 2)], t[(0, 2)]);
        let upper = 0.5 * (xx + zz) + (0.25 * (xx - zz).powi(2) + xz * xz).sqrt();
        upper - t[(1, 1)]
    };
    let target = 0.05 * (MOMENTS[0] - MOMENTS[1]);
    let (mut lo, mut hi) = (0.0, 0.01);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if gap(mid) > target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let m1 = 0.5 * (lo + hi);
    let mut text = String::from(
        "# The inertia history of bodies/planet.toml, written by `cargo run --example planet_table`\n\
         # (examples/planet_table.rs says what it models). Units: the planet's mass and radius.\n",
    );
    let _ = writeln!(text, "# load m(τ): smootherstep 0 → {m1:?} over [{START}, {END}], colatitude 25° from x in the x–z plane");
    text.push_str("tau,ixx,iyy,izz,ixy,ixz,iyz,hx,hy,hz\n");
    let n = 2048;
    let mut taus: Vec<f64> = (0..=n).map(|i| i as f64 / n as f64).collect();
    // The ramp's ends as breaks (the load's third derivative jumps there).
    for b in [START, END] {
        taus.retain(|t| (t - b).abs() >= 1.0 / n as f64);
        taus.push(b);
        taus.push(b);
    }
    taus.sort_by(f64::total_cmp);
    let mut worst = f64::INFINITY;
    for tau in &taus {
        let t = tensor(load_mass(*tau, m1));
        let e = sorted_moments(&t);
        worst = worst.min((e[0] - e[1]).min(e[1] - e[2]) / e[0]);
        let _ = writeln!(
            text,
            "{tau:?},{:?},{:?},{:?},{:?},{:?},{:?},0,0,0",
            t[(0, 0)],
            t[(1, 1)],
            t[(2, 2)],
            t[(0, 1)],
            t[(0, 2)],
            t[(1, 2)]
        );
    }
    std::fs::write("bodies/planet_load.csv", text)?;
    println!(
        "wrote bodies/planet_load.csv: {} rows, final load {m1:.6e}, smallest relative gap {worst:.3e}",
        taus.len()
    );
    Ok(())
}
