//! Accuracy studies of DOP853 (`src/reduced/dop853.rs`) on a frozen rigid body: its
//! self-convergence over 1000 time units, and its dense output against its step ends. The
//! tolerances of `tests/val_reduced.rs` quote the first. Each prints what it measured and asserts
//! what the study claims; they are `#[ignore]`d (a study, not part of the default run) and take
//! well under a second:
//!
//! ```sh
//! cargo test --test study_accuracy -- --ignored --nocapture --test-threads=1
//! ```

use nalgebra::Vector3;
use overturn::reduced::{run, Integrator, Liouville, RunOptions, SlowTable};
use overturn::rigid_body::{Deprit, Moments};

/// A frozen body (ε = 0) with the moments of `val_reduced`'s frozen checks, started in D1 at
/// (l, L) = (3, 0.3) with |G| = 1.
fn frozen() -> (Liouville, Vector3<f64>) {
    let m = Moments::new(1.82, 1.3335, 1.02).unwrap();
    let lv = Liouville {
        eps: 0.0,
        table: SlowTable::constant(m, Vector3::zeros()),
    };
    let g0 = Deprit { l: 3.0, big_l: 0.3 }.to_components(1.0);
    (lv, g0)
}

fn distance(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// Each tenfold tightening of rtol shrinks the difference between successive final G at least
/// this much: DOP853's error is about proportional to rtol, so 10 per decade, and this allows
/// half of that (measured 7–33 per decade from rtol 1e-9 to 1e-14).
const SHRINK_PER_DECADE: f64 = 5.0;
/// The final G at the default rtol 1e-12 after 1000 time units, against the rtol 1e-14 run: the
/// ~1.5e-9 per 1000 time units that `tests/val_reduced.rs` builds its frozen-body bounds on
/// (measured 8.7e-11: the 1.5e-9 is the difference between the rtol 1e-11 and 1e-12 runs).
const DEFAULT_RTOL_G_ERROR: f64 = 1.5e-9;
/// |G| drift over the run at the step ends, in units of rtol (atol = rtol, |G| = 1): the local
/// error per step is held below rtol and only partly accumulates (measured 3–11 × rtol).
const G_DRIFT_PER_RTOL: f64 = 20.0;

/// DOP853 self-convergence on a frozen rigid body over 1000 time units, rtol 1e-9 … 1e-14.
#[test]
#[ignore = "accuracy study: cargo test --test study_accuracy -- --ignored --nocapture"]
fn dop853_converges_with_rtol_on_a_frozen_body() {
    let (lv, g0) = frozen();
    let rtols = [1e-9, 1e-10, 1e-11, 1e-12, 1e-13, 1e-14];
    let mut finals: Vec<[f64; 3]> = Vec::new();
    for rtol in rtols {
        let r = run(
            &lv,
            &g0,
            &RunOptions {
                t_end: 1000.0,
                rows: None,
                stop_at_first_crossing: false,
                integrator: Integrator::Dop853 { rtol, atol: rtol },
            },
        )
        .unwrap();
        let d = finals.last().map(|p| distance(p, &r.g_final));
        println!(
            "rtol {rtol:e}: steps {} evals {} g_drift {:e} h0 drift {:e} diff to previous {:?}",
            r.steps, r.evaluations, r.max_g_drift, r.max_h0_drift, d
        );
        assert!(
            r.max_g_drift <= G_DRIFT_PER_RTOL * rtol,
            "rtol {rtol:e}: |G| drift {:e}",
            r.max_g_drift
        );
        finals.push(r.g_final);
    }
    let diffs: Vec<f64> = finals.windows(2).map(|w| distance(&w[0], &w[1])).collect();
    for (k, w) in diffs.windows(2).enumerate() {
        println!(
            "diff to previous at rtol {:e} over that at {:e}: {:.1}×",
            rtols[k + 1],
            rtols[k + 2],
            w[0] / w[1]
        );
        assert!(
            w[0] >= SHRINK_PER_DECADE * w[1],
            "rtol {:e} → {:e}: {:e} then {:e}",
            rtols[k + 1],
            rtols[k + 2],
            w[0],
            w[1]
        );
    }
    let default = rtols.iter().position(|&r| r == 1e-12).unwrap();
    let err = distance(&finals[default], finals.last().unwrap());
    println!("rtol 1e-12: final G off the rtol 1e-14 run by {err:e} after 1000 time units");
    assert!(err <= DEFAULT_RTOL_G_ERROR, "rtol 1e-12: {err:e}");
}

/// The 7th-order dense output keeps |G| at interpolated samples within this factor of the
/// drift at the step ends: interpolating adds no error beyond the steps' own (measured 3.3–5.8×
/// at rtol 1e-10 … 1e-14).
const DENSE_OVER_STEP_END: f64 = 10.0;
/// |G| at the samples at the default rtol 1e-12: 100× below the 5e-8 the `differential-equations`
/// crate's dense output (of order 5) gave between the steps at that rtol
/// (`src/reduced/dop853.rs`) (measured 2.8e-12).
const DENSE_AT_DEFAULT_RTOL: f64 = 5e-10;

/// DOP853 dense output accuracy: |G| at 7300 samples of 100 time units against |G|
/// at the step ends, rtol 1e-10, 1e-12, 1e-14.
#[test]
#[ignore = "accuracy study: cargo test --test study_accuracy -- --ignored --nocapture"]
fn dop853_dense_output_is_as_accurate_as_its_step_ends() {
    let (lv, g0) = frozen();
    for rtol in [1e-10, 1e-12, 1e-14] {
        let r = run(
            &lv,
            &g0,
            &RunOptions {
                t_end: 100.0,
                rows: Some(7299),
                stop_at_first_crossing: false,
                integrator: Integrator::Dop853 { rtol, atol: rtol },
            },
        )
        .unwrap();
        let worst = r
            .rows
            .iter()
            .map(|x| (x.g_norm - 1.0).abs())
            .fold(0.0, f64::max);
        println!(
            "rtol {rtol:e}: steps {} (mean h {:.3}), step-end |G| drift {:e}, worst |G| error at samples {:e}",
            r.steps,
            100.0 / r.steps as f64,
            r.max_g_drift,
            worst
        );
        assert!(
            worst <= DENSE_OVER_STEP_END * r.max_g_drift.max(f64::EPSILON),
            "rtol {rtol:e}: samples {worst:e}, step ends {:e}",
            r.max_g_drift
        );
        if rtol == 1e-12 {
            assert!(worst <= DENSE_AT_DEFAULT_RTOL, "rtol 1e-12: {worst:e}");
        }
    }
}

/// The batched RK4's |G| drift falls at least this fast with the step (as h^order): RK4 is
/// fourth order and its drift of the quadratic invariant |G|² is measured one order higher,
/// 4.85–4.98 between the steps of this study; 4.5 leaves room for the smallest step's
/// round-off.
const RK4_DRIFT_ORDER_MIN: f64 = 4.5;

/// The batched RK4's relative |G| drift over 1000 time units on the frozen body, at steps from
/// the old default 2e-2·C/|G| to the largest accepted 0.5·C/|G|: fourth order, and far below the
/// engine's guard `NORM_DRIFT_MAX` even over the 32-times longer run at ε = 3.125e-5 at the
/// steps the step study accepts (docs/capture.md, § the step).
#[test]
#[ignore = "accuracy study: cargo test --test study_accuracy -- --ignored --nocapture"]
fn batched_rk4_drift_is_fourth_order_in_the_step() {
    use overturn::reduced::batch;
    let (lv, _) = frozen();
    let rot = overturn::reduced::rotation_time(&lv.table, 1.0);
    let starts: Vec<[f64; 3]> = (0..8)
        .map(|i| {
            let g = Deprit {
                l: 3.0 + 0.2 * i as f64,
                big_l: 0.3,
            }
            .to_components(1.0);
            [g[0], g[1], g[2]]
        })
        .collect();
    let fractions = [0.02, 0.05, 0.1, 0.2, 0.5];
    let mut drifts = Vec::new();
    for f in fractions {
        let end = batch::integrate_states(&lv, &starts, 1000.0, f * rot).unwrap();
        let drift = end
            .iter()
            .map(|g| ((g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt() - 1.0).abs())
            .fold(0.0, f64::max);
        println!("step {f}·C/|G|: largest |G| drift over 1000 time units {drift:.2e}");
        drifts.push(drift);
    }
    for i in 1..fractions.len() {
        let order = (drifts[i] / drifts[i - 1]).ln() / (fractions[i] / fractions[i - 1]).ln();
        println!(
            "order between {} and {}: {order:.2}",
            fractions[i - 1],
            fractions[i]
        );
        // The smallest step's drift may sit near round-off; the order is read above it.
        if drifts[i - 1] > 1e-13 {
            assert!(order >= RK4_DRIFT_ORDER_MIN, "order {order}");
        }
    }
    let default = batch::DEFAULT_DT_FRACTION;
    // From the nearest measured step at or above the default, scaled down as h⁴ (conservative:
    // the measured order is 5).
    let i = fractions
        .iter()
        .position(|f| *f >= default)
        .unwrap_or(fractions.len() - 1);
    let at_default = drifts[i] * (default / fractions[i]).powi(4);
    println!(
        "at the default {default}·C/|G|, 32 × 1000 time units: ~{:.1e}",
        32.0 * at_default
    );
    assert!(32.0 * at_default < batch::NORM_DRIFT_MAX);
}
