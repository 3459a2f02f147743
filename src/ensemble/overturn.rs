//! Overturn times: starts of the disc integrated by the reduced model until their first
//! separatrix crossing, the measured τ against each start's own predicted τ*.

use super::starts::{DiscStarts, Sampling};
use super::stats::MeanSpread;
use super::EnsembleError;
use crate::body::Body;
use crate::geometry::MassModel;
use crate::output::{OutputError, Provenance};
use crate::reduced::{run, Integrator, Liouville, RunOptions};
use crate::rigid::Domain;
use crate::theory::adiabatic::predict;
use std::path::{Path, PathBuf};

/// One start of an overturn-time ensemble.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct OverturnSample {
    /// ε of the run.
    pub epsilon: f64,
    /// Sample index.
    pub index: u64,
    /// Initial l.
    pub l0: f64,
    /// Initial L.
    #[serde(rename = "L0")]
    pub big_l0: f64,
    /// Predicted τ* for this start.
    pub tau_star: f64,
    /// Measured τ of the first transition.
    pub tau_measured: f64,
    /// Domain entered.
    pub into: Domain,
}

/// Summary of an overturn-time ensemble.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct OverturnStats {
    /// ε.
    pub epsilon: f64,
    /// Samples that crossed (and had a predicted crossing).
    pub n: usize,
    /// Mean of τ_measured − τ*.
    pub mean_offset: f64,
    /// Standard deviation of τ_measured − τ*.
    pub sd_offset: f64,
    /// Standard error of the mean.
    pub se_offset: f64,
}

/// The overturn times of `n` starts of the disc of radius `delta` around the body's initial
/// point (in the (l, L) plane, seeded by (seed, index)), each integrated by `integrator` until
/// its first transition, against each start's predicted τ*. Starts without a predicted or
/// measured crossing in [0, K] are left out (and counted by the caller from `n`).
pub fn overturn_times(
    body: &Body,
    eps: f64,
    n: usize,
    delta: f64,
    seed: u64,
    integrator: Integrator,
) -> Result<(Vec<OverturnSample>, OverturnStats), EnsembleError> {
    let model = MassModel::new(body)?;
    let liouville = Liouville::new(&model, eps)?;
    let start = predict(&model, &body.initial_g())?.start;
    let starts = DiscStarts::new(
        body,
        model.sample(0.0)?.moments,
        start,
        seed,
        delta,
        Sampling::Random,
    );
    let opts = RunOptions {
        t_end: model.horizon() / eps,
        rows: None,
        stop_at_first_crossing: true,
        integrator,
    };
    let mut out = Vec::with_capacity(n);
    let mut offset = MeanSpread::default();
    for index in 0..n as u64 {
        let st = starts.start(index)?;
        let Some(c) = predict(&model, &st.g0)?.crossing else {
            continue;
        };
        let r = run(&liouville, &st.g0, &opts)?;
        if let Some(tr) = r.first_crossing() {
            offset.push(tr.tau - c.tau_star);
            out.push(OverturnSample {
                epsilon: eps,
                index,
                l0: st.l0,
                big_l0: st.big_l0,
                tau_star: c.tau_star,
                tau_measured: tr.tau,
                into: tr.to,
            });
        }
    }
    if out.len() < 2 {
        return Err(EnsembleError::TooFewCrossings {
            crossed: out.len(),
            n,
        });
    }
    let stats = OverturnStats {
        epsilon: eps,
        n: out.len(),
        mean_offset: offset.mean(),
        sd_offset: offset.sd(),
        se_offset: offset.se(),
    };
    Ok((out, stats))
}

/// Writes `<body>_overturn_samples.csv` and `<body>_overturn_summary.csv` into `out`.
pub fn write_tables(
    body: &str,
    samples: &[OverturnSample],
    stats: &[OverturnStats],
    out: &Path,
    prov: &Provenance,
) -> Result<[PathBuf; 2], OutputError> {
    let p1 = out.join(format!("{body}_overturn_samples.csv"));
    let p2 = out.join(format!("{body}_overturn_summary.csv"));
    prov.write_table(&p1, samples)?;
    prov.write_table(&p2, stats)?;
    Ok([p1, p2])
}

/// The unit of every column of the overturn-time tables.
mod columns {
    use super::{OverturnSample, OverturnStats};
    use crate::output::units::*;

    impl crate::output::Row for OverturnSample {
        const UNITS: &'static [(&'static str, &'static str)] = &[
            ("epsilon", DIMENSIONLESS),
            ("index", COUNT),
            ("l0", ANGLE),
            ("L0", ANGULAR_MOMENTUM),
            ("tau_star", SLOW_TIME),
            ("tau_measured", SLOW_TIME),
            ("into", LABEL),
        ];
    }

    impl crate::output::Row for OverturnStats {
        const UNITS: &'static [(&'static str, &'static str)] = &[
            ("epsilon", DIMENSIONLESS),
            ("n", COUNT),
            ("mean_offset", SLOW_TIME),
            ("sd_offset", SLOW_TIME),
            ("se_offset", SLOW_TIME),
        ];
    }
}
