//! The starts' samplings against integrals known in closed form: Sobol starts cover the disc
//! uniformly (a smooth function's replicate mean equals its disc average, with a variance far
//! below plain Monte Carlo's), and the replicate Student-t interval covers the area of O(ε)
//! stripes, the shape of a capture indicator, at its nominal 95% rate over many seeds; the
//! Wilson interval of random starts does too.

use overturn::ensemble::stats::replicated;
use overturn::ensemble::{wilson, MeanSpread, Sampling};

/// Replicas of the tests: the default of the tool.
const R: u32 = overturn::ensemble::starts::DEFAULT_REPLICAS;

/// A false failure of a 5-standard-error bound of a t statistic on 15 degrees of freedom has
/// probability 1.6e-4.
const T_BOUND: f64 = 5.0;

/// Seeds of the coverage tests: the coverage count of S independent intervals at rate 0.95 has
/// binomial standard deviation √(S·0.95·0.05) = 4.4 for S = 400.
const SEEDS: u64 = 400;

/// The coverage count may fall 4 binomial standard deviations from 0.95·S (a false failure
/// at 6e-5 per check).
const COVERAGE_SIGMAS: f64 = 4.0;

/// The point of sample `i` in the unit disc around the origin.
fn point(sampling: &Sampling, seed: u64, i: u64) -> (f64, f64) {
    sampling.in_disc(seed, i, 0.0, 0.0, 1.0).unwrap()
}

/// The replicate estimate of the disc average of `f` from R replicas of `n` points each.
fn replicate_mean(
    seed: u64,
    n: usize,
    f: &dyn Fn(f64, f64) -> f64,
) -> overturn::ensemble::Replicated {
    let s = Sampling::sobol(R).unwrap();
    let mut sums = vec![0.0; R as usize];
    for i in 0..(n * R as usize) as u64 {
        let (x, y) = point(&s, seed, i);
        sums[s.group_of(i)] += f(x, y);
    }
    let means: Vec<f64> = sums.iter().map(|s| s / n as f64).collect();
    replicated(&means)
}

#[test]
fn val_sobol_starts_integrate_a_smooth_function_to_its_disc_average() {
    // Over the unit disc: E[x²] = 1/4, E[xy] = 0, E[y⁴] = E[r⁴]·E[sin⁴φ] = (1/3)(3/8) = 1/8.
    let f = |x: f64, y: f64| x * x + 3.0 * x * y + y.powi(4);
    let truth = 0.25 + 0.125;
    let n = 1024;
    let q = replicate_mean(3, n, &f);
    assert!(
        (q.p - truth).abs() < T_BOUND * q.se,
        "replicate mean {} ± {} against {truth}",
        q.p,
        q.se
    );
    // Plain Monte Carlo's standard error for the same R·n points, measured.
    let mut m = MeanSpread::default();
    for i in 0..(n * R as usize) as u64 {
        let (x, y) = point(&Sampling::Random, 3, i);
        m.push(f(x, y));
    }
    let se_random = m.se();
    // For a smooth integrand of the unit square a scrambled net's variance falls like n⁻³
    // against n⁻¹; the polar map's √u at the centre spoils the smoothness, and at n = 1024 the
    // standard error is 103 times below plain Monte Carlo's (measured, printed below). A
    // factor 30 fails only if the points are not a net.
    assert!(
        q.se * 30.0 < se_random,
        "Sobol se {} against random {se_random}",
        q.se
    );
    eprintln!(
        "smooth f: Sobol {} ± {:.2e}, random se {se_random:.2e} (ratio {:.0})",
        q.p,
        q.se,
        se_random / q.se
    );
}

/// ∫ 2√(1 − t²) dt = t√(1 − t²) + asin t: the area of the unit disc's slab below t.
fn slab(t: f64) -> f64 {
    let t = t.clamp(-1.0, 1.0);
    t * (1.0 - t * t).sqrt() + t.asin()
}

/// Straight stripes across the unit disc: the points whose t = x cos α + y sin α has
/// frac(t/w + φ) < q. Their area fraction exactly: the slabs' areas over π.
struct Stripes {
    w: f64,
    q: f64,
    phase: f64,
    alpha: f64,
}

impl Stripes {
    fn contains(&self, x: f64, y: f64) -> bool {
        let t = x * self.alpha.cos() + y * self.alpha.sin();
        (t / self.w + self.phase).rem_euclid(1.0) < self.q
    }

    fn area_fraction(&self) -> f64 {
        let k0 = (-1.0 / self.w + self.phase).floor() as i64 - 1;
        let k1 = (1.0 / self.w + self.phase).ceil() as i64 + 1;
        (k0..=k1)
            .map(|k| {
                let a = (k as f64 - self.phase) * self.w;
                let b = (k as f64 + self.q - self.phase) * self.w;
                slab(b) - slab(a)
            })
            .sum::<f64>()
            / std::f64::consts::PI
    }
}

