//! DOP853 dense output accuracy, |G| at interpolated samples vs at step ends: `cargo run --example dense_check`.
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
        println!("rtol {rtol:e}: steps {} (mean h {:.3}), step-end |G| drift {:e}, worst |G| error at samples {:e}", r.steps, 100.0 / r.steps as f64, r.max_g_drift, worst);
    }
}
