//! rapier against the reduced model from the same state ([`CompareFigure`]): G around the
//! crossing and |ΔG|/|G| over the whole run.

use super::{bounds, key, legend, DrawResult, Figure, COMPONENT, GREY, SERIES};
use plotters::coord::Shift;
use plotters::prelude::*;

/// Differences below this are not drawn on the log axis (the first rows are exactly 0, and
/// 1e-12 is below any difference the runs resolve: their rounding is ~1e-13 of |G|).
const LOG_FLOOR: f64 = 1e-12;

/// The rapier model against the reduced model from the same state: G components in a window
/// around the crossing (top), and |ΔG|/|G| over the whole run on a log scale (bottom), with the
/// Richardson-extrapolated difference where present.
#[derive(Debug, Clone)]
pub struct CompareFigure {
    /// Figure title.
    pub title: String,
    /// Times t.
    pub t: Vec<f64>,
    /// rapier's G in principal axes (the top panel's solid lines).
    pub full: Vec<[f64; 3]>,
    /// What `full` is, for the legend ("rapier", "rapier, Richardson").
    pub full_label: String,
    /// The reduced model's G.
    pub reduced: Vec<[f64; 3]>,
    /// |ΔG|/|G| of the single run.
    pub diff: Vec<f64>,
    /// |ΔG|/|G| of the Richardson extrapolation.
    pub richardson_diff: Option<Vec<f64>>,
    /// Further differences for the bottom panel, each with its legend (MuJoCo against the
    /// reduced model in the three-way comparison).
    pub more_diffs: Vec<(String, Vec<f64>)>,
    /// t of the reduced model's first crossing.
    pub t_cross: Option<f64>,
    /// The window of the top panel.
    pub window: (f64, f64),
    /// Size in pixels.
    pub size: (u32, u32),
}

/// The grey vertical line of the reduced model's crossing at `tc`, from `y0` to `y1`.
fn crossing_line(tc: f64, y0: f64, y1: f64) -> PathElement<(f64, f64)> {
    PathElement::new(vec![(tc, y0), (tc, y1)], GREY.stroke_width(2))
}

impl CompareFigure {
    /// An error unless every column has one value per time.
    fn check_lengths(&self) -> DrawResult {
        let n = self.t.len();
        let rich_len = self.richardson_diff.as_ref().map_or(n, Vec::len);
        if [
            self.full.len(),
            self.reduced.len(),
            self.diff.len(),
            rich_len,
        ]
        .iter()
        .chain(
            self.more_diffs
                .iter()
                .map(|(_, d)| d.len())
                .collect::<Vec<_>>()
                .iter(),
        )
        .any(|&k| k != n)
        {
            return Err(format!(
                "the comparison's columns differ in length: t {n}, rapier {}, reduced {}, difference {}, Richardson {rich_len}",
                self.full.len(),
                self.reduced.len(),
                self.diff.len()
            )
            .into());
        }
        Ok(())
    }

    /// The rows inside the window of the top panel whose G components are all finite.
    fn in_window(&self) -> Vec<usize> {
        let (w0, w1) = self.window;
        (0..self.t.len())
            .filter(|&i| {
                self.t[i] >= w0
                    && self.t[i] <= w1
                    && self.full[i]
                        .iter()
                        .chain(&self.reduced[i])
                        .all(|x| x.is_finite())
            })
            .collect()
    }

