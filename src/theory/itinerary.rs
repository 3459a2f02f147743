//! Itineraries of several crossings (docs/crossings.md, C15): when S(τ) is not monotone on
//! [0, K] a point crosses at every root of S(τ) = 2πI₀, its action staying I₀ between them, and
//! each crossing branches by the separatrix-passage map ([`super::passage`]) with Θ and ρ at
//! that root. The distribution over the four domains, the first domain entered and the number
//! of domain changes is carried from root to root (the tree of paths, which doubles at every
//! root, is kept only as the tests' oracle); it gives the distribution of the final domain, of
//! the paths (first, final) and of the number of domain changes.
//!
//! ## References
//! - Bao & Neishtadt, Sect. 3 and 4.1 (I = I₀ across a crossing).
//! - docs/crossings.md, (C6), (C7), (C9), (C14), (C15).

use super::adiabatic::{bisect, gap_fn, node, rho, scan_roots, start_and_action, theta, Predictor};
use super::passage::{must_leave, outcomes};
use super::TheoryError;
use crate::mass_geometry::MassModel;
use crate::rigid_body::Domain;
use nalgebra::Vector3;

/// One root of S(τ) = 2πI₀ in [0, K]: a crossing of every branch (C15).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Root {
    /// τ of the root.
    pub tau: f64,
    /// Θ there (its sign is the crossing's direction).
    pub theta: f64,
    /// ρ there.
    pub rho: f64,
}

/// One class of the distribution at τ = K: the points that entered the same domain at the
/// first root, end in the same domain and changed domain as many times.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Branch {
    /// The domain after the first root and the final domain (one domain with one root; none
    /// without roots). The domains in between are summed over: the distribution is carried
    /// root by root, not as a tree of paths.
    pub domains: Vec<Domain>,
    /// Domain changes along the way (the intermediate ones of Case II included, C14).
    pub transitions: u64,
    /// Its probability.
    pub probability: f64,
}

impl Branch {
    /// The domain at τ = K.
    pub fn final_domain(&self, start: Domain) -> Domain {
        self.domains.last().copied().unwrap_or(start)
    }

    /// The domain entered at the first root (`None` without roots).
    pub fn first_domain(&self) -> Option<Domain> {
        self.domains.first().copied()
    }
}

/// The itinerary of a start: its roots, the distribution over the domains at each, and the
/// distribution at τ = K.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Itinerary {
    /// The start domain.
    pub start: Domain,
    /// I₀.
    pub i0: f64,
    /// The roots of S(τ) = 2πI₀ in [0, K], in order.
    pub roots: Vec<Root>,
    /// The probability of meeting each root in D1, D2, D3, D4 (one entry per root).
    pub at_roots: Vec<[f64; 4]>,
    /// The classes at τ = K (first domain, final domain, changes), most probable first.
    pub branches: Vec<Branch>,
}

impl Itinerary {
    /// The probability of ending in `d` at τ = K.
    pub fn final_probability(&self, d: Domain) -> f64 {
        self.branches
            .iter()
            .filter(|b| b.final_domain(self.start) == d)
            .map(|b| b.probability)
            .sum()
    }

    /// The probability of `n` domain changes in [0, K].
    pub fn transitions_probability(&self, n: u64) -> f64 {
        self.branches
            .iter()
            .filter(|b| b.transitions == n)
            .map(|b| b.probability)
            .sum()
    }

    /// The probability of entering `first` at the first root and ending in `last`.
    pub fn path_probability(&self, first: Domain, last: Domain) -> f64 {
        self.branches
            .iter()
            .filter(|b| b.first_domain() == Some(first) && b.final_domain(self.start) == last)
            .map(|b| b.probability)
            .sum()
    }

    /// The numbers of domain changes that have a class, in increasing order.
    pub fn transition_counts(&self) -> Vec<u64> {
        let mut n: Vec<u64> = self.branches.iter().map(|b| b.transitions).collect();
        n.sort_unstable();
        n.dedup();
        n
    }

