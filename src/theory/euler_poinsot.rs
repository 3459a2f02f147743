//! draft
use std::f64::consts::FRAC_PI_2;

const MAX_LANDEN: usize = 40;
const K_SMALL: f64 = 1e-9;

/// Precomputed descending Landen sequence.
#[derive(Debug, Clone, Copy)]
pub struct Landen {
    m: f64,
    m1: f64,
    kp: f64,
    k: f64,
    prod: f64,
    ks: [f64; MAX_LANDEN],
    cks: [f64; MAX_LANDEN],
    m_last: f64,
    n: usize,
}

impl Landen {
    /// new
    pub fn new(m: f64, m1: f64) -> Self {
        let mut ks = [0.0; MAX_LANDEN];
        let mut cks = [0.0; MAX_LANDEN];
        let kp0 = m1.sqrt();
        if m1 == 0.0 {
            return Self { m, m1, kp: kp0, k: f64::INFINITY, prod: f64::INFINITY, ks, cks, m_last: 1.0, n: 0 };
        }
        let (mut k, mut kp) = (m.sqrt(), kp0);
        let mut n = 0;
        let mut prod = 1.0;
        while k > K_SMALL && n < MAX_LANDEN {
            let s = 1.0 + kp;
            let k_next = k * k / (s * s);
            cks[n] = 2.0 * kp / s;
            kp = 2.0 * kp.sqrt() / s;
            k = k_next;
            ks[n] = k;
            prod *= 1.0 + k;
            n += 1;
        }
        Self { m, m1, kp: kp0, k: FRAC_PI_2 * prod, prod, ks, cks, m_last: k * k, n }
    }

    fn base(&self, r: f64) -> (f64, f64, f64) {
        let v = r / self.prod;
        let (mut s, mut c) = v.sin_cos();
        let mut d = 1.0 - 0.5 * self.m_last * s * s;
        for i in (0..self.n).rev() {
            let k = self.ks[i];
            let s2 = s * s;
            let den = 1.0 + k * s2;
            // 1 − k = 2k'/(1 + k') of the level above; (1 − k) + k c².
            let one_minus_k = self.cks[i];
            let s_new = (1.0 + k) * s / den;
            let c_new = c * d / den;
            let d_new = (one_minus_k + k * c * c) / den;
            s = s_new; c = c_new; d = d_new;
        }
        (s, c, d)
    }

    /// eval
    pub fn eval(&self, u: f64) -> (f64, f64, f64) {
        if self.m1 == 0.0 {
            let ch = u.cosh();
            return (u.tanh(), 1.0 / ch, 1.0 / ch);
        }
        if self.m == 0.0 {
            let (s, c) = u.sin_cos();
            return (s, c, 1.0);
        }
        let q = (u / self.k).round();
        let r = (-q).mul_add(self.k, u);
        let (s, c, d) = self.base(r);
        let kp = self.kp;
        match q.rem_euclid(4.0) as u8 {
            0 => (s, c, d),
            1 => (c / d, -kp * s / d, kp / d),
            2 => (-s, -c, d),
            _ => (-c / d, kp * s / d, kp / d),
        }
    }
    /// K
    pub fn k(&self) -> f64 { self.k }
}