    /// The top panel: the G components of both models in the window around the crossing.
    fn draw_window<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let (w0, w1) = self.window;
        let in_window = self.in_window();
        let (glo, ghi) = bounds(
            in_window
                .iter()
                .flat_map(|&i| self.full[i].iter().chain(&self.reduced[i]).copied()),
        );
        let mut chart = ChartBuilder::on(area)
            .caption(
                format!(
                    "t ∈ [{w0:.0}, {w1:.0}]: G in principal axes (solid: {}; dashed: reduced; grey: the reduced model's crossing)",
                    self.full_label
                ),
                ("sans-serif", 15),
            )
            .margin(10)
            .x_label_area_size(35)
            .y_label_area_size(60)
            .build_cartesian_2d(w0..w1, (glo - 0.05)..(ghi + 0.05))?;
        chart
            .configure_mesh()
            .x_desc("t")
            .x_label_formatter(&|x| format!("{x:.0}"))
            .y_desc("G in principal axes")
            .y_label_formatter(&|y| format!("{:.1}", if y.abs() < 1e-9 { 0.0 } else { *y }))
            .light_line_style(WHITE.mix(0.0))
            .draw()?;
        let short = if self.full_label.contains("extrapolated") {
            "rapier, extrapolated"
        } else {
            "rapier"
        };
        for (k, name) in ["G1", "G2", "G3"].iter().enumerate() {
            let colour = COMPONENT[k];
            chart
                .draw_series(LineSeries::new(
                    in_window.iter().map(|&i| (self.t[i], self.full[i][k])),
                    colour.stroke_width(2),
                ))?
                .label(format!("{name} {short}"))
                .legend(key(colour.stroke_width(2)));
            chart
                .draw_series(DashedLineSeries::new(
                    in_window.iter().map(|&i| (self.t[i], self.reduced[i][k])),
                    5,
                    4,
                    BLACK.stroke_width(1),
                ))?
                .label(format!("{name} reduced"))
                .legend(key(BLACK));
        }
        if let Some(tc) = self.t_cross.filter(|t| *t >= w0 && *t <= w1) {
            chart.draw_series(std::iter::once(crossing_line(tc, glo - 0.05, ghi + 0.05)))?;
        }
        legend(&mut chart, SeriesLabelPosition::UpperLeft, 12)?;
        Ok(())
    }

    /// The points (t, d) of a difference column above [`LOG_FLOOR`] (the log axis's bottom).
    fn above_floor(&self, d: &[f64]) -> Vec<(f64, f64)> {
        self.t
            .iter()
            .zip(d)
            .filter(|(t, d)| t.is_finite() && **d > LOG_FLOOR)
            .map(|(t, d)| (*t, *d))
            .collect()
    }

    /// The bottom panel: every |ΔG|/|G| over the whole run on a log scale.
    fn draw_differences<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let floor = LOG_FLOOR;
        let rich = self.richardson_diff.as_deref().unwrap_or(&[]);
        let (dlo, dhi) = bounds(
            self.diff
                .iter()
                .chain(rich)
                .chain(self.more_diffs.iter().flat_map(|(_, d)| d.iter()))
                .copied()
                .filter(|d| *d > floor)
                .map(f64::log10),
        );
        let (t0, t1) = bounds(self.t.iter().copied());
        let mut chart = ChartBuilder::on(area)
            .caption("the whole run: |ΔG|/|G|", ("sans-serif", 15))
            .margin(10)
            .x_label_area_size(35)
            .y_label_area_size(60)
            .build_cartesian_2d(
                t0..t1,
                (10f64.powf(dlo.floor())..10f64.powf(dhi.ceil())).log_scale(),
            )?;
        chart
            .configure_mesh()
            .x_desc("t")
            .x_label_formatter(&|x| format!("{x:.0}"))
            .y_desc("|ΔG|/|G|")
            .y_label_formatter(&|y| format!("{y:.0e}"))
            .light_line_style(WHITE.mix(0.0))
            .draw()?;
        chart
            .draw_series(LineSeries::new(
                self.above_floor(&self.diff),
                SERIES[0].stroke_width(1),
            ))?
            .label("rapier at dt against reduced")
            .legend(key(SERIES[0].stroke_width(2)));
        if !rich.is_empty() {
            chart
                .draw_series(LineSeries::new(
                    self.above_floor(rich),
                    SERIES[1].stroke_width(1),
                ))?
                .label("Richardson (dt, dt/2, dt/4) against reduced")
                .legend(key(SERIES[1].stroke_width(2)));
        }
        for (k, (label, d)) in self.more_diffs.iter().enumerate() {
            let colour = SERIES[(2 + k) % SERIES.len()];
            chart
                .draw_series(LineSeries::new(self.above_floor(d), colour.stroke_width(1)))?
                .label(label.clone())
                .legend(key(colour.stroke_width(2)));
        }
        if let Some(tc) = self.t_cross {
            chart
                .draw_series(std::iter::once(crossing_line(
                    tc,
                    10f64.powf(dlo.floor()),
                    10f64.powf(dhi.ceil()),
                )))?
                .label("the reduced model's crossing")
                .legend(key(GREY.stroke_width(2)));
        }
        legend(&mut chart, SeriesLabelPosition::UpperLeft, 12)?;
        Ok(())
    }
}

impl Figure for CompareFigure {
    super::size_in_field!();

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        self.check_lengths()?;
        root.fill(&WHITE)?;
        let root = root.titled(&self.title, ("sans-serif", 20))?;
        let (top, bottom) = root.split_vertically(root.dim_in_pixel().1 * 55 / 100);
        self.draw_window(&top)?;
        // The difference, log scale.
        self.draw_differences(&bottom)?;
        Ok(())
    }
}
