//! The finite-ε law pipeline (`overturn convergence`): for every body, disc radius δ and ε of
//! the plan an ordinary capture run (batched engine, Sobol starts, summary only), then
//! `convergence.csv` (the departures from the formula), `convergence_fit.csv` (their power of
//! ε with an interval, per body and δ, [`fit`]) and a log–log figure.
//!
//! Hours of work: the runs go cheapest first (largest ε), the tables and the figure are written
//! again after every run from the runs finished so far, and the pipeline started again skips
//! the runs whose tables are there (made by the same run, here or merged from shards).

pub mod fit;

use super::{check_bodies, execute_all, shell_words, state, State, StepObserver, StudyError};
use crate::ensemble::{CaptureSummary, Engine};
use crate::output::Provenance;
use crate::report::figures::convergence::{ConvergenceFigure, ConvergenceSeries};
use crate::runs::capture::StartsChoice;
use crate::runs::{Capture, CommandLine, Run};
use crate::studies::convergence::fit::{fits, ConvergenceRow, FitRow};
use std::path::{Path, PathBuf};

/// One capture run of the study.
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    /// Body name (a file of the bodies directory).
    pub body: String,
    /// δ, as written on the command line.
    pub delta: String,
    /// ε, as written on the command line.
    pub eps: String,
    /// Starts.
    pub samples: usize,
}

/// The bodies of the study: Case I and Case II with k = 1, 2, 3.
pub const BODIES: [&str; 4] = [
    "rotor_case1",
    "rotor_case2",
    "rotor_case2_even",
    "rotor_case2_k3",
];

/// The disc radii: the shipped one and half of it (the departure from the value at M tends to
/// P̄ − P, which shrinks with δ).
pub const DELTAS: [&str; 2] = ["0.05", "0.025"];

/// The values of ε, a factor 2 apart, from 4e-3 down to 3.125e-5 (the two smallest opened by
/// the batched engine's larger step: 0.14 and 0.1·C/|G| there, `batch::default_dt_fraction`).
pub const EPS: [&str; 8] = [
    "4e-3", "2e-3", "1e-3", "5e-4", "2.5e-4", "1.25e-4", "6.25e-5", "3.125e-5",
];

/// Starts per run: 2¹⁸ (se ≈ 0.0008 at P = 0.75; the Sobol gain is ≈ 1 at these n,
/// docs/capture.md) down to ε = 5e-4, 2¹⁷ below, where a start costs 4–32 times as much; at the
/// default step of the batched engine a run is at most ~15 minutes on 2 cores (ε = 3.125e-5),
/// the whole plan about 5 core-hours.
pub fn samples_at(eps: &str) -> usize {
    let e: f64 = eps.parse().unwrap_or(1.0);
    if e >= 5e-4 {
        1 << 18
    } else {
        1 << 17
    }
}

/// The plan, cheapest runs first: ε from the largest, then the bodies, then δ. `quick`: one
/// body, δ and three large ε with 2048 starts, for tests.
pub fn plan(quick: bool) -> Vec<Point> {
    let p = |body: &str, delta: &str, eps: &str, samples| Point {
        body: body.to_owned(),
        delta: delta.to_owned(),
        eps: eps.to_owned(),
        samples,
    };
    if quick {
        return ["8e-3", "4e-3", "2e-3"]
            .iter()
            .map(|e| p("rotor_case2_even", "0.05", e, 2048))
            .collect();
    }
    let mut v = Vec::new();
    for eps in EPS {
        for body in BODIES {
            for delta in DELTAS {
                v.push(p(body, delta, eps, samples_at(eps)));
            }
        }
    }
    v
}

/// The output folder of a point.
pub fn run_dir(out: &Path, p: &Point) -> PathBuf {
    out.join(&p.body)
        .join(format!("delta_{}", p.delta))
        .join(format!("eps_{}", p.eps))
}

/// The capture run of a point (with `threads` threads).
pub fn capture(p: &Point, out: &Path, bodies: &Path, threads: Option<usize>) -> Capture {
    Capture {
        body: bodies.join(format!("{}.toml", p.body)),
        engine: Engine::Batch,
        eps: Some(p.eps.parse().unwrap_or(f64::NAN)),
        delta: p.delta.parse().unwrap_or(f64::NAN),
        samples: p.samples,
        starts: StartsChoice::Sobol(Some(16)),
        seed: 1,
        keep_samples: false,
        threads,
        out: run_dir(out, p),
        ..Capture::default()
    }
}

