//! Output files: CSV tables written atomically (a temporary file in the same directory, then a
//! rename), so that a failed run never leaves a half-written table that looks complete.

use serde::Serialize;
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Writing outputs.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// I/O on an output file.
    #[error("{}: {error}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        error: std::io::Error,
    },
    /// CSV encoding.
    #[error("{}: {error}", path.display())]
    Csv {
        /// The file.
        path: PathBuf,
        /// The CSV error.
        error: csv::Error,
    },
}

impl OutputError {
    /// A stable identifier: `output.io` or `output.csv`.
    pub fn kind(&self) -> &'static str {
        match self {
            OutputError::Io { .. } => "output.io",
            OutputError::Csv { .. } => "output.csv",
        }
    }
}

/// Writes `bytes` to `path` atomically, creating parent directories.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    let io = |error| OutputError::Io {
        path: path.to_path_buf(),
        error,
    };
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        fs::create_dir_all(dir).map_err(io)?;
    }
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(format!(".tmp{}", std::process::id()));
    let tmp = PathBuf::from(tmp);
    let result = (|| {
        let mut f = fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result.map_err(io)
}

/// Serialises `rows` as CSV with a header row and writes them atomically to `path`.
pub fn write_csv<T: Serialize>(path: &Path, rows: &[T]) -> Result<(), OutputError> {
    let csv_err = |error| OutputError::Csv {
        path: path.to_path_buf(),
        error,
    };
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.serialize(r).map_err(csv_err)?;
    }
    let bytes = w.into_inner().map_err(|e| OutputError::Io {
        path: path.to_path_buf(),
        error: e.into_error(),
    })?;
    write_atomic(path, &bytes)
}

/// The unit of a column of any table the commands write, by its name, or `None` for a name this
/// table does not know (the tests check that no written column is unknown).
///
/// M, L and T are the body file's units of mass, length and time (SI when the body file is in
/// SI); ε is a pure number, so the slow time τ = εt is in T as well.
pub fn column_unit(name: &str) -> Option<&'static str> {
    const ANGULAR_MOMENTUM: &str = "M·L²/T";
    const ENERGY: &str = "M·L²/T²";
    const SLOW_TIME: &str = "T (slow time τ = εt)";
    const RELATIVE: &str = "dimensionless (relative)";
    const PROBABILITY: &str = "dimensionless (probability)";
    const COUNT: &str = "count";
    const LABEL: &str = "label";
    Some(match name {
        "t" | "t_end" => "T",
        "tau"
        | "tau_final"
        | "tau_first"
        | "tau_first_crossing"
        | "tau_first_mean"
        | "tau_first_sd"
        | "tau_measured"
        | "tau_star"
        | "tau_star_predicted"
        | "full_tau_first_crossing"
        | "reduced_tau_first_crossing"
        | "mean_offset"
        | "sd_offset"
        | "se_offset"
        | "horizon"
        | "mean_abs_dtau_first" => SLOW_TIME,
        "g1" | "g2" | "g3" | "g_norm" | "L" | "L0" | "full_g1" | "full_g2" | "full_g3"
        | "reduced_g1" | "reduced_g2" | "reduced_g3" | "richardson_g1" | "richardson_g2"
        | "richardson_g3" | "lw1" | "lw2" | "lw3" | "i0" | "action" | "action_final" | "s"
        | "s0" | "s_tilde" => ANGULAR_MOMENTUM,
        "theta" | "rho" | "theta_star" | "rho_star" => "M·L²/T² (Θ = ½ dS/dτ, ρ = f₂G)",
        "h0" | "e" | "kinetic" => ENERGY,
        "a" | "b" | "c" => "M·L²",
        "f1" | "f2" | "f3" => "1/T",
        "l" | "l0" => "rad",
        "delta" => "rad in l, M·L²/T in L (radius of the start disc in the (l, L) plane)",
        "dt" => "T",
        "step" | "step_or_rtol" => "T for a fixed step, dimensionless for a relative tolerance",
        "track_position" | "max_track_position" => "L",
        "diff"
        | "richardson_diff"
        | "max_diff"
        | "max_diff_before_crossing"
        | "richardson_max_diff_before_crossing"
        | "max_g_drift"
        | "max_lw_drift"
        | "full_max_lw_drift"
        | "lw_drift"
        | "track_spin"
        | "max_track_spin" => RELATIVE,
        "p_into_d2"
        | "p_into_d3"
        | "p12_predicted"
        | "p12_measured"
        | "p12_lo"
        | "p12_hi"
        | "p12_predicted_disc"
        | "p13_predicted"
        | "p13_measured"
        | "p13_lo"
        | "p13_hi"
        | "p12_first"
        | "p12_second"
        | "same_final_fraction"
        | "same_final_lo"
        | "same_final_hi" => PROBABILITY,
        "p12_z" | "p12_z_disc" | "p13_z" => "dimensionless (standard errors)",
        "epsilon"
        | "spin_scale"
        | "two_rho_over_theta"
        | "two_rho_over_theta_sd"
        | "observed_order" => "dimensionless",
        "n" | "n_failed" | "n_multiple" | "n_other" | "steps" | "transitions" | "index" | "k"
        | "same_final" | "same_first" | "substeps" | "segment" => COUNT,
        "body"
        | "engine"
        | "integrator"
        | "case"
        | "domain"
        | "start_domain"
        | "final_domain"
        | "first_into"
        | "first_crossing_into"
        | "full_first_into"
        | "reduced_first_into"
        | "full_final_domain"
        | "reduced_final_domain"
        | "from"
        | "to"
        | "into"
        | "failure"
        | "verdict"
        | "full_domain"
        | "reduced_domain"
        | "quantity" => LABEL,
        "seed" => "label (the random seed)",
        "at_dt" | "at_dt_2" | "at_dt_4" | "richardson" => "the unit of the row's quantity",
        "wall_seconds" | "rapier_seconds" => "s (wall clock)",
        _ => return None,
    })
}
