//! clap subcommands.

use anyhow::{bail, Context, Result};
use clap::{Parser, Subcommand};
use overturn::body::Body;
use overturn::experiment::{predict_body, reduced_body, PredictRun};
use overturn::output::{Entries, Provenance};
use overturn::reduced::{Composition, Integrator};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Free rotation of a body with slowly moving parts, against the Bao–Neishtadt theory.
#[derive(Debug, Parser)]
#[command(name = "overturn", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
    /// Print nothing but errors.
    #[arg(long, short, global = true)]
    quiet: bool,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Adiabatic prediction for the body's initial point: I0, τ*, Θ*, ρ*, case, k, P₁,₂, P₁,₃.
    ///
    /// Writes DIR/<body>_predict.csv (one summary row) and DIR/<body>_slow.csv (A, B, C, S, S̃,
    /// Θ, ρ, f over τ ∈ [0, K]).
    Predict {
        /// Body file (TOML), e.g. bodies/symmetric.toml.
        body: PathBuf,
        /// Output directory.
        #[arg(long, default_value = "results/predict")]
        out: PathBuf,
    },
    /// Integrate the reduced (Liouville) model from the body's initial point to τ = K.
    ///
    /// Writes DIR/<body>_reduced_<integrator>.csv (the trajectory: t, τ, G, |G|, H0, E, action,
    /// domain, l, L), DIR/<body>_reduced_<integrator>_transitions.csv (every domain transition)
    /// and DIR/<body>_reduced_<integrator>_summary.csv (start domain, I0, τ* predicted, first
    /// crossing measured, final domain, conservation and cost figures).
    Reduced {
        /// Body file (TOML).
        body: PathBuf,
        /// ε (default: the body file's experiment.epsilon).
        #[arg(long)]
        eps: Option<f64>,
        /// Integrator: dop853 (adaptive reference) or fixed (Lie–Poisson splitting).
        #[arg(long, value_enum, default_value_t = IntegratorKind::Dop853)]
        integrator: IntegratorKind,
        /// DOP853 relative tolerance (absolute tolerance: the same times |G|).
        #[arg(long, default_value_t = overturn::reduced::DOP853_DEFAULT_RTOL)]
        rtol: f64,
        /// Fixed step in t (default: 2e-2·C/|G|).
        #[arg(long)]
        dt: Option<f64>,
        /// Composition of the fixed-step splitting.
        #[arg(long, value_enum, default_value_t = overturn::reduced::FIXED_DEFAULT_SCHEME)]
        scheme: Composition,
        /// Number of output samples over [0, K] (0: none).
        #[arg(long, default_value_t = overturn::experiment::REDUCED_DEFAULT_SAMPLES)]
        samples: usize,
        /// Output directory.
        #[arg(long, default_value = "results/reduced")]
        out: PathBuf,
    },
    /// Run the full rapier model (impulse joints with motors) from the body's initial point.
    ///
    /// Writes DIR/<body>_full.csv (t, τ, G in principal axes, |G|, E, action, domain, world
    /// angular momentum, its drift, kinetic energy, tracking errors), DIR/<body>_full_transitions.csv
    /// and DIR/<body>_full_summary.csv.
    Full {
        /// Body file (TOML; not the abstract kind).
        body: PathBuf,
        #[command(flatten)]
        rapier: RapierArgs,
        /// Instead of one run: runs at dt, dt/2, dt/4 and writes DIR/<body>_dt_study.csv with the
        /// observed orders and Richardson-extrapolated values (world L drift, kinetic energy,
        /// action and G at t_end).
        #[arg(long)]
        dt_study: bool,
        /// Output directory.
        #[arg(long, default_value = "results/full")]
        out: PathBuf,
    },
    /// Run the rapier and the reduced model from the same state and compare them: writes
    /// DIR/<body>_compare.csv (both G(t) in principal axes, their difference, both domains) and
    /// DIR/<body>_compare_summary.csv (both crossings, both final domains, a verdict).
    Compare {
        /// Body file (TOML; not the abstract kind).
        body: PathBuf,
        #[command(flatten)]
        rapier: RapierArgs,
        /// Also run rapier at dt/2 and dt/4 (in parallel) and compare the Richardson-extrapolated
        /// G, (8 G(dt/4) − 6 G(dt/2) + G(dt))/3, which removes rapier's first-order error.
        #[arg(long)]
        richardson: bool,
        /// Output directory.
        #[arg(long, default_value = "results/compare")]
        out: PathBuf,
    },
    /// Capture statistics: N starts uniform in a disc around the body's initial point, each
    /// integrated to τ = K; the fractions ending in D2 and D3 (95% Wilson intervals) against
    /// the predicted P₁,₂ and P₁,₃ at the disc's centre.
    ///
    /// Writes DIR/<body>_capture_samples.csv (one row per start and sweep point) and
    /// DIR/<body>_capture.csv (per point: ε, spin scale, ρ*, Θ*, 2ρ*/Θ*, case, k, N, predicted
    /// and measured fractions, intervals, z-scores, overturn-time mean and spread).
    Capture {
        /// Body file (TOML).
        body: PathBuf,
        /// Number of starts N.
        #[arg(long, default_value_t = 1000)]
        samples: usize,
        /// Seed (start i uses (seed, i), whatever the thread count).
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Radius δ of the disc in the (l, L) plane.
        #[arg(long, default_value_t = overturn::capture::DEFAULT_DELTA)]
        delta: f64,
        /// Model: reduced (Liouville, one trajectory at a time), batch (the reduced model,
        /// many trajectories in lock step with RK4: the fast one) or full (rapier).
        #[arg(long, value_enum, default_value_t = overturn::capture::Engine::Reduced)]
        engine: overturn::capture::Engine,
        /// ε (default: the body file's); with --sweep eps, the list of ε.
        #[arg(long)]
        eps: Option<f64>,
        /// Sweep: eps (over --values as ε) or rho (over --values as scales of the rotor spin).
        #[arg(long, value_enum)]
        sweep: Option<SweepKind>,
        /// Values of the sweep.
        #[arg(long, num_args = 1.., value_delimiter = ',')]
        values: Vec<f64>,
        /// Reduced model: dop853 or fixed (Lie–Poisson splitting).
        #[arg(long, value_enum, default_value_t = IntegratorKind::Dop853)]
        integrator: IntegratorKind,
        /// DOP853 relative tolerance.
        #[arg(long, default_value_t = overturn::reduced::DOP853_DEFAULT_RTOL)]
        rtol: f64,
        /// Fixed step of the splitting, or of RK4 with --engine batch (default: 2e-2·C/|G|).
        #[arg(long)]
        dt: Option<f64>,
        /// rapier time step (engine full).
        #[arg(long, default_value_t = overturn::full::DEFAULT_DT)]
        full_dt: f64,
        /// Worker threads (default: all cores); the results do not depend on it.
        #[arg(long)]
        threads: Option<usize>,
        /// Keep no per-sample rows (memory O(chunk) instead of O(N); no samples CSV; such a run
        /// cannot be resumed).
        #[arg(long)]
        no_samples: bool,
        /// Continue an interrupted run from DIR/<body>_capture_samples.csv.partial (the same
        /// arguments are required); the result is that of an uninterrupted run.
        #[arg(long)]
        resume: bool,
        /// With --engine full: also run the reduced model on the same starts and write their
        /// sample-by-sample agreement to DIR/<body>_capture_paired.csv.
        #[arg(long)]
        paired: bool,
        /// Output directory.
        #[arg(long, default_value = "results/capture")]
        out: PathBuf,
    },
    /// Write the reduced model's slow table (the nodes of A, B, C, f1, f2, f3 over τ ∈ [0, K])
    /// and an ensemble's initial points, for running the same ensemble elsewhere (the Python
    /// baselines of benches/baselines).
    ///
    /// Writes DIR/<body>_table.csv (segment, τ, A, B, C, f1, f2, f3: within a segment the nodes
    /// are uniform and the table is the 4-point Lagrange cubic through them) and
    /// DIR/<body>_starts.csv (index, G1, G2, G3 of N starts of the capture disc).
    ExportTable {
        /// Body file (TOML).
        body: PathBuf,
        /// Number of starts.
        #[arg(long, default_value_t = 10_000)]
        samples: usize,
        /// Seed of the starts.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Radius δ of the disc.
        #[arg(long, default_value_t = overturn::capture::DEFAULT_DELTA)]
        delta: f64,
        /// Output directory.
        #[arg(long, default_value = "target/baselines")]
        out: PathBuf,
    },
    /// Regenerate every table and figure of results/ from the shipped bodies, and
    /// results/README.md listing each file, what it shows and the command that made it.
    ///
    /// The full run takes about 25 minutes on 2 cores; --quick runs the same steps with small
    /// ensembles and short rapier runs in under a minute, into target/paper-quick.
    Paper {
        /// Small ensembles and short runs (a check of the pipeline, not results for a paper).
        #[arg(long)]
        quick: bool,
        /// Output directory (default: results, or target/paper-quick with --quick).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Directory of the shipped bodies.
        #[arg(long, default_value = "bodies")]
        bodies: PathBuf,
    },
    /// Draw the figures (PNG and SVG) from the tables of a results directory into DIR/figures:
    /// the phase portrait at two τ, the trajectory on the sphere, the action against τ, the
    /// capture sawtooth, rapier against the reduced model, and the drift against dt.
    Figures {
        /// The results directory (as written by `overturn paper`).
        #[arg(long, default_value = "results")]
        results: PathBuf,
        /// Directory of the shipped bodies (for the moments of inertia at each τ).
        #[arg(long, default_value = "bodies")]
        bodies: PathBuf,
        /// The two ε of the spin sweeps shown in the sawtooth (DIR/capture/rho_<ε>).
        #[arg(long, value_delimiter = ',', default_value = "1e-3,5e-4")]
        rho_eps: Vec<String>,
    },
    /// Overturn times: starts uniform in a disc around the body's initial point, each integrated
    /// (reduced model) to its first transition, against each start's predicted τ*.
    ///
    /// Writes DIR/<body>_overturn_samples.csv (one row per start and ε) and
    /// DIR/<body>_overturn_summary.csv (per ε: n, mean and spread of τ_measured − τ*).
    OverturnTimes {
        /// Body file (TOML).
        body: PathBuf,
        /// Values of ε (default: the body file's).
        #[arg(long, num_args = 1.., value_delimiter = ',')]
        eps: Vec<f64>,
        /// Number of starts.
        #[arg(long, default_value_t = 400)]
        samples: usize,
        /// Radius δ of the disc in the (l, L) plane.
        #[arg(long, default_value_t = 0.05)]
        radius: f64,
        /// Seed of the starts (sample i uses (seed, i), whatever the order of the runs).
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Fixed step in t of the splitting used (default: 2e-2·C/|G|).
        #[arg(long)]
        dt: Option<f64>,
        /// Output directory.
        #[arg(long, default_value = "results/overturn")]
        out: PathBuf,
    },
}

