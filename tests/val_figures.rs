//! Figures: each renders from a small run to valid PNG and SVG files of the asked size, and is
//! not blank.

use overturn::experiment::initial_g;
use overturn::geometry::MassModel;
use overturn::reduced::{run, Integrator, Liouville, RunOptions};
use overturn::theory::portrait::Deprit;
use std::path::Path;

mod common;

/// Width and height from a PNG's IHDR chunk (bytes 16..24), after checking the signature.
fn png_size(bytes: &[u8]) -> (u32, u32) {
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "not a PNG");
    assert_eq!(&bytes[12..16], b"IHDR");
    let be = |b: &[u8]| u32::from_be_bytes([b[0], b[1], b[2], b[3]]);
    (be(&bytes[16..20]), be(&bytes[20..24]))
}

/// A blank (single-colour) image has variance 0; curves, labels and text on white give far more.
/// The bound: at least 2% of the pixels differ from white.
const MIN_INK: f64 = 0.02;

#[test]
fn phase_portrait_renders_png_and_svg_with_a_trajectory() {
    let body = common::shipped("rotor_case1.toml");
    let model = MassModel::new(&body).unwrap();
    let lv = Liouville::new(&model, 4e-3).unwrap();
    let g0 = initial_g(&body);
    let r = run(
        &lv,
        &g0,
        &RunOptions {
            t_end: 50.0,
            samples: Some(400),
            stop_at_first_crossing: false,
            integrator: Integrator::Dop853 {
                rtol: 1e-10,
                atol: 1e-10,
            },
        },
    )
    .unwrap();
    let traj: Vec<(f64, f64)> = r
        .rows
        .iter()
        .map(|row| {
            let d = Deprit::from_components(&nalgebra::Vector3::new(row.g1, row.g2, row.g3));
            (d.l, d.big_l)
        })
        .collect();
    let m = model.sample(0.0).unwrap().moments;
    let dir = tempfile::tempdir().unwrap();
    let (png, svg) = (
        dir.path().join("portrait.png"),
        dir.path().join("portrait.svg"),
    );
    overturn::figures::phase_portrait(&m, 1.0, "rotor_case1, τ = 0", &traj, &png, &svg, (800, 500))
        .unwrap();
    assert_eq!(png_size(&std::fs::read(&png).unwrap()), (800, 500));
    // To look at it: KEEP_FIGURES=dir cargo test --test val_figures.
    if let Ok(keep) = std::env::var("KEEP_FIGURES") {
        std::fs::create_dir_all(&keep).unwrap();
        std::fs::copy(&png, Path::new(&keep).join("portrait.png")).unwrap();
        std::fs::copy(&svg, Path::new(&keep).join("portrait.svg")).unwrap();
    }
    let svg_text = std::fs::read_to_string(&svg).unwrap();
    assert!(
        svg_text.starts_with("<svg")
            && svg_text.contains("width=\"800\"")
            && svg_text.contains("D2")
    );
    let px =
        overturn::figures::phase_portrait_pixels(&m, 1.0, "rotor_case1, τ = 0", &traj, (800, 500))
            .unwrap();
    let ink = px.chunks(3).filter(|p| p != &[255, 255, 255]).count() as f64 / (800.0 * 500.0);
    eprintln!("phase portrait: {:.1}% of the pixels inked", 100.0 * ink);
    assert!(ink >= MIN_INK, "ink {ink}");
}
