//! Level curves of a function of two variables on a rectangular grid: marching squares gives
//! the segments ([`trace`]), [`polylines`] joins them into paths (the phase portraits' curves).

/// Line segments of the level set {f = level} on a grid (marching squares).
///
/// `f` is sampled on the `n.0` × `n.1` cells of the rectangle `x` × `y`; each cell crossed by
/// the level gives one segment (two at a saddle). An empty grid gives no segments.
pub fn trace(
    f: &dyn Fn(f64, f64) -> f64,
    x: (f64, f64),
    y: (f64, f64),
    n: (usize, usize),
    level: f64,
) -> Vec<[(f64, f64); 2]> {
    let (dx, dy) = ((x.1 - x.0) / n.0 as f64, (y.1 - y.0) / n.1 as f64);
    let at = |i: usize, j: usize| (x.0 + dx * i as f64, y.0 + dy * j as f64);
    let vals: Vec<Vec<f64>> = (0..=n.0)
        .map(|i| {
            (0..=n.1)
                .map(|j| {
                    let (a, b) = at(i, j);
                    f(a, b) - level
                })
                .collect()
        })
        .collect();
    let mut segs = Vec::new();
    for i in 0..n.0 {
        for j in 0..n.1 {
            let corners = [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)];
            let mut pts = Vec::with_capacity(4);
            for k in 0..4 {
                // Each edge interpolated from its lower corner, so the two cells sharing it get
                // the same point, bit for bit.
                let (p, q) = {
                    let (a, b) = (corners[k], corners[(k + 1) % 4]);
                    if a <= b {
                        (a, b)
                    } else {
                        (b, a)
                    }
                };
                let (vp, vq) = (vals[p.0][p.1], vals[q.0][q.1]);
                if (vp < 0.0) != (vq < 0.0) {
                    let t = vp / (vp - vq);
                    let (a, b) = (at(p.0, p.1), at(q.0, q.1));
                    pts.push((a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1)));
                }
            }
            if pts.len() >= 2 {
                segs.push([pts[0], pts[1]]);
            }
            if pts.len() == 4 {
                segs.push([pts[2], pts[3]]);
            }
        }
    }
    segs
}

/// Joins segments that share end points (to 1e-12 of the domain) into polylines, so that a
/// closed level curve is one path instead of hundreds.
///
/// `scale` is the size of the domain, the unit of that tolerance.
pub fn polylines(segs: Vec<[(f64, f64); 2]>, scale: f64) -> Vec<Vec<(f64, f64)>> {
    use std::collections::HashMap;
    let key = |p: (f64, f64)| {
        (
            (p.0 / scale * 1e9).round() as i64,
            (p.1 / scale * 1e9).round() as i64,
        )
    };
    // A grid node exactly on the level gives zero-length segments: nothing to draw.
    let segs: Vec<[(f64, f64); 2]> = segs
        .into_iter()
        .filter(|s| key(s[0]) != key(s[1]))
        .collect();
    let mut ends: HashMap<(i64, i64), Vec<usize>> = HashMap::new();
    for (i, s) in segs.iter().enumerate() {
        ends.entry(key(s[0])).or_default().push(i);
        ends.entry(key(s[1])).or_default().push(i);
    }
    let mut used = vec![false; segs.len()];
    let mut out = Vec::new();
    for start in 0..segs.len() {
        if used[start] {
            continue;
        }
        used[start] = true;
        let mut line = std::collections::VecDeque::from(vec![segs[start][0], segs[start][1]]);
        // Extend at the back, then at the front.
        for back in [true, false] {
            loop {
                let tip = if back {
                    *line.back().unwrap()
                } else {
                    *line.front().unwrap()
                };
                let next = ends
                    .get(&key(tip))
                    .and_then(|v| v.iter().copied().find(|&j| !used[j]));
                let Some(j) = next else { break };
                used[j] = true;
                let other = if key(segs[j][0]) == key(tip) {
                    segs[j][1]
                } else {
                    segs[j][0]
                };
                if back {
                    line.push_back(other);
                } else {
                    line.push_front(other);
                }
            }
        }
        out.push(line.into_iter().collect());
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Marching squares on a circle x² + y² = r²: every vertex lies on it to the grid's
    /// interpolation error (h²/r for a grid step h: 1e-3 here). Radius √0.2 passes exactly
    /// through grid nodes such as (0.44, 0.08): their zero-length segments must not split the
    /// closed curve.
    #[test]
    fn contour_of_a_circle_lies_on_the_circle() {
        let f = |x: f64, y: f64| x * x + y * y;
        let segs = trace(&f, (-1.0, 1.0), (-1.0, 1.0), (200, 200), 0.2);
        assert!(segs.len() > 100);
        for s in &segs {
            for (x, y) in s {
                assert!(((x * x + y * y).sqrt() - 0.2f64.sqrt()).abs() < 1e-3);
            }
        }
        // Joined, the circle is one closed polyline.
        let n = segs.len();
        let lines = polylines(segs, 1.0);
        assert_eq!(lines.len(), 1);
        assert!(lines[0].len() > n / 2);
        let (a, b) = (lines[0][0], *lines[0].last().unwrap());
        assert!(
            (a.0 - b.0).abs() < 1e-12 && (a.1 - b.1).abs() < 1e-12,
            "not closed: {a:?} {b:?}"
        );
    }
}