/// Options shared by the commands that run the rapier model.
#[derive(Debug, clap::Args)]
struct RapierArgs {
    /// ε (default: the body file's).
    #[arg(long)]
    eps: Option<f64>,
    /// rapier time step.
    #[arg(long, default_value_t = overturn::full::DEFAULT_DT)]
    dt: f64,
    /// rapier substeps per step.
    #[arg(long, default_value_t = overturn::full::DEFAULT_SUBSTEPS)]
    substeps: usize,
    /// Gyroscopic term: rapier's own (first order) or a symmetric splitting around each step
    /// (default: strang with impulse joints; multibody joints need rapier's).
    #[arg(long, value_enum)]
    gyro: Option<overturn::full::Gyro>,
    /// How the parts are joined to the base.
    #[arg(long, value_enum, default_value_t = overturn::full::Joints::Impulse)]
    joints: overturn::full::Joints,
    /// rapier's unbiased joint passes after the position update (0 keeps the world angular
    /// momentum best, 1 follows G better).
    #[arg(long, default_value_t = 0)]
    stabilization: usize,
    /// Stiffness of the point masses' position motors (per unit mass).
    #[arg(long, default_value_t = overturn::full::FullOptions::default().motor_stiffness)]
    motor_stiffness: f64,
    /// Damping of the point masses' position motors (per unit mass).
    #[arg(long, default_value_t = overturn::full::FullOptions::default().motor_damping)]
    motor_damping: f64,
    /// End time (default: K/ε, the whole horizon).
    #[arg(long)]
    t_end: Option<f64>,
    /// Number of output samples.
    #[arg(long, default_value_t = 2000)]
    samples: usize,
}

