//! The figures of `results/` drawn from its tables, read back into their own row types: the
//! phase portrait, the sphere and the action of one reduced trajectory, the capture sawtooth,
//! and rapier against the reduced model with its drift against dt.

use super::figures::{
    render, ActionFigure, CapturePoint, CompareFigure, DepritPoint, DriftFigure, Figure,
    PortraitPanel, Portraits, Sawtooth, Sphere,
};
use super::ReportError;
use super::{BODY_TAUS, FIGURE_BODY, LINK_BODIES, RAPIER_BODIES};
use crate::body::Body;
use crate::ensemble::CaptureSummary;
use crate::mass_geometry::MassModel;
use crate::output::{read_csv, Sidecar};
use crate::reduced::TrajectoryRow;
use crate::rigid_body::Moments;
use crate::tables::{CompareRow, CompareSummary, DtStudyRow, ReducedSummary};
use crate::theory::SlowRow;
use serde::de::DeserializeOwned;
use std::path::{Path, PathBuf};

/// Horizontal distance between the two ε series of the sawtooth, in units of 2ρ*/Θ*: enough
/// for their intervals (6 px caps) not to overlap, small against the 0.25 spacing of the sweep.
const SAWTOOTH_OFFSET: f64 = 0.04;
/// Half width (in t) of the window around the crossing in the top panel of the comparison:
/// about three turns of G near the separatrix (the l-circulation takes ~100 time units there).
const COMPARE_HALF_WINDOW: f64 = 150.0;

/// A table of `results`, read into its rows; an error if it is missing or empty.
fn table<T: DeserializeOwned>(path: &Path) -> Result<Vec<T>, ReportError> {
    let rows: Vec<T> = read_csv(path).map_err(|e| ReportError::Table {
        path: path.to_path_buf(),
        message: format!("{e} (run the step that writes it first)"),
    })?;
    if rows.is_empty() {
        return Err(ReportError::Table {
            path: path.to_path_buf(),
            message: "the table has no rows".to_owned(),
        });
    }
    Ok(rows)
}

/// The figures take the moments from the body file: it must be the one the table was made
/// from (its hash in the table's provenance sidecar).
fn same_body(table: &Path, body: &Body) -> Result<(), ReportError> {
    let side = Sidecar::read(table)?;
    let want = format!("{:016x}", body.hash);
    if side.bodies.iter().any(|b| b.fnv1a64 == want) {
        Ok(())
    } else {
        Err(ReportError::BodyChanged {
            table: table.to_path_buf(),
            found: side
                .bodies
                .iter()
                .map(|b| b.fnv1a64.as_str())
                .collect::<Vec<_>>()
                .join(", "),
            body: body.name.clone(),
            want,
        })
    }
}

/// What a capture table's intervals are, for a legend: "95% Wilson" or "95% Student-t over
/// R Sobol replicas".
fn interval_label(s: &CaptureSummary) -> String {
    match (s.interval.as_str(), s.replicas) {
        ("student-t", Some(r)) => format!("95% Student-t over {r} Sobol replicas"),
        ("wilson", _) => "95% Wilson".to_owned(),
        (other, _) => format!("95% {other}"),
    }
}

/// `x` if finite.
fn finite(x: f64) -> Option<f64> {
    Some(x).filter(|x| x.is_finite())
}

/// The PNG files drawn so far into one directory, each with its SVG beside it.
struct FigureFiles {
    /// The directory the figures go to.
    dir: PathBuf,
    /// The PNG files written, in the order they were drawn.
    written: Vec<PathBuf>,
}

impl FigureFiles {
    /// Renders `fig` as `<stem>.png` and `<stem>.svg` in the directory and records the PNG.
    fn put<F: Figure>(&mut self, stem: &str, fig: &F) -> Result<(), ReportError> {
        let png = render_into(fig, &self.dir, stem)?;
        self.written.push(png);
        Ok(())
    }
}

/// Renders `fig` as `dir/<stem>.png` and `dir/<stem>.svg`; returns the PNG's path.
pub(crate) fn render_into<F: Figure>(
    fig: &F,
    dir: &Path,
    stem: &str,
) -> Result<PathBuf, ReportError> {
    let (png, svg) = (
        dir.join(format!("{stem}.png")),
        dir.join(format!("{stem}.svg")),
    );
    render(fig, &png, &svg)?;
    Ok(png)
}

