//! `figures`: every figure of a results folder, drawn from its tables.

use super::RunError;
use std::path::PathBuf;

/// The figures of a results folder.
#[derive(Debug, Clone, PartialEq)]
pub struct Figures {
    /// The results folder (as `paper` writes it).
    pub results: PathBuf,
    /// The folder of the shipped bodies (for the moments of inertia at each τ).
    pub bodies: PathBuf,
    /// The two ε of the spin sweeps the sawtooth shows, as the folders are named.
    pub rho_eps: Vec<String>,
}

/// The figures drawn.
#[derive(Debug)]
pub struct FiguresOutcome {
    /// The PNG files (each with an SVG beside it).
    pub files: Vec<PathBuf>,
}

impl Figures {
    /// Draws every figure into `results/figures`.
    pub fn execute(&self) -> Result<FiguresOutcome, RunError> {
        if self.rho_eps.len() != 2 {
            return Err(super::bad(
                "rho_eps",
                self.rho_eps.join(","),
                "give two values of ε",
            ));
        }
        let files = crate::report::draw::draw_all(&self.results, &self.bodies, &self.rho_eps)?;
        Ok(FiguresOutcome { files })
    }
}

impl std::fmt::Display for FiguresOutcome {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        for p in &self.files {
            writeln!(f, "wrote {} (and .svg)", p.display())?;
        }
        Ok(())
    }
}