impl RapierArgs {
    /// The body, ε and the rapier options, checked.
    fn resolve(
        &self,
        body: &Path,
        prov: &mut Provenance,
    ) -> Result<(overturn::body::Body, f64, overturn::full::FullOptions)> {
        let b = load_body(body, prov)?;
        let eps = checked_eps(self.eps.unwrap_or(b.spec.experiment.epsilon))?;
        prov.resolve("epsilon", eps);
        prov.resolve(
            "t_end",
            self.t_end.unwrap_or(b.spec.experiment.horizon / eps),
        );
        if self.samples == 0 || self.samples > overturn::reduced::MAX_SAMPLES {
            bail!(
                "--samples {}: must lie in [1, {}]",
                self.samples,
                overturn::reduced::MAX_SAMPLES
            );
        }
        let opts = overturn::full::FullOptions {
            dt: self.dt,
            substeps: self.substeps,
            gyro: self.gyro.unwrap_or(match self.joints {
                overturn::full::Joints::Impulse => overturn::full::Gyro::Strang,
                _ => overturn::full::Gyro::Rapier,
            }),
            joints: self.joints,
            motor_stiffness: self.motor_stiffness,
            stabilization: self.stabilization,
            motor_damping: self.motor_damping,
            ..overturn::full::FullOptions::default()
        };
        prov.resolve("gyro", format!("{:?}", opts.gyro).to_lowercase());
        Ok((b, eps, opts))
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum SweepKind {
    Eps,
    Rho,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum IntegratorKind {
    Dop853,
    Fixed,
}

pub fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().collect();
    let (cli, settings) = match parse(&args) {
        Ok(x) => x,
        Err(e) => e.exit(),
    };
    let mut prov = Provenance::new(args.join(" "), settings);
    match run(&cli, &mut prov) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

/// Parses a command line, and lists every argument of its subcommand with its value (given or
/// default) for the provenance sidecars.
fn parse(args: &[String]) -> std::result::Result<(Cli, Entries), clap::Error> {
    use clap::{CommandFactory, FromArgMatches};
    let m = Cli::command().try_get_matches_from(args)?;
    let cli = Cli::from_arg_matches(&m)?;
    let mut settings = Vec::new();
    if let Some((name, sub)) = m.subcommand() {
        settings.push(("command".to_owned(), name.to_owned()));
        let cmd = Cli::command();
        let args: Vec<String> = cmd
            .find_subcommand(name)
            .map(|c| c.get_arguments().map(|a| a.get_id().to_string()).collect())
            .unwrap_or_default();
        for id in sub.ids() {
            // Argument groups (the derived structs) have ids too: only arguments are settings.
            if !args.iter().any(|a| a == id.as_str()) {
                continue;
            }
            if let Ok(Some(v)) = sub.try_get_raw(id.as_str()) {
                let v: Vec<String> = v.map(|x| x.to_string_lossy().into_owned()).collect();
                settings.push((id.to_string(), v.join(",")));
            }
        }
    }
    Ok((cli, Entries(settings)))
}

/// Runs one command line inside this process (the steps of `overturn paper`), with its own
/// provenance: the sidecars name this command line, so each file can be remade alone.
pub(crate) fn run_line(args: &[String]) -> Result<()> {
    let (cli, settings) = parse(args).map_err(|e| anyhow::anyhow!("{}: {e}", args.join(" ")))?;
    let mut prov = Provenance::new(args.join(" "), settings);
    run(&cli, &mut prov)
}

fn run(cli: &Cli, prov: &mut Provenance) -> Result<()> {
    match &cli.command {
        Command::Predict { body, out } => {
            let b = load_body(body, prov)?;
            prov.resolve("epsilon", b.spec.experiment.epsilon);
            let run = predict_body(&b).with_context(|| format!("{}", body.display()))?;
            let summary_path = out.join(format!("{}_predict.csv", b.name));
            let slow_path = out.join(format!("{}_slow.csv", b.name));
            prov.write_table(&summary_path, std::slice::from_ref(&run.summary))?;
            prov.write_table(&slow_path, &run.slow)?;
            if !cli.quiet {
                print_summary(&b, &run, &summary_path, &slow_path);
            }
            Ok(())
        }
        Command::Reduced {
            body,
            eps,
            integrator,
            rtol,
            dt,
            scheme,
            samples,
            out,
        } => {
            let b = load_body(body, prov)?;
            let eps = checked_eps(eps.unwrap_or(b.spec.experiment.epsilon))?;
            prov.resolve("epsilon", eps);
            let integ = match integrator {
                IntegratorKind::Dop853 => Integrator::Dop853 {
                    rtol: *rtol,
                    atol: *rtol,
                },
                IntegratorKind::Fixed => {
                    let dt = match dt {
                        Some(dt) => *dt,
                        None => {
                            let model = overturn::geometry::MassModel::new(&b)
                                .with_context(|| format!("{}", body.display()))?;
                            let table = overturn::reduced::SlowTable::new(&model)?;
                            overturn::reduced::default_fixed_dt(&table, b.spec.experiment.g_norm)
                        }
                    };
                    prov.resolve("dt", dt);
                    Integrator::Fixed {
                        dt,
                        scheme: *scheme,
                    }
                }
            };
            let r = reduced_body(&b, eps, integ, *samples)
                .with_context(|| format!("{}", body.display()))?;
            let stem = format!("{}_reduced_{}", b.name, r.summary.integrator);
            let traj = out.join(format!("{stem}.csv"));
            let trans = out.join(format!("{stem}_transitions.csv"));
            let summ = out.join(format!("{stem}_summary.csv"));
            prov.write_table(&traj, &r.run.rows)?;
            prov.write_table(&trans, &r.run.transitions)?;
            prov.write_table(&summ, std::slice::from_ref(&r.summary))?;
            if !cli.quiet {
                let s = &r.summary;
                println!(
                    "body {}: ε = {}, {} ({} = {:e}), {} steps in {:.3} s",
                    s.body,
                    s.epsilon,
                    s.integrator,
                    if s.integrator == "fixed" {
                        "dt"
                    } else {
                        "rtol"
                    },
                    s.step_or_rtol,
                    s.steps,
                    s.wall_seconds
                );
                println!("start in {}, I0 = {:.12}", s.start_domain, s.i0);
                match (s.tau_star_predicted, s.tau_first_crossing) {
                    (Some(p), Some(m)) => println!(
                        "first crossing at τ = {m:.9} into {} (predicted τ* = {p:.9}, difference {:.3e} = {:.2} ε)",
                        s.first_crossing_into.as_deref().unwrap_or("?"),
                        m - p,
                        (m - p) / s.epsilon
                    ),
                    (None, Some(m)) => println!("first crossing at τ = {m:.9} (no crossing predicted)"),
                    (Some(p), None) => println!("no crossing measured (predicted τ* = {p:.9})"),
                    (None, None) => println!("no crossing predicted or measured"),
                }
                println!(
                    "{} transitions; final domain {} at τ = {}, action {:.9}; max ||G| − |G0||/|G0| = {:.2e}",
                    s.transitions, s.final_domain, s.tau_final, s.action_final, s.max_g_drift
                );
                println!(
                    "wrote {}, {} and {}",
                    traj.display(),
                    trans.display(),
                    summ.display()
                );
            }
            Ok(())
        }
        Command::Full {
            body,
            rapier,
            dt_study,
            out,
        } => {
            let (b, eps, opts) = rapier.resolve(body, prov)?;
            let (t_end, samples, dt) = (&rapier.t_end, &rapier.samples, &rapier.dt);
            if *dt_study {
                let t = t_end.unwrap_or(b.spec.experiment.horizon / eps);
                let rows = with_rapier_progress(cli.quiet, &format!("{} dt study", b.name), |p| {
                    overturn::experiment::dt_study_observed(&b, eps, opts, t, p)
                })
                .with_context(|| format!("{}", body.display()))?;
                let p = out.join(format!("{}_dt_study.csv", b.name));
                prov.write_table(&p, &rows)?;
                if !cli.quiet {
                    println!(
                        "dt study of {} at dt = {dt}, {dt}/2, {dt}/4 over t ∈ [0, {t}]:",
                        b.name
                    );
                    for r in &rows {
                        println!(
                            "  {:<24} {:>14.7e} {:>14.7e} {:>14.7e}   order {:>5.2}   Richardson {:.9e}",
                            r.quantity, r.at_dt, r.at_dt_2, r.at_dt_4, r.observed_order, r.richardson
                        );
                    }
                    println!("wrote {}", p.display());
                }
                return Ok(());
            }
            let r = with_rapier_progress(cli.quiet, &format!("{} rapier", b.name), |p| {
                overturn::experiment::full_body_observed(&b, eps, opts, *t_end, *samples, p)
            })
            .with_context(|| format!("{}", body.display()))?;
            let p1 = out.join(format!("{}_full.csv", b.name));
            let p2 = out.join(format!("{}_full_transitions.csv", b.name));
            let p3 = out.join(format!("{}_full_summary.csv", b.name));
            prov.write_table(&p1, &r.run.rows)?;
            prov.write_table(&p2, &r.run.transitions)?;
            prov.write_table(&p3, std::slice::from_ref(&r.summary))?;
            if !cli.quiet {
                let s = &r.summary;
                println!(
                    "body {}: ε = {}, rapier dt = {} ({} substeps), t ∈ [0, {}]: {} steps in {:.1} s ({:.1} s in rapier's step)",
                    s.body, s.epsilon, s.dt, s.substeps, s.t_end, s.steps, s.wall_seconds, s.rapier_seconds
                );
                match (s.tau_star_predicted, s.tau_first_crossing) {
                    (Some(p), Some(m)) => println!(
                        "start in {}; first crossing at τ = {m:.6} into {} (predicted τ* = {p:.6})",
                        s.start_domain,
                        s.first_crossing_into.as_deref().unwrap_or("?")
                    ),
                    _ => println!("start in {}; no crossing in the run", s.start_domain),
                }
                println!(
                    "final domain {}; max world L drift {:.2e}; tracking: position {:.2e}, spin rate {:.2e} (relative)",
                    s.final_domain, s.max_lw_drift, s.max_track_position, s.max_track_spin
                );
                println!(
                    "wrote {}, {} and {}",
                    p1.display(),
                    p2.display(),
                    p3.display()
                );
            }
            Ok(())
        }
        Command::Compare {
            body,
            rapier,
            richardson,
            out,
        } => {
            let (b, eps, opts) = rapier.resolve(body, prov)?;
            let (t_end, samples) = (&rapier.t_end, &rapier.samples);
            let message = format!("{} rapier{}", b.name, if *richardson { " ×3" } else { "" });
            let (rows, summary) = with_rapier_progress(cli.quiet, &message, |p| {
                overturn::experiment::compare_body_observed(
                    &b,
                    eps,
                    opts,
                    *t_end,
                    *samples,
                    *richardson,
                    p,
                )
            })
            .with_context(|| format!("{}", body.display()))?;
            let p1 = out.join(format!("{}_compare.csv", b.name));
            let p2 = out.join(format!("{}_compare_summary.csv", b.name));
            prov.write_table(&p1, &rows)?;
            prov.write_table(&p2, std::slice::from_ref(&summary))?;
            if !cli.quiet {
                println!("{}", summary.verdict);
                println!("wrote {} and {}", p1.display(), p2.display());
            }
            Ok(())
        }
        Command::Capture {
            body,
            samples,
            seed,
            delta,
            engine,
            eps,
            sweep,
            values,
            integrator,
            rtol,
            dt,
            full_dt,
            threads,
            paired,
            no_samples,
            resume,
            out,
        } => {
            let args = CaptureArgs {
                resume: *resume,
                no_samples: *no_samples,
                paired: *paired,
                samples: *samples,
                seed: *seed,
                delta: *delta,
                engine: *engine,
                eps: *eps,
                sweep: *sweep,
                values: values.clone(),
                integrator: *integrator,
                rtol: *rtol,
                dt: *dt,
                full_dt: *full_dt,
                threads: *threads,
            };
            capture_cmd(cli, prov, body, &args, out)
        }
        Command::ExportTable {
            body,
            samples,
            seed,
            delta,
            out,
        } => {
            #[derive(serde::Serialize)]
            struct Node {
                segment: usize,
                tau: f64,
                a: f64,
                b: f64,
                c: f64,
                f1: f64,
                f2: f64,
                f3: f64,
            }
            #[derive(serde::Serialize)]
            struct StartRow {
                index: u64,
                g1: f64,
                g2: f64,
                g3: f64,
            }
            impl overturn::output::Row for Node {
                const UNITS: &'static [(&'static str, &'static str)] = &[
                    ("segment", overturn::output::units::COUNT),
                    ("tau", overturn::output::units::SLOW_TIME),
                    ("a", overturn::output::units::MOMENT_OF_INERTIA),
                    ("b", overturn::output::units::MOMENT_OF_INERTIA),
                    ("c", overturn::output::units::MOMENT_OF_INERTIA),
                    ("f1", overturn::output::units::RATE),
                    ("f2", overturn::output::units::RATE),
                    ("f3", overturn::output::units::RATE),
                ];
            }
            impl overturn::output::Row for StartRow {
                const UNITS: &'static [(&'static str, &'static str)] = &[
                    ("index", overturn::output::units::COUNT),
                    ("g1", overturn::output::units::ANGULAR_MOMENTUM),
                    ("g2", overturn::output::units::ANGULAR_MOMENTUM),
                    ("g3", overturn::output::units::ANGULAR_MOMENTUM),
                ];
            }

            let b = load_body(body, prov)?;
            if !(delta.is_finite() && *delta > 0.0) {
                bail!("--delta {delta}: must be finite and positive");
            }
            let model = overturn::geometry::MassModel::new(&b)
                .with_context(|| format!("{}", body.display()))?;
            let table = overturn::reduced::SlowTable::new(&model)?;
            let nodes: Vec<Node> = table
                .nodes()
                .into_iter()
                .map(|(segment, tau, r)| Node {
                    segment,
                    tau,
                    a: r[0],
                    b: r[1],
                    c: r[2],
                    f1: r[3],
                    f2: r[4],
                    f3: r[5],
                })
                .collect();
            let g_m = overturn::experiment::initial_g(&b);
            let m = overturn::rigid::Deprit::from_components(&g_m);
            let starts: Vec<StartRow> = (0..*samples as u64)
                .map(|i| {
                    let (l, big_l) = overturn::rng::in_disc(*seed, i, m.l, m.big_l, *delta);
                    let g = overturn::rigid::Deprit { l, big_l }.to_components(g_m.norm());
                    StartRow {
                        index: i,
                        g1: g.x,
                        g2: g.y,
                        g3: g.z,
                    }
                })
                .collect();
            let p1 = out.join(format!("{}_table.csv", b.name));
            let p2 = out.join(format!("{}_starts.csv", b.name));
            prov.write_table(&p1, &nodes)?;
            prov.write_table(&p2, &starts)?;
            if !cli.quiet {
                println!("wrote {} and {}", p1.display(), p2.display());
            }
            Ok(())
        }
        Command::Paper { quick, out, bodies } => {
            let out = out.clone().unwrap_or_else(|| {
                PathBuf::from(if *quick {
                    "target/paper-quick"
                } else {
                    "results"
                })
            });
            crate::paper::paper(&out, bodies, *quick, cli.quiet)
        }
        Command::Figures {
            results,
            bodies,
            rho_eps,
        } => {
            if rho_eps.len() != 2 {
                bail!("--rho-eps {}: give two values of ε", rho_eps.join(","));
            }
            crate::paper::figures(results, bodies, rho_eps, cli.quiet)
        }
        Command::OverturnTimes {
            body,
            eps,
            samples,
            radius,
            seed,
            dt,
            out,
        } => overturn_times_cmd(cli, prov, body, eps, *samples, *radius, *seed, *dt, out),
    }
}

#[allow(clippy::too_many_arguments)]
fn overturn_times_cmd(
    cli: &Cli,
    prov: &mut Provenance,
    body: &Path,
    eps: &[f64],
    samples: usize,
    radius: f64,
    seed: u64,
    dt: Option<f64>,
    out: &Path,
) -> Result<()> {
    let b = load_body(body, prov)?;
    let eps_list = if eps.is_empty() {
        vec![b.spec.experiment.epsilon]
    } else {
        eps.to_vec()
    };
    for e in &eps_list {
        checked_eps(*e)?;
    }
    if samples < 2 {
        bail!("--samples {samples}: need at least 2 starts");
    }
    if !(radius.is_finite() && radius > 0.0) {
        bail!("--radius {radius}: must be finite and positive");
    }
    let model =
        overturn::geometry::MassModel::new(&b).with_context(|| format!("{}", body.display()))?;
    let dt = match dt {
        Some(dt) => dt,
        None => overturn::reduced::default_fixed_dt(
            &overturn::reduced::SlowTable::new(&model)?,
            b.spec.experiment.g_norm,
        ),
    };
    prov.resolve(
        "epsilon",
        eps_list
            .iter()
            .map(|e| format!("{e:e}"))
            .collect::<Vec<_>>()
            .join(","),
    );
    prov.resolve("dt", dt);
    let integ = Integrator::Fixed {
        dt,
        scheme: overturn::reduced::FIXED_DEFAULT_SCHEME,
    };
    let mut rows = Vec::new();
    let mut stats = Vec::new();
    for e in &eps_list {
        let clock = std::time::Instant::now();
        let (s, st) = overturn::experiment::overturn_times(&b, *e, samples, radius, seed, integ)
            .with_context(|| format!("{}", body.display()))?;
        if !cli.quiet {
            println!(
                "ε = {e:e}: {} of {samples} crossed; mean(τ_meas − τ*) = {:.3} ε ± {:.3} ε (se), sd {:.2} ε; {:.1} s",
                st.n,
                st.mean_offset / e,
                st.se_offset / e,
                st.sd_offset / e,
                clock.elapsed().as_secs_f64()
            );
        }
        rows.extend(s);
        stats.push(st);
    }
    let p1 = out.join(format!("{}_overturn_samples.csv", b.name));
    let p2 = out.join(format!("{}_overturn_summary.csv", b.name));
    prov.write_table(&p1, &rows)?;
    prov.write_table(&p2, &stats)?;
    if !cli.quiet {
        println!("wrote {} and {}", p1.display(), p2.display());
    }
    Ok(())
}

struct CaptureArgs {
    resume: bool,
    no_samples: bool,
    paired: bool,
    samples: usize,
    seed: u64,
    delta: f64,
    engine: overturn::capture::Engine,
    eps: Option<f64>,
    sweep: Option<SweepKind>,
    values: Vec<f64>,
    integrator: IntegratorKind,
    rtol: f64,
    dt: Option<f64>,
    full_dt: f64,
    threads: Option<usize>,
}

fn capture_cmd(
    cli: &Cli,
    prov: &mut Provenance,
    body: &Path,
    a: &CaptureArgs,
    out: &Path,
) -> Result<()> {
    use overturn::capture::{ensemble, EnsembleOptions};
    let b = load_body(body, prov)?;
    if a.samples == 0 || a.samples > MAX_CAPTURE_SAMPLES {
        bail!(
            "--samples {}: must lie in [1, {MAX_CAPTURE_SAMPLES}]",
            a.samples
        );
    }
    if !(a.delta.is_finite() && a.delta > 0.0) {
        bail!("--delta {}: must be finite and positive", a.delta);
    }
    if !(a.rtol.is_finite() && a.rtol > 0.0) {
        bail!("--rtol {}: must be finite and positive", a.rtol);
    }
    if a.threads == Some(0) {
        bail!("--threads 0: need at least one thread");
    }
    if a.resume && (a.no_samples || a.paired) {
        bail!(
            "--resume continues a run's samples file: it cannot go with --no-samples or --paired"
        );
    }
    if a.paired && a.no_samples {
        bail!("--paired compares samples: it cannot go with --no-samples");
    }
    if a.paired && a.engine != overturn::capture::Engine::Full {
        bail!("--paired compares the rapier model with the reduced one: use it with --engine full");
    }
    let eps0 = checked_eps(a.eps.unwrap_or(b.spec.experiment.epsilon))?;
    // (ε, spin scale) of every point.
    let points: Vec<(f64, f64)> = match a.sweep {
        None => {
            if !a.values.is_empty() {
                bail!("--values needs --sweep eps or --sweep rho");
            }
            vec![(eps0, 1.0)]
        }
        Some(_) if a.values.is_empty() => bail!("--sweep needs --values"),
        Some(SweepKind::Eps) => a
            .values
            .iter()
            .map(|e| checked_eps(*e).map(|e| (e, 1.0)))
            .collect::<Result<_>>()?,
        Some(SweepKind::Rho) => {
            if b.spec.rotor.is_empty() && b.spec.abstract_body.is_none() {
                bail!(
                    "--sweep rho scales the rotors' spin, and {} has no rotor",
                    body.display()
                );
            }
            for k in &a.values {
                if !k.is_finite() {
                    bail!("--values {k}: spin scales must be finite");
                }
            }
            a.values.iter().map(|k| (eps0, *k)).collect()
        }
    };
    let eps_used: Vec<String> = points.iter().map(|(e, _)| format!("{e:e}")).collect();
    let scales: Vec<String> = points.iter().map(|(_, k)| format!("{k}")).collect();
    prov.resolve("epsilon", eps_used.join(","));
    prov.resolve("spin_scale", scales.join(","));
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(t) = a.threads {
        pool = pool.num_threads(t);
    }
    let pool = pool.build().context("thread pool")?;
    let p1 = out.join(format!("{}_capture_samples.csv", b.name));
    let p2 = out.join(format!("{}_capture.csv", b.name));
    let run_file = out.join(format!("{}_capture.run", b.name));
    // What identifies the run, for --resume.
    let identity = format!(
        "overturn {}\nbody {} fnv1a64 {:016x}\nsamples {} seed {} delta {:e} engine {} integrator {:?} rtol {:e} dt {:?} full_dt {:e}\npoints {:?}\n",
        env!("CARGO_PKG_VERSION"),
        b.name,
        b.hash,
        a.samples,
        a.seed,
        a.delta,
        a.engine,
        a.integrator,
        a.rtol,
        a.dt,
        a.full_dt,
        points
    );
    let mut partial = Partial {
        path: {
            let mut p = p1.clone().into_os_string();
            p.push(".partial");
            PathBuf::from(p)
        },
        header: false,
    };
    let mut earlier = Vec::new();
    if !a.no_samples {
        if a.resume {
            let id = std::fs::read_to_string(&run_file).with_context(|| {
                format!(
                    "--resume: no interrupted run here ({} missing)",
                    run_file.display()
                )
            })?;
            if id != identity {
                bail!(
                    "--resume: {} was started with other arguments:\n{id}now:\n{identity}",
                    run_file.display()
                );
            }
            earlier = partial.read_complete(a.samples, &points)?;
        } else if partial.path.exists() {
            bail!(
                "{} holds an interrupted run: continue it with --resume, or remove it",
                partial.path.display()
            );
        } else {
            overturn::output::write_atomic(&run_file, identity.as_bytes())?;
            partial.rewrite(&[])?;
        }
    }
    let mut all = Vec::new();
    let mut table = Vec::new();
    let mut paired_rows = Vec::new();
    for (eps, scale) in points.iter().copied() {
        let bk = if scale == 1.0 {
            b.clone()
        } else {
            b.with_spin_scale(scale)
        };
        let model = overturn::geometry::MassModel::new(&bk)
            .with_context(|| format!("{} (spin scale {scale})", body.display()))?;
        let reduced = match a.integrator {
            IntegratorKind::Dop853 => Integrator::Dop853 {
                rtol: a.rtol,
                atol: a.rtol,
            },
            IntegratorKind::Fixed => Integrator::Fixed {
                dt: match a.dt {
                    Some(dt) => dt,
                    None => overturn::reduced::default_fixed_dt(
                        &overturn::reduced::SlowTable::new(&model)?,
                        bk.spec.experiment.g_norm,
                    ),
                },
                scheme: overturn::reduced::FIXED_DEFAULT_SCHEME,
            },
        };
        let opts = EnsembleOptions {
            samples: a.samples,
            seed: a.seed,
            delta: a.delta,
            engine: a.engine,
            reduced,
            full: overturn::full::FullOptions {
                dt: a.full_dt,
                ..overturn::full::FullOptions::default()
            },
            batch_dt: a.dt,
        };
        let clock = std::time::Instant::now();
        let quiet = cli.quiet;
        let n = a.samples;
        let bar = Progress::new(
            n as u64,
            quiet,
            "samples",
            &format!("ε = {eps:e}, spin ×{scale}"),
        );
        let progress = |done: usize| bar.set(done as u64);
        let (samples, summary) = if a.no_samples {
            let s = pool
                .install(|| {
                    overturn::capture::ensemble_streaming(
                        &bk,
                        eps,
                        scale,
                        &opts,
                        &[],
                        &progress,
                        &mut |_| {},
                    )
                })
                .with_context(|| format!("{} (ε = {eps}, spin scale {scale})", body.display()))?;
            (Vec::new(), s)
        } else {
            // Durable: every finished chunk is appended to the partial file at once.
            let before: Vec<overturn::capture::CaptureSample> = earlier
                .iter()
                .filter(|s| s.epsilon == eps && s.spin_scale == scale)
                .cloned()
                .collect();
            if !before.is_empty() {
                bar.resume_from(before.len() as u64);
            }
            let mut write_err: Option<anyhow::Error> = None;
            let mut kept = before.clone();
            let result = pool.install(|| {
                overturn::capture::ensemble_streaming(
                    &bk,
                    eps,
                    scale,
                    &opts,
                    &before,
                    &progress,
                    &mut |chunk| {
                        if write_err.is_none() {
                            if let Err(e) = partial.append(chunk) {
                                write_err = Some(e);
                            }
                        }
                        kept.extend_from_slice(chunk);
                    },
                )
            });
            let s = match result {
                Ok(s) => s,
                // Samples on disk: keep them for --resume.
                Err(e) if partial.header => {
                    return Err(anyhow::Error::new(e).context(format!(
                        "{} (ε = {eps}, spin scale {scale}); the finished chunks are in {}: run again with --resume",
                        body.display(),
                        partial.path.display()
                    )))
                }
                // Nothing computed yet (a set-up error): leave nothing behind.
                Err(e) => {
                    let _ = std::fs::remove_file(&partial.path);
                    let _ = std::fs::remove_file(&run_file);
                    return Err(anyhow::Error::new(e)
                        .context(format!("{} (ε = {eps}, spin scale {scale})", body.display())));
                }
            };
            if let Some(e) = write_err {
                return Err(e);
            }
            (kept, s)
        };
        bar.finish();
        if !cli.quiet {
            println!(
                "ε = {eps:e}, spin ×{scale}: 2ρ*/Θ* = {:.4} (Case {}{}), N = {}: D2 {:.4} [{:.4}, {:.4}] vs P₁,₂ = {:.4} at M (z = {:+.2}), {:.4} over the disc (z = {:+.2}); D3 {:.4} [{:.4}, {:.4}] vs P₁,₃ = {:.4} (z = {:+.2}); {:.1} s",
                summary.two_rho_over_theta,
                summary.case,
                if summary.k > 0 { format!(", k = {}", summary.k) } else { String::new() },
                summary.n,
                summary.p12_measured,
                summary.p12_lo,
                summary.p12_hi,
                summary.p12_predicted,
                summary.p12_z,
                summary.p12_predicted_disc,
                summary.p12_z_disc,
                summary.p13_measured,
                summary.p13_lo,
                summary.p13_hi,
                summary.p13_predicted,
                summary.p13_z,
                clock.elapsed().as_secs_f64()
            );
            if summary.n_failed > 0 {
                println!(
                    "  {} samples stopped by a guard (see the failure column)",
                    summary.n_failed
                );
            }
        }
        if a.paired {
            let red_opts = EnsembleOptions {
                engine: overturn::capture::Engine::Reduced,
                ..opts
            };
            let (red, red_summary) = pool
                .install(|| ensemble(&bk, eps, scale, &red_opts, &|_| {}))
                .with_context(|| format!("{} (reduced, paired)", body.display()))?;
            let ag = overturn::capture::agreement(&bk.name, &red, &samples)?;
            if !cli.quiet {
                println!(
                    "paired with the reduced model: same final domain {}/{} ({:.4} [{:.4}, {:.4}]), same first transition {}/{}; D2 fraction reduced {:.4} [{:.4}, {:.4}], full {:.4}; mean |Δτ| of the first transitions {:.2e}",
                    ag.same_final,
                    ag.n,
                    ag.same_final_fraction,
                    ag.same_final_lo,
                    ag.same_final_hi,
                    ag.same_first,
                    ag.n,
                    ag.p12_first,
                    red_summary.p12_lo,
                    red_summary.p12_hi,
                    ag.p12_second,
                    ag.mean_abs_dtau_first
                );
            }
            paired_rows.push(ag);
            table.push(red_summary);
        }
        all.extend(samples);
        table.push(summary);
    }
    if a.paired {
        let p3 = out.join(format!("{}_capture_paired.csv", b.name));
        prov.write_table(&p3, &paired_rows)?;
        if !cli.quiet {
            println!("wrote {}", p3.display());
        }
    }
    prov.write_table(&p2, &table)?;
    if !a.no_samples {
        // The samples file appears, complete, only after the summary.
        std::fs::rename(&partial.path, &p1)
            .with_context(|| format!("renaming {} to {}", partial.path.display(), p1.display()))?;
        prov.write_sidecar::<overturn::capture::CaptureSample>(&p1, all.len())?;
        let _ = std::fs::remove_file(&run_file);
    }
    if !cli.quiet {
        if a.no_samples {
            println!("wrote {}", p2.display());
        } else {
            println!("wrote {} and {}", p1.display(), p2.display());
        }
    }
    Ok(())
}

/// Progress of a long run: a bar with rate and ETA when stderr is a terminal, a plain line at
/// every tenth when it is not (logs, CI), nothing with `--quiet`. Usable from several threads.
pub(crate) struct Progress {
    bar: indicatif::ProgressBar,
    plain: bool,
    /// Plain lines at every tenth (off where the caller logs its own lines).
    tenths: bool,
    unit: &'static str,
    /// The last tenth printed as a plain line.
    tenth: std::sync::atomic::AtomicU64,
    /// Done before this process started (a resumed run): not counted in the rate.
    start: std::sync::atomic::AtomicU64,
}

impl Progress {
    pub(crate) fn new(n: u64, quiet: bool, unit: &'static str, message: &str) -> Self {
        let bar = if quiet {
            indicatif::ProgressBar::hidden()
        } else {
            indicatif::ProgressBar::new(n)
        };
        if let Ok(style) = indicatif::ProgressStyle::with_template(
            "{msg} [{elapsed_precise}] {wide_bar} {human_pos}/{human_len} {per_sec:1} ETA {eta}",
        ) {
            bar.set_style(style);
        }
        bar.set_message(message.to_owned());
        Progress {
            plain: !quiet && bar.is_hidden(),
            tenths: true,
            bar,
            unit,
            tenth: std::sync::atomic::AtomicU64::new(0),
            start: std::sync::atomic::AtomicU64::new(0),
        }
    }

