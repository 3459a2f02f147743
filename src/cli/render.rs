//! Runs written as command lines and read back: the one place that knows how each run of the
//! library ([`Run`]) is spelled with this tool's flags. The studies use it for the provenance
//! sidecars, the READMEs and the shard headers; a line read back gives the same run
//! (tested below for every run the studies make).

use super::args::{FullEngineArg, SchemeArg};
use super::commands::Command;
use overturn::output::{Entries, Provenance};
use overturn::runs::capture::{ReducedKind, StartsChoice};
use overturn::runs::{
    Capture, CommandLine, Compare, Full, FullEngine, OverturnTimes, RapierSettings, Reduced,
    ReducedIntegrator, Run, Split, Sweep,
};
use std::path::Path;

/// This tool's rendering of runs.
pub(crate) struct Lines;

impl CommandLine for Lines {
    fn render(&self, run: &Run) -> Vec<String> {
        let mut w = Words(vec!["overturn".to_owned()]);
        match run {
            Run::Predict(r) => {
                w.word("predict")
                    .path(&r.body)
                    .opt("--out", r.out.display());
            }
            Run::Reduced(r) => reduced(&mut w, r),
            Run::Full(r) => full(&mut w, r),
            Run::Compare(r) => compare(&mut w, r),
            Run::Capture(r) => capture(&mut w, r),
            Run::OverturnTimes(r) => overturn_times(&mut w, r),
            Run::Figures(r) => {
                w.word("figures")
                    .opt("--results", r.results.display())
                    .opt("--bodies", r.bodies.display())
                    .opt("--rho-eps", r.rho_eps.join(","));
            }
        }
        w.0
    }

    fn read(&self, line: &[String]) -> Option<Run> {
        let (cli, _) = super::parse(line).ok()?;
        Some(match &cli.command {
            Command::Predict(a) => Run::Predict(a.run()),
            Command::Reduced(a) => Run::Reduced(a.run()),
            Command::Full(a) => Run::Full(a.run()),
            Command::Compare(a) => Run::Compare(a.run()),
            Command::Capture(a) => Run::Capture(a.run().ok()?),
            Command::OverturnTimes(a) => Run::OverturnTimes(a.run()),
            Command::Figures(a) => Run::Figures(a.run()),
            _ => return None,
        })
    }

    fn provenance(&self, run: &Run) -> Provenance {
        let line = self.render(run);
        let settings = super::parse(&line).map_or(Entries(Vec::new()), |(_, s)| s);
        Provenance::new(line.join(" "), settings)
    }
}

/// A command line being written.
struct Words(Vec<String>);

impl Words {
    /// A word.
    fn word(&mut self, w: &str) -> &mut Self {
        self.0.push(w.to_owned());
        self
    }

    /// A path.
    fn path(&mut self, p: &Path) -> &mut Self {
        self.0.push(p.display().to_string());
        self
    }

    /// A flag with its value.
    fn opt(&mut self, flag: &str, value: impl std::fmt::Display) -> &mut Self {
        self.0.push(flag.to_owned());
        self.0.push(value.to_string());
        self
    }

    /// A flag with its value, when there is one.
    fn some<T: std::fmt::Display>(&mut self, flag: &str, value: Option<T>) -> &mut Self {
        if let Some(v) = value {
            self.opt(flag, v);
        }
        self
    }

    /// A number flag, unless it has its default value.
    fn num_unless(&mut self, flag: &str, value: f64, default: f64) -> &mut Self {
        if value != default {
            self.opt(flag, num(value));
        }
        self
    }

    /// A flag without a value, when `on`.
    fn switch(&mut self, flag: &str, on: bool) -> &mut Self {
        if on {
            self.0.push(flag.to_owned());
        }
        self
    }
}

/// A number as short as it reads back exactly: `4e-3` rather than `0.004`, `20` rather than
/// `2e1`.
fn num(x: f64) -> String {
    let (plain, exp) = (format!("{x}"), format!("{x:e}"));
    if exp.len() < plain.len() {
        exp
    } else {
        plain
    }
}

/// A list of numbers, comma-separated.
fn nums(xs: &[f64]) -> String {
    xs.iter().map(|x| num(*x)).collect::<Vec<_>>().join(",")
}

/// The name of a value of a clap value enum.
fn value_name(v: impl clap::ValueEnum) -> String {
    v.to_possible_value()
        .map_or_else(String::new, |p| p.get_name().to_owned())
}

/// `reduced BODY …`.
fn reduced(w: &mut Words, r: &Reduced) {
    w.word("reduced")
        .path(&r.body)
        .some("--eps", r.eps.map(num));
    match r.integrator {
        ReducedIntegrator::Dop853 { rtol } => {
            w.num_unless("--rtol", rtol, overturn::reduced::DOP853_DEFAULT_RTOL);
        }
        ReducedIntegrator::Fixed { dt, scheme } => {
            w.opt("--integrator", "fixed").some("--dt", dt.map(num));
            if scheme != overturn::reduced::FIXED_DEFAULT_SCHEME {
                w.opt("--scheme", value_name(SchemeArg::from(scheme)));
            }
        }
    }
    if r.rows != overturn::experiment::REDUCED_DEFAULT_SAMPLES {
        w.opt("--rows", r.rows);
    }
    w.opt("--out", r.out.display());
}

