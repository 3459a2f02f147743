//! The step study (`overturn step-study`, `src/studies/steps/`): its rows pair the batched
//! engine with DOP853 start by start, a step that agrees passes, a resumed study keeps its
//! cells, and the largest passing step is the largest one below every failure.

use overturn::output::Provenance;
use overturn::studies::steps::{largest_passing, measure_steps, StepRow, StepStudyOptions};
use std::sync::atomic::{AtomicUsize, Ordering};

mod common;

/// Counts what the study reports.
#[derive(Default)]
struct Counting {
    started: AtomicUsize,
    kept: AtomicUsize,
}

impl overturn::studies::CellObserver for Counting {
    fn start(&self, _: &str, _: usize) {
        self.started.fetch_add(1, Ordering::Relaxed);
    }
    fn progress(&self, _: usize) {}
    fn kept(&self, _: &str) {
        self.kept.fetch_add(1, Ordering::Relaxed);
    }
}

fn small() -> StepStudyOptions {
    StepStudyOptions {
        eps: vec![4e-3],
        steps: vec![0.02, 0.2],
        samples: 256,
        replicas: 4,
        seed: 3,
        ..StepStudyOptions::default()
    }
}

/// At the old default step 2e-2·C/|G| and at 0.2·C/|G| every one of 256 starts keeps DOP853's
/// final domain and first transition on rotor_case1 at ε = 4e-3 (measured: all of 4096 at ε =
/// 2e-3 and 5e-4 up to 0.2), and the row's counts are those of the two capture ensembles
/// compared directly; run again with `resume`, the cell is kept and nothing runs.
#[test]
fn a_step_that_agrees_passes_and_a_resumed_study_keeps_its_cells() {
    use overturn::ensemble::{measure, Engine, EnsembleOptions, Sampling};
    let body = common::shipped("rotor_case1.toml");
    let dir = tempfile::tempdir().unwrap();
    let prov = Provenance::default();
    let opts = small();
    let seen = Counting::default();
    let (_, rows) =
        measure_steps(std::slice::from_ref(&body), &opts, dir.path(), &prov, &seen).unwrap();
    assert_eq!(rows.len(), 2);
    assert_eq!(seen.started.load(Ordering::Relaxed), 3);
    for r in &rows {
        assert_eq!((r.compared, r.left_out), (256, 0), "{r}");
        assert_eq!(r.same_final, 256, "{r}");
        assert_eq!(r.same_first, 256, "{r}");
        assert!(r.passes, "{r}");
        assert_eq!(r.change_over_se, 0.0);
    }
    // The batched run at 0.2·C/|G| by the ensemble API directly: the same fraction.
    let ens = EnsembleOptions::default()
        .with_samples(256)
        .unwrap()
        .with_seed(3)
        .with_eps(4e-3)
        .unwrap()
        .with_sampling(Sampling::sobol(4).unwrap())
        .with_engine(Engine::Batch)
        .with_batch_dt(rows[1].dt)
        .unwrap();
    let (_, summary) = measure(&body, &ens, &|_| {}).unwrap();
    assert_eq!(summary.p12_measured, rows[1].p12_batch);
    // Resumed: kept, nothing started.
    let again = Counting::default();
    let resumed = StepStudyOptions {
        resume: true,
        ..small()
    };
    let (_, kept) = measure_steps(
        std::slice::from_ref(&body),
        &resumed,
        dir.path(),
        &prov,
        &again,
    )
    .unwrap();
    assert_eq!(kept, rows);
    assert_eq!(again.started.load(Ordering::Relaxed), 0);
    assert_eq!(again.kept.load(Ordering::Relaxed), 1);
}

/// A step list that is not ascending, or beyond 0.5·C/|G|, is refused naming `steps`.
#[test]
fn a_bad_step_list_is_refused() {
    let body = common::shipped("rotor_case1.toml");
    let dir = tempfile::tempdir().unwrap();
    for steps in [vec![0.2, 0.1], vec![0.1, 0.6], vec![]] {
        let opts = StepStudyOptions { steps, ..small() };
        let e = measure_steps(
            std::slice::from_ref(&body),
            &opts,
            dir.path(),
            &Provenance::default(),
            &Counting::default(),
        )
        .unwrap_err();
        assert!(e.to_string().contains("steps"), "{e}");
    }
}

fn row(body: &str, step: f64, passes: bool) -> StepRow {
    StepRow {
        body: body.into(),
        case: "I".into(),
        k: 0,
        epsilon: 1e-3,
        step_fraction: step,
        dt: step,
        samples: 1,
        seed: 1,
        delta: 0.05,
        replicas: 16,
        rtol: 1e-12,
        compared: 1,
        left_out: 0,
        same_final: 1,
        same_final_fraction: 1.0,
        same_final_lo: 0.0,
        same_final_hi: 1.0,
        same_first: 1,
        p12_reference: 0.5,
        p12_batch: 0.5,
        p12_se: 0.1,
        p13_reference: 0.5,
        p13_batch: 0.5,
        p13_se: 0.1,
        change_over_se: 0.0,
        mean_abs_dtau_first: 0.0,
        max_abs_dtau_first: 0.0,
        passes,
    }
}

/// The largest passing step must pass in every cell, and so must every smaller step.
#[test]
fn the_largest_passing_step_is_below_every_failure() {
    let rows = vec![
        row("a", 0.1, true),
        row("b", 0.1, true),
        row("a", 0.2, true),
        row("b", 0.2, false),
        row("a", 0.3, true),
        row("b", 0.3, true),
    ];
    assert_eq!(largest_passing(&rows), Some(0.1));
    assert_eq!(largest_passing(&rows[..3]), Some(0.2));
    assert_eq!(largest_passing(&[row("a", 0.1, false)]), None);
}
