//! Figures: each renders from a small run to valid PNG and SVG files of its size, and is not
//! blank (ink, grey-level variance and coloured data above named bounds); columns of different
//! lengths are an error. A rendering check, not a validation against independent values. (The
//! files `overturn paper --quick` writes are checked in `tests/regress_paper_quick.rs`.)

use nalgebra::Vector3;
use overturn::mass_geometry::MassModel;
use overturn::reduced::{run, Integrator, Liouville, Run, RunOptions};
use overturn::report::figures::{
    pixels, render, ActionFigure, CapturePoint, CompareFigure, DepritPoint, DriftFigure, Figure,
    PortraitPanel, Portraits, Sawtooth, Sphere,
};
use overturn::rigid_body::Deprit;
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
/// The bounds: at least 2% of the pixels differ from white, and the grey-level variance is at
/// least 1% of the largest possible (127.5²) (the figures here: 3–9%).
const MIN_INK: f64 = 0.02;
const MIN_VARIANCE: f64 = 0.01 * 127.5 * 127.5;
/// Axes, text, level curves and separatrices are black or grey; the data (trajectories, points,
/// series) are coloured. The data must add at least 0.2% of the pixels in colour (channel
/// spread > 60) to the same figure with its data removed, which keeps its labels and marker
/// lines (measured: 0.3–1.3% added here).
const MIN_COLOURED: f64 = 0.002;

/// The fraction of pixels whose channels differ by more than 60 (not white, black or grey).
fn coloured(px: &[u8]) -> f64 {
    let n = px.len() / 3;
    px.chunks(3)
        .filter(|p| {
            let (lo, hi) = (p.iter().min().unwrap(), p.iter().max().unwrap());
            hi - lo > 60
        })
        .count() as f64
        / n as f64
}

/// Renders `fig` to files and to memory, checks both against `empty` (the same figure without
/// its data), and keeps the files with KEEP_FIGURES=dir (to look at them).
fn check<F: Figure>(name: &str, fig: &F, empty: &F, must_contain: &str) {
    let dir = tempfile::tempdir().unwrap();
    let (png, svg) = (
        dir.path().join(format!("{name}.png")),
        dir.path().join(format!("{name}.svg")),
    );
    render(fig, &png, &svg).unwrap();
    assert_eq!(
        png_size(&std::fs::read(&png).unwrap()),
        fig.size(),
        "{name}"
    );
    let svg_text = std::fs::read_to_string(&svg).unwrap();
    assert!(
        svg_text.starts_with("<svg")
            && svg_text.trim_end().ends_with("</svg>")
            && svg_text.contains(&format!("width=\"{}\"", fig.size().0))
            && svg_text.contains(must_contain),
        "{name}: SVG incomplete or without {must_contain:?}"
    );
    if let Ok(keep) = std::env::var("KEEP_FIGURES") {
        std::fs::create_dir_all(&keep).unwrap();
        std::fs::copy(&png, Path::new(&keep).join(format!("{name}.png"))).unwrap();
        std::fs::copy(&svg, Path::new(&keep).join(format!("{name}.svg"))).unwrap();
    }
    let px = pixels(fig).unwrap();
    let n = px.len() / 3;
    let ink = px.chunks(3).filter(|p| p != &[255, 255, 255]).count() as f64 / n as f64;
    let grey: Vec<f64> = px
        .chunks(3)
        .map(|p| (f64::from(p[0]) + f64::from(p[1]) + f64::from(p[2])) / 3.0)
        .collect();
    let mean = grey.iter().sum::<f64>() / n as f64;
    let var = grey.iter().map(|g| (g - mean).powi(2)).sum::<f64>() / n as f64;
    let c = coloured(&px) - coloured(&pixels(empty).unwrap());
    eprintln!(
        "{name}: {:.1}% of the pixels inked, grey variance {:.1}% of the largest, {:.2}% coloured by the data",
        100.0 * ink,
        100.0 * var / (127.5 * 127.5),
        100.0 * c
    );
    assert!(ink >= MIN_INK, "{name}: ink {ink}");
    assert!(c >= MIN_COLOURED, "{name}: coloured {c}");
    assert!(var >= MIN_VARIANCE, "{name}: variance {var}");
}

/// rotor_case1's reduced trajectory at ε = 4e-3 over the whole horizon (it crosses into D2).
fn trajectory() -> (MassModel, Run) {
    let body = common::shipped("rotor_case1.toml");
    let model = MassModel::new(&body).unwrap();
    let lv = Liouville::new(&model, 4e-3).unwrap();
    let r = run(
        &lv,
        &body.initial_g(),
        &RunOptions {
            t_end: 250.0,
            rows: Some(1000),
            stop_at_first_crossing: false,
            integrator: Integrator::Dop853 {
                rtol: 1e-10,
                atol: 1e-10,
            },
        },
    )
    .unwrap();
    assert!(!r.transitions.is_empty(), "the test trajectory must cross");
    (model, r)
}

#[test]
fn phase_portraits_at_two_tau_with_the_trajectory() {
    let (model, r) = trajectory();
    let tc = r.transitions[0].tau;
    let pts: Vec<DepritPoint> = r
        .rows
        .iter()
        .map(|row| {
            let d = Deprit::from_components(&Vector3::new(row.g1, row.g2, row.g3));
            DepritPoint {
                tau: row.tau,
                l: d.l,
                big_l: d.big_l,
            }
        })
        .collect();
    let fig = Portraits {
        title: "rotor_case1".into(),
        g: 1.0,
        panels: vec![
            PortraitPanel {
                moments: model.sample(0.0).unwrap().moments,
                caption: "τ = 0".into(),
                bold: (0.0, 0.1),
            },
            PortraitPanel {
                moments: model.sample(tc).unwrap().moments,
                caption: "at the crossing".into(),
                bold: (tc - 0.05, tc + 0.05),
            },
        ],
        trajectory: pts,
        tau_cross: Some(tc),
        size: (1200, 500),
    };
    let empty = Portraits {
        trajectory: Vec::new(),
        tau_cross: None,
        ..fig.clone()
    };
    check("portrait", &fig, &empty, "D2");
}

