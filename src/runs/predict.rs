//! `predict`: the adiabatic prediction for the body's initial point and its tables.

use super::{load_body, wrote, RunError};
use crate::experiment::{predict_body, PredictRun};
use crate::output::Provenance;
use std::path::PathBuf;

/// The prediction of a body file, written into `out`.
#[derive(Debug, Clone, PartialEq)]
pub struct Predict {
    /// The body file.
    pub body: PathBuf,
    /// The output folder.
    pub out: PathBuf,
}

/// The prediction and the files written.
#[derive(Debug)]
pub struct PredictOutcome {
    /// The prediction with its tables.
    pub run: PredictRun,
    /// The files written.
    pub files: Vec<PathBuf>,
}

impl Predict {
    /// Predicts and writes `<body>_predict.csv`, `<body>_slow.csv` and
    /// `<body>_predict_itinerary.csv`.
    pub fn execute(&self, prov: &mut Provenance) -> Result<PredictOutcome, RunError> {
        let b = load_body(&self.body, prov)?;
        prov.resolve("epsilon", b.spec.experiment.epsilon);
        let run = predict_body(&b).map_err(|e| RunError::at(&self.body, e))?;
        let files = run.write_tables(&self.out, prov)?.to_vec();
        Ok(PredictOutcome { run, files })
    }
}

impl std::fmt::Display for PredictOutcome {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.run)?;
        writeln!(f, "{}", wrote(&self.files))
    }
}
