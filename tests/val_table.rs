//! Inertia histories from a table (the abstract kind's `table`): a tensor history with turning
//! axes against its closed form, every shipped body read back from its own exported table, and
//! each bad table refused with its line and column.

mod common;

use nalgebra::{Matrix3, Rotation3, Vector3};
use overturn::body::{load, parse, BodyError};
use overturn::mass_geometry::MassModel;
use overturn::output::Provenance;
use overturn::runs::predict::predict_body;
use overturn::runs::ExportInertia;
use std::path::Path;

/// A body read back from its own table against the body: the τ-derivative of the not-a-knot
/// interpolant at rows K/2048 apart errs by O(h³) ≈ 1e-10 × the history's fourth derivative;
/// measured worst 2.8e-9 (`arm`, 2ρ*/Θ*), the issue asks 1e-8.
const TABLE_ROUND_TRIP: f64 = 1e-8;

/// The closed-form history sampled at 2049 rows: interpolation error h⁴/384 × |I''''| with
/// |I''''| ≲ 10 and h ≈ 5e-4 for values (≈ 2e-15), h³/24 × 10 for rates (≈ 5e-11).
const CLOSED_FORM: f64 = 1e-9;

fn experiment(horizon: f64) -> String {
    format!(
        "[experiment]\nepsilon = 0.001\ng_norm = 1.0\nhorizon = {horizon:?}\n\
         initial = {{ l = 3.141592653589793, L = 0.2 }}\n"
    )
}

/// Writes `rows` (τ, six components, h) as a table next to a body file naming it; loads it.
fn table_body(dir: &Path, name: &str, text: &str) -> Result<overturn::body::Body, BodyError> {
    std::fs::write(dir.join(format!("{name}.csv")), text).unwrap();
    let body = format!("[abstract]\ntable = \"{name}.csv\"\n\n{}", experiment(1.0));
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, &body).unwrap();
    load(&path)
}

/// I(τ) = R(α) diag(A, B, C) R(α)ᵀ, R(α) a rotation about z by α = 0.3τ²: the moments stay
/// (A, B, C), the principal axes turn at w = (0, 0, α′) and, with h = 0, f = −w.
#[test]
fn turning_axes_from_a_table_match_the_closed_form() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b, c) = (1.8, 1.35, 0.97);
    let tensor = |tau: f64| {
        let r = Rotation3::from_axis_angle(&Vector3::z_axis(), 0.3 * tau * tau);
        r.matrix() * Matrix3::from_diagonal(&Vector3::new(a, b, c)) * r.matrix().transpose()
    };
    let mut text = String::from("tau,ixx,iyy,izz,ixy,ixz,iyz,hx,hy,hz\n");
    for i in 0..=2048 {
        let tau = i as f64 / 2048.0;
        let m = tensor(tau);
        text += &format!(
            "{tau:?},{:?},{:?},{:?},{:?},{:?},{:?},0,0,0\n",
            m[(0, 0)],
            m[(1, 1)],
            m[(2, 2)],
            m[(0, 1)],
            m[(0, 2)],
            m[(1, 2)]
        );
    }
    let body = table_body(dir.path(), "turning", &text).unwrap();
    let model = MassModel::new(&body).unwrap();
    for tau in [0.0, 0.137, 0.5, 0.861, 1.0] {
        let s = model.sample(tau).unwrap();
        assert!(
            (s.moments.a - a).abs() < CLOSED_FORM,
            "A at {tau}: {}",
            s.moments.a
        );
        assert!((s.moments.b - b).abs() < CLOSED_FORM, "B at {tau}");
        assert!((s.moments.c - c).abs() < CLOSED_FORM, "C at {tau}");
        assert!(s.d_moments.norm() < CLOSED_FORM, "moments' rates at {tau}");
        let want = Vector3::new(0.0, 0.0, -0.6 * tau);
        assert!(
            (s.f - want).norm() < CLOSED_FORM,
            "f at {tau}: {:?}, want {want:?}",
            s.f
        );
    }
}

/// `export inertia-table` of every shipped body, read back through the body file it writes,
/// predicts the same τ*, Θ*, ρ*, 2ρ*/Θ* and P₁,₂, P₁,₃.
#[test]
fn every_shipped_body_read_back_from_its_table_predicts_the_same() {
    let dir = tempfile::tempdir().unwrap();
    for path in common::shipped_bodies() {
        let body = load(&path).unwrap();
        let run = ExportInertia {
            body: path.clone(),
            intervals: overturn::runs::MAX_TABLE_INTERVALS,
            out: dir.path().to_path_buf(),
        };
        let outcome = run.execute(&mut Provenance::default()).unwrap();
        let back = load(&dir.path().join(format!("{}_inertia.toml", body.name))).unwrap();
        let (p, q) = (
            predict_body(&body).unwrap().summary,
            predict_body(&back).unwrap().summary,
        );
        let pairs = [
            ("tau_star", p.tau_star, q.tau_star),
            ("theta_star", p.theta_star, q.theta_star),
            ("rho_star", p.rho_star, q.rho_star),
            (
                "two_rho_over_theta",
                p.two_rho_over_theta,
                q.two_rho_over_theta,
            ),
            ("p_into_d2", p.p_into_d2, q.p_into_d2),
            ("p_into_d3", p.p_into_d3, q.p_into_d3),
        ];
        assert_eq!(p.start_domain, q.start_domain, "{}", body.name);
        assert_eq!(p.case, q.case, "{}", body.name);
        for (what, x, y) in pairs {
            match (x, y) {
                (Some(x), Some(y)) => assert!(
                    (x - y).abs() <= TABLE_ROUND_TRIP * x.abs().max(1.0),
                    "{}: {what} {x} vs {y} from {} rows",
                    body.name,
                    outcome.rows
                ),
                (None, None) => {}
                _ => panic!("{}: {what} {x:?} vs {y:?}", body.name),
            }
        }
    }
}