#[test]
fn sphere_action_and_their_inputs() {
    let (model, r) = trajectory();
    let tc = r.transitions[0].tau;
    let fig = Sphere {
        title: "rotor_case1 on the sphere".into(),
        trajectory: r
            .rows
            .iter()
            .map(|row| (row.tau, Vector3::new(row.g1, row.g2, row.g3).normalize()))
            .collect(),
        tau_cross: Some(tc),
        separatrices: vec![
            (model.sample(0.0).unwrap().moments, "τ = 0".into(), false),
            (model.sample(tc).unwrap().moments, "crossing".into(), true),
        ],
        view: ((-30f64).to_radians(), 25f64.to_radians()),
        size: (700, 700),
    };
    let empty = Sphere {
        trajectory: Vec::new(),
        ..fig.clone()
    };
    check("sphere", &fig, &empty, "G3 (C)");
    let s: Vec<(f64, f64)> = (0..=50)
        .map(|k| {
            let tau = f64::from(k) / 50.0;
            let m = model.sample(tau).unwrap().moments;
            (tau, m.area_s(1.0) / (2.0 * std::f64::consts::PI))
        })
        .collect();
    let fig = ActionFigure {
        title: "action".into(),
        action: r.rows.iter().map(|row| (row.tau, row.action)).collect(),
        separatrix: s,
        i0: r.rows[0].action,
        tau_star: Some(0.5079),
        tau_cross: Some(tc),
        size: (900, 550),
    };
    let empty = ActionFigure {
        action: Vec::new(),
        ..fig.clone()
    };
    check("action", &fig, &empty, "predicted τ*");
}

#[test]
fn sawtooth_compare_and_drift() {
    let pts = |shift: f64| -> Vec<CapturePoint> {
        (0..9)
            .map(|k| {
                let x = 0.5 * f64::from(k);
                let p = overturn::theory::capture::probabilities(
                    1.0,
                    x / 2.0,
                    overturn::rigid_body::Domain::D1,
                )
                .unwrap()
                .into_d2
                    + shift;
                CapturePoint {
                    x,
                    p,
                    lo: (p - 0.04).max(0.0),
                    hi: (p + 0.04).min(1.0),
                }
            })
            .collect()
    };
    let fig = Sawtooth {
        title: "sawtooth".into(),
        series: vec![
            ("ε = 1e-3".into(), pts(0.01)),
            ("ε = 5e-4".into(), pts(-0.01)),
        ],
        disc: pts(0.0).iter().map(|q| (q.x, q.p)).collect(),
        offset: 0.04,
        size: (900, 550),
    };
    let empty = Sawtooth {
        series: Vec::new(),
        disc: Vec::new(),
        ..fig.clone()
    };
    check("sawtooth", &fig, &empty, "Case I");
    let t: Vec<f64> = (0..=400).map(|k| f64::from(k) * 0.5).collect();
    let g = |t: f64, d: f64| [(t * 0.1 + d).sin(), (t * 0.1 + d).cos(), 0.2];
    let fig = CompareFigure {
        title: "compare".into(),
        t: t.clone(),
        full: t.iter().map(|&t| g(t, 1e-3 * t / 200.0)).collect(),
        full_label: "rapier".into(),
        reduced: t.iter().map(|&t| g(t, 0.0)).collect(),
        diff: t.iter().map(|&t| 1e-3 * t / 200.0 + 1e-9).collect(),
        richardson_diff: Some(t.iter().map(|&t| 1e-6 * t / 200.0 + 1e-10).collect()),
        more_diffs: Vec::new(),
        t_cross: Some(120.0),
        window: (60.0, 180.0),
        size: (1000, 750),
    };
    let empty = CompareFigure {
        t: Vec::new(),
        full: Vec::new(),
        reduced: Vec::new(),
        diff: Vec::new(),
        richardson_diff: None,
        more_diffs: Vec::new(),
        ..fig.clone()
    };
    check("compare", &fig, &empty, "Richardson");
    let fig = DriftFigure {
        title: "drift".into(),
        series: vec![
            (
                "drift".into(),
                vec![(1e-3, 4e-6), (5e-4, 2e-6), (2.5e-4, 1e-6)],
            ),
            (
                "action".into(),
                vec![(1e-3, 8e-7), (5e-4, 4e-7), (2.5e-4, 2e-7)],
            ),
        ],
        size: (800, 550),
    };
    let empty = DriftFigure {
        series: Vec::new(),
        ..fig.clone()
    };
    check("drift", &fig, &empty, "slope 1");
}

/// Columns of different lengths are an error, not a panic.
#[test]
fn a_comparison_with_columns_of_different_lengths_is_an_error() {
    let fig = CompareFigure {
        title: "bad".into(),
        t: vec![0.0, 1.0, 2.0],
        full: vec![[1.0, 0.0, 0.0]; 2],
        full_label: "rapier".into(),
        reduced: vec![[1.0, 0.0, 0.0]; 3],
        diff: vec![0.0; 3],
        richardson_diff: None,
        more_diffs: Vec::new(),
        t_cross: None,
        window: (0.0, 2.0),
        size: (400, 300),
    };
    let e = pixels(&fig).unwrap_err().to_string();
    assert!(e.contains("differ in length"), "{e}");
}