/// The rapier flags of `full` and `compare` that differ from their defaults.
fn rapier(w: &mut Words, s: &RapierSettings) {
    let d = RapierSettings::default();
    w.some("--eps", s.eps.map(num))
        .num_unless("--dt", s.dt, d.dt);
    if s.substeps != d.substeps {
        w.opt("--substeps", s.substeps);
    }
    if let Some(g) = s.gyro {
        w.opt("--gyro", value_name(crate::cli::args::GyroArg::from(g)));
    }
    if s.joints != d.joints {
        w.opt(
            "--joints",
            value_name(crate::cli::args::JointsArg::from(s.joints)),
        );
    }
    if s.stabilization != d.stabilization {
        w.opt("--stabilization", s.stabilization);
    }
    w.num_unless("--motor-stiffness", s.motor_stiffness, d.motor_stiffness)
        .num_unless("--motor-damping", s.motor_damping, d.motor_damping)
        .some("--t-end", s.t_end.map(num));
    if s.rows != d.rows {
        w.opt("--rows", s.rows);
    }
}

/// `full BODY …`.
fn full(w: &mut Words, r: &Full) {
    w.word("full").path(&r.body);
    rapier(w, &r.rapier);
    w.switch("--dt-study", r.dt_study);
    if r.engine == FullEngine::Mujoco {
        w.opt("--engine", value_name(FullEngineArg::Mujoco));
    }
    w.num_unless(
        "--mujoco-dt",
        r.mujoco_dt,
        overturn::mujoco::mjcf::DEFAULT_TIMESTEP,
    )
    .opt("--out", r.out.display());
}

/// `compare BODY …`.
fn compare(w: &mut Words, r: &Compare) {
    w.word("compare").path(&r.body);
    rapier(w, &r.rapier);
    w.switch("--richardson", r.richardson)
        .some("--engines", r.engines.as_ref().map(|e| e.join(",")))
        .num_unless(
            "--mujoco-dt",
            r.mujoco_dt,
            overturn::mujoco::mjcf::DEFAULT_TIMESTEP,
        )
        .opt("--out", r.out.display());
}

/// `capture BODY …`.
fn capture(w: &mut Words, r: &Capture) {
    let d = Capture::default();
    w.word("capture")
        .path(&r.body)
        .opt("--samples", r.samples)
        .some("--eps", r.eps.map(num));
    match &r.sweep {
        Some(Sweep::Eps(v)) => {
            w.opt("--sweep", "eps").opt("--values", nums(v));
        }
        Some(Sweep::Rho(v)) => {
            w.opt("--sweep", "rho").opt("--values", nums(v));
        }
        None => {}
    }
    w.opt(
        "--engine",
        value_name(crate::cli::args::EngineArg::from(r.engine)),
    );
    if r.full_dt != d.full_dt || r.engine == overturn::ensemble::Engine::Rapier {
        w.opt("--full-dt", num(r.full_dt));
    }
    match r.starts {
        StartsChoice::Random => {
            w.opt("--sampling", "random");
        }
        StartsChoice::Sobol(replicas) => {
            w.some("--replicas", replicas);
        }
    }
    w.num_unless("--delta", r.delta, d.delta);
    if r.seed != d.seed {
        w.opt("--seed", r.seed);
    }
    if r.integrator == ReducedKind::Fixed {
        w.opt("--integrator", "fixed");
    }
    w.num_unless("--rtol", r.rtol, d.rtol)
        .some("--dt", r.dt.map(num))
        .some("--mujoco-dt", r.mujoco_dt.map(num))
        .some("--threads", r.threads)
        .switch("--no-samples", !r.keep_samples)
        .switch("--resume", r.resume)
        .switch("--paired", r.paired);
    match &r.split {
        Split::Whole => {}
        Split::Shard(s) => {
            w.opt("--shard", s);
        }
        Split::Mpi(chunk) => {
            w.switch("--mpi", true).some("--mpi-chunk", *chunk);
        }
    }
    w.opt("--out", r.out.display());
}

