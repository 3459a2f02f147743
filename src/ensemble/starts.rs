//! The starts of an ensemble: points uniform in a disc of radius δ around the body's initial
//! point M in the (l, L) plane, start i a pure function of (seed, i) whatever the thread count.
//!
//! The randomness is counter-based: every draw is a pure function of (seed, sample index, draw
//! number). The generator is SplitMix64's finaliser applied to a combination of the three counters
//! (Steele, Lea & Flood, "Fast splittable pseudorandom number generators", OOPSLA 2014), and
//! a double in [0, 1) from its top 53 bits.

use super::EnsembleError;
use crate::body::Body;
use crate::rigid::{classify, Deprit, Domain, Moments};
use nalgebra::Vector3;

/// SplitMix64 finaliser: a bijective mixing of 64 bits.
fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The `draw`-th uniform number in [0, 1) of sample `index` under `seed`.
pub fn uniform(seed: u64, index: u64, draw: u64) -> f64 {
    const GOLDEN: u64 = 0x9e37_79b9_7f4a_7c15;
    let key = mix(seed.wrapping_add(GOLDEN))
        ^ mix(index
            .wrapping_mul(GOLDEN)
            .wrapping_add(0x632b_e59b_d9b4_e019))
        ^ mix(draw
            .wrapping_add(0xd1b5_4a32_d192_ed03)
            .wrapping_mul(GOLDEN));
    (mix(key) >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// A point uniform in the disc of radius `radius` around (x0, y0), for sample `index`.
pub fn in_disc(seed: u64, index: u64, x0: f64, y0: f64, radius: f64) -> (f64, f64) {
    let r = radius * uniform(seed, index, 0).sqrt();
    let phi = 2.0 * std::f64::consts::PI * uniform(seed, index, 1);
    (x0 + r * phi.cos(), y0 + r * phi.sin())
}

/// One start of the disc: its index, (l, L) and G in principal axes at τ = 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Start {
    /// Sample index.
    pub index: u64,
    /// Initial l.
    pub l0: f64,
    /// Initial L.
    pub big_l0: f64,
    /// Initial G in principal axes.
    pub g0: Vector3<f64>,
}

/// The starts of an ensemble: the disc of radius `delta` around the body's initial point, which
/// must lie inside the start domain of that point.
#[derive(Debug, Clone, Copy)]
pub struct DiscStarts {
    seed: u64,
    delta: f64,
    centre: Deprit,
    g_norm: f64,
    moments0: Moments,
    domain: Domain,
}

impl DiscStarts {
    /// The disc around the initial point of `body`, whose principal moments at τ = 0 are
    /// `moments0` and whose start domain is `domain`.
    pub fn new(body: &Body, moments0: Moments, domain: Domain, seed: u64, delta: f64) -> Self {
        DiscStarts {
            seed,
            delta,
            centre: Deprit::from_components(&body.initial_g()),
            g_norm: body.spec.experiment.g_norm,
            moments0,
            domain,
        }
    }

    /// Start `index`, checked: inside the sphere |L| < |G| and in the start domain.
    pub fn start(&self, index: u64) -> Result<Start, EnsembleError> {
        let (l0, big_l0) = in_disc(
            self.seed,
            index,
            self.centre.l,
            self.centre.big_l,
            self.delta,
        );
        if big_l0.abs() >= self.g_norm {
            return Err(EnsembleError::DiscOutsideSphere {
                index,
                big_l: big_l0,
                g_norm: self.g_norm,
            });
        }
        let g0 = Deprit {
            l: l0,
            big_l: big_l0,
        }
        .to_components(self.g_norm);
        let domain =
            classify(&self.moments0, &g0).ok_or(EnsembleError::DiscOnSeparatrix { index })?;
        if domain != self.domain {
            return Err(EnsembleError::DiscLeavesDomain {
                index,
                l: l0,
                big_l: big_l0,
                domain,
                start: self.domain,
            });
        }
        Ok(Start {
            index,
            l0,
            big_l0,
            g0,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// For N uniforms the sample mean has standard error 1/√(12N); 5σ bounds a false failure
    /// at ~6e-7.
    const FIVE_SIGMA: f64 = 5.0;

    #[test]
    fn uniform_moments_and_pure_function() {
        let n = 200_000u64;
        let (mut s, mut s2) = (0.0, 0.0);
        for i in 0..n {
            let u = uniform(7, i, 3);
            assert!((0.0..1.0).contains(&u));
            s += u;
            s2 += u * u;
        }
        let mean = s / n as f64;
        let se = (1.0 / (12.0 * n as f64)).sqrt();
        assert!((mean - 0.5).abs() < FIVE_SIGMA * se, "mean {mean}");
        // Var(U²) = 1/5 − 1/9 = 4/45.
        let m2 = s2 / n as f64;
        assert!((m2 - 1.0 / 3.0).abs() < FIVE_SIGMA * (4.0 / 45.0 / n as f64).sqrt());
        assert_eq!(uniform(7, 12345, 3), uniform(7, 12345, 3));
        assert_ne!(uniform(7, 12345, 3), uniform(8, 12345, 3));
        assert_ne!(uniform(7, 12345, 3), uniform(7, 12346, 3));
    }

    #[test]
    fn disc_points_are_uniform_in_area() {
        // Fraction inside half the radius is 1/4 for a uniform disc.
        let n = 100_000u64;
        let inner = (0..n)
            .filter(|&i| {
                let (x, y) = in_disc(1, i, 0.3, -0.2, 2.0);
                let r = ((x - 0.3).powi(2) + (y + 0.2).powi(2)).sqrt();
                assert!(r <= 2.0);
                r < 1.0
            })
            .count() as f64
            / n as f64;
        let se = (0.25 * 0.75 / n as f64).sqrt();
        assert!(
            (inner - 0.25).abs() < FIVE_SIGMA * se,
            "inner fraction {inner}"
        );
    }
}
