//! clap subcommands.

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use overturn::body::Body;
use overturn::experiment::{predict_body, PredictRun};
use overturn::output::write_csv;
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
}

pub fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(&cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

fn run(cli: &Cli) -> Result<()> {
    match &cli.command {
        Command::Predict { body, out } => {
            let b = overturn::body::load(body)?;
            let run = predict_body(&b).with_context(|| format!("{}", body.display()))?;
            let summary_path = out.join(format!("{}_predict.csv", b.name));
            let slow_path = out.join(format!("{}_slow.csv", b.name));
            write_csv(&summary_path, std::slice::from_ref(&run.summary))?;
            write_csv(&slow_path, &run.slow)?;
            if !cli.quiet {
                print_summary(&b, &run, &summary_path, &slow_path);
            }
            Ok(())
        }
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