/// `overturn-times BODY …`.
fn overturn_times(w: &mut Words, r: &OverturnTimes) {
    w.word("overturn-times").path(&r.body);
    if !r.eps.is_empty() {
        w.opt("--eps", nums(&r.eps));
    }
    w.opt("--samples", r.samples)
        .num_unless("--delta", r.delta, overturn::ensemble::DEFAULT_DELTA);
    if r.seed != 1 {
        w.opt("--seed", r.seed);
    }
    w.some("--dt", r.dt.map(num))
        .some("--threads", r.threads)
        .some("--shard", r.shard.as_ref())
        .opt("--out", r.out.display());
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    /// Every run a study makes, in both sizes.
    fn study_runs() -> Vec<Run> {
        let (out, bodies) = (Path::new("target/x"), Path::new("bodies"));
        let mut runs: Vec<Run> = Vec::new();
        for quick in [true, false] {
            runs.extend(
                overturn::studies::paper::steps(quick, out, bodies)
                    .into_iter()
                    .map(|s| s.run),
            );
            let entries = overturn::studies::evidence::plan(quick);
            for (r, _) in
                overturn::studies::evidence::runs(&entries, out, bodies, 5e-4, Some(2), &Lines)
            {
                runs.push(r);
            }
            for p in overturn::studies::convergence::plan(quick) {
                runs.push(Run::Capture(overturn::studies::convergence::capture(
                    &p, out, bodies, None,
                )));
            }
        }
        runs
    }

    #[test]
    fn every_run_of_the_studies_reads_back_from_its_command_line_as_itself() {
        let runs = study_runs();
        assert!(runs.len() > 60, "{} runs", runs.len());
        for r in &runs {
            let line = Lines.render(r);
            assert_eq!(Lines.read(&line).as_ref(), Some(r), "{}", line.join(" "));
        }
    }

    #[test]
    fn runs_with_every_setting_changed_read_back_as_themselves() {
        let body = PathBuf::from("bodies/rotor_case1.toml");
        let capture = Capture {
            body: body.clone(),
            samples: 77,
            seed: 9,
            delta: 0.01,
            engine: overturn::ensemble::Engine::Mujoco,
            starts: StartsChoice::Random,
            eps: Some(1.25e-4),
            sweep: Some(Sweep::Rho(vec![0.0, 0.25, 7.75])),
            integrator: ReducedKind::Fixed,
            rtol: 1e-10,
            dt: Some(0.3),
            full_dt: 2.5e-4,
            mujoco_dt: Some(5e-4),
            threads: Some(3),
            keep_samples: false,
            resume: true,
            paired: true,
            split: Split::Mpi(Some(64)),
            out: PathBuf::from("o"),
        };
        let rapier = RapierSettings {
            eps: Some(2e-3),
            dt: 1e-3,
            substeps: 2,
            gyro: Some(overturn::full::Gyro::Rapier),
            joints: overturn::full::Joints::MultibodyMotor,
            stabilization: 1,
            motor_stiffness: 3.0,
            motor_damping: 0.5,
            t_end: Some(12.5),
            rows: 17,
        };
        let runs = [
            Run::Capture(capture.clone()),
            Run::Capture(Capture {
                split: Split::Shard("slurm".into()),
                sweep: Some(Sweep::Eps(vec![4e-3, 1e-3])),
                starts: StartsChoice::Sobol(Some(8)),
                ..capture
            }),
            Run::Full(Full {
                body: body.clone(),
                rapier,
                dt_study: false,
                engine: FullEngine::Mujoco,
                mujoco_dt: 2e-3,
                out: PathBuf::from("o"),
            }),
            Run::Compare(Compare {
                body: body.clone(),
                rapier,
                richardson: true,
                engines: Some(vec!["rapier".into(), "mujoco".into()]),
                mujoco_dt: 2e-3,
                out: PathBuf::from("o"),
            }),
            Run::Reduced(Reduced {
                body: body.clone(),
                eps: Some(3e-3),
                integrator: ReducedIntegrator::Fixed {
                    dt: Some(0.01),
                    scheme: overturn::reduced::Composition::Yoshida4,
                },
                rows: 5,
                out: PathBuf::from("o"),
            }),
            Run::OverturnTimes(OverturnTimes {
                body,
                eps: vec![4e-3, 2e-3],
                samples: 5,
                delta: 0.02,
                seed: 4,
                dt: Some(0.1),
                threads: Some(1),
                shard: Some("1/3".into()),
                out: PathBuf::from("o"),
            }),
        ];
        for r in &runs {
            let line = Lines.render(r);
            assert_eq!(Lines.read(&line).as_ref(), Some(r), "{}", line.join(" "));
        }
    }

    #[test]
    fn old_spellings_read_as_the_current_run() {
        // `--engine full` is the rapier engine's old name: lines of earlier sidecars still
        // read as the run that writes the same tables.
        let words = |s: &str| s.split_whitespace().map(str::to_owned).collect::<Vec<_>>();
        let old = Lines.read(&words(
            "overturn capture -q bodies/symmetric.toml --engine full --eps 1e-3 --samples 512 --sampling sobol --replicas 16 --seed 1 --full-dt 5e-4 --threads 2 --out o",
        ));
        let new = Lines.read(&words(
            "overturn capture bodies/symmetric.toml --samples 512 --eps 1e-3 --engine rapier --full-dt 5e-4 --replicas 16 --out o",
        ));
        assert!(old.is_some() && new.is_some());
        assert!(old.unwrap().same_tables(&new.unwrap()));
    }
}