#[test]
fn val_stripe_area_is_the_sum_of_its_slabs() {
    // The closed form against a fine midpoint rule over the disc in polar coordinates.
    let s = Stripes {
        w: 0.13,
        q: 0.37,
        phase: 0.21,
        alpha: 0.3,
    };
    let (nr, nphi) = (2000, 4000);
    let mut inside = 0.0;
    for i in 0..nr {
        let r = (i as f64 + 0.5) / nr as f64;
        for j in 0..nphi {
            let phi = 2.0 * std::f64::consts::PI * (j as f64 + 0.5) / nphi as f64;
            if s.contains(r * phi.cos(), r * phi.sin()) {
                inside += r;
            }
        }
    }
    let quadrature = inside / (nr as f64 * nphi as f64) * 2.0;
    // The midpoint rule of an indicator errs by ~ the boundary cells' share, 1e-3 here.
    assert!(
        (quadrature - s.area_fraction()).abs() < 2e-3,
        "{quadrature} against {}",
        s.area_fraction()
    );
}

/// The coverage count of SEEDS intervals of `interval(seed)` around the truth.
fn coverage(truth: f64, interval: &dyn Fn(u64) -> (f64, f64)) -> u64 {
    (0..SEEDS)
        .filter(|&seed| {
            let (lo, hi) = interval(seed + 100);
            lo <= truth && truth <= hi
        })
        .count() as u64
}

/// Asserts that `covered` of SEEDS is within COVERAGE_SIGMAS of the nominal 95%.
fn assert_nominal(covered: u64, what: &str) {
    let s = SEEDS as f64;
    let sd = (s * 0.95 * 0.05).sqrt();
    eprintln!("{what}: {covered} of {SEEDS} intervals cover the truth");
    assert!(
        (covered as f64 - 0.95 * s).abs() <= COVERAGE_SIGMAS * sd,
        "{what}: {covered} of {SEEDS} cover (nominal {:.0} ± {:.1})",
        0.95 * s,
        sd
    );
}

#[test]
fn val_replicate_and_wilson_intervals_cover_stripe_areas_at_the_nominal_rate() {
    // Stripe widths from the disc's scale down to the O(ε/δ) width of the capture stripes
    // (ε = 1e-3 in a disc of radius δ = 0.05: 0.02 of the radius).
    let n = 256;
    for w in [0.5, 0.05, 0.005] {
        let s = Stripes {
            w,
            q: 0.37,
            phase: 0.21,
            alpha: 0.3,
        };
        let truth = s.area_fraction();
        let f = |x: f64, y: f64| f64::from(u8::from(s.contains(x, y)));
        let sobol = coverage(truth, &|seed| {
            let q = replicate_mean(seed, n, &f);
            (q.lo, q.hi)
        });
        assert_nominal(sobol, &format!("Sobol, stripes of width {w}"));
        let random = coverage(truth, &|seed| {
            let count = (0..(n * R as usize) as u64)
                .filter(|&i| {
                    let (x, y) = point(&Sampling::Random, seed, i);
                    s.contains(x, y)
                })
                .count();
            let fr = wilson(count, n * R as usize);
            (fr.lo, fr.hi)
        });
        assert_nominal(random, &format!("random, stripes of width {w}"));
    }
}

#[test]
fn val_sobol_points_are_pure_functions_of_seed_replica_and_index() {
    let s = Sampling::sobol(R).unwrap();
    let a: Vec<(f64, f64)> = (0..5000).map(|i| point(&s, 9, i)).collect();
    let b: Vec<(f64, f64)> = (0..5000).rev().map(|i| point(&s, 9, i)).collect();
    assert!(
        a.iter().eq(b.iter().rev()),
        "order of evaluation changed a point"
    );
    assert_ne!(point(&s, 9, 17), point(&s, 10, 17), "seed ignored");
    // Replica r of point j is sample j·R + r: the replicas are different scramblings.
    assert_ne!(point(&s, 9, 0), point(&s, 9, 1));
    // The last point a replica holds is accepted, the next one refused with an error.
    let last = (overturn::ensemble::starts::SOBOL_MAX_POINTS as u64 - 1) * u64::from(R);
    assert!(s.in_disc(9, last + u64::from(R) - 1, 0.0, 0.0, 1.0).is_ok());
    let e = s
        .in_disc(9, last + u64::from(R), 0.0, 0.0, 1.0)
        .unwrap_err();
    assert_eq!(e.kind(), "ensemble.sampling_mismatch");
    assert!(s.check(65536 * R as usize).is_ok());
    assert!(s.check(65536 * R as usize + 1).is_err());
}

mod common;

/// Counts what the study reports.
#[derive(Default)]
struct Counting {
    started: std::sync::atomic::AtomicUsize,
    kept: std::sync::atomic::AtomicUsize,
}

impl overturn::studies::CellObserver for Counting {
    fn start(&self, _: &str, _: usize) {
        self.started
            .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    }
    fn progress(&self, _: usize) {}
    fn kept(&self, _: &str) {
        self.kept.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    }
}

