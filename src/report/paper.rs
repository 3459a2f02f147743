//! The paper pipeline: every table and figure of `results/` from the shipped bodies, as typed
//! steps, and `results/README.md` listing each file, what it shows and the command that made it.
//!
//! Each step is an ordinary command of the tool ([`Command`], rendered as its command line by
//! [`Command::args`]); [`run`] hands each line to the caller's executor (the command-line
//! tool runs it in its own process), so every table's sidecar names a command that remakes that
//! file alone. `quick` runs the same steps with small ensembles and short rapier runs.

use super::ReportError;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// A command of the tool, typed: what one step runs. Values are kept as they are written on
/// the command line (ε as "4e-3"), since the output folders are named by them.
#[derive(Debug, Clone, PartialEq)]
pub enum Command {
    /// `overturn predict BODY --out OUT`.
    Predict {
        /// Body name (a file of the bodies directory).
        body: &'static str,
        /// Output subdirectory.
        out: String,
    },
    /// `overturn reduced BODY --out OUT` (DOP853, the body's ε).
    Reduced {
        /// Body name.
        body: &'static str,
        /// Output subdirectory.
        out: String,
    },
    /// `overturn overturn-times BODY --eps E --samples N --delta D --seed S --out OUT`.
    OverturnTimes {
        /// Body name.
        body: &'static str,
        /// The list of ε.
        eps: &'static str,
        /// Starts.
        samples: usize,
        /// Output subdirectory.
        out: String,
    },
    /// `overturn capture BODY --samples N [--eps E] [--sweep K --values V] --engine ENG
    /// [--full-dt DT] [--sampling sobol --replicas R] --delta D --seed S [--no-samples]
    /// [--paired] --out OUT`.
    Capture {
        /// Body name.
        body: &'static str,
        /// Starts per point.
        samples: usize,
        /// Sobol starts in this many replicas (none: random starts).
        replicas: Option<u32>,
        /// ε (none: the body file's, or the values of an ε sweep).
        eps: Option<&'static str>,
        /// A sweep: `eps` or `rho`, and its values.
        sweep: Option<(&'static str, String)>,
        /// The engine.
        engine: &'static str,
        /// The rapier step (engine full).
        full_dt: Option<f64>,
        /// Summaries only.
        no_samples: bool,
        /// The reduced model on the same starts too.
        paired: bool,
        /// Output subdirectory.
        out: String,
    },
    /// `overturn compare BODY --dt DT --richardson [--t-end T] --out OUT`.
    Compare {
        /// Body name.
        body: &'static str,
        /// End time (none: the whole horizon).
        t_end: Option<&'static str>,
        /// Output subdirectory.
        out: String,
    },
    /// `overturn full BODY --dt DT --dt-study --t-end T --out OUT`.
    DtStudy {
        /// Body name.
        body: &'static str,
        /// End time.
        t_end: &'static str,
        /// Output subdirectory.
        out: String,
    },
    /// `overturn figures --results OUT --bodies BODIES --rho-eps A,B`.
    Figures {
        /// The two ε of the sawtooth.
        rho_eps: [&'static str; 2],
    },
}

impl Command {
    /// The command line, with the output directory `out` and the bodies directory `bodies`.
    pub fn args(&self, out: &Path, bodies: &Path) -> Vec<String> {
        let o = |sub: &str| out.join(sub).display().to_string();
        let body = |b: &str| bodies.join(format!("{b}.toml")).display().to_string();
        let mut a: Vec<String> = vec!["overturn".into()];
        let mut push = |xs: &[&str]| a.extend(xs.iter().map(|x| (*x).to_owned()));
        match self {
            Command::Predict { body: b, out } => {
                push(&["predict", &body(b), "--out", &o(out)]);
            }
            Command::Reduced { body: b, out } => {
                push(&["reduced", &body(b), "--out", &o(out)]);
            }
            Command::OverturnTimes {
                body: b,
                eps,
                samples,
                out,
            } => push(&[
                "overturn-times",
                &body(b),
                "--eps",
                eps,
                "--samples",
                &samples.to_string(),
                "--delta",
                &DELTA.to_string(),
                "--seed",
                &SEED.to_string(),
                "--out",
                &o(out),
            ]),
            Command::Capture {
                body: b,
                samples,
                replicas,
                eps,
                sweep,
                engine,
                full_dt,
                no_samples,
                paired,
                out,
            } => {
                push(&["capture", &body(b), "--samples", &samples.to_string()]);
                if let Some(e) = eps {
                    push(&["--eps", e]);
                }
                if let Some((kind, values)) = sweep {
                    push(&["--sweep", kind, "--values", values]);
                }
                push(&["--engine", engine]);
                if let Some(dt) = full_dt {
                    push(&["--full-dt", &dt.to_string()]);
                }
                if let Some(r) = replicas {
                    push(&["--sampling", "sobol", "--replicas", &r.to_string()]);
                }
                push(&["--delta", &DELTA.to_string(), "--seed", &SEED.to_string()]);
                if *no_samples {
                    push(&["--no-samples"]);
                }
                if *paired {
                    push(&["--paired"]);
                }
                push(&["--out", &o(out)]);
            }
            Command::Compare {
                body: b,
                t_end,
                out,
            } => {
                push(&["compare", &body(b), "--dt", &DT.to_string(), "--richardson"]);
                if let Some(t) = t_end {
                    push(&["--t-end", t]);
                }
                push(&["--out", &o(out)]);
            }
            Command::DtStudy {
                body: b,
                t_end,
                out,
            } => push(&[
                "full",
                &body(b),
                "--dt",
                &DT.to_string(),
                "--dt-study",
                "--t-end",
                t_end,
                "--out",
                &o(out),
            ]),
            Command::Figures { rho_eps } => push(&[
                "figures",
                "--results",
                &out.display().to_string(),
                "--bodies",
                &bodies.display().to_string(),
                "--rho-eps",
                &format!("{},{}", rho_eps[0], rho_eps[1]),
            ]),
        }
        a
    }
}

/// One step: a command and the files it writes (relative to the output directory), each with
/// what it shows.
#[derive(Debug, Clone, PartialEq)]
pub struct Step {
    /// The command.
    pub command: Command,
    /// `(file, what it shows)`.
    pub files: Vec<(String, String)>,
}

/// Sizes of the two variants of the run.
struct Plan {
    /// Sobol replicas of the reduced-model capture ensembles (ε and ρ sweeps, large runs).
    replicas: u32,
    /// Sobol replicas of the rapier ensemble (fewer: it has few starts).
    full_replicas: u32,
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
                replicas: crate::ensemble::starts::DEFAULT_REPLICAS,
                full_replicas: 2,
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
                replicas: crate::ensemble::starts::DEFAULT_REPLICAS,
                full_replicas: 8,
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
                full_dt: crate::full::DEFAULT_DT,
                compare_t_end: None,
                dt_study_t_end: "200",
            }
        }
    }
}

