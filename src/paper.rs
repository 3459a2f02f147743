//! `overturn paper`: every table and figure of `results/` from the shipped bodies, and
//! `results/README.md` listing each file, what it shows and the command that made it.
//!
//! Each step is an ordinary command line of the tool, run in this process: the sidecar of every
//! table names that command line, so any file can be remade alone. `--quick` runs the same steps
//! with small ensembles and short rapier runs (into `target/paper-quick` unless `--out` is
//! given), so that the whole pipeline is exercised in well under two minutes.

use anyhow::{bail, Context, Result};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// One step: a command line and the files it writes (relative to the output directory), each
/// with what it shows.
struct Step {
    args: Vec<String>,
    files: Vec<(String, String)>,
}

/// Sizes of the two variants of the run.
struct Plan {
    capture_n: usize,
    capture_eps: &'static str,
    capture_engine: &'static str,
    rho_n: usize,
    rho_eps: [&'static str; 2],
    rho_values: Vec<f64>,
    rho_engine: &'static str,
    large_n: usize,
    large_eps: Vec<&'static str>,
    overturn_n: usize,
    overturn_eps: &'static str,
    full_n: usize,
    full_dt: f64,
    compare_t_end: Option<&'static str>,
    dt_study_t_end: &'static str,
}

impl Plan {
    fn new(quick: bool) -> Self {
        if quick {
            Plan {
                capture_n: 200,
                capture_eps: "4e-3,2e-3",
                capture_engine: "batch",
                rho_n: 200,
                rho_eps: ["4e-3", "2e-3"],
                rho_values: (0..=8).map(f64::from).collect(),
                rho_engine: "batch",
                large_n: 20_000,
                large_eps: vec!["4e-3"],
                overturn_n: 40,
                overturn_eps: "4e-3,2e-3",
                full_n: 4,
                full_dt: 1e-3,
                compare_t_end: Some("20"),
                dt_study_t_end: "20",
            }
        } else {
            Plan {
                capture_n: 4000,
                capture_eps: "4e-3,2e-3,1e-3,5e-4",
                capture_engine: "reduced",
                rho_n: 2000,
                rho_eps: ["1e-3", "5e-4"],
                rho_values: (0..=32).map(|k| f64::from(k) * 0.25).collect(),
                rho_engine: "reduced",
                large_n: 1_000_000,
                large_eps: vec!["2e-3", "1e-3", "5e-4"],
                overturn_n: 400,
                overturn_eps: "4e-3,2e-3,1e-3,5e-4",
                full_n: 200,
                full_dt: overturn::full::DEFAULT_DT,
                compare_t_end: None,
                dt_study_t_end: "200",
            }
        }
    }
}

/// Bodies of each kind of step.
const PREDICT_BODIES: [&str; 5] = [
    "abstract_linear",
    "symmetric",
    "rotor_case1",
    "rotor_case2",
    "rotor_case2_even",
];
const CAPTURE_BODIES: [(&str, &str); 4] = [
    ("symmetric", "ρ = 0"),
    ("rotor_case1", "Case I"),
    ("rotor_case2", "Case II, k = 1 (odd)"),
    ("rotor_case2_even", "Case II, k = 2 (even)"),
];
const RAPIER_BODIES: [&str; 2] = ["symmetric", "rotor_case1"];
/// The body whose trajectory the portrait, sphere and action figures show.
const FIGURE_BODY: &str = "rotor_case1";

/// The seed of every ensemble.
const SEED: u64 = 1;
/// The radius of the start disc of every ensemble.
const DELTA: f64 = overturn::ensemble::DEFAULT_DELTA;
/// The rapier step of the comparisons and dt studies.
const DT: f64 = overturn::full::DEFAULT_DT;

fn steps(out: &Path, bodies: &Path, quick: bool) -> Vec<Step> {
    let p = Plan::new(quick);
    // The command lines are written with placeholders for the two directories and split at
    // spaces before the placeholders are filled in, so paths with spaces stay one argument.
    const OUT: &str = "\u{1}OUT";
    const BODIES: &str = "\u{1}BODIES";
    let o = |sub: &str| format!("{OUT}/{sub}");
    let body = |b: &str| format!("{BODIES}/{b}.toml");
    let (out_s, bodies_s) = (out.display().to_string(), bodies.display().to_string());
    let line = |s: String| -> Vec<String> {
        s.split(' ')
            .filter(|a| !a.is_empty())
            .map(|a| a.replace(OUT, &out_s).replace(BODIES, &bodies_s))
            .collect()
    };
    let f = |path: String, what: String| (path, what);
    let mut v = Vec::new();
    for b in PREDICT_BODIES {
        v.push(Step {
            args: line(format!("overturn predict {} --out {}", body(b), o("predict"))),
            files: vec![
                f(
                    format!("predict/{b}_predict.csv"),
                    "adiabatic prediction for the body's initial point: I0, τ*, Θ*, ρ*, 2ρ*/Θ*, case, k, P₁,₂, P₁,₃".into(),
                ),
                f(
                    format!("predict/{b}_slow.csv"),
                    "slow parameters over τ ∈ [0, K]: principal moments A, B, C, areas S and S̃, Θ = ½ dS/dτ, ρ = f₂G, f in principal axes".into(),
                ),
            ],
        });
    }
    for b in RAPIER_BODIES {
        v.push(Step {
            args: line(format!("overturn reduced {} --out {}", body(b), o("reduced"))),
            files: vec![
                f(
                    format!("reduced/{b}_reduced_dop853.csv"),
                    "reduced-model trajectory from the body's initial point to τ = K at its ε (DOP853, rtol 1e-12): t, τ, G, |G|, H0, E, action, domain, l, L".into(),
                ),
                f(
                    format!("reduced/{b}_reduced_dop853_transitions.csv"),
                    "every domain transition of that run".into(),
                ),
                f(
                    format!("reduced/{b}_reduced_dop853_summary.csv"),
                    "start domain, I0, τ* predicted, first crossing measured, final domain, |G| drift, steps".into(),
                ),
            ],
        });
    }
    v.push(Step {
        args: line(format!(
            "overturn overturn-times {} --eps {} --samples {} --delta {DELTA} --seed {SEED} --out {}",
            body("symmetric"),
            p.overturn_eps,
            p.overturn_n,
            o("overturn")
        )),
        files: vec![
            f(
                "overturn/symmetric_overturn_samples.csv".into(),
                format!("{} starts in the disc of radius {DELTA} around the initial point, seed {SEED}, at ε = {}: each start's τ* and measured first crossing, the domain entered", p.overturn_n, p.overturn_eps),
            ),
            f(
                "overturn/symmetric_overturn_summary.csv".into(),
                "per ε: n, mean, standard deviation and standard error of τ_measured − τ*".into(),
            ),
        ],
    });
    for (b, what) in CAPTURE_BODIES {
        v.push(Step {
            args: line(format!(
                "overturn capture {} --samples {} --sweep eps --values {} --engine {} --delta {DELTA} --seed {SEED} --out {}",
                body(b),
                p.capture_n,
                p.capture_eps,
                p.capture_engine,
                o("capture")
            )),
            files: vec![
                f(
                    format!("capture/{b}_capture.csv"),
                    format!("capture statistics, {what}: per ε ∈ {{{}}}, N = {} starts in the disc of radius {DELTA}, seed {SEED}: P₁,₂ and P₁,₃ predicted (at the centre and averaged over the disc) and measured with 95% Wilson intervals and z-scores, overturn-time mean and spread", p.capture_eps, p.capture_n),
                ),
                f(
                    format!("capture/{b}_capture_samples.csv"),
                    "one row per start and ε: l0, L0, first transition, transitions, final domain, the start's own τ*, 2ρ*/Θ*, P₁,₂".into(),
                ),
            ],
        });
    }
    let values: Vec<String> = p.rho_values.iter().map(|x| format!("{x}")).collect();
    for e in p.rho_eps {
        v.push(Step {
            args: line(format!(
                "overturn capture {} --samples {} --eps {e} --sweep rho --values {} --engine {} --delta {DELTA} --seed {SEED} --no-samples --out {}",
                body("rotor_case1"),
                p.rho_n,
                values.join(","),
                p.rho_engine,
                o(&format!("capture/rho_{e}"))
            )),
            files: vec![f(
                format!("capture/rho_{e}/rotor_case1_capture.csv"),
                format!("the sawtooth at ε = {e}: rotor_case1 with its rotor spin scaled by {} … {} ({} values: Case I, Case II k = 1 and 2), N = {} each", values[0], values[values.len() - 1], values.len(), p.rho_n),
            )],
        });
    }
    for e in &p.large_eps {
        v.push(Step {
            args: line(format!(
                "overturn capture {} --engine batch --samples {} --eps {e} --delta {DELTA} --seed {SEED} --no-samples --out {}",
                body("rotor_case1"),
                p.large_n,
                o(&format!("capture/large_{e}"))
            )),
            files: vec![f(
                format!("capture/large_{e}/rotor_case1_capture.csv"),
                format!("N = {} starts at ε = {e} (batched RK4, summary only): the fraction against the prediction at the centre and over the disc", p.large_n),
            )],
        });
    }
    v.push(Step {
        args: line(format!(
            "overturn capture {} --samples {} --eps 4e-3 --engine full --full-dt {} --delta {DELTA} --seed {SEED} --paired --out {}",
            body("rotor_case1"),
            p.full_n,
            p.full_dt,
            o("capture/full")
        )),
        files: vec![
            f(
                "capture/full/rotor_case1_capture.csv".into(),
                format!("the rapier model (dt {}) and the reduced model on the same {} starts at ε = 4e-3 (one row each)", p.full_dt, p.full_n),
            ),
            f(
                "capture/full/rotor_case1_capture_paired.csv".into(),
                "their sample-by-sample agreement: same final domain, same first transition, both D2 fractions, mean |Δτ| of the first transitions".into(),
            ),
            f(
                "capture/full/rotor_case1_capture_samples.csv".into(),
                "the rapier model's samples".into(),
            ),
        ],
    });
    let t_end = p
        .compare_t_end
        .map_or(String::new(), |t| format!(" --t-end {t}"));
    for b in RAPIER_BODIES {
        v.push(Step {
            args: line(format!(
                "overturn compare {} --dt {DT} --richardson{t_end} --out {}",
                body(b),
                o("compare")
            )),
            files: vec![
                f(
                    format!("compare/{b}_compare.csv"),
                    format!("rapier (dt {DT}, impulse joints) and the reduced model from the same state over {}: both G(t), |ΔG|/|G|, both domains, and the Richardson extrapolation from dt, dt/2, dt/4", p.compare_t_end.map_or("the whole horizon t ∈ [0, K/ε]".to_owned(), |t| format!("t ∈ [0, {t}]"))),
                ),
                f(
                    format!("compare/{b}_compare_summary.csv"),
                    "both crossings, both final domains, the largest differences, the world angular momentum drift, the verdict".into(),
                ),
            ],
        });
    }
    for b in RAPIER_BODIES {
        v.push(Step {
            args: line(format!(
                "overturn full {} --dt {DT} --dt-study --t-end {} --out {}",
                body(b),
                p.dt_study_t_end,
                o("full")
            )),
            files: vec![f(
                format!("full/{b}_dt_study.csv"),
                format!("rapier at dt = {DT}, dt/2, dt/4 over t ∈ [0, {}]: world angular momentum drift, kinetic energy, action and G at t_end, observed orders, Richardson values", p.dt_study_t_end),
            )],
        });
    }
    let rho = p.rho_eps;
    let mut figs = vec![
        (format!("figures/portrait_{FIGURE_BODY}"), format!("phase portrait on the Deprit cylinder at τ = 0 and at the crossing, with {FIGURE_BODY}'s reduced trajectory (from `reduced/{FIGURE_BODY}_reduced_dop853.csv`)")),
        (format!("figures/sphere_{FIGURE_BODY}"), "the same trajectory of G/|G| on the unit sphere (orthographic view) with the separatrices at τ = 0 and at the crossing".to_owned()),
        (format!("figures/action_{FIGURE_BODY}"), "its action against τ: the adiabatic plateau, S(τ)/2π, I0, the predicted τ* and the measured crossing".to_owned()),
        ("figures/sawtooth".to_owned(), format!("P₁,₂ against 2ρ*/Θ*: the theory and the Monte Carlo fractions with 95% intervals at ε = {} and {} (from `capture/rho_*`)", rho[0], rho[1])),
    ];
    for b in RAPIER_BODIES {
        figs.push((format!("figures/compare_{b}"), format!("rapier against the reduced model for {b}: G components around the crossing, |ΔG|/|G| over the run (from `compare/{b}_compare.csv`)")));
        figs.push((format!("figures/drift_{b}"), format!("conservation and convergence against the rapier step for {b} (from `full/{b}_dt_study.csv`)")));
    }
    let mut files = Vec::new();
    for (stem, what) in figs {
        files.push((format!("{stem}.png"), what.clone()));
        files.push((format!("{stem}.svg"), "the same, as SVG".to_owned()));
    }
    v.push(Step {
        args: line(format!(
            "overturn figures --results {OUT} --bodies {BODIES} --rho-eps {},{}",
            rho[0], rho[1]
        )),
        files,
    });
    v
}

/// Runs every step, then writes `OUT/README.md`.
pub(crate) fn paper(out: &Path, bodies: &Path, quick: bool, quiet: bool) -> Result<()> {
    if !bodies.join("rotor_case1.toml").is_file() {
        bail!(
            "{}: no shipped bodies here (run from the repository root, or give --bodies)",
            bodies.display()
        );
    }
    let steps = steps(out, bodies, quick);
    let bar =
        crate::cli::Progress::new(steps.len() as u64, quiet, "steps", "paper").without_tenths();
    let clock = std::time::Instant::now();
    for (i, s) in steps.iter().enumerate() {
        let shown = s.args.join(" ");
        bar.message(format!("step {}/{}", i + 1, steps.len()));
        let t = std::time::Instant::now();
        // Files of an earlier run must not pass for this step's output.
        for (file, _) in &s.files {
            for p in [out.join(file), out.join(format!("{file}.provenance.toml"))] {
                match std::fs::remove_file(&p) {
                    Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                        return Err(e).with_context(|| format!("removing {}", p.display()));
                    }
                    _ => {}
                }
            }
        }
        let mut args = s.args.clone();
        args.insert(2, "-q".to_owned());
        crate::cli::run_line(&args).with_context(|| format!("step {}: {shown}", i + 1))?;
        for (file, _) in &s.files {
            if !out.join(file).is_file() {
                bail!("step {}: {shown} did not write {file}", i + 1);
            }
        }
        bar.set(i as u64 + 1);
        bar.log(&format!(
            "[{}/{}] {:.1} s  {shown}",
            i + 1,
            steps.len(),
            t.elapsed().as_secs_f64()
        ));
    }
    bar.finish();
    write_readme(out, &steps, quick)?;
    if !quiet {
        println!(
            "wrote {} steps' files and {} in {:.1} s",
            steps.len(),
            out.join("README.md").display(),
            clock.elapsed().as_secs_f64()
        );
    }
    Ok(())
}