/// The window of the top panel of a comparison: [`COMPARE_HALF_WINDOW`] either side of the
/// crossing at `t_cross` within [0, `t_last`], or the whole run without a crossing.
fn compare_window(t_cross: Option<f64>, t_last: f64) -> (f64, f64) {
    match t_cross {
        Some(c) => (
            (c - COMPARE_HALF_WINDOW).max(0.0),
            (c + COMPARE_HALF_WINDOW).min(t_last),
        ),
        None => (0.0, t_last),
    }
}

/// Draws every figure from the tables under `results` into `results/figures` and returns the
/// PNG files written (each with its SVG beside it). `rho_eps` are the two ε of the sawtooth
/// (`results/capture/rho_<ε>`).
pub fn draw_all(
    results: &Path,
    bodies: &Path,
    rho_eps: &[String],
) -> Result<Vec<PathBuf>, ReportError> {
    let mut files = FigureFiles {
        dir: results.join("figures"),
        written: Vec::new(),
    };
    let b = FIGURE_BODY;
    let trajectory = FigureTrajectory::read(results, bodies)?;
    files.put(&format!("portrait_{b}"), &trajectory.portraits()?)?;
    files.put(&format!("sphere_{b}"), &trajectory.sphere()?)?;
    files.put(&format!("action_{b}"), &trajectory.action())?;
    files.put("sawtooth", &sawtooth_figure(results, rho_eps)?)?;
    // rapier against the reduced model, and the drift against dt.
    for b in RAPIER_BODIES {
        files.put(&format!("compare_{b}"), &compare_figure(results, b)?)?;
        files.put(&format!("drift_{b}"), &drift_figure(results, b)?)?;
    }
    // The link bodies as they move (from their files alone).
    for b in LINK_BODIES {
        let body = crate::body::load(&bodies.join(format!("{b}.toml")))?;
        files.put(&format!("body_{b}"), &body_figure(&body, &BODY_TAUS)?)?;
    }
    Ok(files.written)
}

/// Draws `body` at τ = K·(0, 0.4, 0.6, 1) into `dir/body_<name>.png` (and `.svg`); returns the
/// PNG's path.
pub fn draw_body(body: &Body, dir: &Path) -> Result<PathBuf, ReportError> {
    let k = body.spec.experiment.horizon;
    let taus = BODY_TAUS.map(|t| t * k);
    render_into(
        &body_figure(body, &taus)?,
        dir,
        &format!("body_{}", body.name),
    )
}

/// Points on a shape's surface in its own frame (its centre at the origin; cylinders and
/// capsules along their `axis`), enough for its projected outline: a box's corners, rings of 16
/// points on balls, cylinders and capsules.
fn shape_points(shape: &crate::body::Shape) -> Vec<nalgebra::Vector3<f64>> {
    use crate::body::Shape;
    use nalgebra::Vector3;
    let ring = |centre: Vector3<f64>, axis: Vector3<f64>, r: f64| {
        let a = axis.normalize();
        let u = if a.x.abs() < 0.9 {
            Vector3::x()
        } else {
            Vector3::y()
        };
        let e1 = a.cross(&u).normalize();
        let e2 = a.cross(&e1);
        (0..16)
            .map(|k| {
                let t = std::f64::consts::TAU * k as f64 / 16.0;
                centre + (e1 * t.cos() + e2 * t.sin()) * r
            })
            .collect::<Vec<_>>()
    };
    match shape {
        Shape::Cuboid { half_extents: h } => (0..8)
            .map(|k| {
                let s = |b: usize| if k & (1 << b) == 0 { -1.0 } else { 1.0 };
                Vector3::new(s(0) * h[0], s(1) * h[1], s(2) * h[2])
            })
            .collect(),
        Shape::Ball { radius } => [Vector3::x(), Vector3::y(), Vector3::z()]
            .into_iter()
            .flat_map(|a| ring(Vector3::zeros(), a, *radius))
            .collect(),
        Shape::Cylinder {
            half_height,
            radius,
            axis,
        }
        | Shape::Capsule {
            half_height,
            radius,
            axis,
        } => {
            let a = crate::body::unit_vector(axis).unwrap_or_else(Vector3::y);
            let mut p = ring(a * *half_height, a, *radius);
            p.extend(ring(-a * *half_height, a, *radius));
            if matches!(shape, Shape::Capsule { .. }) {
                // The caps: a ring at 45° and the tip, each end.
                let c = std::f64::consts::FRAC_1_SQRT_2 * *radius;
                for sign in [1.0, -1.0] {
                    p.extend(ring(a * sign * (*half_height + c), a, c));
                    p.push(a * sign * (*half_height + *radius));
                }
            }
            p
        }
    }
}