/// Each bad table: its kind, and the line and column in the message.
#[test]
fn bad_tables_are_refused_with_line_and_column() {
    let dir = tempfile::tempdir().unwrap();
    let header = "tau,ixx,iyy,izz,ixy,ixz,iyz,hx,hy,hz\n";
    let row = |tau: f64| format!("{tau:?},1.8,1.35,0.97,0,0,0,0,0.1,0\n");
    let good: String = (0..=8).map(|i| row(i as f64 / 8.0)).collect();
    let cases: Vec<(&str, String, &str, &str)> = vec![
        (
            "unsorted",
            format!("{header}{}{}{}", row(0.0), row(0.5), row(0.25) + &row(1.0)),
            "body.table.unsorted",
            ":4: column tau",
        ),
        (
            "three_repeats",
            format!(
                "{header}{}{}{}{}",
                row(0.0),
                row(0.5),
                row(0.5),
                row(0.5) + &row(1.0)
            ),
            "body.table.unsorted",
            ":5: column tau",
        ),
        (
            "nan",
            format!(
                "{header}{}0.5,1.8,NaN,0.97,0,0,0,0,0,0\n{}",
                row(0.0),
                row(1.0)
            ),
            "body.table.not_finite",
            ":3: column iyy",
        ),
        (
            "word",
            format!(
                "{header}{}0.5,1.8,1.3,0.97,0,zero,0,0,0,0\n{}",
                row(0.0),
                row(1.0)
            ),
            "body.table.not_a_number",
            ":3: column ixz",
        ),
        (
            "unknown_column",
            format!("tau,ixx,iyy,izz,ixy,ixz,iyz,hx,hy,hz,mass\n{good}"),
            "body.table.header",
            ":1: column mass",
        ),
        (
            "missing_column",
            "tau,ixx,iyy,izz,ixy,ixz,iyz,hx,hy\n0,1,1,1,0,0,0,0,0\n".to_owned(),
            "body.table.header",
            ":1: column hz",
        ),
        (
            "short",
            format!("{header}{}{}", row(0.0), row(0.75)),
            "body.table.coverage",
            "cover [0, 0.75]",
        ),
        (
            "not_an_inertia",
            format!(
                "{header}{}0.5,1.8,0.3,0.97,0,0,0,0,0,0\n{}",
                row(0.0),
                row(1.0)
            ),
            "body.table.not_an_inertia",
            ":3: column ixx",
        ),
        (
            "negative",
            format!(
                "{header}{}0.5,-1.8,-1.3,-0.97,0,0,0,0,0,0\n{}",
                row(0.0),
                row(1.0)
            ),
            "body.table.not_an_inertia",
            ":3: column ixx",
        ),
        (
            "too_fast",
            format!("{header}{}{}{}", row(0.0), row(0.0001), row(1.0)),
            "body.table.too_fast",
            ":3: column tau",
        ),
        (
            "ragged",
            format!("{header}{}0.5,1.8,1.35\n{}", row(0.0), row(1.0)),
            "body.table.csv",
            ":3: row",
        ),
    ];
    for (name, text, kind, where_) in cases {
        let err = table_body(dir.path(), name, &text).unwrap_err();
        let msg = err.to_string();
        assert_eq!(err.kind(), kind, "{name}: {msg}");
        assert!(msg.contains(&format!("{name}.csv")), "{name}: {msg}");
        assert!(msg.contains(where_), "{name}: {msg} lacks {where_:?}");
        common::predict_refuses(
            &dir.path().join(format!("{name}.toml")),
            &dir.path().join("out"),
            where_,
        );
    }
    // The good one loads, and a body without its table names the file.
    table_body(dir.path(), "good", &format!("{header}{good}")).unwrap();
    let err = parse(
        &format!("[abstract]\ntable = \"nowhere.csv\"\n\n{}", experiment(1.0)),
        &dir.path().join("x.toml"),
    )
    .unwrap_err();
    assert_eq!(err.kind(), "body.read", "{err}");
    assert!(err.to_string().contains("nowhere.csv"), "{err}");
}

/// The table's bytes are part of the body's fingerprint: an altered row is another body.
#[test]
fn the_fingerprint_covers_the_table() {
    let dir = tempfile::tempdir().unwrap();
    let header = "tau,ixx,iyy,izz,ixy,ixz,iyz,hx,hy,hz\n";
    let one = table_body(
        dir.path(),
        "t",
        &format!("{header}0,1.8,1.35,0.97,0,0,0,0,0.1,0\n1,1.8,1.35,0.97,0,0,0,0,0.1,0\n"),
    )
    .unwrap();
    let two = table_body(
        dir.path(),
        "t",
        &format!("{header}0,1.8,1.35,0.97,0,0,0,0,0.1,0\n1,1.8,1.35,0.97,0,0,0,0,0.2,0\n"),
    )
    .unwrap();
    assert_ne!(one.hash, two.hash);
}