#[test]
fn sampling_study_reads_every_n_off_the_runs_that_capture_makes() {
    use overturn::ensemble::{measure, Engine, EnsembleOptions};
    use overturn::studies::sampling::{measure_gain, StudyOptions};
    let body = common::shipped("rotor_case1.toml");
    let dir = tempfile::tempdir().unwrap();
    let opts = StudyOptions {
        eps: vec![4e-3],
        log2_n: (4, 6),
        sobol_replicas: 4,
        random_replicas: 3,
        seed: 5,
        delta: 0.05,
        resume: false,
    };
    let prov = overturn::output::Provenance::new("test".into(), Default::default());
    let seen = Counting::default();
    let (path, rows) =
        measure_gain(std::slice::from_ref(&body), &opts, dir.path(), &prov, &seen).unwrap();
    assert_eq!(rows.len(), 3);
    assert_eq!(seen.started.load(std::sync::atomic::Ordering::Relaxed), 2);
    for r in &rows {
        // The binomial variance at the pooled fraction, and the gains as its ratios.
        let pooled = (r.p12_sobol * 4.0 + r.p12_random * 3.0) / 7.0;
        assert!((r.var_binomial - pooled * (1.0 - pooled) / r.n as f64).abs() < 1e-15);
        assert!((r.gain - r.var_binomial / r.var_sobol).abs() <= 1e-12 * r.gain);
        assert!(r.var_sobol_lo < r.var_sobol && r.var_sobol < r.var_sobol_hi);
        assert_eq!(r.failed, 0);
    }
    // The first n points of each replica are the capture ensemble of N = R·n Sobol starts.
    for r in &rows {
        let e = EnsembleOptions::default()
            .with_samples(4 * r.n)
            .unwrap()
            .with_seed(5)
            .with_eps(4e-3)
            .unwrap()
            .with_engine(Engine::Batch)
            .with_sampling(Sampling::sobol(4).unwrap());
        let (_, s) = measure(&body, &e, &|_| {}).unwrap();
        assert_eq!(s.p12_measured, r.p12_sobol, "n = {}", r.n);
        assert!((s.p12_se.powi(2) * 4.0 - r.var_sobol).abs() <= 1e-12 * r.var_sobol);
    }
    // Resumed: the cell is kept, nothing runs again, the rows are the same.
    let again = Counting::default();
    let (_, kept) = measure_gain(
        std::slice::from_ref(&body),
        &StudyOptions {
            resume: true,
            ..opts.clone()
        },
        dir.path(),
        &prov,
        &again,
    )
    .unwrap();
    assert_eq!(kept, rows);
    assert_eq!(again.kept.load(std::sync::atomic::Ordering::Relaxed), 1);
    assert_eq!(again.started.load(std::sync::atomic::Ordering::Relaxed), 0);
    let read: Vec<overturn::studies::sampling::StudyRow> =
        overturn::output::read_csv(&path).unwrap();
    assert_eq!(read, rows);
}

/// The study's sidecar names the batched engine's step per body and ε, and a resume at another
/// step (a default changed since the rows were made) is refused, naming the table and both.
#[test]
fn sampling_study_records_its_step_and_refuses_to_resume_at_another() {
    use overturn::studies::sampling::{run, StudyOptions};
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let body_path = root.join("bodies/rotor_case1.toml");
    let dir = tempfile::tempdir().unwrap();
    let opts = StudyOptions {
        eps: vec![4e-3],
        log2_n: (4, 4),
        sobol_replicas: 4,
        random_replicas: 3,
        seed: 5,
        delta: 0.05,
        resume: false,
    };
    let go = |opts: &StudyOptions| {
        let mut prov = overturn::output::Provenance::new("test".into(), Default::default());
        run(
            std::slice::from_ref(&body_path),
            opts,
            Some(1),
            dir.path(),
            &mut prov,
            &Counting::default(),
        )
    };
    let (table, _, rows) = go(&opts).unwrap();
    let sidecar = dir.path().join("sampling_study.csv.provenance.toml");
    let text = std::fs::read_to_string(&sidecar).unwrap();
    let body = overturn::body::load(&body_path).unwrap();
    let dt = overturn::reduced::batch::default_dt_fraction(4e-3)
        * overturn::reduced::rotation_time_of(&body).unwrap();
    let line = format!("batch_dt_rotor_case1 = \"{dt:e}\"");
    assert!(text.contains(&line), "{line} not in\n{text}");
    // Resumed at the same step: kept.
    let resumed = StudyOptions {
        resume: true,
        ..opts.clone()
    };
    assert_eq!(go(&resumed).unwrap().2, rows);
    // The sidecar altered as if an older default had made the rows: refused.
    std::fs::write(
        &sidecar,
        text.replace(
            &line,
            &format!("batch_dt_rotor_case1 = \"{:e}\"", dt / 10.0),
        ),
    )
    .unwrap();
    let err = go(&resumed).unwrap_err().to_string();
    assert!(
        err.contains(&table.display().to_string())
            && err.contains(&format!("{:e}", dt / 10.0))
            && err.contains(&format!("{dt:e}")),
        "{err}"
    );
}