/// The state of a point's run in `out`.
pub fn point_state(p: &Point, out: &Path, bodies: &Path, lines: &dyn CommandLine) -> State {
    let run = Run::Capture(capture(p, out, bodies, None));
    state(&run, lines, &run_dir(out, p), &p.body, false)
}

/// The tables of the study so far.
#[derive(Debug, Clone, Default)]
pub struct Tables {
    /// One row per finished run, in the plan's order of bodies, δ and ε.
    pub rows: Vec<ConvergenceRow>,
    /// The fits per body and δ.
    pub fits: Vec<FitRow>,
}

/// The rows and fits of the finished runs of `plan` in `out`.
pub fn tables(
    plan: &[Point],
    out: &Path,
    bodies: &Path,
    lines: &dyn CommandLine,
) -> Result<Tables, StudyError> {
    let mut t = Tables::default();
    let mut groups: Vec<(String, String)> = Vec::new();
    for p in plan {
        if !groups.contains(&(p.body.clone(), p.delta.clone())) {
            groups.push((p.body.clone(), p.delta.clone()));
        }
    }
    for (body, delta) in groups {
        let mut rows = Vec::new();
        for p in plan.iter().filter(|p| p.body == body && p.delta == delta) {
            let dir = run_dir(out, p);
            if point_state(p, out, bodies, lines) != State::Done {
                continue;
            }
            let path = dir.join(format!("{}_capture.csv", p.body));
            let s: Vec<CaptureSummary> =
                crate::output::read_csv(&path).map_err(|e| StudyError::Table {
                    path: path.clone(),
                    message: e.to_string(),
                })?;
            rows.extend(s.iter().map(ConvergenceRow::of));
        }
        rows.sort_by(|a, b| b.epsilon.total_cmp(&a.epsilon));
        t.fits.extend(fits(&rows));
        t.rows.extend(rows);
    }
    Ok(t)
}

/// Every run of `plan` into `out` with the bodies of `bodies`, executed here (finished runs
/// are skipped), and after each the tables of the runs finished so far handed to `written`.
#[allow(clippy::too_many_arguments)]
pub fn run(
    plan: &[Point],
    out: &Path,
    bodies: &Path,
    threads: Option<usize>,
    lines: &dyn CommandLine,
    written: &mut dyn FnMut(&Tables) -> Result<(), StudyError>,
    observer: &dyn StepObserver,
) -> Result<Tables, StudyError> {
    check_bodies(bodies, plan.iter().map(|p| p.body.as_str()))?;
    let runs: Vec<(Run, State)> = plan
        .iter()
        .map(|p| {
            let run = Run::Capture(capture(p, out, bodies, threads));
            (run, point_state(p, out, bodies, lines))
        })
        .collect();
    execute_all(&runs, lines, observer, &mut || {
        written(&tables(plan, out, bodies, lines)?)
    })?;
    let t = tables(plan, out, bodies, lines)?;
    written(&t)?;
    Ok(t)
}

/// Writes `out/convergence.csv`, `out/convergence_fit.csv`, the figure and `out/README.md`.
pub fn write(
    t: &Tables,
    plan: &[Point],
    out: &Path,
    bodies: &Path,
    prov: &Provenance,
    lines: &dyn CommandLine,
) -> Result<Vec<PathBuf>, StudyError> {
    let (a, b) = (out.join("convergence.csv"), out.join("convergence_fit.csv"));
    prov.write_table(&a, &t.rows)?;
    prov.write_table(&b, &t.fits)?;
    let fig = draw_convergence(&t.rows, &t.fits, out)?;
    let readme = write_readme(plan, out, bodies, &prov.command_line, t.rows.len(), lines)?;
    Ok(vec![a, b, fig, readme])
}

