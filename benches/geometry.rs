//! The cost of big bodies (divan, `cargo bench --bench geometry`): the mass geometry of a body
//! of 1000 balls and the prediction on it, and the mass geometry and slow table of a chain of
//! 50 links. Each builds the body's geometry from its file text, which checks it over the
//! whole grid of [0, K] (finite values, distinct moments, no overlaps or intersections).

use divan::Bencher;
use overturn::body::{parse, Body};
use overturn::mass_geometry::MassModel;
use overturn::reduced::Liouville;
use std::fmt::Write;
use std::path::Path;

fn main() {
    divan::main();
}

const EXPERIMENT: &str = r#"
[experiment]
epsilon = 1e-3
g_norm = 1.0
horizon = 1.0
initial = { l = 3.141592653589793, L = 0.2 }
"#;

/// A box base with `n` small balls (a 10 × 10 × 10 lattice for n = 1000) drifting along y.
fn balls(n: usize) -> Body {
    let mut t = String::from(
        "name = \"balls\"\n[base]\nshape = { kind = \"cuboid\", half_extents = [0.5, 0.8, 1.0] }\ndensity = 1.0\n",
    );
    let side = (n as f64).cbrt().ceil() as usize;
    for i in 0..n {
        let (a, b, c) = (i % side, (i / side) % side, i / (side * side));
        let x = -0.45 + 0.9 * a as f64 / side as f64;
        let y = -0.7 + 1.2 * b as f64 / side as f64;
        let z = -0.9 + 1.8 * c as f64 / side as f64;
        let _ = write!(
            t,
            "[[point_mass]]\nmass = 1e-4\nradius = 0.005\npath = {{ kind = \"line\", offset = [{x}, {y}, {z}], direction = [0.0, 1.0, 0.0], s = {{ kind = \"linear\", value = 0.0, rate = 0.05 }} }}\n"
        );
    }
    t.push_str(EXPERIMENT);
    parse(&t, Path::new("balls.toml")).expect("the balls body")
}

/// A box base with a chain of `n` links (small boxes 0.05 apart along x) hanging off its +x
/// face, each turning on a revolute joint about z by a small slow sine.
fn chain(n: usize) -> Body {
    let mut t = String::from(
        "name = \"chain\"\n[base]\nshape = { kind = \"cuboid\", half_extents = [0.5, 0.8, 1.0] }\ndensity = 1.0\n",
    );
    for i in 0..n {
        let (parent, anchor) = if i == 0 {
            ("base".to_owned(), "[0.55, 0.0, 0.0]")
        } else {
            (format!("l{}", i - 1), "[0.05, 0.0, 0.0]")
        };
        let _ = write!(
            t,
            "[[link]]\nname = \"l{i}\"\nparent = \"{parent}\"\nshape = {{ kind = \"cuboid\", half_extents = [0.02, 0.01, 0.01] }}\noffset = [0.025, 0.0, 0.0]\ndensity = 20.0\njoint = {{ kind = \"revolute\", anchor = {anchor}, axis = [0.0, 0.0, 1.0], angle = {{ kind = \"sine\", amplitude = 0.02, period = 0.5 }} }}\n"
        );
    }
    t.push_str(EXPERIMENT);
    parse(&t, Path::new("chain.toml")).expect("the chain body")
}

#[divan::bench(sample_count = 3, sample_size = 1)]
fn predict_1000_balls(bencher: Bencher) {
    let b = balls(1000);
    bencher.bench_local(|| {
        let m = MassModel::new(&b).expect("geometry");
        overturn::theory::adiabatic::predict(&m, &b.initial_g()).expect("prediction")
    });
}

#[divan::bench(sample_count = 3, sample_size = 1)]
fn geometry_50_link_chain(bencher: Bencher) {
    let b = chain(50);
    bencher.bench_local(|| MassModel::new(&b).expect("geometry"));
}

#[divan::bench(sample_count = 3, sample_size = 1)]
fn slow_table_50_link_chain(bencher: Bencher) {
    let b = chain(50);
    let m = MassModel::new(&b).expect("geometry");
    bencher.bench_local(|| Liouville::new(&m, 1e-3).expect("slow table"));
}
