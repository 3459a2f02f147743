//! An ensemble exported for running elsewhere (the Python baselines of `benches/baselines`):
//! the reduced model's slow table and the starts of the disc.

use crate::body::Body;
use crate::ensemble::starts::{DiscStarts, Sampling};
use crate::ensemble::EnsembleError;
use crate::mass_geometry::MassModel;
use crate::output::Provenance;
use crate::reduced::SlowTable;
use std::path::{Path, PathBuf};

/// One node of the slow table: within a segment the nodes are uniform and the table is the
/// 4-point Lagrange cubic through them.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TableNode {
    /// Segment index.
    pub segment: usize,
    /// Slow time.
    pub tau: f64,
    /// A.
    pub a: f64,
    /// B.
    pub b: f64,
    /// C.
    pub c: f64,
    /// f1.
    pub f1: f64,
    /// f2.
    pub f2: f64,
    /// f3.
    pub f3: f64,
}

/// One start of the disc, G in principal axes.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StartRow {
    /// Sample index.
    pub index: u64,
    /// G1.
    pub g1: f64,
    /// G2.
    pub g2: f64,
    /// G3.
    pub g3: f64,
}

/// Writes `<body>_table.csv` (the slow table's nodes) and `<body>_starts.csv` (the first
/// `samples` starts of the disc of radius `delta` under `seed`) into `out`.
pub fn write_tables(
    body: &Body,
    samples: usize,
    seed: u64,
    delta: f64,
    out: &Path,
    prov: &Provenance,
) -> Result<[PathBuf; 2], EnsembleError> {
    let model = MassModel::new(body)?;
    let table = SlowTable::new(&model)?;
    let nodes: Vec<TableNode> = table
        .nodes()
        .into_iter()
        .map(|(segment, tau, r)| TableNode {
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
    let disc = DiscStarts::of_model(body, &model, seed, delta, Sampling::Random)?;
    let starts = (0..samples as u64)
        .map(|i| {
            disc.start(i).map(|s| StartRow {
                index: i,
                g1: s.g0.x,
                g2: s.g0.y,
                g3: s.g0.z,
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    let p1 = out.join(format!("{}_table.csv", body.name));
    let p2 = out.join(format!("{}_starts.csv", body.name));
    prov.write_table(&p1, &nodes)?;
    prov.write_table(&p2, &starts)?;
    Ok([p1, p2])
}

/// The unit of every column of the exported tables.
mod columns {
    use super::{StartRow, TableNode};
    use crate::output::units::*;

    impl crate::output::Row for TableNode {
        const UNITS: &'static [(&'static str, &'static str)] = &[
            ("segment", COUNT),
            ("tau", SLOW_TIME),
            ("a", MOMENT_OF_INERTIA),
            ("b", MOMENT_OF_INERTIA),
            ("c", MOMENT_OF_INERTIA),
            ("f1", RATE),
            ("f2", RATE),
            ("f3", RATE),
        ];
    }
    impl crate::output::Row for StartRow {
        const UNITS: &'static [(&'static str, &'static str)] = &[
            ("index", COUNT),
            ("g1", ANGULAR_MOMENTUM),
            ("g2", ANGULAR_MOMENTUM),
            ("g3", ANGULAR_MOMENTUM),
        ];
    }
}
