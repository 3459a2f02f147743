//! Richardson extrapolation of a quantity q(h) computed at the steps h, h/2, h/4 (one routine
//! for the comparison and the dt study), and the observed order of its error.
//!
//! ## References
//! - L. F. Richardson, "The deferred approach to the limit", Phil. Trans. R. Soc. A 226 (1927).

/// Which error terms q(h) = q* + a hᵖ + … the extrapolation assumes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Orders {
    /// Orders 1 and 2 (a first-order method such as rapier's step): both terms removed,
    /// q* ≈ (8 q(h/4) − 6 q(h/2) + q(h))/3.
    FirstAndSecond,
    /// One term of the order observed from the three values ([`observed_order`]):
    /// q* ≈ q(h/4) + (q(h/4) − q(h/2))/(2ᵖ − 1).
    Observed,
}

/// The order p = log₂|(q(h) − q(h/2))/(q(h/2) − q(h/4))| of the error of `q` = [q(h), q(h/2),
/// q(h/4)].
pub fn observed_order(q: [f64; 3]) -> f64 {
    ((q[0] - q[1]) / (q[1] - q[2])).abs().log2()
}

/// The extrapolated value of `q` = [q(h), q(h/2), q(h/4)] under `orders`.
pub fn extrapolate(q: [f64; 3], orders: Orders) -> f64 {
    match orders {
        Orders::FirstAndSecond => (8.0 * q[2] - 6.0 * q[1] + q[0]) / 3.0,
        Orders::Observed => {
            let p = observed_order(q);
            q[2] + (q[2] - q[1]) / (2f64.powf(p) - 1.0)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rounding of the extrapolation on values of order 1 (a few ulps).
    const TOL: f64 = 1e-14;

    #[test]
    fn both_extrapolations_remove_the_terms_they_assume() {
        // q(h) = 2 + 3h − 5h² is extrapolated exactly by FirstAndSecond.
        let q = |h: f64| 2.0 + 3.0 * h - 5.0 * h * h;
        let (h, v) = (0.1, |h: f64| [q(h), q(h / 2.0), q(h / 4.0)]);
        assert!((extrapolate(v(h), Orders::FirstAndSecond) - 2.0).abs() < TOL);
        // q(h) = 1 + 0.7 h^1.5 has observed order 1.5 and is extrapolated exactly by Observed,
        // while FirstAndSecond leaves an error.
        let r = |h: f64| 1.0 + 0.7 * h.powf(1.5);
        let w = [r(h), r(h / 2.0), r(h / 4.0)];
        assert!((observed_order(w) - 1.5).abs() < 1e-12);
        assert!((extrapolate(w, Orders::Observed) - 1.0).abs() < TOL);
        assert!((extrapolate(w, Orders::FirstAndSecond) - 1.0).abs() > 1e-4);
    }
}