fn write_readme(out: &Path, steps: &[Step], quick: bool) -> Result<()> {
    let mut t = String::new();
    t.push_str("# results/\n\n");
    let _ = writeln!(
        t,
        "Written by `overturn paper{}` (this file too): every table and figure below, regenerated from the shipped bodies with the command given (from the repository root). Each step is an ordinary command of the tool, so any file can be remade alone.\n",
        if quick { " --quick" } else { "" }
    );
    t.push_str("Every table `X.csv` has a sidecar `X.csv.provenance.toml`: the crate version, the git commit, the command line, every setting of the command (given or default: seed, engine, ε, dt, tolerances, sizes), the body files with their FNV-1a hashes, and the unit of every column (`[units]`; M, L, T are the body file's units of mass, length and time, and the slow time τ = εt is in T). Figures are drawn from the tables, so `overturn figures --results results` redraws them without recomputing.\n\n");
    t.push_str("| file | what it shows | command |\n|---|---|---|\n");
    for s in steps {
        let line: Vec<String> = s
            .args
            .iter()
            .map(|a| {
                if a.contains(' ') {
                    format!("'{a}'")
                } else {
                    a.clone()
                }
            })
            .collect();
        for (file, what) in &s.files {
            let _ = writeln!(
                t,
                "| `{file}` | {} | `{}` |",
                what.replace('|', "\\|"),
                line.join(" ")
            );
        }
    }
    overturn::output::write_atomic(&out.join("README.md"), t.as_bytes())?;
    Ok(())
}