    /// Whether every point changes domain exactly once at every root (every crossing in
    /// Case I, none missed).
    pub fn all_case_i(&self) -> bool {
        self.branches
            .iter()
            .all(|b| b.transitions == self.roots.len() as u64)
    }
}

/// Θ and ρ at the root `tau`.
fn root_at(model: &MassModel, tau: f64, g_norm: f64) -> Result<Root, TheoryError> {
    let s = model.sample(tau)?;
    Ok(Root {
        tau,
        theta: theta(&s.moments, &s.d_moments, g_norm),
        rho: rho(&s.f, g_norm),
    })
}

/// The roots of S(τ) = 2πI₀ in [0, K], by the scan of [`predict`](super::adiabatic::predict)
/// (its first root is predict's τ*, bit for bit); roots closer than K/SCAN_INTERVALS can be
/// missed.
pub fn roots(model: &MassModel, g_norm: f64, i0: f64) -> Result<Vec<Root>, TheoryError> {
    let k = model.horizon();
    let gap = gap_fn(model, g_norm, i0);
    scan_roots(
        k,
        &|i| gap(node(k, i)),
        &|lo, hi, g_lo, _| bisect(&gap, lo, hi, g_lo),
        false,
    )?
    .into_iter()
    .map(|tau| root_at(model, tau, g_norm))
    .collect()
}

/// The itinerary of the start `g0` (principal axes at τ = 0) over [0, K].
pub fn predict(model: &MassModel, g0: &Vector3<f64>) -> Result<Itinerary, TheoryError> {
    let (start, i0) = start_and_action(&model.sample(0.0)?.moments, g0)?;
    propagate(start, i0, roots(model, g0.norm(), i0)?)
}

/// [`predict`] for one of many starts of the same |G|, from the predictor's table (its roots
/// refined by the Illinois method: [`predict`]'s to the root tolerance).
pub fn itinerary_with(p: &Predictor, g0: &Vector3<f64>) -> Result<Itinerary, TheoryError> {
    let (start, i0) = p.start_and_action(g0)?;
    let roots = p
        .roots_of(i0, false)?
        .into_iter()
        .map(|tau| root_at(p.model(), tau, p.g_norm()))
        .collect::<Result<Vec<_>, _>>()?;
    propagate(start, i0, roots)
}

/// The index 0..4 of D1..D4.
fn slot(d: Domain) -> usize {
    match d {
        Domain::D1 => 0,
        Domain::D2 => 1,
        Domain::D3 => 2,
        Domain::D4 => 3,
    }
}

/// The classes of a distribution: by first domain (0 before the first root, else the slot
/// + 1) and current domain, the (changes, probability) pairs in increasing changes.
type Classes = [[Vec<(u64, f64)>; 4]; 5];

/// D1..D4 by their index.
const DOMAINS: [Domain; 4] = [Domain::D1, Domain::D2, Domain::D3, Domain::D4];