/// Bodies of each kind of step.
pub(crate) const PREDICT_BODIES: [&str; 7] = [
    "abstract_linear",
    "symmetric",
    "rotor_case1",
    "rotor_case2",
    "rotor_case2_even",
    "out_and_back",
    "inward",
];
pub(crate) const CAPTURE_BODIES: [(&str, &str); 4] = [
    ("symmetric", "ρ = 0"),
    ("rotor_case1", "Case I"),
    ("rotor_case2", "Case II, k = 1 (odd)"),
    ("rotor_case2_even", "Case II, k = 2 (even)"),
];
pub(crate) const RAPIER_BODIES: [&str; 2] = ["symmetric", "rotor_case1"];
/// The body whose trajectory the portrait, sphere and action figures show.
pub(crate) const FIGURE_BODY: &str = "rotor_case1";

/// The seed of every ensemble.
const SEED: u64 = 1;
/// The radius of the start disc of every ensemble.
const DELTA: f64 = crate::ensemble::DEFAULT_DELTA;
/// The rapier step of the comparisons and dt studies.
const DT: f64 = crate::full::DEFAULT_DT;

/// Every step of the pipeline, in order.
pub fn steps(quick: bool) -> Vec<Step> {
    let p = Plan::new(quick);
    let f = |path: String, what: String| (path, what);
    let mut v = Vec::new();
    for b in PREDICT_BODIES {
        v.push(Step {
            command: Command::Predict {
                body: b,
                out: "predict".into(),
            },
            files: vec![
                f(
                    format!("predict/{b}_predict.csv"),
                    "adiabatic prediction for the body's initial point: I0, τ*, Θ*, ρ*, 2ρ*/Θ*, case, k, P₁,₂, P₁,₃".into(),
                ),
                f(
                    format!("predict/{b}_slow.csv"),
                    "slow parameters over τ ∈ [0, K]: principal moments A, B, C, areas S and S̃, Θ = ½ dS/dτ, ρ = f₂G, f in principal axes".into(),
                ),
                f(
                    format!("predict/{b}_predict_itinerary.csv"),
                    "the itinerary of the initial point (docs/crossings.md): every root of S(τ) = 2πI0 with Θ, ρ and the probability of meeting it in each domain, the branches, the final domains and the numbers of domain changes".into(),
                ),
            ],
        });
    }
    for b in RAPIER_BODIES {
        v.push(Step {
            command: Command::Reduced {
                body: b,
                out: "reduced".into(),
            },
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
        command: Command::OverturnTimes {
            body: "symmetric",
            eps: p.overturn_eps,
            samples: p.overturn_n,
            out: "overturn".into(),
        },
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
            command: Command::Capture {
                body: b,
                samples: p.capture_n,
                replicas: Some(p.replicas),
                eps: None,
                sweep: Some(("eps", p.capture_eps.to_owned())),
                engine: p.capture_engine,
                full_dt: None,
                no_samples: false,
                paired: false,
                out: "capture".into(),
            },
            files: vec![
                f(
                    format!("capture/{b}_capture.csv"),
                    format!("capture statistics, {what}: per ε ∈ {{{}}}, N = {} starts in the disc of radius {DELTA}, seed {SEED}: P₁,₂ and P₁,₃ predicted (at the centre and averaged over the disc) and measured (Sobol starts in {} replicas: replicate means with 95% Student-t intervals) and z-scores, overturn-time mean and spread", p.capture_eps, p.capture_n, p.replicas),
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
            command: Command::Capture {
                body: "rotor_case1",
                samples: p.rho_n,
                replicas: Some(p.replicas),
                eps: Some(e),
                sweep: Some(("rho", values.join(","))),
                engine: p.rho_engine,
                full_dt: None,
                no_samples: true,
                paired: false,
                out: format!("capture/rho_{e}"),
            },
            files: vec![f(
                format!("capture/rho_{e}/rotor_case1_capture.csv"),
                format!("the sawtooth at ε = {e}: rotor_case1 with its rotor spin scaled by {} … {} ({} values: Case I, Case II k = 1 and 2), N = {} each (Sobol starts in {} replicas)", values[0], values[values.len() - 1], values.len(), p.rho_n, p.replicas),
            )],
        });
    }
    for e in p.large_eps.iter().copied() {
        v.push(Step {
            command: Command::Capture {
                body: "rotor_case1",
                samples: p.large_n,
                replicas: Some(p.replicas),
                eps: Some(e),
                sweep: None,
                engine: "batch",
                full_dt: None,
                no_samples: true,
                paired: false,
                out: format!("capture/large_{e}"),
            },
            files: vec![f(
                format!("capture/large_{e}/rotor_case1_capture.csv"),
                format!("N = {} starts at ε = {e} (batched RK4, Sobol starts in {} replicas, summary only): the fraction against the prediction at the centre and over the disc", p.large_n, p.replicas),
            )],
        });
    }
    v.push(Step {
        command: Command::Capture {
            body: "rotor_case1",
            samples: p.full_n,
            replicas: Some(p.full_replicas),
            eps: Some("4e-3"),
            sweep: None,
            engine: "full",
            full_dt: Some(p.full_dt),
            no_samples: false,
            paired: true,
            out: "capture/full".into(),
        },
        files: vec![
            f(
                "capture/full/rotor_case1_capture.csv".into(),
                format!("the rapier model (dt {}) and the reduced model on the same {} starts at ε = 4e-3 (Sobol starts in {} replicas; one row each)", p.full_dt, p.full_n, p.full_replicas),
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
    for b in RAPIER_BODIES {
        v.push(Step {
            command: Command::Compare {
                body: b,
                t_end: p.compare_t_end,
                out: "compare".into(),
            },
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
            command: Command::DtStudy {
                body: b,
                t_end: p.dt_study_t_end,
                out: "full".into(),
            },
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
        command: Command::Figures { rho_eps: rho },
        files,
    });
    v
}

/// What a paper run reports while it goes.
pub trait PaperObserver {
    /// Step `i` (from 0) of `n` starts: its command line.
    fn step_started(&self, _i: usize, _n: usize, _line: &str) {}
    /// Step `i` is done after `seconds`.
    fn step_finished(&self, _i: usize, _n: usize, _line: &str, _seconds: f64) {}
}

/// Runs every step into `out` with the bodies of `bodies`, each command line handed to
/// `execute` (with `-q` after the subcommand), then writes `out/README.md`. Files of an earlier
/// run are removed before each step, so that they cannot pass for its output.
pub fn run<E: std::fmt::Display>(
    out: &Path,
    bodies: &Path,
    quick: bool,
    execute: &mut dyn FnMut(&[String]) -> Result<(), E>,
    observer: &dyn PaperObserver,
) -> Result<Vec<Step>, ReportError> {
    if !bodies.join(format!("{FIGURE_BODY}.toml")).is_file() {
        return Err(ReportError::NoBodies {
            dir: bodies.to_path_buf(),
        });
    }
    let steps = steps(quick);
    let n = steps.len();
    for (i, s) in steps.iter().enumerate() {
        let args = s.command.args(out, bodies);
        let shown = args.join(" ");
        observer.step_started(i, n, &shown);
        let t = std::time::Instant::now();
        for (file, _) in &s.files {
            for p in [out.join(file), out.join(format!("{file}.provenance.toml"))] {
                match std::fs::remove_file(&p) {
                    Err(error) if error.kind() != std::io::ErrorKind::NotFound => {
                        return Err(ReportError::Io { path: p, error });
                    }
                    _ => {}
                }
            }
        }
        let mut quiet = args.clone();
        quiet.insert(2, "-q".to_owned());
        execute(&quiet).map_err(|e| ReportError::Step {
            index: i + 1,
            line: shown.clone(),
            message: format!("{e:#}"),
        })?;
        for (file, _) in &s.files {
            if !out.join(file).is_file() {
                return Err(ReportError::StepDidNotWrite {
                    index: i + 1,
                    line: shown,
                    file: file.clone(),
                });
            }
        }
        observer.step_finished(i, n, &shown, t.elapsed().as_secs_f64());
    }
    write_readme(out, bodies, &steps, quick)?;
    Ok(steps)
}

/// Writes `out/README.md`: every file of every step, what it shows, and its command.
fn write_readme(
    out: &Path,
    bodies: &Path,
    steps: &[Step],
    quick: bool,
) -> Result<PathBuf, ReportError> {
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
            .command
            .args(out, bodies)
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
    let path = out.join("README.md");
    crate::output::write_atomic(&path, t.as_bytes())?;
    Ok(path)
}
