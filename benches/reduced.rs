//! Benchmark of the reduced-model integrators (a plain timing harness, `cargo bench --bench
//! reduced`): time per trajectory of a shipped body at ε = 1e-3 over τ ∈ [0, 1], with the
//! accuracy each setting reaches against a DOP853 reference at rtol 1e-14.
//!
//! Accuracy is |G − G_ref|/|G| at τ = 0.4 (before the crossing) and at τ = 1 (after it, where the
//! separatrix passage amplifies earlier errors), and the error of the first-crossing τ.

use overturn::body::load;
use overturn::mass_geometry::MassModel;
use overturn::reduced::{default_fixed_dt, run, Composition, Integrator, Liouville, RunOptions};
use std::path::Path;
use std::time::Instant;

/// Repeats per setting; the median wall time is reported.
const REPEATS: usize = 7;

fn main() {
    let body_path = std::env::args()
        .skip(1)
        .find(|a| a.ends_with(".toml"))
        .unwrap_or_else(|| "bodies/rotor_case1.toml".to_owned());
    let body = load(Path::new(&body_path)).expect("body");
    let model = MassModel::new(&body).expect("geometry");
    let eps = 1e-3;
    let lv = Liouville::new(&model, eps).expect("table");
    let g0 = body.initial_g();
    let t_end = 1.0 / eps;
    let t_probe = 0.4 / eps;
    let probe = |integrator: Integrator, t: f64| {
        run(
            &lv,
            &g0,
            &RunOptions {
                t_end: t,
                rows: None,
                stop_at_first_crossing: false,
                integrator,
            },
        )
        .expect("run")
    };
    let reference = Integrator::Dop853 {
        rtol: 1e-14,
        atol: 1e-14,
    };
    let ref_probe = probe(reference, t_probe);
    let ref_end = probe(reference, t_end);
    let dist = |a: &[f64; 3], b: &[f64; 3]| {
        ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt() / g0.norm()
    };
    let dt0 = default_fixed_dt(&lv.table, g0.norm());
    let settings: Vec<(String, Integrator)> = vec![
        (
            "dop853 rtol 1e-12".into(),
            Integrator::Dop853 {
                rtol: 1e-12,
                atol: 1e-12,
            },
        ),
        (
            "dop853 rtol 1e-10".into(),
            Integrator::Dop853 {
                rtol: 1e-10,
                atol: 1e-10,
            },
        ),
        (
            format!("fixed suzuki4 dt {dt0:.2e} (default)"),
            Integrator::Fixed {
                dt: dt0,
                scheme: Composition::Suzuki4,
            },
        ),
        (
            format!("fixed suzuki4 dt {:.2e}", 0.5 * dt0),
            Integrator::Fixed {
                dt: 0.5 * dt0,
                scheme: Composition::Suzuki4,
            },
        ),
        (
            format!("fixed yoshida4 dt {dt0:.2e}"),
            Integrator::Fixed {
                dt: dt0,
                scheme: Composition::Yoshida4,
            },
        ),
        (
            format!("fixed strang dt {:.2e}", 0.25 * dt0),
            Integrator::Fixed {
                dt: 0.25 * dt0,
                scheme: Composition::Strang,
            },
        ),
    ];
    println!(
        "body {body_path}, ε = {eps:e}, τ ∈ [0, 1] (t ∈ [0, {t_end}]); reference DOP853 rtol 1e-14"
    );
    println!(
        "| setting | ms per trajectory | steps | RHS evals / stages | err G at τ=0.4 | err G at τ=1 | err τ first crossing | max ||G|−|G0||/|G0| |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    for (name, integ) in settings {
        let mut times = Vec::with_capacity(REPEATS);
        let mut last = None;
        for _ in 0..REPEATS {
            let clock = Instant::now();
            let r = probe(integ, t_end);
            times.push(clock.elapsed().as_secs_f64());
            last = Some(r);
        }
        times.sort_by(f64::total_cmp);
        let r = last.unwrap();
        let p = probe(integ, t_probe);
        let tau_err = match (r.first_crossing(), ref_end.first_crossing()) {
            (Some(a), Some(b)) => format!("{:.1e}", (a.tau - b.tau).abs()),
            _ => "—".into(),
        };
        println!(
            "| {name} | {:.2} | {} | {} | {:.1e} | {:.1e} | {tau_err} | {:.1e} |",
            1e3 * times[REPEATS / 2],
            r.steps,
            r.evaluations,
            dist(&p.g_final, &ref_probe.g_final),
            dist(&r.g_final, &ref_end.g_final),
            r.max_g_drift
        );
    }
}
