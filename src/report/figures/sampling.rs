//! The measured gain of Sobol starts ([`SamplingGain`]): on log–log axes, the variance of the
//! capture fraction against the points per replica n for random and Sobol starts (left), and
//! their ratio against ε√n/δ (right): the capture stripes' width O(ε) over the points' spacing
//! δ/√n in the disc.

use super::{bounds, key, legend, log_chart, titled_halves, DrawResult, Figure, LogAxes, GREY};
use plotters::coord::Shift;
use plotters::prelude::*;

/// One cell (body, ε) of the study.
#[derive(Debug, Clone)]
pub struct GainSeries {
    /// Legend label, e.g. "Case I, ε = 2e-3".
    pub label: String,
    /// ε/δ: the stripes' width in units of the disc's radius.
    pub eps_over_delta: f64,
    /// Per n: (n, var_sobol, its 95% interval lo, hi, var_binomial, var_random).
    pub points: Vec<(f64, f64, f64, f64, f64, f64)>,
}

/// Variance against n (left) and the gain var_binomial/var_sobol against ε√n/δ (right).
#[derive(Debug, Clone)]
pub struct SamplingGain {
    /// Figure title.
    pub title: String,
    /// One series per cell.
    pub series: Vec<GainSeries>,
    /// Size in pixels.
    pub size: (u32, u32),
}

/// `x` to two significant digits, e.g. 0.63, 1.6, 25.
fn two_digits(x: f64) -> String {
    let decimals = (1 - x.abs().log10().floor() as i32).max(0) as usize;
    format!("{x:.decimals$}")
}

/// Six distinguishable colours, one per cell.
const CELLS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(230, 110, 0),
    RGBColor(23, 190, 207),
];

/// One measured point of a cell, as in [`GainSeries::points`]: (n, var_sobol, its 95%
/// interval lo, hi, var_binomial, var_random).
type GainPoint = (f64, f64, f64, f64, f64, f64);

/// The gain of every point of `s` with a positive Sobol variance: (ε√n/δ, var_binomial over
/// var_sobol, and over the upper and the lower end of var_sobol's interval).
fn gains(s: &GainSeries) -> impl Iterator<Item = (f64, f64, f64, f64)> + '_ {
    s.points.iter().filter(|p| p.1 > 0.0).map(move |p| {
        (
            p.0.sqrt() * s.eps_over_delta,
            p.4 / p.1,
            p.4 / p.3,
            p.4 / p.2.max(1e-300),
        )
    })
}

impl SamplingGain {
    /// Every point of every cell.
    fn all(&self) -> impl Iterator<Item = &GainPoint> {
        self.series.iter().flat_map(|s| s.points.iter())
    }

