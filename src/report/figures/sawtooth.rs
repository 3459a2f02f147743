//! The capture probability P₁,₂ against 2ρ*/Θ* ([`Sawtooth`]): the theory's triangle wave and
//! the Monte Carlo points ([`CapturePoint`]) with their intervals.

use super::{finite_points, key, legend, DrawResult, Figure, GREY, SERIES};
use plotters::coord::Shift;
use plotters::prelude::*;

/// One Monte Carlo point of the capture sawtooth: x = 2ρ*/Θ*, the measured fraction and its
/// interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CapturePoint {
    /// 2ρ*/Θ* at the disc's centre.
    pub x: f64,
    /// Fraction of the starts ending in D2.
    pub p: f64,
    /// Lower end of its interval.
    pub lo: f64,
    /// Upper end of its interval.
    pub hi: f64,
}

/// P₁,₂ against 2ρ*/Θ*: the paper's triangle wave (Case I for x < 1, Case II k odd and even
/// beyond), Monte Carlo points with their intervals for each ε, and the prediction averaged
/// over the starts of the disc.
#[derive(Debug, Clone)]
pub struct Sawtooth {
    /// Figure title.
    pub title: String,
    /// (legend label, points) per ε.
    pub series: Vec<(String, Vec<CapturePoint>)>,
    /// (x, the disc-averaged prediction).
    pub disc: Vec<(f64, f64)>,
    /// Horizontal offset between the series, in units of x (so intervals do not hide each
    /// other; the legend says so).
    pub offset: f64,
    /// Size in pixels.
    pub size: (u32, u32),
}

impl Figure for Sawtooth {
    super::size_in_field!();

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE)?;
        let x_max = self
            .series
            .iter()
            .flat_map(|(_, p)| p.iter().map(|q| q.x))
            .fold(1.0f64, f64::max)
            * 1.04;
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(55)
            .build_cartesian_2d(0.0..x_max, 0.0..1.0)?;
        chart
            .configure_mesh()
            .x_desc("2ρ*/Θ*")
            .y_desc("P₁,₂ (probability of capture into D2)")
            .light_line_style(WHITE.mix(0.0))
            .draw()?;
        // Case boundaries.
        let mut b = 1.0;
        while b < x_max {
            chart.draw_series(DashedLineSeries::new(
                vec![(b, 0.0), (b, 1.0)],
                3,
                5,
                GREY.stroke_width(1),
            ))?;
            b += 2.0;
        }
        for (x, text) in [(0.5, "Case I"), (2.0, "II, k = 1"), (4.0, "II, k = 2")] {
            if x < x_max {
                chart.draw_series(std::iter::once(Text::new(
                    text,
                    (x - 0.25, 0.05),
                    ("sans-serif", 14).into_font().color(&BLACK),
                )))?;
            }
        }
        let theory: Vec<(f64, f64)> = (0..=1000)
            .map(|k| {
                let x = x_max * f64::from(k) / 1000.0;
                let p = crate::theory::capture::probabilities(
                    1.0,
                    x / 2.0,
                    crate::rigid_body::Domain::D1,
                )
                .map_or(f64::NAN, |c| c.into_d2);
                (x, p)
            })
            .collect();
        chart
            .draw_series(LineSeries::new(theory, BLACK.stroke_width(2)))?
            .label("theory at the disc's centre (eqs. 12–14)")
            .legend(key(BLACK.stroke_width(2)));
        if !self.disc.is_empty() {
            chart
                .draw_series(DashedLineSeries::new(
                    finite_points(self.disc.iter().copied()),
                    4,
                    3,
                    GREY.stroke_width(2),
                ))?
                .label("theory averaged over the disc's starts (at the sweep points)")
                .legend(key(GREY.stroke_width(2)));
        }
        let n = self.series.len() as f64;
        for (k, (label, pts)) in self.series.iter().enumerate() {
            let colour = SERIES[k % SERIES.len()];
            let pts: Vec<&CapturePoint> = pts
                .iter()
                .filter(|q| [q.x, q.p, q.lo, q.hi].iter().all(|v| v.is_finite()))
                .collect();
            let dx = self.offset * (k as f64 - 0.5 * (n - 1.0));
            chart.draw_series(pts.iter().map(|q| {
                ErrorBar::new_vertical(q.x + dx, q.lo, q.p, q.hi, colour.stroke_width(1), 6)
            }))?;
            chart
                .draw_series(
                    pts.iter()
                        .map(|q| Circle::new((q.x + dx, q.p), 3, colour.filled())),
                )?
                .label(label.clone())
                .legend(move |(x, y)| Circle::new((x + 10, y), 3, colour.filled()));
        }
        legend(&mut chart, SeriesLabelPosition::UpperRight, 14)?;
        Ok(())
    }
}
