//! Figures rendered headless to PNG and SVG with plotters and a bundled font (DejaVu Sans from
//! the `dejavu` crate, Bitstream Vera licence): no system fonts are read.
//!
//! Today: the Euler–Poinsot phase portrait on the Deprit cylinder (l ∈ [0, 2π], L ∈ [−G, G]) with
//! level curves of E, the separatrices E = 0, the domains D1–D4 labelled, and a trajectory
//! overlaid.

use crate::theory::portrait::Moments;
use plotters::prelude::*;
use std::path::Path;

/// Failures of rendering.
#[derive(Debug, thiserror::Error)]
pub enum FigureError {
    /// The plotting backend failed (a file that cannot be written, a bad size).
    #[error("{path}: cannot render the figure: {message}")]
    Render {
        /// The output file.
        path: String,
        /// The backend's message.
        message: String,
    },
}

/// Registers the bundled font once, under the family the default labels use.
fn font() -> Result<(), FigureError> {
    static DONE: std::sync::OnceLock<Result<(), String>> = std::sync::OnceLock::new();
    DONE.get_or_init(|| {
        plotters::style::register_font(
            "sans-serif",
            plotters::style::FontStyle::Normal,
            dejavu::sans::regular(),
        )
        .map_err(|_| "the bundled font is not a valid font".to_owned())
    })
    .clone()
    .map_err(|message| FigureError::Render {
        path: "(font)".to_owned(),
        message,
    })
}

/// 2E/G² at (l, L) on the sphere of radius `g`.
fn energy(m: &Moments, g: f64, l: f64, big_l: f64) -> f64 {
    let s2 = (g * g - big_l * big_l).max(0.0);
    let g1 = s2.sqrt() * l.sin();
    (m.q() * big_l * big_l - m.p() * g1 * g1) / (g * g)
}

/// Line segments of the level set {f = level} on a grid (marching squares).
fn contour(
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
fn polylines(segs: Vec<[(f64, f64); 2]>, scale: f64) -> Vec<Vec<(f64, f64)>> {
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

/// The phase portrait for moments `m` and |G| = `g` (title `title`), with `trajectory` (points
/// (l, L)) overlaid, written to `png` and `svg` at `size` pixels.
pub fn phase_portrait(
    m: &Moments,
    g: f64,
    title: &str,
    trajectory: &[(f64, f64)],
    png: &Path,
    svg: &Path,
    size: (u32, u32),
) -> Result<(), FigureError> {
    font()?;
    let err = |path: &Path| {
        let path = path.display().to_string();
        move |e: Box<dyn std::error::Error>| FigureError::Render {
            path: path.clone(),
            message: e.to_string(),
        }
    };
    draw_portrait(
        BitMapBackend::new(png, size).into_drawing_area(),
        m,
        g,
        title,
        trajectory,
    )
    .map_err(err(png))?;
    draw_portrait(
        SVGBackend::new(svg, size).into_drawing_area(),
        m,
        g,
        title,
        trajectory,
    )
    .map_err(err(svg))?;
    Ok(())
}

/// The same figure as RGB pixels (3 bytes each, row by row), for checks.
pub fn phase_portrait_pixels(
    m: &Moments,
    g: f64,
    title: &str,
    trajectory: &[(f64, f64)],
    size: (u32, u32),
) -> Result<Vec<u8>, FigureError> {
    font()?;
    let mut buf = vec![0u8; 3 * size.0 as usize * size.1 as usize];
    draw_portrait(
        BitMapBackend::with_buffer(&mut buf, size).into_drawing_area(),
        m,
        g,
        title,
        trajectory,
    )
    .map_err(|e| FigureError::Render {
        path: "(buffer)".to_owned(),
        message: e.to_string(),
    })?;
    Ok(buf)
}

fn draw_portrait<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    m: &Moments,
    g: f64,
    title: &str,
    trajectory: &[(f64, f64)],
) -> Result<(), Box<dyn std::error::Error>>
where
    DB::ErrorType: 'static,
{
    use std::f64::consts::PI;
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(55)
        .build_cartesian_2d(0.0..2.0 * PI, -g..g)?;
    chart
        .configure_mesh()
        .x_desc("l (rad)")
        .y_desc("L = G3")
        .disable_mesh()
        .draw()?;
    let f = |l: f64, big_l: f64| energy(m, g, l, big_l);
    let (lo, hi) = (-m.p(), m.q());
    let grid = (360, 180);
    for k in 1..10 {
        let level = lo + (hi - lo) * k as f64 / 10.0;
        if level.abs() < 1e-9 {
            continue;
        }
        for line in polylines(contour(&f, (0.0, 2.0 * PI), (-g, g), grid, level), g) {
            chart.draw_series(std::iter::once(PathElement::new(
                line,
                RGBColor(150, 150, 150),
            )))?;
        }
    }
    for line in polylines(contour(&f, (0.0, 2.0 * PI), (-g, g), grid, 0.0), g) {
        chart.draw_series(std::iter::once(PathElement::new(
            line,
            BLACK.stroke_width(2),
        )))?;
    }
    chart.draw_series(
        trajectory
            .iter()
            .map(|&(l, big_l)| Circle::new((l, big_l), 1, BLUE.filled())),
    )?;
    for (text, l, big_l) in [
        ("D1", PI, 0.85 * g),
        ("D4", PI, -0.85 * g),
        ("D2", 0.5 * PI, 0.0),
        ("D3", 1.5 * PI, 0.0),
    ] {
        chart.draw_series(std::iter::once(Text::new(
            text,
            (l, big_l),
            ("sans-serif", 18).into_font().color(&RED),
        )))?;
    }
    root.present()?;
    Ok(())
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
        let segs = contour(&f, (-1.0, 1.0), (-1.0, 1.0), (200, 200), 0.2);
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