/// The distribution of a start in `start` with action `i0` through `roots` (C15), carried root
/// by root: at each root every class (first domain, current domain, changes) in a domain that
/// must leave splits by the passage map, the others stay; classes that agree are one. The work
/// is (roots) × (classes), the classes at most 20 × (the distinct numbers of changes): linear
/// in the roots where the crossings are of Case I, quadratic where every one is of Case II
/// (the changes then spread by 2 per root), where the tree of paths doubled at every root.
fn propagate(start: Domain, i0: f64, roots: Vec<Root>) -> Result<Itinerary, TheoryError> {
    // live[first][d]: the classes of first domain `first` (its slot + 1, 0 before the first
    // root) now in domain d, as (changes, probability) in increasing changes.
    let mut live: Classes = Default::default();
    live[0][slot(start)].push((0, 1.0));
    let mut at_roots = Vec::with_capacity(roots.len());
    for r in &roots {
        let mut here = [0.0; 4];
        for by_domain in &live {
            for (d, list) in by_domain.iter().enumerate() {
                here[d] += list.iter().map(|c| c.1).sum::<f64>();
            }
        }
        at_roots.push(here);
        let mut next: Classes = Default::default();
        for (first, by_domain) in live.iter().enumerate() {
            for (d, list) in by_domain.iter().enumerate() {
                if list.is_empty() {
                    continue;
                }
                // The passage map of this domain at this root (None: it stays, C6).
                let map = if must_leave(DOMAINS[d], r.theta) {
                    outcomes(DOMAINS[d], r.theta, r.rho)?
                } else {
                    None
                };
                let Some(os) = map else {
                    let first = if first == 0 { d + 1 } else { first };
                    next[first][d].extend_from_slice(list);
                    continue;
                };
                for o in os.iter().filter(|o| o.probability > 0.0) {
                    let to = slot(o.into);
                    let first = if first == 0 { to + 1 } else { first };
                    next[first][to].extend(
                        list.iter()
                            .map(|&(n, p)| (n + o.transitions, p * o.probability)),
                    );
                }
            }
        }
        // Each list is a few sorted runs (one per source and outcome, all shifted by one
        // number of changes): the stable sort merges them, then equal changes are one class.
        for list in next.iter_mut().flatten() {
            list.sort_by_key(|c| c.0);
            list.dedup_by(|later, kept| {
                let same = later.0 == kept.0;
                if same {
                    kept.1 += later.1;
                }
                same
            });
        }
        live = next;
    }
    let live = live.iter().enumerate().flat_map(|(first, by_domain)| {
        by_domain
            .iter()
            .enumerate()
            .flat_map(move |(d, list)| list.iter().map(move |&(n, p)| ((first, d, n), p)))
    });
    let mut branches: Vec<Branch> = live
        .map(|((first, d, transitions), probability)| {
            let domains = match (roots.len(), first) {
                (0, _) | (_, 0) => Vec::new(),
                (1, _) => vec![DOMAINS[d]],
                _ => vec![DOMAINS[first - 1], DOMAINS[d]],
            };
            Branch {
                domains,
                transitions,
                probability,
            }
        })
        .collect();
    branches.sort_by(|a, b| b.probability.total_cmp(&a.probability));
    Ok(Itinerary {
        start,
        i0,
        roots,
        at_roots,
        branches,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::theory::adiabatic::predict;
    use crate::theory::capture::probabilities;
    use crate::theory::passage::{must_leave, outcomes};

    /// Products and sums of O(1) probabilities: a few ulps.
    const PROB_TOL: f64 = 1e-12;

    fn body(name: &str) -> (MassModel, Vector3<f64>) {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("bodies")
            .join(format!("{name}.toml"));
        let b = crate::body::load(&path).unwrap();
        (MassModel::new(&b).unwrap(), b.initial_g())
    }

    /// A leaf of the tree of paths: the domain after every root.
    struct Path {
        domains: Vec<Domain>,
        transitions: u64,
        probability: f64,
    }

    /// The tree of paths the propagation replaced (the code before it, as the oracle): one leaf
    /// per path, merged only where the whole path and the changes agree.
    fn tree(start: Domain, roots: &[Root]) -> Vec<Path> {
        let mut live = vec![Path {
            domains: Vec::new(),
            transitions: 0,
            probability: 1.0,
        }];
        for r in roots {
            let mut next: Vec<Path> = Vec::new();
            for b in live {
                let d = b.domains.last().copied().unwrap_or(start);
                let os = if must_leave(d, r.theta) {
                    outcomes(d, r.theta, r.rho).unwrap()
                } else {
                    None
                };
                match os {
                    None => {
                        let mut b = b;
                        b.domains.push(d);
                        next.push(b);
                    }
                    Some(os) => {
                        for o in os.into_iter().filter(|o| o.probability > 0.0) {
                            let mut domains = b.domains.clone();
                            domains.push(o.into);
                            next.push(Path {
                                domains,
                                transitions: b.transitions + o.transitions,
                                probability: b.probability * o.probability,
                            });
                        }
                    }
                }
            }
            let mut merged: Vec<Path> = Vec::new();
            for b in next {
                match merged
                    .iter_mut()
                    .find(|m| m.domains == b.domains && m.transitions == b.transitions)
                {
                    Some(m) => m.probability += b.probability,
                    None => merged.push(b),
                }
            }
            live = merged;
        }
        live
    }

    /// splitmix64: the random root sets of the oracle test, reproducible.
    fn next_u64(state: &mut u64) -> u64 {
        *state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = *state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform on [0, 1).
    fn uniform(state: &mut u64) -> f64 {
        (next_u64(state) >> 11) as f64 / (1u64 << 53) as f64
    }

    #[test]
    fn the_propagation_is_the_tree_of_paths_on_random_small_root_sets() {
        let mut rng = 39u64;
        for case in 0..400 {
            let n = (next_u64(&mut rng) % 9) as usize;
            // Θ of either sign (alternating as C15 has it in 3 cases of 4, else at random:
            // tangencies and missed roots leave some classes where they are), 2ρ/|Θ| in
            // (−7, 7): Case I and Case II with k up to 3.
            let alternate = case % 4 != 0;
            let mut sign = if uniform(&mut rng) < 0.5 { 1.0 } else { -1.0 };
            let roots: Vec<Root> = (0..n)
                .map(|j| {
                    if !alternate && uniform(&mut rng) < 0.5 {
                        sign = -sign;
                    }
                    let theta = sign * (0.3 + 1.2 * uniform(&mut rng));
                    if alternate {
                        sign = -sign;
                    }
                    let x = 14.0 * uniform(&mut rng) - 7.0;
                    Root {
                        tau: j as f64 + 0.5,
                        theta,
                        rho: x * theta.abs() / 2.0,
                    }
                })
                .collect();
            let start = DOMAINS[case % 4];
            let it = propagate(start, 0.3, roots.clone()).unwrap();
            let paths = tree(start, &roots);
            let sum = |keep: &dyn Fn(&Path) -> bool| -> f64 {
                paths
                    .iter()
                    .filter(|b| keep(b))
                    .map(|b| b.probability)
                    .sum()
            };
            let last = |b: &Path| b.domains.last().copied().unwrap_or(start);
            for d in DOMAINS {
                let want = sum(&|b| last(b) == d);
                let got = it.final_probability(d);
                assert!((got - want).abs() < PROB_TOL, "case {case}: final {d}");
                for f in DOMAINS {
                    let want = sum(&|b| b.domains.first() == Some(&f) && last(b) == d);
                    let got = it.path_probability(f, d);
                    assert!((got - want).abs() < PROB_TOL, "case {case}: {f}>{d}");
                }
                // The domain at root j: the start's at the first, the path's before it after.
                for j in 0..n {
                    let at = |b: &Path| if j == 0 { start } else { b.domains[j - 1] };
                    let want = sum(&|b| at(b) == d);
                    let got = it.at_roots[j][slot(d)];
                    assert!((got - want).abs() < PROB_TOL, "case {case}: root {j} {d}");
                }
            }
            let mut counts: Vec<u64> = paths.iter().map(|b| b.transitions).collect();
            counts.sort_unstable();
            counts.dedup();
            assert_eq!(counts, it.transition_counts(), "case {case}");
            for c in counts {
                let want = sum(&|b| b.transitions == c);
                let got = it.transitions_probability(c);
                assert!((got - want).abs() < PROB_TOL, "case {case}: {c} changes");
            }
            let case_i = paths
                .iter()
                .all(|b| b.transitions as usize == b.domains.len());
            assert_eq!(case_i, it.all_case_i(), "case {case}");
        }
    }

    #[test]
    fn a_thousand_roots_are_carried_in_few_classes() {
        // Alternating Case I crossings: 2¹⁰⁰⁰ paths, 16 classes at most at every root.
        let roots: Vec<Root> = (0..1000)
            .map(|j| {
                let theta = if j % 2 == 0 { 0.8 } else { -0.8 };
                Root {
                    tau: j as f64,
                    theta,
                    rho: 0.2 * (j as f64).sin(),
                }
            })
            .collect();
        let it = propagate(Domain::D1, 0.3, roots).unwrap();
        assert!(it.branches.len() <= 16, "{}", it.branches.len());
        assert!(it.all_case_i());
        let total: f64 = DOMAINS.iter().map(|&d| it.final_probability(d)).sum();
        assert!((total - 1.0).abs() < 1e-9);
        assert_eq!(it.at_roots.len(), 1000);
        // After an even number of crossings the points are above the separatrix again.
        assert_eq!(
            it.final_probability(Domain::D2) + it.final_probability(Domain::D3),
            0.0
        );
    }

    #[test]
    fn one_root_gives_the_papers_crossing() {
        let (m, g0) = body("rotor_case1");
        let it = super::predict(&m, &g0).unwrap();
        let p = predict(&m, &g0).unwrap();
        let c = p.crossing.unwrap();
        assert_eq!(it.roots.len(), 1);
        assert_eq!(it.roots[0].tau, c.tau_star);
        let cap = c.capture.unwrap();
        assert!((it.final_probability(Domain::D2) - cap.into_d2).abs() < PROB_TOL);
        assert!((it.final_probability(Domain::D3) - cap.into_d3).abs() < PROB_TOL);
        assert!((it.transitions_probability(1) - 1.0).abs() < PROB_TOL);
    }

    #[test]
    fn out_and_back_crosses_twice_and_composes_the_branches() {
        let (m, g0) = body("out_and_back");
        let it = super::predict(&m, &g0).unwrap();
        assert_eq!(it.start, Domain::D1);
        assert_eq!(it.roots.len(), 2, "{:?}", it.roots);
        let (r1, r2) = (it.roots[0], it.roots[1]);
        assert!(r1.theta > 0.0 && r2.theta < 0.0);
        // (C9) at each root: f at the first (D1 → D2), f̄ at the second (D2 → D4, D3 → D1).
        let f1 = probabilities(r1.theta, r1.rho, Domain::D1).unwrap().into_d2;
        let f2 = probabilities(-r2.theta, r2.rho, Domain::D1)
            .unwrap()
            .into_d2;
        let d1 = f1 * (1.0 - f2) + (1.0 - f1) * f2;
        let d4 = f1 * f2 + (1.0 - f1) * (1.0 - f2);
        assert!((it.final_probability(Domain::D1) - d1).abs() < PROB_TOL);
        assert!((it.final_probability(Domain::D4) - d4).abs() < PROB_TOL);
        assert_eq!(it.final_probability(Domain::D2), 0.0);
        assert!((it.transitions_probability(2) - 1.0).abs() < PROB_TOL);
        assert_eq!(it.branches.len(), 4);
    }

    #[test]
    fn the_predictors_itinerary_is_the_scans_to_the_root_tolerance() {
        // Illinois and bisection stop at a bracket of ~4 ulps of K; Θ and ρ are smooth there.
        const ROOT_TOL: f64 = 1e-12;
        let (m, g0) = body("out_and_back");
        let exact = super::predict(&m, &g0).unwrap();
        let p = Predictor::new(&m, g0.norm()).unwrap();
        let fast = itinerary_with(&p, &g0).unwrap();
        assert_eq!(exact.roots.len(), fast.roots.len());
        for (a, b) in exact.roots.iter().zip(&fast.roots) {
            assert!((a.tau - b.tau).abs() < ROOT_TOL, "{a:?} {b:?}");
        }
        for d in [Domain::D1, Domain::D2, Domain::D3, Domain::D4] {
            let (a, b) = (exact.final_probability(d), fast.final_probability(d));
            assert!((a - b).abs() < ROOT_TOL, "{d}: {a} {b}");
        }
    }
}