/// The figures take the moments from the body file: it must be the one the table was made
/// from (its hash in the table's provenance sidecar).
fn same_body(table: &Path, body: &overturn::body::Body) -> Result<()> {
    let side = PathBuf::from(format!("{}.provenance.toml", table.display()));
    let text = std::fs::read_to_string(&side)
        .with_context(|| format!("{}: cannot read the provenance sidecar", side.display()))?;
    let v: toml::Table = text
        .parse()
        .with_context(|| format!("{}: not valid TOML", side.display()))?;
    let want = format!("{:016x}", body.hash);
    let found: Vec<&str> = v
        .get("body")
        .and_then(|b| b.as_array())
        .map(|a| {
            a.iter()
                .filter_map(|b| b.get("fnv1a64").and_then(|h| h.as_str()))
                .collect()
        })
        .unwrap_or_default();
    if found.contains(&want.as_str()) {
        Ok(())
    } else {
        bail!(
            "{}: made from a body with hash {} but {} has hash {want}: regenerate the table or give the body it was made from",
            table.display(),
            found.join(", "),
            body.name
        )
    }
}

/// A table read back: its header and rows, with columns looked up by name.
struct Table {
    path: PathBuf,
    header: Vec<String>,
    rows: Vec<csv::StringRecord>,
}