/// The corners of the box with the mass and tensor of `mp` (a solid box of that mass whose
/// principal moments are the tensor's: half sizes aₖ = √(3(Iᵢ + Iⱼ − Iₖ)/2m)), on its principal
/// axes at its centre: how a part without a shape (a model's body, a mesh) is drawn. None for a
/// massless part.
fn equivalent_box(mp: &crate::body::MassPropertiesSpec) -> Option<Vec<nalgebra::Vector3<f64>>> {
    use nalgebra::Vector3;
    let massive = mp.mass > 0.0;
    if !massive {
        return None;
    }
    let eig = crate::rigid_body::inertia_from_six(&mp.inertia).symmetric_eigen();
    let e = eig.eigenvalues;
    let half = |k: usize, i: usize, j: usize| {
        (3.0 * (e[i] + e[j] - e[k]) / (2.0 * mp.mass))
            .max(0.0)
            .sqrt()
    };
    let h = [half(0, 1, 2), half(1, 0, 2), half(2, 0, 1)];
    let c = Vector3::from(mp.center);
    Some(
        (0..8)
            .map(|k| {
                let s = |b: usize| if k & (1 << b) == 0 { -1.0 } else { 1.0 };
                c + eig.eigenvectors * Vector3::new(s(0) * h[0], s(1) * h[1], s(2) * h[2])
            })
            .collect(),
    )
}

/// A body's parts at each τ of `taus` projected on the base frame's x–y and x–z planes: the
/// base's shape, every link's shape in its pose (a part without a shape, as a model's bodies
/// are, its inertia-equivalent box), the balls and the rotors.
pub fn body_figure(
    body: &Body,
    taus: &[f64],
) -> Result<crate::report::figures::BodyFigure, ReportError> {
    use crate::report::figures::{convex_hull, BodyFigure, PartOutline};
    use nalgebra::Vector3;
    let geometry = crate::mass_geometry::MultibodyGeometry::new(body)?;
    let spec = &body.spec;
    let order = crate::body::link_order(&spec.link);
    let outline = |kind: &'static str, pts: Vec<Vector3<f64>>| PartOutline {
        kind,
        polygons: [
            convex_hull(pts.iter().map(|p| (p.x, p.y)).collect()),
            convex_hull(pts.iter().map(|p| (p.x, p.z)).collect()),
        ],
    };
    let shapeless = spec.base.as_ref().is_some_and(|b| b.shape.is_none())
        || spec.link.iter().any(|l| l.shape.is_none());
    let columns = taus
        .iter()
        .map(|&tau| {
            let mut parts = Vec::new();
            if let Some(b) = spec.base.as_ref() {
                match (&b.shape, &b.mass_properties) {
                    (Some(shape), _) => parts.push(outline("base", shape_points(shape))),
                    (None, Some(mp)) => {
                        if let Some(pts) = equivalent_box(mp) {
                            parts.push(outline("base", pts));
                        }
                    }
                    (None, None) => {}
                }
            }
            let st = crate::kinematics::states(geometry.links(), tau);
            for (k, &(i, _)) in order.iter().enumerate() {
                let l = &spec.link[i];
                let off = Vector3::from(l.offset);
                let local = match (&l.shape, &l.mass_properties) {
                    (Some(shape), _) => shape_points(shape).into_iter().map(|p| off + p).collect(),
                    (None, Some(mp)) => match equivalent_box(mp) {
                        Some(pts) => pts,
                        None => continue,
                    },
                    (None, None) => continue,
                };
                let pts = local
                    .into_iter()
                    .map(|p: Vector3<f64>| st[k].origin + st[k].rotation * p)
                    .collect();
                parts.push(outline("link", pts));
            }
            for (p, s) in spec.point_mass.iter().zip(geometry.point_states(tau)) {
                let ball = crate::body::Shape::Ball { radius: p.radius };
                parts.push(outline(
                    "ball",
                    shape_points(&ball).into_iter().map(|q| s.r + q).collect(),
                ));
            }
            for r in &spec.rotor {
                let cyl = crate::body::Shape::Cylinder {
                    half_height: r.half_length,
                    radius: r.radius,
                    axis: r.axis,
                };
                let at = Vector3::from(r.position);
                parts.push(outline(
                    "rotor",
                    shape_points(&cyl).into_iter().map(|q| at + q).collect(),
                ));
            }
            (tau, parts)
        })
        .collect();
    Ok(BodyFigure {
        title: format!(
            "{}: the body in its base frame at τ = {} (base grey, links blue{})",
            body.name,
            taus.iter()
                .map(|t| t.to_string())
                .collect::<Vec<_>>()
                .join(", "),
            if shapeless {
                "; a part without a shape as its inertia-equivalent box"
            } else {
                ""
            }
        ),
        planes: [("x", "y"), ("x", "z")],
        columns,
        size: (1400, 760),
    })
}