    /// Starts from `done` units finished by an earlier run: shown as done, but not counted in
    /// the rate and the ETA.
    pub(crate) fn resume_from(&self, done: u64) {
        self.bar.set_position(done);
        self.bar.reset_elapsed();
        self.bar.reset_eta();
        self.start.store(done, std::sync::atomic::Ordering::Relaxed);
        let n = self.bar.length().unwrap_or(0).max(1);
        self.tenth
            .store(done * 10 / n, std::sync::atomic::Ordering::Relaxed);
    }

    /// Sets the number done.
    pub(crate) fn set(&self, done: u64) {
        self.bar.set_position(done);
        self.plain_line(done);
    }

    /// Adds `k` done and `more` to the total (see [`overturn::full::StepProgress`]).
    pub(crate) fn add(&self, k: u64, more: u64) {
        if more > 0 {
            // A later run announcing its steps: count tenths of the new total from here.
            self.bar.inc_length(more);
            let n = self.bar.length().unwrap_or(0).max(1);
            self.tenth.store(
                self.bar.position() * 10 / n,
                std::sync::atomic::Ordering::Relaxed,
            );
        }
        if k > 0 {
            self.bar.inc(k);
            self.plain_line(self.bar.position());
        }
    }

    fn plain_line(&self, done: u64) {
        let n = self.bar.length().unwrap_or(0);
        if !(self.plain && self.tenths) || n == 0 {
            return;
        }
        let tenth = (done.min(n) * 10) / n;
        let before = self
            .tenth
            .fetch_max(tenth, std::sync::atomic::Ordering::Relaxed);
        if tenth > before {
            let secs = self.bar.elapsed().as_secs_f64();
            let start = self.start.load(std::sync::atomic::Ordering::Relaxed);
            let rate = done.saturating_sub(start) as f64 / secs.max(1e-9);
            eprintln!(
                "  {}: {done}/{n} {} in {secs:.0} s ({rate:.3e}/s, ETA {:.0} s)",
                self.bar.message(),
                self.unit,
                (n - done.min(n)) as f64 / rate.max(1e-300)
            );
        }
    }