impl Table {
    fn read(path: &Path) -> Result<Self> {
        let mut r = csv::Reader::from_path(path).with_context(|| {
            format!(
                "{}: cannot read the table (run the step that writes it first)",
                path.display()
            )
        })?;
        let header = r
            .headers()
            .with_context(|| format!("{}", path.display()))?
            .iter()
            .map(str::to_owned)
            .collect();
        let rows = r
            .records()
            .collect::<Result<Vec<_>, _>>()
            .with_context(|| format!("{}", path.display()))?;
        if rows.is_empty() {
            bail!("{}: the table has no rows", path.display());
        }
        Ok(Table {
            path: path.to_path_buf(),
            header,
            rows,
        })
    }

    fn index(&self, name: &str) -> Result<usize> {
        self.header
            .iter()
            .position(|h| h == name)
            .with_context(|| format!("{}: no column {name:?}", self.path.display()))
    }

    /// A numeric column; empty cells (absent values) are NaN.
    fn col(&self, name: &str) -> Result<Vec<f64>> {
        let i = self.index(name)?;
        self.rows
            .iter()
            .enumerate()
            .map(|(k, r)| {
                let cell = r.get(i).unwrap_or("");
                if cell.is_empty() {
                    Ok(f64::NAN)
                } else {
                    cell.parse().with_context(|| {
                        format!(
                            "{}: row {}, column {name}: {cell:?} is not a number",
                            self.path.display(),
                            k + 1
                        )
                    })
                }
            })
            .collect()
    }