/// The reduced trajectory of [`FIGURE_BODY`] that the portrait, sphere and action figures
/// show, read from its tables with what the figures take from its summary.
struct FigureTrajectory {
    /// The body's mass geometry, for the moments at any τ.
    model: MassModel,
    /// |G| of the body's experiment.
    g: f64,
    /// The trajectory's rows.
    traj: Vec<TrajectoryRow>,
    /// The slow quantities of the prediction (for the separatrix's action).
    slow: Vec<SlowRow>,
    /// τ of the first crossing, if finite.
    tau_cross: Option<f64>,
    /// The predicted τ*, if finite.
    tau_star: Option<f64>,
    /// The initial action (the first row's if the summary has none).
    i0: f64,
    /// ε of the run (the body's default if the summary has none).
    eps: f64,
    /// The domain entered at the first crossing (empty without one).
    into: String,
}

impl FigureTrajectory {
    /// Reads the trajectory of [`FIGURE_BODY`], its summary and its slow quantities from
    /// `results`, checking that the body file under `bodies` is the one they were made from.
    fn read(results: &Path, bodies: &Path) -> Result<Self, ReportError> {
        let b = FIGURE_BODY;
        let body = crate::body::load(&bodies.join(format!("{b}.toml")))?;
        let model = MassModel::new(&body)?;
        let traj_path = results.join(format!("reduced/{b}_reduced_dop853.csv"));
        same_body(&traj_path, &body)?;
        let traj: Vec<TrajectoryRow> = table(&traj_path)?;
        let summary: Vec<ReducedSummary> =
            table(&results.join(format!("reduced/{b}_reduced_dop853_summary.csv")))?;
        let summary = &summary[0];
        let slow: Vec<SlowRow> = table(&results.join(format!("predict/{b}_slow.csv")))?;
        Ok(Self {
            model,
            g: body.spec.experiment.g_norm,
            tau_cross: summary.tau_first_crossing.and_then(finite),
            tau_star: summary.tau_star_predicted.and_then(finite),
            i0: finite(summary.i0).unwrap_or(traj[0].action),
            eps: finite(summary.epsilon).unwrap_or(body.spec.experiment.epsilon),
            into: summary.first_crossing_into.clone().unwrap_or_default(),
            traj,
            slow,
        })
    }

    /// The principal moments at `tau`.
    fn moments(&self, tau: f64) -> Result<Moments, ReportError> {
        Ok(self.model.sample(tau)?.moments)
    }

    /// The phase portrait at τ = 0 and at the crossing (or at the end without one).
    fn portraits(&self) -> Result<Portraits, ReportError> {
        let (b, eps, into) = (FIGURE_BODY, self.eps, &self.into);
        let points: Vec<DepritPoint> = self
            .traj
            .iter()
            .map(|r| DepritPoint {
                tau: r.tau,
                l: r.l,
                big_l: r.big_l,
            })
            .collect();
        let tau_end = self.traj.iter().map(|r| r.tau).fold(0.0, f64::max);
        let mut panels = vec![PortraitPanel {
            moments: self.moments(0.0)?,
            caption: "τ = 0 (bold: τ ≤ 0.1, the first turns)".to_owned(),
            bold: (0.0, 0.1),
        }];
        if let Some(c) = self.tau_cross {
            panels.push(PortraitPanel {
                moments: self.moments(c)?,
                caption: format!("τ = {c:.4}, the crossing into {into} (bold: τ within ±0.05)"),
                bold: (c - 0.05, c + 0.05),
            });
        } else {
            panels.push(PortraitPanel {
                moments: self.moments(tau_end)?,
                caption: format!("τ = {tau_end:.3}, the end (no crossing)"),
                bold: (tau_end - 0.1, tau_end),
            });
        }
        let title = format!(
            "{b}, ε = {eps}: the phase portrait, with the trajectory (blue before the crossing, orange after, × the crossing)"
        );
        Ok(Portraits {
            title,
            g: self.g,
            panels,
            trajectory: points,
            tau_cross: self.tau_cross,
            size: (1500, 600),
        })
    }

