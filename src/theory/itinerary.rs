//! Itineraries of several crossings (docs/crossings.md, C15): when S(τ) is not monotone on
//! [0, K] a point crosses at every root of S(τ) = 2πI₀, its action staying I₀ between them, and
//! each crossing branches by the separatrix-passage map ([`super::passage`]) with Θ and ρ at
//! that root. The tree of branches gives the distribution of the final domain and of the
//! number of crossings and of domain changes.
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

/// One leaf of the itinerary tree: the domain after each crossing, the domain changes, and the
/// probability.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Branch {
    /// The domain after each root, in order (the same domain again at a root where the
    /// branch does not cross: a tangency or a missed root; empty without roots).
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
}

/// The itinerary of a start: its roots and the tree's leaves.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Itinerary {
    /// The start domain.
    pub start: Domain,
    /// I₀.
    pub i0: f64,
    /// The roots of S(τ) = 2πI₀ in [0, K], in order.
    pub roots: Vec<Root>,
    /// The leaves, merged where they agree, most probable first.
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
    tree(start, i0, roots(model, g0.norm(), i0)?)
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
    tree(start, i0, roots)
}

/// The tree of branches of a start in `start` with action `i0` through `roots`.
fn tree(start: Domain, i0: f64, roots: Vec<Root>) -> Result<Itinerary, TheoryError> {
    let mut live = vec![Branch {
        domains: Vec::new(),
        transitions: 0,
        probability: 1.0,
    }];
    for r in &roots {
        let mut next: Vec<Branch> = Vec::new();
        for b in live {
            let d = b.final_domain(start);
            // (C15): at every root the branch's domain is the one that must leave; a tangency
            // or a missed root would break that, and the branch then stays where it is.
            let outcomes = if must_leave(d, r.theta) {
                outcomes(d, r.theta, r.rho)?
            } else {
                None
            };
            match outcomes {
                None => {
                    let mut b = b;
                    b.domains.push(d);
                    next.push(b);
                }
                Some(os) => {
                    for o in os.into_iter().filter(|o| o.probability > 0.0) {
                        let mut domains = b.domains.clone();
                        domains.push(o.into);
                        next.push(Branch {
                            domains,
                            transitions: b.transitions + o.transitions,
                            probability: b.probability * o.probability,
                        });
                    }
                }
            }
        }
        // Branches that agree on every domain and the number of changes are one.
        let mut merged: Vec<Branch> = Vec::new();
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
    live.sort_by(|a, b| b.probability.total_cmp(&a.probability));
    Ok(Itinerary {
        start,
        i0,
        roots,
        branches: live,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::theory::adiabatic::predict;
    use crate::theory::capture::probabilities;

    /// Products and sums of O(1) probabilities: a few ulps.
    const PROB_TOL: f64 = 1e-12;

    fn body(name: &str) -> (MassModel, Vector3<f64>) {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("bodies")
            .join(format!("{name}.toml"));
        let b = crate::body::load(&path).unwrap();
        (MassModel::new(&b).unwrap(), b.initial_g())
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