    /// A numeric cell of the first row; None if empty.
    fn first(&self, name: &str) -> Result<Option<f64>> {
        Ok(Some(self.col(name)?[0]).filter(|x| x.is_finite()))
    }

    /// A text column.
    fn text(&self, name: &str) -> Result<Vec<String>> {
        let i = self.index(name)?;
        Ok(self
            .rows
            .iter()
            .map(|r| r.get(i).unwrap_or("").to_owned())
            .collect())
    }
}

/// Horizontal distance between the two ε series of the sawtooth, in units of 2ρ*/Θ*: enough
/// for their intervals (6 px caps) not to overlap, small against the 0.25 spacing of the sweep.
const SAWTOOTH_OFFSET: f64 = 0.04;
/// Half width (in t) of the window around the crossing in the top panel of the comparison:
/// about three turns of G near the separatrix (the l-circulation takes ~100 time units there).
const COMPARE_HALF_WINDOW: f64 = 150.0;

/// Draws every figure from the tables under `results` into `results/figures`.
pub(crate) fn figures(
    results: &Path,
    bodies: &Path,
    rho_eps: &[String],
    quiet: bool,
) -> Result<()> {
    use overturn::report::figures::{
        render, ActionFigure, CapturePoint, CompareFigure, DepritPoint, DriftFigure, FigureError,
        PortraitPanel, Portraits, Sawtooth, Sphere,
    };
    let dir = results.join("figures");
    let mut written = Vec::new();
    let mut put = |stem: &str, f: &dyn Fn(&Path, &Path) -> Result<(), FigureError>| -> Result<()> {
        let (png, svg) = (
            dir.join(format!("{stem}.png")),
            dir.join(format!("{stem}.svg")),
        );
        f(&png, &svg)?;
        written.push(png);
        Ok(())
    };

    // The trajectory figures.
    let b = FIGURE_BODY;
    let body = overturn::body::load(&bodies.join(format!("{b}.toml")))?;
    let model = overturn::geometry::MassModel::new(&body)
        .with_context(|| format!("{}", bodies.join(format!("{b}.toml")).display()))?;
    let moments = |tau: f64| -> Result<overturn::rigid::Moments> {
        Ok(model
            .sample(tau)
            .with_context(|| format!("{b}: the mass geometry at τ = {tau}"))?
            .moments)
    };
    let g = body.spec.experiment.g_norm;
    let traj_path = results.join(format!("reduced/{b}_reduced_dop853.csv"));
    same_body(&traj_path, &body)?;
    let traj = Table::read(&traj_path)?;
    let summary = Table::read(&results.join(format!("reduced/{b}_reduced_dop853_summary.csv")))?;
    let slow = Table::read(&results.join(format!("predict/{b}_slow.csv")))?;
    let (tau, l, big_l) = (traj.col("tau")?, traj.col("l")?, traj.col("L")?);
    let (g1, g2, g3) = (traj.col("g1")?, traj.col("g2")?, traj.col("g3")?);
    let action = traj.col("action")?;
    let tau_cross = summary.first("tau_first_crossing")?;
    let tau_star = summary.first("tau_star_predicted")?;
    let i0 = summary.first("i0")?.unwrap_or(action[0]);
    let eps = summary
        .first("epsilon")?
        .unwrap_or(body.spec.experiment.epsilon);
    let into = summary.text("first_crossing_into")?[0].clone();
    let points: Vec<DepritPoint> = (0..tau.len())
        .map(|i| DepritPoint {
            tau: tau[i],
            l: l[i],
            big_l: big_l[i],
        })
        .collect();
    let tau_end = tau.iter().copied().fold(0.0, f64::max);
    let mut panels = vec![PortraitPanel {
        moments: moments(0.0)?,
        caption: "τ = 0 (bold: τ ≤ 0.1, the first turns)".to_owned(),
        bold: (0.0, 0.1),
    }];
    if let Some(c) = tau_cross {
        panels.push(PortraitPanel {
            moments: moments(c)?,
            caption: format!("τ = {c:.4}, the crossing into {into} (bold: τ within ±0.05)"),
            bold: (c - 0.05, c + 0.05),
        });
    } else {
        panels.push(PortraitPanel {
            moments: moments(tau_end)?,
            caption: format!("τ = {tau_end:.3}, the end (no crossing)"),
            bold: (tau_end - 0.1, tau_end),
        });
    }
    let title = format!(
        "{b}, ε = {eps}: the phase portrait, with the trajectory (blue before the crossing, orange after, × the crossing)"
    );
    let fig = Portraits {
        title,
        g,
        panels,
        trajectory: points,
        tau_cross,
        size: (1500, 600),
    };
    put(&format!("portrait_{b}"), &|p, s| render(&fig, p, s))?;

    let mut separatrices = vec![(moments(0.0)?, "separatrices at τ = 0".to_owned(), false)];
    if let Some(c) = tau_cross {
        separatrices.push((
            moments(c)?,
            format!("separatrices at the crossing, τ = {c:.4}"),
            true,
        ));
    }
    let fig = Sphere {
        title: format!("{b}, ε = {eps}: G/|G| on the unit sphere, principal axes"),
        trajectory: (0..tau.len())
            .map(|i| {
                let v = nalgebra::Vector3::new(g1[i], g2[i], g3[i]);
                (tau[i], v / v.norm())
            })
            .collect(),
        tau_cross,
        separatrices,
        view: ((-30f64).to_radians(), 25f64.to_radians()),
        size: (800, 800),
    };
    put(&format!("sphere_{b}"), &|p, s| render(&fig, p, s))?;

    let (stau, s_area) = (slow.col("tau")?, slow.col("s")?);
    let fig = ActionFigure {
        title: format!("{b}, ε = {eps}: the action (adiabatic invariant) against τ"),
        action: tau.iter().copied().zip(action.iter().copied()).collect(),
        separatrix: stau
            .iter()
            .zip(&s_area)
            .map(|(t, s)| (*t, s / (2.0 * std::f64::consts::PI)))
            .collect(),
        i0,
        tau_star,
        tau_cross,
        size: (1000, 600),
    };
    put(&format!("action_{b}"), &|p, s| render(&fig, p, s))?;

    // The sawtooth.
    let mut series = Vec::new();
    let mut disc = Vec::new();
    for e in rho_eps {
        let t = Table::read(&results.join(format!("capture/rho_{e}/rotor_case1_capture.csv")))?;
        let (x, p, lo, hi) = (
            t.col("two_rho_over_theta")?,
            t.col("p12_measured")?,
            t.col("p12_lo")?,
            t.col("p12_hi")?,
        );
        let n = t.col("n")?;
        let pts: Vec<CapturePoint> = (0..x.len())
            .filter(|&i| x[i].is_finite() && p[i].is_finite())
            .map(|i| CapturePoint {
                x: x[i],
                p: p[i],
                lo: lo[i],
                hi: hi[i],
            })
            .collect();
        if disc.is_empty() {
            let d = t.col("p12_predicted_disc")?;
            disc = (0..x.len())
                .filter(|&i| x[i].is_finite() && d[i].is_finite())
                .map(|i| (x[i], d[i]))
                .collect();
        }
        let (nlo, nhi) = n
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(a, b), &x| (a.min(x), b.max(x)));
        let per_point = if nlo == nhi {
            format!("{nlo}")
        } else {
            format!("{nlo}–{nhi}")
        };
        series.push((
            format!("ε = {e}, N = {per_point} per point, 95% Wilson"),
            pts,
        ));
    }
    let fig = Sawtooth {
        title: format!(
            "rotor_case1 with its rotor spin scaled: P₁,₂ against 2ρ*/Θ* (points offset ±{} in x)",
            SAWTOOTH_OFFSET / 2.0
        ),
        series,
        disc,
        offset: SAWTOOTH_OFFSET,
        size: (1000, 600),
    };
    put("sawtooth", &|p, s| render(&fig, p, s))?;

    // rapier against the reduced model, and the drift against dt.
    for b in RAPIER_BODIES {
        let t = Table::read(&results.join(format!("compare/{b}_compare.csv")))?;
        let sm = Table::read(&results.join(format!("compare/{b}_compare_summary.csv")))?;
        let eps = sm.first("epsilon")?.unwrap_or(f64::NAN);
        let dt = sm.first("dt")?.unwrap_or(f64::NAN);
        let tt = t.col("t")?;
        let cols = |p: &str| -> Result<Vec<[f64; 3]>> {
            let (a, b, c) = (
                t.col(&format!("{p}_g1"))?,
                t.col(&format!("{p}_g2"))?,
                t.col(&format!("{p}_g3"))?,
            );
            Ok((0..a.len()).map(|i| [a[i], b[i], c[i]]).collect())
        };
        let rich = t.col("richardson_diff")?;
        // The top panel shows the extrapolated G where there is one (the converged answer of
        // the rapier model); the bottom panel shows both differences.
        let has_rich = rich.iter().any(|x| x.is_finite());
        let t_cross = sm.first("reduced_tau_first_crossing")?.map(|x| x / eps);
        let t_last = tt.iter().copied().fold(0.0, f64::max);
        let window = match t_cross {
            Some(c) => (
                (c - COMPARE_HALF_WINDOW).max(0.0),
                (c + COMPARE_HALF_WINDOW).min(t_last),
            ),
            None => (0.0, t_last),
        };
        let fig = CompareFigure {
            title: format!(
                "{b}, ε = {eps}: rapier (dt = {dt}) against the reduced model from the same state"
            ),
            t: tt.clone(),
            full: if has_rich {
                cols("richardson")?
            } else {
                cols("full")?
            },
            full_label: if has_rich {
                "rapier extrapolated from dt, dt/2, dt/4".to_owned()
            } else {
                "rapier".to_owned()
            },
            reduced: cols("reduced")?,
            diff: t.col("diff")?,
            richardson_diff: has_rich.then_some(rich),
            t_cross,
            window,
            size: (1100, 800),
        };
        put(&format!("compare_{b}"), &|p, s| render(&fig, p, s))?;

        let d = Table::read(&results.join(format!("full/{b}_dt_study.csv")))?;
        let q = d.text("quantity")?;
        let (dt0, v1, v2, v4) = (
            d.col("dt")?,
            d.col("at_dt")?,
            d.col("at_dt_2")?,
            d.col("at_dt_4")?,
        );
        let steps = |i: usize| [dt0[i], dt0[i] / 2.0, dt0[i] / 4.0];
        let find = |name: &str| -> Result<usize> {
            q.iter()
                .position(|x| x == name)
                .with_context(|| format!("{}: no row {name:?}", d.path.display()))
        };
        let mut series = Vec::new();
        let i = find("max_world_L_drift")?;
        series.push((
            "world angular momentum drift, max |ΔL|/|L|".to_owned(),
            steps(i).into_iter().zip([v1[i], v2[i], v4[i]]).collect(),
        ));
        // The converging quantities: the change when dt is halved, |q(h) − q(h/2)| at h = dt
        // and dt/2, relative to q(dt/4). (Errors against the Richardson value would lie on a
        // line of the observed order by construction, since that value is made from the same
        // three runs.)
        for (name, label) in [
            ("kinetic_energy_at_t_end", "kinetic energy at t_end"),
            ("action_at_t_end", "action at t_end"),
        ] {
            let i = find(name)?;
            let rel = |x: f64, y: f64| ((x - y) / v4[i]).abs();
            series.push((
                format!("{label}: change when dt is halved"),
                vec![
                    (dt0[i], rel(v1[i], v2[i])),
                    (dt0[i] / 2.0, rel(v2[i], v4[i])),
                ],
            ));
        }
        let gi = [
            find("g1_at_t_end")?,
            find("g2_at_t_end")?,
            find("g3_at_t_end")?,
        ];
        let norm = |v: &[f64]| gi.iter().map(|&i| v[i].powi(2)).sum::<f64>().sqrt();
        let change = |x: &[f64], y: &[f64]| {
            gi.iter()
                .map(|&i| (x[i] - y[i]).powi(2))
                .sum::<f64>()
                .sqrt()
                / norm(&v4)
        };
        series.push((
            "G(t_end) in principal axes: |ΔG|/|G| when dt is halved".to_owned(),
            vec![
                (dt0[gi[0]], change(&v1, &v2)),
                (dt0[gi[0]] / 2.0, change(&v2, &v4)),
            ],
        ));
        let t_end = d.col("t_end")?[0];
        let fig = DriftFigure {
            title: format!(
                "{b}: rapier conservation and convergence against dt over t ∈ [0, {t_end}]"
            ),
            series,
            size: (900, 600),
        };
        put(&format!("drift_{b}"), &|p, s| render(&fig, p, s))?;
    }
    if !quiet {
        for p in &written {
            println!("wrote {} (and .svg)", p.display());
        }
    }
    Ok(())
}
