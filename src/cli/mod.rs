//! The command-line tool: argument parsing ([`args`]), dispatch of each subcommand to the
//! library, and the display of progress and results ([`progress`]).

mod args;
mod progress;

use anyhow::{bail, Context, Result};
use args::{Cli, Command, ExportWhat, FullEngine, IntegratorKind, RapierArgs, SweepKind};
use overturn::body::Body;
use overturn::ensemble::sweep::{run_sweep, Point, ReducedChoice, SweepOptions};
use overturn::ensemble::EnsembleOptions;
use overturn::experiment::{predict_body, reduced_body, PredictRun};
use overturn::output::{Entries, Provenance};
use overturn::reduced::Integrator;
use progress::{with_rapier_progress, CaptureDisplay};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

pub(crate) use progress::Progress;

/// Runs the command line of this process.
pub fn main() -> ExitCode {
    // The program by its name, not its path: the provenance names no directory of this machine.
    let args: Vec<String> = std::env::args()
        .enumerate()
        .map(|(i, a)| {
            if i == 0 {
                Path::new(&a)
                    .file_name()
                    .map_or(a.clone(), |n| n.to_string_lossy().into_owned())
            } else {
                a
            }
        })
        .collect();
    let (cli, settings) = match parse(&args) {
        Ok(x) => x,
        Err(e) => e.exit(),
    };
    let mut prov = Provenance::new(args.join(" "), settings);
    match run(&cli, &args, &mut prov) {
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
    if let Some((name, mut sub)) = m.subcommand() {
        // A command with subcommands of its own (`export mjcf`): its name is the path of names,
        // its settings the innermost one's arguments.
        let mut cmd = Cli::command().find_subcommand(name).cloned();
        let mut path = name.to_owned();
        while let Some((inner, inner_m)) = sub.subcommand() {
            path = format!("{path} {inner}");
            cmd = cmd.and_then(|c| c.find_subcommand(inner).cloned());
            sub = inner_m;
        }
        settings.push(("command".to_owned(), path));
        let args: Vec<String> = cmd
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
fn run_line(args: &[String]) -> Result<()> {
    let (cli, settings) = parse(args).map_err(|e| anyhow::anyhow!("{}: {e}", args.join(" ")))?;
    let mut prov = Provenance::new(args.join(" "), settings);
    run(&cli, args, &mut prov)
}

fn run(cli: &Cli, args: &[String], prov: &mut Provenance) -> Result<()> {
    match &cli.command {
        Command::Predict { body, out } => {
            let b = load_body(body, prov)?;
            prov.resolve("epsilon", b.spec.experiment.epsilon);
            let run = predict_body(&b).with_context(|| format!("{}", body.display()))?;
            let files = run.write_tables(out, prov)?;
            if !cli.quiet {
                print_summary(&b, &run, &files);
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
            rows,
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
                        None => default_fixed_dt(&b, body)?,
                    };
                    prov.resolve("dt", dt);
                    Integrator::Fixed {
                        dt,
                        scheme: (*scheme).into(),
                    }
                }
            };
            let r = reduced_body(&b, eps, integ, *rows)
                .with_context(|| format!("{}", body.display()))?;
            let files = r.write_tables(out, prov)?;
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
                println!("{}", wrote(&files));
            }
            Ok(())
        }
        Command::Full {
            body,
            rapier,
            dt_study,
            engine,
            mujoco_dt,
            out,
        } => {
            let (b, run) = rapier.resolve(body, prov)?;
            let (t_end, dt, eps) = (&rapier.t_end, &rapier.dt, run.eps_for(&b));
            if *engine == FullEngine::Mujoco && *dt_study {
                bail!("--dt-study studies rapier's first-order step: use it with --engine rapier");
            }
            let r = if *engine == FullEngine::Mujoco {
                mujoco_full(cli.quiet, &b, eps, *mujoco_dt, *t_end, rapier.rows)
                    .with_context(|| format!("{}", body.display()))?
            } else if *dt_study {
                let t = t_end.unwrap_or(b.spec.experiment.horizon / eps);
                let rows = with_rapier_progress(cli.quiet, &format!("{} dt study", b.name), |p| {
                    overturn::experiment::dt_study_observed(&b, &run.with_t_end(t)?, p)
                })
                .with_context(|| format!("{}", body.display()))?;
                let p = overturn::experiment::dt_study::write_table(&b.name, &rows, out, prov)?;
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
            } else {
                with_rapier_progress(cli.quiet, &format!("{} rapier", b.name), |p| {
                    overturn::experiment::full_body_observed(&b, &run, p)
                })
                .with_context(|| format!("{}", body.display()))?
            };
            let files = r.write_tables(out, prov)?;
            if !cli.quiet {
                let s = &r.summary;
                let engine = if r.stem == "mujoco" {
                    "MuJoCo"
                } else {
                    "rapier"
                };
                println!(
            "body {}: ε = {}, {engine} dt = {} ({} substeps), t ∈ [0, {}]: {} steps in {:.1} s ({:.1} s in {engine}'s step)",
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
                println!("{}", wrote(&files));
            }
            Ok(())
        }
        Command::Compare {
            body,
            rapier,
            richardson,
            engines,
            mujoco_dt,
            out,
        } => {
            let (b, run) = rapier.resolve(body, prov)?;
            if let Some(engines) = engines {
                overturn::experiment::engines::check_engines(engines).map_err(|_| {
                    anyhow::anyhow!(
                        "--engines {}: the three-way comparison takes rapier,mujoco",
                        engines.join(",")
                    )
                })?;
                return compare_engines(cli.quiet, &b, &run, *mujoco_dt, *richardson, out, prov)
                    .with_context(|| format!("{}", body.display()));
            }
            let message = format!("{} rapier{}", b.name, if *richardson { " ×3" } else { "" });
            let (rows, summary) = with_rapier_progress(cli.quiet, &message, |p| {
                overturn::experiment::compare_body_observed(&b, &run, *richardson, p)
            })
            .with_context(|| format!("{}", body.display()))?;
            let files = overturn::experiment::compare::write_tables(&rows, &summary, out, prov)?;
            if !cli.quiet {
                println!("{}", summary.verdict);
                println!("{}", wrote(&files));
            }
            Ok(())
        }
        Command::Capture { .. } => capture(cli, args, prov),
        Command::Merge { .. } => merge(cli, prov),
        Command::SamplingStudy { .. } => sampling_study(cli, prov),
        Command::ExportTable {
            body,
            samples,
            seed,
            delta,
            out,
        } => {
            let b = load_body(body, prov)?;
            if !(delta.is_finite() && *delta > 0.0) {
                bail!("--delta {delta}: must be finite and positive");
            }
            let files = overturn::ensemble::export::export(&b, *samples, *seed, *delta, out, prov)
                .with_context(|| format!("{}", body.display()))?;
            if !cli.quiet {
                println!("{}", wrote(&files));
            }
            Ok(())
        }
        Command::Export { what } => match what {
            ExportWhat::Mjcf {
                body,
                eps,
                dt,
                rows,
                out,
            } => {
                let b = load_body(body, prov)?;
                let eps = checked_eps(eps.unwrap_or(b.spec.experiment.epsilon))?;
                prov.resolve("epsilon", eps);
                let m = overturn::mujoco::mjcf::Mjcf::new(&b, eps, &b.initial_g(), *dt)
                    .with_context(|| format!("{}", body.display()))?;
                let files = overturn::mujoco::mjcf::write(&m, &b.name, *rows, out, prov)?;
                if !cli.quiet {
                    println!(
                        "{}: {} part joints, RK4 at dt = {dt}, t ∈ [0, {}]",
                        b.name,
                        m.joints.len(),
                        m.horizon / eps
                    );
                    println!("{}", wrote(&files));
                }
                Ok(())
            }
        },
        Command::Evidence { .. } => evidence(cli, prov),
        Command::Convergence { .. } => convergence(cli, prov),
        Command::Paper { quick, out, bodies } => {
            let out = out.clone().unwrap_or_else(|| {
                PathBuf::from(if *quick {
                    "target/paper-quick"
                } else {
                    "results"
                })
            });
            paper(&out, bodies, *quick, cli.quiet)
        }
        Command::Figures {
            results,
            bodies,
            rho_eps,
        } => {
            if rho_eps.len() != 2 {
                bail!("--rho-eps {}: give two values of ε", rho_eps.join(","));
            }
            let written = overturn::report::draw::draw_all(results, bodies, rho_eps)?;
            if !cli.quiet {
                for p in &written {
                    println!("wrote {} (and .svg)", p.display());
                }
            }
            Ok(())
        }
        Command::OverturnTimes { .. } => overturn_times(cli, args, prov),
        Command::Itinerary { .. } => itinerary(cli, prov),
    }
}

/// `full --engine mujoco`: the MuJoCo run of the body (feature `mujoco`).
#[cfg(feature = "mujoco")]
fn mujoco_full(
    quiet: bool,
    b: &Body,
    eps: f64,
    dt: f64,
    t_end: Option<f64>,
    rows: usize,
) -> Result<overturn::experiment::full::FullBodyRun> {
    Ok(progress::with_steps_progress(
        quiet,
        "MuJoCo steps",
        &b.name,
        |p| overturn::experiment::full::mujoco_body_observed(b, Some(eps), dt, t_end, rows, p),
    )?)
}

/// `compare --engines rapier,mujoco`: the three-way comparison, its tables and figure.
#[cfg(feature = "mujoco")]
fn compare_engines(
    quiet: bool,
    b: &Body,
    run: &overturn::experiment::RapierRun,
    mujoco_dt: f64,
    richardson: bool,
    out: &Path,
    prov: &Provenance,
) -> Result<()> {
    let message = format!(
        "{} rapier{} and MuJoCo",
        b.name,
        if richardson { " ×3" } else { "" }
    );
    let (rows, summary) = with_rapier_progress(quiet, &message, |p| {
        overturn::experiment::engines::compare_engines(b, run, mujoco_dt, richardson, p)
    })?;
    let mut files =
        overturn::experiment::engines::write_tables(&b.name, &rows, &summary, out, prov)?.to_vec();
    files.push(overturn::report::draw::draw_engines(
        &b.name, &rows, &summary, out,
    )?);
    if !quiet {
        for s in &summary {
            println!(
                "{:<18} dt {:<8} first crossing {:<22} final {:<3} max |ΔG|/|G| against reduced: before the crossing {:.2e}, all {:.2e}; world L drift {}; {:.1} s per 1000 time units",
                s.engine,
                s.dt.map_or("adaptive".to_owned(), |d| format!("{d:e}")),
                s.first_crossing_tau.map_or("-".to_owned(), |t| format!("τ = {t:.6} → {}", s.first_into.as_deref().unwrap_or("?"))),
                s.final_domain.as_deref().unwrap_or("-"),
                s.max_diff_before_crossing,
                s.max_diff,
                s.max_lw_drift.map_or("-".to_owned(), |d| format!("{d:.2e}")),
                s.seconds_per_1000
            );
        }
        println!("{}", wrote(&files));
    }
    Ok(())
}

/// `compare --engines` in a build without the feature: says how to get it.
#[cfg(not(feature = "mujoco"))]
fn compare_engines(
    _quiet: bool,
    _b: &Body,
    _run: &overturn::experiment::RapierRun,
    _mujoco_dt: f64,
    _richardson: bool,
    _out: &Path,
    _prov: &Provenance,
) -> Result<()> {
    bail!("--engines rapier,mujoco: this build has no MuJoCo; build with `--features mujoco` (needs Debian's libmujoco-dev)")
}

/// `full --engine mujoco` in a build without the feature: says how to get it.
#[cfg(not(feature = "mujoco"))]
fn mujoco_full(
    _quiet: bool,
    _b: &Body,
    _eps: f64,
    _dt: f64,
    _t_end: Option<f64>,
    _rows: usize,
) -> Result<overturn::experiment::full::FullBodyRun> {
    bail!("--engine mujoco: this build has no MuJoCo; build with `--features mujoco` (needs Debian's libmujoco-dev)")
}

impl RapierArgs {
    /// The body, ε and the rapier options, checked.
    fn resolve(
        &self,
        body: &Path,
        prov: &mut Provenance,
    ) -> Result<(Body, overturn::experiment::RapierRun)> {
        let b = load_body(body, prov)?;
        let eps = checked_eps(self.eps.unwrap_or(b.spec.experiment.epsilon))?;
        prov.resolve("epsilon", eps);
        prov.resolve(
            "t_end",
            self.t_end.unwrap_or(b.spec.experiment.horizon / eps),
        );
        if self.rows == 0 || self.rows > overturn::reduced::MAX_ROWS {
            bail!(
                "--rows {}: must lie in [1, {}]",
                self.rows,
                overturn::reduced::MAX_ROWS
            );
        }
        let joints = overturn::full::Joints::from(self.joints);
        let opts = overturn::full::FullOptions {
            dt: self.dt,
            substeps: self.substeps,
            gyro: self.gyro.map_or(
                match joints {
                    overturn::full::Joints::Impulse => overturn::full::Gyro::Strang,
                    _ => overturn::full::Gyro::Rapier,
                },
                Into::into,
            ),
            joints,
            motor_stiffness: self.motor_stiffness,
            stabilization: self.stabilization,
            motor_damping: self.motor_damping,
            ..overturn::full::FullOptions::default()
        };
        prov.resolve("gyro", format!("{:?}", opts.gyro).to_lowercase());
        let run = overturn::experiment::RapierRun {
            eps: Some(eps),
            t_end: self.t_end,
            rows: self.rows,
            full: opts,
        };
        Ok((b, run))
    }
}

/// The default step of the fixed-step reduced integrators for `b` (loaded from `path`).
fn default_fixed_dt(b: &Body, path: &Path) -> Result<f64> {
    overturn::reduced::default_fixed_dt_of(b).with_context(|| format!("{}", path.display()))
}

/// An overturn-time run set up from its command line.
struct OverturnPlan {
    body: Body,
    body_path: PathBuf,
    opts: overturn::ensemble::overturn::OverturnOptions,
    out: PathBuf,
    threads: Option<usize>,
    shard: Option<String>,
}

fn overturn_plan(cli: &Cli, prov: &mut Provenance) -> Result<OverturnPlan> {
    let Command::OverturnTimes {
        body,
        eps,
        samples,
        delta,
        seed,
        dt,
        threads,
        shard,
        out,
    } = &cli.command
    else {
        unreachable!("dispatched on the variant")
    };
    let b = load_body(body, prov)?;
    let eps_list = if eps.is_empty() {
        vec![b.spec.experiment.epsilon]
    } else {
        eps.clone()
    };
    for (k, e) in eps_list.iter().enumerate() {
        checked_eps(*e)?;
        if eps_list[..k].contains(e) {
            bail!("--eps {e} is given twice");
        }
    }
    if *samples < 2 || *samples > overturn::ensemble::MAX_SAMPLES {
        bail!(
            "--samples {samples}: must lie in [2, {}]",
            overturn::ensemble::MAX_SAMPLES
        );
    }
    if !(delta.is_finite() && *delta > 0.0) {
        bail!("--delta {delta}: must be finite and positive");
    }
    if *threads == Some(0) {
        bail!("--threads 0: need at least one thread");
    }
    let dt = match dt {
        Some(dt) => *dt,
        None => default_fixed_dt(&b, body)?,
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
    let opts = overturn::ensemble::overturn::OverturnOptions {
        eps: eps_list,
        samples: *samples,
        delta: *delta,
        seed: *seed,
        integrator: Integrator::Fixed {
            dt,
            scheme: overturn::reduced::FIXED_DEFAULT_SCHEME,
        },
    };
    Ok(OverturnPlan {
        body: b,
        body_path: body.clone(),
        opts,
        out: out.clone(),
        threads: *threads,
        shard: shard.clone(),
    })
}

fn overturn_times(cli: &Cli, args: &[String], prov: &mut Provenance) -> Result<()> {
    let plan = overturn_plan(cli, prov)?;
    let (b, opts) = (&plan.body, &plan.opts);
    let pool = pool(plan.threads)?;
    if let Some(spec) = &plan.shard {
        let shard = overturn::ensemble::shard::Shard::parse(spec, &|v| std::env::var(v).ok())?;
        let body_file = std::fs::canonicalize(&plan.body_path)
            .with_context(|| format!("{}", plan.body_path.display()))?;
        let display = CaptureDisplay::overturn(cli.quiet);
        let file = pool
            .install(|| {
                overturn::ensemble::shard::run_overturn_shard(
                    b,
                    opts,
                    shard,
                    without_shard(args),
                    &body_file,
                    &plan.out,
                    &display,
                )
            })
            .with_context(|| format!("{}", plan.body_path.display()))?;
        if !cli.quiet {
            println!(
                "wrote {} (shard {} of {}: starts {:?} of every ε)",
                file.display(),
                shard.index,
                shard.count,
                shard.range(opts.samples)
            );
        }
        return Ok(());
    }
    // One writer for the run's whole life, as for capture.
    let _lock = overturn::output::WriterLock::acquire(
        &plan.out.join(format!("{}_overturn.lock", b.name)),
        &format!("overturn-times {}", b.name),
    )?;
    let setups = opts
        .setups(b)
        .with_context(|| format!("{}", plan.body_path.display()))?;
    let display = CaptureDisplay::overturn(cli.quiet);
    let mut rows = Vec::new();
    let mut stats = Vec::new();
    for (e, setup) in opts.eps.iter().zip(&setups) {
        use overturn::ensemble::sweep::{Point, SweepObserver};
        let point = Point {
            eps: *e,
            spin_scale: 1.0,
        };
        display.point_started(point, opts.samples, 0);
        let mut outcomes = Vec::with_capacity(opts.samples);
        pool.install(|| {
            setup.outcomes(
                0..opts.samples as u64,
                &|k| display.samples_done(k),
                &mut |r| outcomes.extend_from_slice(r),
            )
        })
        .and_then(|()| overturn::ensemble::overturn::fold(*e, opts.samples, &outcomes))
        .map(|(s, st)| {
            let secs = display.end_bar();
            print_overturn_stats(cli, &st, opts.samples, Some(secs));
            rows.extend(s);
            stats.push(st);
        })
        .with_context(|| format!("{}", plan.body_path.display()))?;
    }
    let files =
        overturn::ensemble::overturn::write_tables(&b.name, &rows, &stats, &plan.out, prov)?;
    if !cli.quiet {
        println!("{}", wrote(&files));
    }
    Ok(())
}

fn itinerary(cli: &Cli, prov: &mut Provenance) -> Result<()> {
    let Command::Itinerary {
        body,
        eps,
        samples,
        seed,
        delta,
        engine,
        sampling,
        replicas,
        dt,
        full_dt,
        threads,
        no_samples,
        out,
    } = &cli.command
    else {
        unreachable!("dispatched on the variant")
    };
    let b = load_body(body, prov)?;
    let eps_list = if eps.is_empty() {
        vec![b.spec.experiment.epsilon]
    } else {
        eps.clone()
    };
    for (k, e) in eps_list.iter().enumerate() {
        checked_eps(*e)?;
        if eps_list[..k].contains(e) {
            bail!("--eps {e} is given twice");
        }
    }
    if *samples == 0 || *samples > overturn::ensemble::MAX_SAMPLES {
        bail!(
            "--samples {samples}: must lie in [1, {}]",
            overturn::ensemble::MAX_SAMPLES
        );
    }
    if !(delta.is_finite() && *delta > 0.0) {
        bail!("--delta {delta}: must be finite and positive");
    }
    if *threads == Some(0) {
        bail!("--threads 0: need at least one thread");
    }
    let mut ensemble = EnsembleOptions::default()
        .with_samples(*samples)?
        .with_delta(*delta)?
        .with_seed(*seed)
        .with_engine((*engine).into())
        .with_sampling(sampling.sampling(*replicas, *samples)?)
        .with_full(
            overturn::full::FullOptions::default()
                .with_dt(*full_dt)
                .map_err(|e| anyhow::anyhow!("--full-dt: {e}"))?,
        );
    if let Some(dt) = dt {
        ensemble = ensemble
            .with_batch_dt(*dt)
            .map_err(|e| anyhow::anyhow!("--dt: {e}"))?;
    }
    prov.resolve(
        "epsilon",
        eps_list
            .iter()
            .map(|e| format!("{e:e}"))
            .collect::<Vec<_>>()
            .join(","),
    );
    let pool = pool(*threads)?;
    let _lock = overturn::output::WriterLock::acquire(
        &out.join(format!("{}_itinerary.lock", b.name)),
        &format!("itinerary {}", b.name),
    )?;
    let display = CaptureDisplay::overturn(cli.quiet);
    let (mut all, mut rows, mut offsets) = (Vec::new(), Vec::new(), Vec::new());
    for e in &eps_list {
        use overturn::ensemble::sweep::{Point, SweepObserver};
        display.point_started(
            Point {
                eps: *e,
                spin_scale: 1.0,
            },
            *samples,
            0,
        );
        let opts = EnsembleOptions {
            eps: Some(*e),
            ..ensemble
        };
        let run = pool
            .install(|| {
                overturn::ensemble::itinerary::itinerary_ensemble(&b, &opts, &|k| {
                    display.samples_done(k)
                })
            })
            .with_context(|| format!("{}: ε = {e:e}", body.display()))?;
        let secs = display.end_bar();
        if !cli.quiet {
            print_itinerary_rows(*e, &run.rows, &run.offsets, secs);
        }
        if !*no_samples {
            all.extend(run.samples);
        }
        rows.extend(run.rows);
        offsets.extend(run.offsets);
        let files = overturn::ensemble::itinerary::write_tables(
            &b.name,
            (!*no_samples).then_some(&all[..]),
            &rows,
            &offsets,
            out,
            prov,
        )?;
        if !cli.quiet && Some(e) == eps_list.last() {
            println!("{}", wrote(&files));
        }
    }
    Ok(())
}

/// The lines of one ε of an itinerary run.
fn print_itinerary_rows(
    eps: f64,
    rows: &[overturn::ensemble::itinerary::ItineraryRow],
    offsets: &[overturn::ensemble::itinerary::OffsetRow],
    seconds: f64,
) {
    let n = rows.first().map_or(0, |r| r.n);
    println!("ε = {eps:e}: {n} starts counted; {seconds:.1} s");
    for r in rows {
        println!(
            "  {:<11} {:<6} measured {:.4} [{:.4}, {:.4}]   predicted at M {:.4} (z {:+.2}), over the disc {:.4} (z {:+.2})",
            r.quantity, r.outcome, r.measured, r.lo, r.hi, r.predicted, r.z, r.predicted_disc, r.z_disc
        );
    }
    for o in offsets {
        println!(
            "  {} crossing: τ at M {:.6}; mean offset {:+.3} ε ± {:.3} ε (se), sd {:.2} ε, {} starts",
            o.crossing, o.tau_predicted, o.mean_offset, o.se, o.sd, o.n
        );
    }
}

/// The line of one ε of an overturn-time run.
fn print_overturn_stats(
    cli: &Cli,
    st: &overturn::ensemble::OverturnStats,
    samples: usize,
    seconds: Option<f64>,
) {
    if !cli.quiet {
        let e = st.epsilon;
        println!(
            "ε = {e:e}: {} of {samples} crossed; mean(τ_meas − τ*) = {:.3} ε ± {:.3} ε (se), sd {:.2} ε{}",
            st.n,
            st.mean_offset / e,
            st.se_offset / e,
            st.sd_offset / e,
            seconds.map_or(String::new(), |s| format!("; {s:.1} s"))
        );
    }
}

/// A capture run set up from its command line: the body, the options, the output directory,
/// the threads and the shard asked for.
struct CapturePlan {
    body: Body,
    body_path: PathBuf,
    opts: SweepOptions,
    out: PathBuf,
    threads: Option<usize>,
    shard: Option<String>,
}

fn capture_plan(cli: &Cli, prov: &mut Provenance) -> Result<CapturePlan> {
    let Command::Capture {
        body,
        samples,
        seed,
        delta,
        engine,
        sampling,
        replicas,
        eps,
        sweep,
        values,
        integrator,
        rtol,
        dt,
        full_dt,
        mujoco_dt,
        threads,
        no_samples,
        resume,
        paired,
        shard,
        mpi,
        mpi_chunk,
        out,
    } = &cli.command
    else {
        unreachable!("dispatched on the variant")
    };
    let b = load_body(body, prov)?;
    let engine = overturn::ensemble::Engine::from(*engine);
    if engine == overturn::ensemble::Engine::Mujoco && !cfg!(feature = "mujoco") {
        bail!("--engine mujoco: this build has no MuJoCo; build with `--features mujoco` (needs Debian's libmujoco-dev)");
    }
    if *threads == Some(0) {
        bail!("--threads 0: need at least one thread");
    }
    if *resume && (*no_samples || *paired) {
        bail!(
            "--resume continues a run's samples file: it cannot go with --no-samples or --paired"
        );
    }
    if *paired && *no_samples {
        bail!("--paired compares samples: it cannot go with --no-samples");
    }
    if *paired && engine != overturn::ensemble::Engine::Full {
        bail!("--paired compares the rapier model with the reduced one: use it with --engine full");
    }
    if *samples == 0 || *samples > overturn::ensemble::MAX_SAMPLES {
        bail!(
            "--samples {samples}: must lie in [1, {}]",
            overturn::ensemble::MAX_SAMPLES
        );
    }
    if !(delta.is_finite() && *delta > 0.0) {
        bail!("--delta {delta}: must be finite and positive");
    }
    let mut ensemble = EnsembleOptions::default()
        .with_samples(*samples)?
        .with_delta(*delta)?
        .with_seed(*seed)
        .with_engine(engine)
        .with_sampling(sampling.sampling(*replicas, *samples)?)
        .with_full(
            overturn::full::FullOptions::default()
                .with_dt(*full_dt)
                .map_err(|e| anyhow::anyhow!("--full-dt: {e}"))?,
        );
    if let Some(dt) = dt {
        ensemble = ensemble
            .with_batch_dt(*dt)
            .map_err(|e| anyhow::anyhow!("--dt: {e}"))?;
    }
    if let Some(dt) = mujoco_dt {
        ensemble = ensemble
            .with_mujoco_dt(*dt)
            .map_err(|e| anyhow::anyhow!("--mujoco-dt: {e}"))?;
    }
    if !(rtol.is_finite() && *rtol > 0.0) {
        bail!("--rtol {rtol}: must be finite and positive");
    }
    let eps0 = checked_eps(eps.unwrap_or(b.spec.experiment.epsilon))?;
    let points: Vec<Point> = match sweep {
        None => {
            if !values.is_empty() {
                bail!("--values needs --sweep eps or --sweep rho");
            }
            vec![Point {
                eps: eps0,
                spin_scale: 1.0,
            }]
        }
        Some(_) if values.is_empty() => bail!("--sweep needs --values"),
        Some(SweepKind::Eps) => values
            .iter()
            .map(|e| {
                checked_eps(*e).map(|eps| Point {
                    eps,
                    spin_scale: 1.0,
                })
            })
            .collect::<Result<_>>()?,
        Some(SweepKind::Rho) => {
            if b.spec.rotor.is_empty() && b.spec.abstract_body.is_none() {
                bail!(
                    "--sweep rho scales the rotors' spin, and {} has no rotor",
                    body.display()
                );
            }
            for k in values {
                if !k.is_finite() {
                    bail!("--values {k}: spin scales must be finite");
                }
            }
            values
                .iter()
                .map(|k| Point {
                    eps: eps0,
                    spin_scale: *k,
                })
                .collect()
        }
    };
    let eps_used: Vec<String> = points.iter().map(|p| format!("{:e}", p.eps)).collect();
    let scales: Vec<String> = points.iter().map(|p| format!("{}", p.spin_scale)).collect();
    prov.resolve("epsilon", eps_used.join(","));
    prov.resolve("spin_scale", scales.join(","));
    let opts = SweepOptions {
        ensemble,
        reduced: match integrator {
            IntegratorKind::Dop853 => ReducedChoice::Dop853 { rtol: *rtol },
            IntegratorKind::Fixed => ReducedChoice::Fixed { dt: *dt },
        },
        points,
        keep_samples: !*no_samples,
        resume: *resume,
        paired: *paired,
    };
    if shard.is_some() && *paired {
        bail!(
            "--paired runs are not sharded: run the rapier and the reduced ensembles as two runs"
        );
    }
    if shard.is_some() && *resume {
        bail!("a shard continues its own partial file when started again: it takes no --resume");
    }
    if *mpi && shard.is_some() {
        bail!("--mpi and --shard split a run in two ways: give one");
    }
    if mpi_chunk.is_some() && !*mpi {
        bail!("--mpi-chunk sets the chunks of an MPI run: it needs --mpi");
    }
    Ok(CapturePlan {
        body: b,
        body_path: body.clone(),
        opts,
        out: out.clone(),
        threads: *threads,
        shard: shard.clone(),
    })
}

/// A thread pool of `threads` (all cores if none).
fn pool(threads: Option<usize>) -> Result<rayon::ThreadPool> {
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(t) = threads {
        pool = pool.num_threads(t);
    }
    pool.build().context("thread pool")
}

/// The command line of a shard as the merge will run it again: without `--shard` and
/// `--resume`.
fn without_shard(args: &[String]) -> Vec<String> {
    let mut out = Vec::new();
    let mut skip = false;
    for a in args {
        if skip {
            skip = false;
        } else if a == "--shard" {
            skip = true;
        } else if !(a.starts_with("--shard=") || a == "--resume") {
            out.push(a.clone());
        }
    }
    out
}

fn capture(cli: &Cli, args: &[String], prov: &mut Provenance) -> Result<()> {
    if let Command::Capture {
        mpi: true,
        mpi_chunk,
        ..
    } = &cli.command
    {
        return capture_mpi(cli, prov, *mpi_chunk);
    }
    let plan = capture_plan(cli, prov)?;
    let display = CaptureDisplay::new(cli.quiet);
    let pool = pool(plan.threads)?;
    if let Some(spec) = &plan.shard {
        let shard = overturn::ensemble::shard::Shard::parse(spec, &|v| std::env::var(v).ok())?;
        let body_file = std::fs::canonicalize(&plan.body_path)
            .with_context(|| format!("{}", plan.body_path.display()))?;
        let file = pool
            .install(|| {
                overturn::ensemble::shard::run_shard(
                    &plan.body,
                    &plan.opts,
                    shard,
                    without_shard(args),
                    &body_file,
                    &plan.out,
                    &display,
                )
            })
            .with_context(|| format!("{}", plan.body_path.display()))?;
        if !cli.quiet {
            println!(
                "wrote {} (shard {} of {}: samples {:?} of every point)",
                file.display(),
                shard.index,
                shard.count,
                shard.range(plan.opts.ensemble.samples)
            );
        }
        return Ok(());
    }
    let files = pool
        .install(|| run_sweep(&plan.body, &plan.opts, &plan.out, prov, &display))
        .with_context(|| format!("{}", plan.body_path.display()))?;
    print_capture_files(cli, &files);
    Ok(())
}

/// `capture … --mpi`: every rank sets the run up; rank 0 writes the tables.
#[cfg(feature = "mpi")]
fn capture_mpi(cli: &Cli, prov: &mut Provenance, chunk: Option<usize>) -> Result<()> {
    use mpi::topology::Communicator;
    use overturn::ensemble::distributed::{default_chunk, give_up, run_sweep_mpi};
    // Only the main thread calls MPI (rank 0 computes on a thread of its own, and every rank
    // on rayon's): the standard's level for that is FUNNELED.
    let (universe, level) = mpi::initialize_with_threading(mpi::Threading::Funneled)
        .context("MPI is already initialised")?;
    if level < mpi::Threading::Funneled {
        bail!("this MPI gives thread level {level:?}; overturn needs Funneled");
    }
    let world = universe.world();
    let size = world.size() as usize;
    // A binary built against one MPI and launched by another's mpirun sees "rank 0 of 1".
    for var in ["OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE"] {
        if let Some(n) = std::env::var(var)
            .ok()
            .and_then(|v| v.parse::<usize>().ok())
        {
            if n != size {
                bail!("{var} = {n} but MPI sees {size} rank(s): the launcher is not the MPI this overturn was built against");
            }
        }
    }
    let plan = match capture_plan(cli, prov) {
        Ok(p) => p,
        Err(e) => {
            give_up(&world, &format!("{e:#}"));
            return Err(e);
        }
    };
    let chunk = chunk.unwrap_or_else(|| default_chunk(plan.opts.ensemble.samples, size));
    prov.resolve(
        "split",
        format!("MPI, {size} ranks, chunks of {chunk} samples"),
    );
    let quiet = cli.quiet || world.rank() != 0;
    let display = CaptureDisplay::new(quiet);
    let files = run_sweep_mpi(
        &world,
        &plan.body,
        &plan.opts,
        &plan.out,
        prov,
        &display,
        chunk,
        plan.threads,
    )
    .with_context(|| format!("{}", plan.body_path.display()))?;
    if let Some(files) = files {
        print_capture_files(cli, &files);
    }
    Ok(())
}

#[cfg(not(feature = "mpi"))]
fn capture_mpi(_: &Cli, _: &mut Provenance, _: Option<usize>) -> Result<()> {
    bail!("--mpi: this overturn was built without MPI; build it with `cargo build --release --features mpi` (Open MPI or MPICH and libclang needed)")
}

/// "wrote …" for the files of a capture run.
fn print_capture_files(cli: &Cli, files: &overturn::ensemble::sweep::SweepFiles) {
    if !cli.quiet {
        if let Some(p) = &files.paired {
            println!("wrote {}", p.display());
        }
        match &files.samples {
            Some(p) => println!("wrote {} and {}", p.display(), files.summary.display()),
            None => println!("wrote {}", files.summary.display()),
        }
    }
}

/// `overturn merge`: the shards' command line parsed again sets the run up, as `capture` (or
/// `overturn-times`) did.
fn merge(cli: &Cli, _prov: &mut Provenance) -> Result<()> {
    use overturn::ensemble::shard::ShardKind;
    let Command::Merge { shards, out } = &cli.command else {
        unreachable!("dispatched on the variant")
    };
    let files = overturn::ensemble::shard::shard_files(shards)?;
    let header = overturn::ensemble::shard::ShardHeader::read(&files[0])?;
    let (run_cli, settings) = parse(&header.command).map_err(|e| {
        anyhow::anyhow!(
            "{}: its command line does not parse: {e}",
            files[0].display()
        )
    })?;
    let kind = header.kind();
    let matching = matches!(
        (&run_cli.command, kind),
        (Command::Capture { .. }, Some(ShardKind::Capture))
            | (
                Command::OverturnTimes { .. },
                Some(ShardKind::OverturnTimes)
            )
    );
    if !matching {
        bail!(
            "{}: its command line is not that of a {:?} shard",
            files[0].display(),
            header.format
        );
    }
    let mut prov = Provenance::new(header.command.join(" "), settings);
    let again = || {
        format!(
            "setting up the run of {} again (run the merge where the shards ran: the body file was {})",
            files[0].display(),
            header.body_file
        )
    };
    if kind == Some(ShardKind::OverturnTimes) {
        let plan = overturn_plan(&run_cli, &mut prov).with_context(again)?;
        let out = out.clone().unwrap_or(plan.out.clone());
        let (written, stats) = pool(plan.threads)?.install(|| {
            overturn::ensemble::shard::merge_overturn(&plan.body, &plan.opts, &files, &out, &prov)
        })?;
        for st in &stats {
            print_overturn_stats(cli, st, plan.opts.samples, None);
        }
        if !cli.quiet {
            println!("{}", wrote(&written));
        }
        return Ok(());
    }
    let plan = capture_plan(&run_cli, &mut prov).with_context(again)?;
    let out = out.clone().unwrap_or(plan.out.clone());
    let display = CaptureDisplay::new(cli.quiet);
    let written = pool(plan.threads)?.install(|| {
        overturn::ensemble::shard::merge(&plan.body, &plan.opts, &files, &out, &prov, &display)
    })?;
    print_capture_files(cli, &written);
    Ok(())
}

fn sampling_study(cli: &Cli, prov: &mut Provenance) -> Result<()> {
    let Command::SamplingStudy {
        bodies,
        eps,
        min_log2,
        max_log2,
        replicas,
        random_replicas,
        seed,
        delta,
        threads,
        resume,
        out,
    } = &cli.command
    else {
        unreachable!("dispatched on the variant")
    };
    if *threads == Some(0) {
        bail!("--threads 0: need at least one thread");
    }
    let loaded = bodies
        .iter()
        .map(|p| load_body(p, prov))
        .collect::<Result<Vec<Body>>>()?;
    let opts = overturn::ensemble::sampling_study::StudyOptions {
        eps: eps.iter().map(|e| checked_eps(*e)).collect::<Result<_>>()?,
        log2_n: (*min_log2, *max_log2),
        sobol_replicas: *replicas,
        random_replicas: *random_replicas,
        seed: *seed,
        delta: *delta,
        resume: *resume,
    };
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(t) = threads {
        pool = pool.num_threads(*t);
    }
    let pool = pool.build().context("thread pool")?;
    let display = progress::StudyDisplay::new(cli.quiet);
    let (table, rows) = pool.install(|| {
        overturn::ensemble::sampling_study::sampling_study(&loaded, &opts, out, prov, &display)
    })?;
    display.finish();
    let figure = overturn::report::draw::draw_sampling_gain(&rows, out)?;
    if !cli.quiet {
        for r in rows.iter().filter(|r| r.n == 4096) {
            println!(
                "{} (Case {}{}), ε = {:e}, n = 4096: var random {:.3e} (binomial {:.3e}), sobol {:.3e}: gain {:.1} [{:.1}, {:.1}]",
                r.body,
                r.case,
                if r.k > 0 { format!(", k = {}", r.k) } else { String::new() },
                r.epsilon,
                r.var_random,
                r.var_binomial,
                r.var_sobol,
                r.gain,
                r.gain_lo,
                r.gain_hi
            );
        }
        println!("wrote {} and {}", table.display(), figure.display());
    }
    Ok(())
}

/// `overturn evidence`: the capture runs of the plan (skipping the finished, resuming the
/// interrupted), then the evidence table and figure.
fn evidence(cli: &Cli, prov: &mut Provenance) -> Result<()> {
    use overturn::report::evidence::{self as ev, State};
    let Command::Evidence {
        quick,
        full_dt,
        threads,
        commands,
        entries,
        samples,
        large,
        replicas,
        out,
        bodies,
    } = &cli.command
    else {
        unreachable!("dispatched on the variant")
    };
    overturn::full::FullOptions::default()
        .with_dt(*full_dt)
        .map_err(|e| anyhow::anyhow!("--full-dt: {e}"))?;
    if *threads == Some(0) {
        bail!("--threads 0: need at least one thread");
    }
    let mut plan = if entries.is_empty() {
        ev::plan(*quick)
    } else {
        entries
            .iter()
            .map(|spec| {
                let (body, eps) = spec
                    .split_once('@')
                    .ok_or_else(|| anyhow::anyhow!("--entry {spec}: give BODY@EPS"))?;
                let e: f64 = eps
                    .parse()
                    .map_err(|_| anyhow::anyhow!("--entry {spec}: {eps:?} is not a number"))?;
                checked_eps(e).with_context(|| format!("--entry {spec}"))?;
                let file = bodies.join(format!("{body}.toml"));
                if !file.is_file() {
                    bail!("--entry {spec}: no body file {}", file.display());
                }
                Ok(ev::Entry {
                    body: body.to_owned(),
                    eps: eps.to_owned(),
                    samples: 512,
                    large: ev::LARGE,
                    replicas: ev::REPLICAS,
                })
            })
            .collect::<Result<Vec<_>>>()?
    };
    for e in &mut plan {
        if let Some(n) = samples {
            e.samples = *n;
        }
        if let Some(n) = large {
            e.large = *n;
        }
        if e.large < e.samples {
            bail!(
                "{}@{}: the large reduced run ({}) must hold the {} paired starts",
                e.body,
                e.eps,
                e.large,
                e.samples
            );
        }
        if let Some(r) = replicas {
            e.replicas = *r;
        }
    }
    let label = |st: State| match st {
        State::Done => "done",
        State::Interrupted => "interrupted: continues with --resume",
        State::Fresh => "to run",
    };
    if *commands {
        for e in &plan {
            for run in ev::Run::ALL {
                let args = ev::capture_args(e, run, out, bodies, *full_dt, *threads);
                let st = ev::state(
                    &args,
                    &ev::run_dir(out, run, e),
                    &e.body,
                    run.keeps_samples(),
                );
                println!("# {}\n{}", label(st), args.join(" "));
            }
        }
        return Ok(());
    }
    struct Steps {
        quiet: bool,
        clock: std::time::Instant,
    }
    impl ev::EvidenceObserver for Steps {
        fn step(&self, i: usize, n: usize, line: &str, st: State) {
            if !self.quiet {
                eprintln!(
                    "[{}/{n}, {:.0} s] {}: {line}",
                    i + 1,
                    self.clock.elapsed().as_secs_f64(),
                    match st {
                        State::Done => "done",
                        State::Interrupted => "resuming",
                        State::Fresh => "running",
                    }
                );
            }
        }
    }
    let steps = Steps {
        quiet: cli.quiet,
        clock: std::time::Instant::now(),
    };
    let rows = ev::run(
        &plan,
        out,
        bodies,
        *full_dt,
        *threads,
        &mut run_line,
        &steps,
    )?;
    let table = overturn::ensemble::evidence::write_table(&rows, out, prov)?;
    let figure = overturn::report::draw::draw_evidence(&rows, out)?;
    ev::write_readme(&plan, out, bodies, *full_dt, &prov.command_line)?;
    if !cli.quiet {
        for r in &rows {
            println!(
                "{} (Case {}{}), ε = {:e}, N = {}: rapier {:.4} [{:.4}, {:.4}] (control variate {:.4} [{:.4}, {:.4}]), reduced {:.4} [{:.4}, {:.4}] (N = {}), formula {:.4} (disc {:.4}); same final domain {}/{}, McNemar p = {:.3} ({} vs {}); τ offset rapier {:+.2} ± {:.2} ε, reduced {:+.2} ± {:.2} ε",
                r.body,
                r.case,
                if r.k > 0 { format!(", k = {}", r.k) } else { String::new() },
                r.epsilon,
                r.n,
                r.p12_rapier,
                r.p12_rapier_lo,
                r.p12_rapier_hi,
                r.p12_rapier_cv,
                r.p12_rapier_cv_lo,
                r.p12_rapier_cv_hi,
                r.p12_reduced_large,
                r.p12_reduced_large_lo,
                r.p12_reduced_large_hi,
                r.n_large,
                r.p12_theory,
                r.p12_theory_disc,
                r.same_final,
                r.pairs,
                r.mcnemar_p,
                r.only_rapier_d2,
                r.only_reduced_d2,
                r.offset_rapier,
                r.offset_rapier_se,
                r.offset_reduced,
                r.offset_reduced_se
            );
        }
        println!("wrote {} and {}", table.display(), figure.display());
    }
    Ok(())
}

fn convergence(cli: &Cli, prov: &mut Provenance) -> Result<()> {
    use overturn::report::convergence as cv;
    use overturn::report::evidence::State;
    let Command::Convergence {
        quick,
        threads,
        commands,
        tables_only,
        out,
        bodies,
    } = &cli.command
    else {
        unreachable!("dispatched on the variant")
    };
    if *threads == Some(0) {
        bail!("--threads 0: need at least one thread");
    }
    let plan = cv::plan(*quick);
    if *commands {
        for p in &plan {
            let args = cv::capture_args(p, out, bodies, *threads);
            let st = overturn::report::evidence::state(&args, &cv::run_dir(out, p), &p.body, false);
            let label = match st {
                State::Done => "done",
                State::Interrupted | State::Fresh => "to run",
            };
            println!("# {label}\n{}", args.join(" "));
        }
        return Ok(());
    }
    let write = |t: &cv::Tables| cv::write(t, &plan, out, bodies, prov).map(|_| ());
    let t = if *tables_only {
        let t = cv::tables(&plan, out, bodies)?;
        write(&t)?;
        t
    } else {
        struct Steps {
            quiet: bool,
            clock: std::time::Instant,
        }
        impl cv::ConvergenceObserver for Steps {
            fn step(&self, i: usize, n: usize, line: &str, st: State) {
                if !self.quiet {
                    eprintln!(
                        "[{}/{n}, {:.0} s] {}: {line}",
                        i + 1,
                        self.clock.elapsed().as_secs_f64(),
                        if st == State::Done { "done" } else { "running" }
                    );
                }
            }
        }
        let steps = Steps {
            quiet: cli.quiet,
            clock: std::time::Instant::now(),
        };
        cv::run(
            &plan,
            out,
            bodies,
            *threads,
            &mut run_line,
            &mut |t: &cv::Tables| write(t),
            &steps,
        )?
    };
    if !cli.quiet {
        for f in &t.fits {
            let opt = |x: Option<f64>| x.map_or("-".to_owned(), |v| format!("{v:.3}"));
            println!(
                "{} (Case {}{}), δ = {}, {}: {} of {} points fitted, exponent {} [{}, {}], χ²/ν {}; ε·(a + b ln(1/ε)) law: b = {} [{}, {}], χ²/ν {}; |d| = 0.01 at ε = {}, 0.001 at {}{}",
                f.body,
                f.case,
                if f.k > 0 { format!(", k = {}", f.k) } else { String::new() },
                f.delta,
                f.quantity,
                f.fitted,
                f.measured,
                opt(f.exponent),
                opt(f.exponent_lo),
                opt(f.exponent_hi),
                opt(f.chi2_dof),
                opt(f.log_law_b),
                opt(f.log_law_b_lo),
                opt(f.log_law_b_hi),
                opt(f.log_law_chi2_dof),
                f.eps_at_1e2.map_or("-".to_owned(), |v| format!("{v:.2e}")),
                f.eps_at_1e3.map_or("-".to_owned(), |v| format!("{v:.2e}")),
                f.bound.map_or(String::new(), |b| format!(
                    "; unresolved below: |d| < {b:.2e} at ε = {:e}",
                    f.bound_eps.unwrap_or(f64::NAN)
                ))
            );
        }
        println!(
            "wrote {} rows to {}",
            t.rows.len(),
            out.join("convergence.csv").display()
        );
    }
    Ok(())
}

/// Runs every step of the paper pipeline in this process, then writes `OUT/README.md`.
fn paper(out: &Path, bodies: &Path, quick: bool, quiet: bool) -> Result<()> {
    let n = overturn::report::paper::steps(quick).len();
    let bar = Progress::new(n as u64, quiet, "steps", "paper").without_tenths();
    let clock = std::time::Instant::now();
    let steps = overturn::report::paper::run(out, bodies, quick, &mut run_line, &bar)?;
    bar.finish();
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

/// The itinerary (docs/crossings.md, C9 and C15), when it says more than the paper's single
/// crossing: several crossings, or a crossing in a direction the paper does not treat.
fn print_itinerary(it: &overturn::theory::itinerary::Itinerary, paper_covers: bool) {
    use overturn::rigid::Domain;
    if it.roots.is_empty() || (it.roots.len() == 1 && paper_covers) {
        return;
    }
    for (i, r) in it.roots.iter().enumerate() {
        println!(
            "crossing {} of {} at τ = {:.9}: Θ = {:.9} ({}), ρ = {:.9}, 2ρ/|Θ| = {:.6}",
            i + 1,
            it.roots.len(),
            r.tau,
            r.theta,
            if r.theta > 0.0 {
                "D2, D3 grow: D1, D4 leave"
            } else {
                "D2, D3 shrink: D2, D3 leave"
            },
            r.rho,
            2.0 * r.rho / r.theta.abs()
        );
    }
    let finals: Vec<String> = [Domain::D1, Domain::D2, Domain::D3, Domain::D4]
        .into_iter()
        .map(|d| (d, it.final_probability(d)))
        .filter(|(_, p)| *p > 0.0)
        .map(|(d, p)| format!("{d} {p:.6}"))
        .collect();
    let mut counts: Vec<u32> = it.branches.iter().map(|b| b.transitions).collect();
    counts.sort_unstable();
    counts.dedup();
    let transitions: Vec<String> = counts
        .iter()
        .map(|n| format!("{n}: {:.6}", it.transitions_probability(*n)))
        .collect();
    println!(
        "itinerary from {}: final domain {}; domain changes {}",
        it.start,
        finals.join(", "),
        transitions.join(", ")
    );
}

/// Loads a body file and records it for the provenance sidecars.
fn load_body(path: &Path, prov: &mut Provenance) -> Result<Body> {
    let b = overturn::body::load(path)?;
    prov.record_body(path, &b.name, b.hash);
    Ok(b)
}

/// "wrote A", "wrote A and B", "wrote A, B and C".
fn wrote(files: &[PathBuf]) -> String {
    let names: Vec<String> = files.iter().map(|p| p.display().to_string()).collect();
    match names.split_last() {
        None => "wrote nothing".to_owned(),
        Some((last, [])) => format!("wrote {last}"),
        Some((last, rest)) => format!("wrote {} and {last}", rest.join(", ")),
    }
}

/// ε from the command line: in (0, 1).
fn checked_eps(eps: f64) -> Result<f64> {
    if overturn::body::valid_epsilon(eps) {
        Ok(eps)
    } else {
        bail!("--eps {eps}: ε must lie in (0, 1)")
    }
}

fn print_summary(body: &Body, run: &PredictRun, files: &[PathBuf]) {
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
                    println!("no capture formula of the paper (it covers starts in D1/D4 with Θ* > 0): see the itinerary")
                }
            }
        }
    }
    print_itinerary(
        &run.itinerary,
        run.prediction.crossing.and_then(|c| c.capture).is_some(),
    );
    println!("{}", wrote(files));
}
