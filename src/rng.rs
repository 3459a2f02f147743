//! Counter-based random numbers: every draw is a pure function of (seed, sample index, draw
//! number), so an ensemble gives the same numbers whatever the thread count or order.
//!
//! The generator is SplitMix64's finaliser applied to a combination of the three counters
//! (Steele, Lea & Flood, "Fast splittable pseudorandom number generators", OOPSLA 2014), and
//! a double in [0, 1) from its top 53 bits.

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