    /// G/|G| on the unit sphere with the separatrices at τ = 0 and at the crossing.
    fn sphere(&self) -> Result<Sphere, ReportError> {
        let (b, eps) = (FIGURE_BODY, self.eps);
        let mut separatrices = vec![(
            self.moments(0.0)?,
            "separatrices at τ = 0".to_owned(),
            false,
        )];
        if let Some(c) = self.tau_cross {
            separatrices.push((
                self.moments(c)?,
                format!("separatrices at the crossing, τ = {c:.4}"),
                true,
            ));
        }
        Ok(Sphere {
            title: format!("{b}, ε = {eps}: G/|G| on the unit sphere, principal axes"),
            trajectory: self
                .traj
                .iter()
                .map(|r| {
                    let v = nalgebra::Vector3::new(r.g1, r.g2, r.g3);
                    (r.tau, v / v.norm())
                })
                .collect(),
            tau_cross: self.tau_cross,
            separatrices,
            view: ((-30f64).to_radians(), 25f64.to_radians()),
            size: (800, 800),
        })
    }

    /// The action against τ with the separatrix's S/2π.
    fn action(&self) -> ActionFigure {
        let (b, eps) = (FIGURE_BODY, self.eps);
        ActionFigure {
            title: format!("{b}, ε = {eps}: the action (adiabatic invariant) against τ"),
            action: self.traj.iter().map(|r| (r.tau, r.action)).collect(),
            separatrix: self
                .slow
                .iter()
                .map(|r| (r.tau, r.s / (2.0 * std::f64::consts::PI)))
                .collect(),
            i0: self.i0,
            tau_star: self.tau_star,
            tau_cross: self.tau_cross,
            size: (1000, 600),
        }
    }
}

/// The capture sawtooth: one series per ε of `rho_eps` from `results/capture/rho_<ε>`, with
/// the formula over the disc of the first.
fn sawtooth_figure(results: &Path, rho_eps: &[String]) -> Result<Sawtooth, ReportError> {
    let mut series = Vec::new();
    let mut disc = Vec::new();
    for e in rho_eps {
        let t: Vec<CaptureSummary> =
            table(&results.join(format!("capture/rho_{e}/rotor_case1_capture.csv")))?;
        let pts: Vec<CapturePoint> = t
            .iter()
            .filter(|r| r.two_rho_over_theta.is_finite() && r.p12_measured.is_finite())
            .map(|r| CapturePoint {
                x: r.two_rho_over_theta,
                p: r.p12_measured,
                lo: r.p12_lo,
                hi: r.p12_hi,
            })
            .collect();
        if disc.is_empty() {
            disc = t
                .iter()
                .filter(|r| r.two_rho_over_theta.is_finite() && r.p12_predicted_disc.is_finite())
                .map(|r| (r.two_rho_over_theta, r.p12_predicted_disc))
                .collect();
        }
        series.push((sawtooth_label(e, &t), pts));
    }
    Ok(Sawtooth {
        title: format!(
            "rotor_case1 with its rotor spin scaled: P₁,₂ against 2ρ*/Θ* (points offset ±{} in x)",
            SAWTOOTH_OFFSET / 2.0
        ),
        series,
        disc,
        offset: SAWTOOTH_OFFSET,
        size: (1000, 600),
    })
}

/// The legend of one ε's series of the sawtooth: ε, the samples per point and the intervals.
fn sawtooth_label(e: &str, t: &[CaptureSummary]) -> String {
    let (nlo, nhi) = t.iter().fold((f64::INFINITY, 0.0f64), |(a, b), r| {
        (a.min(r.n as f64), b.max(r.n as f64))
    });
    let per_point = if nlo == nhi {
        format!("{nlo}")
    } else {
        format!("{nlo}–{nhi}")
    };
    format!(
        "ε = {e}, N = {per_point} per point, {}",
        interval_label(&t[0])
    )
}