    /// The left panel: the variances against n, one colour per cell.
    fn draw_variances<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let (nlo, nhi) = bounds(self.all().map(|p| p.0.log2()));
        let (vlo, vhi) = bounds(
            self.all()
                .flat_map(|p| [p.2, p.3, p.4, p.5])
                .filter(|v| *v > 0.0)
                .map(f64::log10),
        );
        // x is log₂ n on a linear axis, labelled with n itself (a log axis labels only 10^k).
        let mut chart = log_chart(
            area,
            &LogAxes {
                x: (nlo - 0.3)..(nhi + 0.3),
                y_log10: (vlo, vhi),
                x_desc: "points per replica n",
                y_desc: "variance of the fraction ending in D2",
                x_labels: Some(((nhi - nlo) as usize + 1).max(2)),
                y_label_area: 65,
                x_label: &|m| format!("{:.0}", 2f64.powf(m.round())),
                y_label: &|v| format!("{v:.0e}"),
            },
        )?;
        for (k, s) in self.series.iter().enumerate() {
            let c = CELLS[k % CELLS.len()];
            let bin: Vec<(f64, f64)> = s.points.iter().map(|p| (p.0.log2(), p.4)).collect();
            chart.draw_series(DashedLineSeries::new(bin, 5, 4, c.stroke_width(1)))?;
            chart.draw_series(
                s.points
                    .iter()
                    .filter(|p| p.5 > 0.0)
                    .map(|p| Cross::new((p.0.log2(), p.5), 4, c.stroke_width(1))),
            )?;
            let sob: Vec<&GainPoint> = s.points.iter().filter(|p| p.1 > 0.0).collect();
            chart.draw_series(LineSeries::new(
                sob.iter().map(|p| (p.0.log2(), p.1)),
                c.stroke_width(2),
            ))?;
            chart.draw_series(sob.iter().map(|p| {
                ErrorBar::new_vertical(p.0.log2(), p.2.max(1e-300), p.1, p.3, c.stroke_width(1), 5)
            }))?;
            chart
                .draw_series(
                    sob.iter()
                        .map(|p| Circle::new((p.0.log2(), p.1), 3, c.filled())),
                )?
                .label(s.label.clone())
                .legend(move |(x, y)| Circle::new((x + 10, y), 3, c.filled()));
        }
        chart
            .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())?
            .label("dashed: random, p(1 − p)/n; ×: measured")
            .legend(key(GREY.stroke_width(1)));
        legend(&mut chart, SeriesLabelPosition::LowerLeft, 13)?;
        Ok(())
    }

    /// The right panel: the gain against ε√n/δ, one colour per cell.
    fn draw_gains<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let (xlo, xhi) = bounds(
            self.all()
                .zip(
                    self.series
                        .iter()
                        .flat_map(|s| s.points.iter().map(move |_| s.eps_over_delta)),
                )
                .map(|(p, e)| (p.0.sqrt() * e).log10()),
        );
        let (glo, ghi) = bounds(
            self.series
                .iter()
                .flat_map(gains)
                .flat_map(|g| [g.1, g.2, g.3.min(1e6)])
                .filter(|g| *g > 0.0)
                .map(f64::log10),
        );
        // x is log₁₀(ε√n/δ) on a linear axis, labelled with ε√n/δ.
        let mut chart = log_chart(
            area,
            &LogAxes {
                x: (xlo - 0.1)..(xhi + 0.1),
                y_log10: (glo.min(0.0), ghi),
                x_desc: "ε√n/δ: stripe width ε over the points' spacing δ/√n",
                y_desc: "gain: binomial variance / Sobol variance",
                x_labels: None,
                y_label_area: 55,
                x_label: &|v| two_digits(10f64.powf(*v)),
                y_label: &|v| format!("{v:.0}"),
            },
        )?;
        let (x0, x1) = (xlo - 0.1, xhi + 0.1);
        chart
            .draw_series(DashedLineSeries::new(
                vec![(x0, 1.0), (x1, 1.0)],
                6,
                4,
                GREY.stroke_width(1),
            ))?
            .label("no gain")
            .legend(key(GREY));
        for (k, s) in self.series.iter().enumerate() {
            let c = CELLS[k % CELLS.len()];
            let g: Vec<(f64, f64, f64, f64)> =
                gains(s).map(|q| (q.0.log10(), q.1, q.2, q.3)).collect();
            chart.draw_series(LineSeries::new(
                g.iter().map(|q| (q.0, q.1)),
                c.stroke_width(2),
            ))?;
            chart.draw_series(
                g.iter()
                    .map(|q| ErrorBar::new_vertical(q.0, q.2, q.1, q.3, c.stroke_width(1), 5)),
            )?;
            chart
                .draw_series(g.iter().map(|q| Circle::new((q.0, q.1), 3, c.filled())))?
                .label(s.label.clone())
                .legend(move |(x, y)| Circle::new((x + 10, y), 3, c.filled()));
        }
        legend(&mut chart, SeriesLabelPosition::UpperLeft, 13)?;
        Ok(())
    }
}

impl Figure for SamplingGain {
    super::size_in_field!();

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let (left, right) = titled_halves(root, &self.title, self.size.0)?;
        // Left: variance against n.
        self.draw_variances(&left)?;
        // Right: the gain against ε√n/δ.
        self.draw_gains(&right)?;
        Ok(())
    }
}
