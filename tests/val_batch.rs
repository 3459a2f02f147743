//! The batched lock-step RK4 against independent references: the exact Euler–Poinsot solution
//! of a frozen body (accuracy and order), and DOP853 on a changing body (outcomes and
//! transition times, start by start).

use overturn::mass_geometry::MassModel;
use overturn::reduced::batch::integrate;
use overturn::reduced::{run, Integrator, Liouville, RunOptions, SlowTable};
use overturn::rigid_body::Moments;
use overturn::theory::euler_poinsot::EulerPoinsot;

mod common;

const M: Moments = Moments {
    a: 1.82,
    b: 1.3335,
    c: 1.02,
};

/// Final-G error of batched RK4 on the frozen body over T against the exact solution, for a
/// start in D1 and one in D2 (one batch).
fn frozen_error(dt: f64, t_end: f64) -> f64 {
    let lv = Liouville {
        eps: 1e-3,
        table: SlowTable::constant(M, nalgebra::Vector3::zeros()),
    };
    let starts = [[0.2, -0.95, 0.24], [0.9, 0.3, -0.2]].map(|v: [f64; 3]| {
        let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        [v[0] / n, v[1] / n, v[2] / n]
    });
    let finals = overturn::reduced::batch::integrate_states(&lv, &starts, t_end, dt).unwrap();
    starts
        .iter()
        .zip(&finals)
        .map(|(g0, got)| {
            let exact = EulerPoinsot::new(M.a, M.b, M.c, *g0).unwrap().at(t_end);
            ((got[0] - exact[0]).powi(2)
                + (got[1] - exact[1]).powi(2)
                + (got[2] - exact[2]).powi(2))
            .sqrt()
        })
        .fold(0.0, f64::max)
}

/// Measured at the step 2e-2·C/|G| (C = 1.02, |G| = 1) over T = 1000: 9.5e-10 of |G| (and
/// 6.0e-11 at dt/2); the bound allows 3×.
const FROZEN_ERR: f64 = 3e-9;

/// Fourth order: halving dt divides the error by 16; within 15%.
const FOURTH_ORDER_RATIO: (f64, f64) = (13.6, 18.4);

#[test]
fn val_batched_rk4_against_exact_euler_poinsot() {
    let dt = 2e-2 * M.c;
    let (e1, e2) = (frozen_error(dt, 1000.0), frozen_error(0.5 * dt, 1000.0));
    eprintln!(
        "batched RK4, frozen body, T = 1000: dt {dt:.4}: {e1:.3e}; dt/2: {e2:.3e}; ratio {:.2}",
        e1 / e2
    );
    assert!(e1 <= FROZEN_ERR, "{e1:e}");
    let r = e1 / e2;
    assert!(
        (FOURTH_ORDER_RATIO.0..=FOURTH_ORDER_RATIO.1).contains(&r),
        "ratio {r}"
    );
}

/// Starts in the disc of rotor_case1 at ε = 4e-3 (t ∈ [0, 250]): the batched RK4 at the default
/// step reaches the same final domain as DOP853 (rtol 1e-12) for every start, and its first
/// transition within 1e-5 in τ: the time comes from E interpolated linearly between checks
/// 8 steps apart (measured 4.5e-6 here, 1.3e-6 at ε = 1e-3).
const TAU_FIRST_TOL: f64 = 1e-5;

#[test]
fn cross_batched_rk4_outcomes_match_dop853() {
    let body = common::shipped("rotor_case1.toml");
    let eps = 4e-3;
    let model = MassModel::new(&body).unwrap();
    let lv = Liouville::new(&model, eps).unwrap();
    let g_m = body.initial_g();
    let m = overturn::rigid_body::Deprit::from_components(&g_m);
    let starts: Vec<[f64; 3]> = (0..64)
        .map(|i| {
            let (l, big_l) = overturn::ensemble::starts::in_disc(5, i, m.l, m.big_l, 0.05);
            let g = overturn::rigid_body::Deprit { l, big_l }.to_components(1.0);
            [g.x, g.y, g.z]
        })
        .collect();
    let t_end = 1.0 / eps;
    let dt = overturn::reduced::default_fixed_dt(&lv.table, 1.0);
    let out = integrate(&lv, &starts, t_end, dt).unwrap();
    let mut worst = 0.0f64;
    for (g0, o) in starts.iter().zip(&out) {
        let r = run(
            &lv,
            &nalgebra::Vector3::from(*g0),
            &RunOptions {
                t_end,
                rows: None,
                stop_at_first_crossing: false,
                integrator: Integrator::Dop853 {
                    rtol: 1e-12,
                    atol: 1e-12,
                },
            },
        )
        .unwrap();
        assert_eq!(o.final_domain, Some(r.end_domain));
        assert_eq!(o.transitions as usize, r.transitions.len());
        let (a, b) = (o.first_t.unwrap(), r.transitions[0].t);
        worst = worst.max(eps * (a - b).abs());
        assert_eq!(o.first_into, Some(r.transitions[0].to));
    }
    eprintln!("batched RK4 vs DOP853, 64 starts, ε = 4e-3: max |Δτ_first| = {worst:.2e}");
    assert!(worst <= TAU_FIRST_TOL, "{worst:e}");
}

/// The guard: at the largest accepted step (0.5·C/|G|) RK4 drifts |G| by ~1.9e-5 per 1000 time
/// units (tests/study_accuracy.rs), so over T = 2·10⁵ beyond NORM_DRIFT_MAX = 1e-3, and every
/// trajectory is stopped with its reason instead of giving a silent outcome; at the default
/// step over T = 1000 none is.
#[test]
fn batched_rk4_stops_trajectories_that_drift() {
    let lv = Liouville {
        eps: 1e-3,
        table: SlowTable::constant(M, nalgebra::Vector3::zeros()),
    };
    let g0 = [[0.2, -0.95, 0.24], [0.9, 0.3, -0.2]].map(|v: [f64; 3]| {
        let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        [v[0] / n, v[1] / n, v[2] / n]
    });
    let bad = integrate(&lv, &g0, 2e5, 0.5 * M.c).unwrap();
    assert!(bad.iter().all(|o| o.failure.is_some()), "{bad:?}");
    let good = integrate(&lv, &g0, 1000.0, 2e-2 * M.c).unwrap();
    assert!(good.iter().all(|o| o.failure.is_none()), "{good:?}");
}