    /// A log line that does not break the bar.
    pub(crate) fn log(&self, line: &str) {
        if self.plain {
            eprintln!("{line}");
        } else if !self.bar.is_hidden() {
            self.bar.suspend(|| eprintln!("{line}"));
        }
    }

    /// No plain lines at tenths: the caller logs a line per unit of work.
    pub(crate) fn without_tenths(mut self) -> Self {
        self.tenths = false;
        self
    }

    pub(crate) fn message(&self, m: String) {
        self.bar.set_message(m);
    }

    pub(crate) fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

/// Runs `f` (one or more rapier runs) with a progress display of their steps.
fn with_rapier_progress<T>(
    quiet: bool,
    message: &str,
    f: impl FnOnce(overturn::full::StepProgress<'_>) -> T,
) -> T {
    let bar = Progress::new(0, quiet, "rapier steps", message);
    let out = f(&|k, n| bar.add(k, n));
    bar.finish();
    out
}

/// Loads a body file and records it for the provenance sidecars.
fn load_body(path: &Path, prov: &mut Provenance) -> Result<Body> {
    let b = overturn::body::load(path)?;
    prov.record_body(path, &b.name, b.hash);
    Ok(b)
}

/// The samples file of a durable capture run, appended chunk by chunk.
struct Partial {
    path: PathBuf,
    header: bool,
}

impl Partial {
    /// Appends rows (with the header first if the file has none yet), flushed and synced.
    fn append(&mut self, rows: &[overturn::capture::CaptureSample]) -> Result<()> {
        use std::io::Write;
        let mut w = csv::WriterBuilder::new()
            .has_headers(!self.header)
            .from_writer(Vec::new());
        for r in rows {
            w.serialize(r)?;
        }
        let bytes = w.into_inner().map_err(|e| anyhow::anyhow!("{e}"))?;
        let mut f = std::fs::OpenOptions::new()
            .append(true)
            .create(true)
            .open(&self.path)
            .with_context(|| format!("{}", self.path.display()))?;
        f.write_all(&bytes)?;
        f.sync_data()?;
        self.header = self.header || !rows.is_empty();
        Ok(())
    }

    /// Replaces the file by `rows` (atomically).
    fn rewrite(&mut self, rows: &[overturn::capture::CaptureSample]) -> Result<()> {
        let mut w = csv::WriterBuilder::new().from_writer(Vec::new());
        for r in rows {
            w.serialize(r)?;
        }
        let bytes = w.into_inner().map_err(|e| anyhow::anyhow!("{e}"))?;
        overturn::output::write_atomic(&self.path, &bytes)?;
        self.header = !rows.is_empty();
        Ok(())
    }

    /// The rows of whole chunks of every point (a chunk cut by the interruption is dropped),
    /// with the file rewritten to hold exactly those.
    fn read_complete(
        &mut self,
        n: usize,
        points: &[(f64, f64)],
    ) -> Result<Vec<overturn::capture::CaptureSample>> {
        let mut rows = Vec::new();
        if self.path.exists() {
            let mut r = csv::Reader::from_path(&self.path)
                .with_context(|| format!("{}", self.path.display()))?;
            for rec in r.deserialize::<overturn::capture::CaptureSample>() {
                match rec {
                    Ok(s) => rows.push(s),
                    Err(_) => break, // a row cut by the interruption
                }
            }
        }
        let mut keep = Vec::new();
        for (eps, scale) in points {
            let mine: Vec<_> = rows
                .iter()
                .filter(|s| s.epsilon == *eps && s.spin_scale == *scale)
                .cloned()
                .collect();
            let whole = if mine.len() >= n {
                n
            } else {
                mine.len() - mine.len() % overturn::capture::CHUNK
            };
            let done_here = whole == n;
            keep.extend(mine.into_iter().take(whole));
            if !done_here {
                break; // later points had not started
            }
        }
        self.rewrite(&keep)?;
        Ok(keep)
    }
}

/// Largest ensemble accepted by `capture` (a guard against a typo; 10⁷ DOP853 trajectories take
/// about 3 hours here).
const MAX_CAPTURE_SAMPLES: usize = 10_000_000;

/// ε from the command line: in (0, 1).
fn checked_eps(eps: f64) -> Result<f64> {
    if eps.is_finite() && eps > 0.0 && eps < 1.0 {
        Ok(eps)
    } else {
        bail!("--eps {eps}: ε must lie in (0, 1)")
    }
}

fn print_summary(body: &Body, run: &PredictRun, summary: &Path, slow: &Path) {
    let s = &run.summary;
    let ex = &body.spec.experiment;
    println!(
        "body {}: ε = {}, |G| = {}, K = {}",
        body.name, ex.epsilon, ex.g_norm, ex.horizon
    );
    println!(
        "start (l, L) = ({:.6}, {:.6}) in {}, I0 = {:.12}, S(0)/2π = {:.12}",
        s.l0,
        s.big_l0,
        s.start_domain,
        s.i0,
        s.s0 / (2.0 * std::f64::consts::PI)
    );
    match run.prediction.crossing {
        None => println!("no crossing in [0, K]: S(τ) = 2πI0 has no root there"),
        Some(c) => {
            println!(
                "τ* = {:.12}   Θ* = {:.9}   ρ* = {:.9}   2ρ*/Θ* = {:.6}",
                c.tau_star,
                c.theta,
                c.rho,
                2.0 * c.rho / c.theta
            );
            match c.capture {
                Some(p) => println!(
                    "Case {}{}: P(into D2) = {:.6}   P(into D3) = {:.6}",
                    p.case.label(),
                    if p.case.k() > 0 {
                        format!(
                            " (k = {}, {})",
                            p.case.k(),
                            if p.case.k() % 2 == 1 { "odd" } else { "even" }
                        )
                    } else {
                        String::new()
                    },
                    p.into_d2,
                    p.into_d3
                ),
                None => {
                    println!("no capture formula: the paper covers starts in D1/D4 with Θ* > 0")
                }
            }
        }
    }
    println!("wrote {} and {}", summary.display(), slow.display());
}