/// Writes `out/README.md`: the files and the command line of every run.
fn write_readme(
    plan: &[Point],
    out: &Path,
    bodies: &Path,
    command: &str,
    done: usize,
    lines: &dyn CommandLine,
) -> Result<PathBuf, StudyError> {
    use std::fmt::Write as _;
    let mut t = String::new();
    let _ = writeln!(
        t,
        "# {}\n\nWritten by `{command}` (this file too), from {done} of the plan's {} runs finished. `convergence.csv`: per body, δ and ε, the measured fraction ending in D2 against the formula at the disc's centre and over the disc, and the mean overturn-time offset in units of ε. `convergence_fit.csv`: per body and δ, the fitted power of ε of the departure from the disc's formula and of the offset, with 95% intervals, the law ε·(a + b·ln(1/ε)) beside it (b with its interval), the ε at which the fit reaches 0.01 and 0.001, and the power fitted over ε ≤ 2.5e-4 alone (`small_eps_*`: where the departure still curves above, the asymptotic one). `convergence.png` (and `.svg`): the departures on log–log axes. The method: docs/capture.md (§ The finite-ε law).\n\nEach row is one ordinary capture run, remade alone by its command line (from the repository root):\n\n| folder | command |\n|---|---|",
        out.display(),
        plan.len()
    );
    for p in plan {
        let dir = run_dir(out, p);
        let _ = writeln!(
            t,
            "| `{}` | `{}` |",
            dir.strip_prefix(out).unwrap_or(&dir).display(),
            shell_words(&lines.render(&Run::Capture(capture(p, out, bodies, None))))
        );
    }
    let path = out.join("README.md");
    crate::output::write_atomic(&path, t.as_bytes())?;
    Ok(path)
}

/// Draws the finite-ε law ([`ConvergenceFigure`]) into `out/convergence.png`
/// (and `.svg`).
pub fn draw_convergence(
    rows: &[crate::studies::convergence::fit::ConvergenceRow],
    fits: &[crate::studies::convergence::fit::FitRow],
    out: &Path,
) -> Result<PathBuf, crate::report::ReportError> {
    use crate::studies::convergence::fit::Departure;
    let mut groups: Vec<(String, f64)> = Vec::new();
    for r in rows {
        if !groups.contains(&(r.body.clone(), r.delta)) {
            groups.push((r.body.clone(), r.delta));
        }
    }
    let mut bodies: Vec<String> = Vec::new();
    let deltas: Vec<f64> = {
        let mut d: Vec<f64> = groups.iter().map(|g| g.1).collect();
        d.sort_by(f64::total_cmp);
        d.dedup();
        d
    };
    let series = groups
        .iter()
        .map(|(body, delta)| {
            if !bodies.contains(body) {
                bodies.push(body.clone());
            }
            let mine: Vec<_> = rows
                .iter()
                .filter(|r| &r.body == body && r.delta == *delta)
                .collect();
            let pt = |d: f64, se: f64, eps: f64| {
                let resolved = Departure { eps, d, se }.resolved();
                (eps, d.abs(), se, resolved)
            };
            let fit = |q: &str| {
                fits.iter()
                    .find(|f| &f.body == body && f.delta == *delta && f.quantity == q)
                    .and_then(|f| Some((f.coefficient?, f.exponent?, f.eps_min?, f.eps_max?)))
            };
            let first = mine.first();
            ConvergenceSeries {
                label: format!(
                    "{} (Case {}{}), δ = {delta}",
                    body,
                    first.map_or("?", |r| r.case.as_str()),
                    first.map_or(String::new(), |r| if r.k > 0 {
                        format!(", k = {}", r.k)
                    } else {
                        String::new()
                    })
                ),
                small_delta: deltas.len() > 1 && *delta == deltas[0],
                colour: bodies.iter().position(|b| b == body).unwrap_or(0),
                capture: mine
                    .iter()
                    .map(|r| pt(r.departure_disc, r.p12_se, r.epsilon))
                    .collect(),
                capture_fit: fit("p12_disc"),
                offset: mine
                    .iter()
                    .filter(|r| r.tau_offset_eps.is_finite())
                    .map(|r| {
                        pt(
                            r.tau_offset_eps * r.epsilon,
                            r.tau_offset_se_eps * r.epsilon,
                            r.epsilon,
                        )
                    })
                    .collect(),
                offset_fit: fit("tau_offset"),
            }
        })
        .collect();
    let fig = ConvergenceFigure {
        title: "The finite-ε law: batched reduced model against the formula (circles δ = 0.05, triangles the smaller δ; open: not resolved, at |d| + 2σ)".to_owned(),
        series,
        size: (1500, 700),
    };
    crate::report::draw::render_into(&fig, out, "convergence")
}
