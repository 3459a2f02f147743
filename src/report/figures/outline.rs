//! A body drawn at a few τ ([`BodyFigure`]): the outlines of its base, links, balls and rotors
//! projected on two planes of the base frame, one column per τ.

use super::{DrawResult, Figure, COMPONENT, GREY};
use plotters::coord::Shift;
use plotters::prelude::*;

/// One part's outline at one τ: a closed polygon in each of the two projections.
#[derive(Debug, Clone, PartialEq)]
pub struct PartOutline {
    /// The part's kind, which picks its colour: `base`, `link`, `ball` or `rotor`.
    pub kind: &'static str,
    /// The polygon in the first projection (its two axes), then in the second.
    pub polygons: [Vec<(f64, f64)>; 2],
}

/// The body at several τ: per τ, every part's outline in two projections of the base frame.
#[derive(Debug, Clone)]
pub struct BodyFigure {
    /// Figure title.
    pub title: String,
    /// The names of the projections' axes, e.g. [("x", "y"), ("x", "z")].
    pub planes: [(&'static str, &'static str); 2],
    /// (τ, the parts' outlines) per column.
    pub columns: Vec<(f64, Vec<PartOutline>)>,
    /// Size in pixels.
    pub size: (u32, u32),
}

impl BodyFigure {
    /// The square window, the same in every panel, that holds every outline with a margin.
    fn window(&self) -> (f64, f64, f64) {
        let pts = || {
            self.columns
                .iter()
                .flat_map(|(_, parts)| parts.iter())
                .flat_map(|p| p.polygons.iter().flatten())
        };
        let (mut lo, mut hi) = ((f64::MAX, f64::MAX), (f64::MIN, f64::MIN));
        for &(a, b) in pts() {
            lo = (lo.0.min(a), lo.1.min(b));
            hi = (hi.0.max(a), hi.1.max(b));
        }
        let half = 0.55 * (hi.0 - lo.0).max(hi.1 - lo.1).max(1e-9);
        (0.5 * (lo.0 + hi.0), 0.5 * (lo.1 + hi.1), half)
    }
}

impl Figure for BodyFigure {
    super::size_in_field!();

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE)?;
        let root = root.titled(&self.title, ("sans-serif", 20))?;
        let n = self.columns.len().max(1);
        let cells = root.split_evenly((2, n));
        let (cx, cy, half) = self.window();
        for (row, plane) in self.planes.iter().enumerate() {
            for (col, (tau, parts)) in self.columns.iter().enumerate() {
                let area = &cells[row * n + col];
                let mut chart = ChartBuilder::on(area)
                    .caption(
                        format!("τ = {tau}: {}–{} plane", plane.0, plane.1),
                        ("sans-serif", 15),
                    )
                    .margin(8)
                    .x_label_area_size(28)
                    .y_label_area_size(40)
                    .build_cartesian_2d(cx - half..cx + half, cy - half..cy + half)?;
                chart
                    .configure_mesh()
                    .x_desc(plane.0)
                    .y_desc(plane.1)
                    .x_labels(5)
                    .y_labels(5)
                    .light_line_style(WHITE.mix(0.0))
                    .draw()?;
                for p in parts {
                    let colour = match p.kind {
                        "base" => GREY,
                        "link" => COMPONENT[0],
                        "ball" => COMPONENT[1],
                        _ => COMPONENT[2],
                    };
                    let poly = &p.polygons[row];
                    chart.draw_series(std::iter::once(Polygon::new(
                        poly.clone(),
                        colour.mix(0.25).filled(),
                    )))?;
                    let mut closed = poly.clone();
                    closed.extend(poly.first().copied());
                    chart.draw_series(LineSeries::new(closed, colour.stroke_width(2)))?;
                }
            }
        }
        Ok(())
    }
}

/// The convex hull of `pts` (Andrew's monotone chain), counter-clockwise.
pub fn convex_hull(mut pts: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    pts.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    pts.dedup();
    if pts.len() < 3 {
        return pts;
    }
    let cross = |o: (f64, f64), a: (f64, f64), b: (f64, f64)| {
        (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0)
    };
    let mut hull: Vec<(f64, f64)> = Vec::with_capacity(2 * pts.len());
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &(f64, f64)>> = if pass == 0 {
            Box::new(pts.iter())
        } else {
            Box::new(pts.iter().rev())
        };
        for &p in iter {
            while hull.len() >= start + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0.0
            {
                hull.pop();
            }
            hull.push(p);
        }
        hull.pop();
    }
    hull
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_hull_of_a_square_with_inner_points_is_its_corners() {
        let pts = vec![
            (0.0, 0.0),
            (1.0, 0.0),
            (0.5, 0.5),
            (1.0, 1.0),
            (0.0, 1.0),
            (0.2, 0.7),
            (1.0, 0.5),
        ];
        let h = convex_hull(pts);
        assert_eq!(h, vec![(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]);
    }
}