/// rapier against the reduced model for body `b`, from `results/compare/<b>_compare*.csv`.
fn compare_figure(results: &Path, b: &str) -> Result<CompareFigure, ReportError> {
    let rows: Vec<CompareRow> = table(&results.join(format!("compare/{b}_compare.csv")))?;
    let sm: Vec<CompareSummary> = table(&results.join(format!("compare/{b}_compare_summary.csv")))?;
    let sm = &sm[0];
    let eps = finite(sm.epsilon).unwrap_or(f64::NAN);
    let dt = finite(sm.dt).unwrap_or(f64::NAN);
    let tt: Vec<f64> = rows.iter().map(|r| r.t).collect();
    let rich: Vec<f64> = rows
        .iter()
        .map(|r| r.richardson_diff.unwrap_or(f64::NAN))
        .collect();
    // The top panel shows the extrapolated G where there is one (the converged answer of
    // the rapier model); the bottom panel shows both differences.
    let has_rich = rich.iter().any(|x| x.is_finite());
    let t_cross = sm
        .reduced_tau_first_crossing
        .and_then(finite)
        .map(|x| x / eps);
    let t_last = tt.iter().copied().fold(0.0, f64::max);
    Ok(CompareFigure {
        title: format!(
            "{b}, ε = {eps}: rapier (dt = {dt}) against the reduced model from the same state"
        ),
        t: tt,
        full: rapier_g(&rows, has_rich),
        full_label: if has_rich {
            "rapier extrapolated from dt, dt/2, dt/4".to_owned()
        } else {
            "rapier".to_owned()
        },
        reduced: rows
            .iter()
            .map(|r| [r.reduced_g1, r.reduced_g2, r.reduced_g3])
            .collect(),
        diff: rows.iter().map(|r| r.diff).collect(),
        richardson_diff: has_rich.then_some(rich),
        more_diffs: Vec::new(),
        t_cross,
        window: compare_window(t_cross, t_last),
        size: (1100, 800),
    })
}

/// rapier's G of every row of a comparison: the Richardson-extrapolated G with `extrapolated`
/// (NaN where a row has none), else the single run's.
fn rapier_g(rows: &[CompareRow], extrapolated: bool) -> Vec<[f64; 3]> {
    let nan = f64::NAN;
    if extrapolated {
        rows.iter()
            .map(|r| {
                [
                    r.richardson_g1.unwrap_or(nan),
                    r.richardson_g2.unwrap_or(nan),
                    r.richardson_g3.unwrap_or(nan),
                ]
            })
            .collect()
    } else {
        rows.iter()
            .map(|r| [r.full_g1, r.full_g2, r.full_g3])
            .collect()
    }
}

/// One series of the drift figure: its legend and its (dt, value) points.
type DriftSeries = (String, Vec<(f64, f64)>);

/// rapier's conservation and convergence against dt for body `b`, from
/// `results/full/<b>_dt_study.csv`.
fn drift_figure(results: &Path, b: &str) -> Result<DriftFigure, ReportError> {
    let path = results.join(format!("full/{b}_dt_study.csv"));
    let d: Vec<DtStudyRow> = table(&path)?;
    let find = |name: &str| dt_study_row(&d, &path, name);
    let steps = |r: &DtStudyRow| [r.dt, r.dt / 2.0, r.dt / 4.0];
    let mut series = Vec::new();
    let r = find("max_world_L_drift")?;
    series.push((
        "world angular momentum drift, max |ΔL|/|L|".to_owned(),
        steps(r)
            .into_iter()
            .zip([r.at_dt, r.at_dt_2, r.at_dt_4])
            .collect(),
    ));
    // The converging quantities: the change when dt is halved, |q(h) − q(h/2)| at h = dt
    // and dt/2, relative to q(dt/4). (Errors against the Richardson value would lie on a
    // line of the observed order by construction, since that value is made from the same
    // three runs.)
    for (name, label) in [
        ("kinetic_energy_at_t_end", "kinetic energy at t_end"),
        ("action_at_t_end", "action at t_end"),
    ] {
        series.push(halving_series(find(name)?, label));
    }
    series.push(g_halving_series([
        find("g1_at_t_end")?,
        find("g2_at_t_end")?,
        find("g3_at_t_end")?,
    ]));
    let t_end = d[0].t_end;
    Ok(DriftFigure {
        title: format!("{b}: rapier conservation and convergence against dt over t ∈ [0, {t_end}]"),
        series,
        size: (900, 600),
    })
}

