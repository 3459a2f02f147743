//! The step study's figure ([`StepFigure`]): against the batched RK4's step (in units of
//! C/|G|, log axis), per ε the worst cell over the bodies: the fraction of starts whose final
//! domain differs from DOP853's (left; a cell without any change is drawn on the floor, half a
//! start, and the criterion, the largest fraction of changed domains accepted, is dashed) and the mean error of the
//! first crossing's time in slow time (right).

use super::{bounds, key, legend, log_chart, titled_halves, DrawResult, Figure, LogAxes, GREY};
use plotters::coord::Shift;
use plotters::prelude::*;

/// One ε: per step, the worst cell's (step fraction, changed fraction, mean |Δτ|).
#[derive(Debug, Clone)]
pub struct StepSeries {
    /// Legend label, e.g. "ε = 1e-3".
    pub label: String,
    /// (step fraction, fraction of changed final domains, mean |Δτ| of the first crossing).
    pub points: Vec<(f64, f64, f64)>,
}

/// The figure of `overturn step-study`.
#[derive(Debug, Clone)]
pub struct StepFigure {
    /// Figure title.
    pub title: String,
    /// One series per ε.
    pub series: Vec<StepSeries>,
    /// The largest fraction of changed final domains the study accepts (a dashed line).
    pub criterion: f64,
    /// The floor of the left panel: half a start of a cell.
    pub floor: f64,
    /// The chosen default step (a vertical line), if any.
    pub default_step: Option<f64>,
    /// Size in pixels.
    pub size: (u32, u32),
}

/// Ten distinguishable colours, one per ε.
const EPS_COLOURS: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(230, 110, 0),
    RGBColor(23, 190, 207),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(188, 189, 34),
    RGBColor(80, 80, 80),
];

impl StepFigure {
    /// The x range: log₁₀ of the steps, padded.
    fn x_range(&self) -> (f64, f64) {
        let (lo, hi) = bounds(
            self.series
                .iter()
                .flat_map(|s| s.points.iter().map(|p| p.0.log10()))
                .chain(self.default_step.map(f64::log10)),
        );
        (lo - 0.05, hi + 0.05)
    }

    /// One panel: `value` of every point against the step, log–log; `floor` replaces values
    /// below it; `line` is a dashed horizontal criterion.
    fn draw_panel<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        y_desc: &str,
        value: fn(&(f64, f64, f64)) -> f64,
        floor: f64,
        line: Option<(f64, &str)>,
    ) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let (x0, x1) = self.x_range();
        let ys = self
            .series
            .iter()
            .flat_map(|s| s.points.iter().map(|p| value(p).max(floor)))
            .chain(line.map(|l| l.0))
            .map(f64::log10);
        let (ylo, yhi) = bounds(ys);
        let mut chart = log_chart(
            area,
            &LogAxes {
                x: x0..x1,
                y_log10: (ylo, yhi),
                x_desc: "batched RK4 step h, in units of C/|G|",
                y_desc,
                x_labels: None,
                y_label_area: 65,
                x_label: &|v| format!("{:.2}", 10f64.powf(*v)),
                y_label: &|v| format!("{v:.0e}"),
            },
        )?;
        if let Some((y, label)) = line {
            chart
                .draw_series(DashedLineSeries::new(
                    vec![(x0, y), (x1, y)],
                    6,
                    4,
                    GREY.stroke_width(1),
                ))?
                .label(label.to_owned())
                .legend(key(GREY));
        }
        if let Some(d) = self.default_step {
            let (lo, hi) = (10f64.powf(ylo.floor()), 10f64.powf(yhi.ceil()));
            chart
                .draw_series(LineSeries::new(
                    vec![(d.log10(), lo), (d.log10(), hi)],
                    BLACK.stroke_width(1),
                ))?
                .label(format!(
                    "the default step, {d}·C/|G| (at ε ≥ {:e}; √ε less below)",
                    crate::reduced::batch::DEFAULT_DT_EPS
                ))
                .legend(key(BLACK));
        }
        for (k, s) in self.series.iter().enumerate() {
            let c = EPS_COLOURS[k % EPS_COLOURS.len()];
            let pts: Vec<(f64, f64)> = s
                .points
                .iter()
                .map(|p| (p.0.log10(), value(p).max(floor)))
                .collect();
            chart.draw_series(LineSeries::new(pts.iter().copied(), c.stroke_width(2)))?;
            chart
                .draw_series(pts.iter().map(|&p| Circle::new(p, 3, c.filled())))?
                .label(s.label.clone())
                .legend(move |(x, y)| Circle::new((x + 10, y), 3, c.filled()));
        }
        legend(&mut chart, SeriesLabelPosition::UpperLeft, 13)?;
        Ok(())
    }
}

impl Figure for StepFigure {
    super::size_in_field!();

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let (left, right) = titled_halves(root, &self.title, self.size.0)?;
        let criterion = self.criterion;
        self.draw_panel(
            &left,
            "fraction of starts with another final domain (worst body)",
            |p| p.1,
            self.floor,
            Some((
                criterion,
                "criterion: 1 in 1000 (none: drawn at half a start)",
            )),
        )?;
        self.draw_panel(
            &right,
            "mean |Δτ| of the first crossing (worst body)",
            |p| p.2,
            1e-12,
            None,
        )?;
        Ok(())
    }
}
