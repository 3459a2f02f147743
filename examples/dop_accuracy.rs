//! DOP853 self-convergence on a frozen rigid body: `cargo run --example dop_accuracy`.
use nalgebra::Vector3;
use overturn::reduced::{run, Integrator, Liouville, RunOptions, SlowTable};
use overturn::rigid::{Deprit, Moments};
fn main() {
    let m = Moments::new(1.82, 1.3335, 1.02).unwrap();
    let lv = Liouville {
        eps: 0.0,
        table: SlowTable::constant(m, Vector3::zeros()),
    };
    let g0 = Deprit { l: 3.0, big_l: 0.3 }.to_components(1.0);
    let mut prev: Option<[f64; 3]> = None;
    for rtol in [1e-9, 1e-10, 1e-11, 1e-12, 1e-13, 1e-14] {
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
        let d = prev.map(|p| {
            ((p[0] - r.g_final[0]).powi(2)
                + (p[1] - r.g_final[1]).powi(2)
                + (p[2] - r.g_final[2]).powi(2))
            .sqrt()
        });
        println!(
            "rtol {rtol:e}: steps {} evals {} g_drift {:e} h0 drift {:e} diff to previous {:?}",
            r.steps, r.evaluations, r.max_g_drift, r.max_h0_drift, d
        );
        prev = Some(r.g_final);
    }
}