/// The row of quantity `name` of the dt study `d` (read from `path`).
fn dt_study_row<'a>(
    d: &'a [DtStudyRow],
    path: &Path,
    name: &str,
) -> Result<&'a DtStudyRow, ReportError> {
    d.iter()
        .find(|r| r.quantity == name)
        .ok_or_else(|| ReportError::Table {
            path: path.to_path_buf(),
            message: format!("no row for the quantity \"{name}\""),
        })
}

/// The change of one quantity when dt is halved, at dt and dt/2, relative to its value at
/// dt/4.
fn halving_series(r: &DtStudyRow, label: &str) -> DriftSeries {
    let rel = |x: f64, y: f64| ((x - y) / r.at_dt_4).abs();
    (
        format!("{label}: change when dt is halved"),
        vec![
            (r.dt, rel(r.at_dt, r.at_dt_2)),
            (r.dt / 2.0, rel(r.at_dt_2, r.at_dt_4)),
        ],
    )
}

/// The change of G(t_end) (its three rows `gi`) when dt is halved, relative to |G| at dt/4.
fn g_halving_series(gi: [&DtStudyRow; 3]) -> DriftSeries {
    // The three columns of a row, as functions.
    type Column = fn(&DtStudyRow) -> f64;
    let (v1, v2, v4): (Column, Column, Column) = (|r| r.at_dt, |r| r.at_dt_2, |r| r.at_dt_4);
    let norm = |v: Column| gi.iter().map(|r| v(r).powi(2)).sum::<f64>().sqrt();
    let change = |x: Column, y: Column| {
        gi.iter().map(|r| (x(r) - y(r)).powi(2)).sum::<f64>().sqrt() / norm(v4)
    };
    (
        "G(t_end) in principal axes: |ΔG|/|G| when dt is halved".to_owned(),
        vec![(gi[0].dt, change(v1, v2)), (gi[0].dt / 2.0, change(v2, v4))],
    )
}

/// Draws `out/<body>_engines.png` (and `.svg`): the three-way comparison as a
/// [`CompareFigure`] (rapier's G against the reduced model's around the crossing; every
/// engine's |ΔG|/|G| against the reduced model over the run).
pub fn draw_engines(
    body: &str,
    rows: &[crate::tables::EnginesRow],
    summary: &[crate::tables::EngineSummary],
    out: &Path,
) -> Result<PathBuf, ReportError> {
    let line = |engine: &str| summary.iter().find(|s| s.engine == engine);
    let eps = line("reduced").map_or(f64::NAN, |s| s.epsilon);
    let dt = |engine: &str| line(engine).and_then(|s| s.dt).unwrap_or(f64::NAN);
    let t_cross = line("reduced")
        .and_then(|s| s.first_crossing_tau)
        .map(|x| x / eps);
    let t_last = rows.iter().map(|r| r.t).fold(0.0, f64::max);
    let rich: Vec<f64> = rows
        .iter()
        .map(|r| r.richardson_diff.unwrap_or(f64::NAN))
        .collect();
    let has_rich = rich.iter().any(|x| x.is_finite());
    let fig = CompareFigure {
        title: format!(
            "{body}, ε = {eps}: rapier (dt = {}) and MuJoCo (RK4, dt = {}) against the reduced model",
            dt("rapier"),
            dt("mujoco")
        ),
        t: rows.iter().map(|r| r.t).collect(),
        full: rows
            .iter()
            .map(|r| [r.rapier_g1, r.rapier_g2, r.rapier_g3])
            .collect(),
        full_label: "rapier".to_owned(),
        reduced: rows
            .iter()
            .map(|r| [r.reduced_g1, r.reduced_g2, r.reduced_g3])
            .collect(),
        diff: rows.iter().map(|r| r.rapier_diff).collect(),
        richardson_diff: has_rich.then_some(rich),
        more_diffs: vec![(
            "MuJoCo (RK4) against reduced".to_owned(),
            rows.iter().map(|r| r.mujoco_diff).collect(),
        )],
        t_cross,
        window: compare_window(t_cross, t_last),
        size: (1100, 800),
    };
    render_into(&fig, out, &format!("{body}_engines"))
}
