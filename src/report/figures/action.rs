//! The action of one trajectory against τ ([`ActionFigure`]), with the separatrix value, I0,
//! the predicted τ* and the measured crossing.

use super::{bounds, finite_points, key, legend, DrawResult, Figure, AFTER, BEFORE, GREY};
use plotters::coord::Shift;
use plotters::prelude::*;

/// The action of one trajectory against τ, with the separatrix value S(τ)/2π it meets at the
/// crossing, the initial action I0, the predicted τ* and the measured crossing.
#[derive(Debug, Clone)]
pub struct ActionFigure {
    /// Figure title.
    pub title: String,
    /// (τ, action) along the trajectory.
    pub action: Vec<(f64, f64)>,
    /// (τ, S(τ)/2π).
    pub separatrix: Vec<(f64, f64)>,
    /// I0, the action at τ = 0.
    pub i0: f64,
    /// Predicted τ*.
    pub tau_star: Option<f64>,
    /// Measured first crossing.
    pub tau_cross: Option<f64>,
    /// Size in pixels.
    pub size: (u32, u32),
}

impl Figure for ActionFigure {
    super::size_in_field!();

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE)?;
        let all = self
            .action
            .iter()
            .chain(&self.separatrix)
            .map(|p| p.1)
            .chain(std::iter::once(self.i0));
        let (lo, hi) = bounds(all);
        let pad = 0.08 * (hi - lo).max(1e-12);
        let (t0, t1) = bounds(self.action.iter().map(|p| p.0));
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(t0..t1, (lo - pad)..(hi + pad))?;
        chart
            .configure_mesh()
            .x_desc("τ = εt")
            .y_desc("action I (M·L²/T, as |G|)")
            .light_line_style(WHITE.mix(0.0))
            .draw()?;
        let cross = self.tau_cross;
        for (colour, label, after) in [
            (BEFORE, "action I(τ) before the crossing", false),
            (AFTER, "action I(τ) after the crossing", true),
        ] {
            let pts: Vec<(f64, f64)> = finite_points(
                self.action
                    .iter()
                    .copied()
                    .filter(|(t, _)| cross.is_some_and(|c| *t >= c) == after),
            );
            if pts.is_empty() {
                continue;
            }
            chart
                .draw_series(LineSeries::new(pts, colour.stroke_width(2)))?
                .label(label)
                .legend(key(colour.stroke_width(2)));
        }
        chart
            .draw_series(DashedLineSeries::new(
                finite_points(self.separatrix.iter().copied()),
                8,
                5,
                BLACK.stroke_width(1),
            ))?
            .label("S(τ)/2π (the separatrix)")
            .legend(key(BLACK));
        chart
            .draw_series(DashedLineSeries::new(
                vec![(t0, self.i0), (t1, self.i0)],
                3,
                4,
                GREY.stroke_width(1),
            ))?
            .label(format!("I0 = {:.5}", self.i0))
            .legend(key(GREY));
        let vline = |t: f64| vec![(t, lo - pad), (t, hi + pad)];
        if let Some(t) = self.tau_star {
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vline(t),
                    RED.stroke_width(2),
                )))?
                .label(format!("predicted τ* = {t:.4}"))
                .legend(key(RED.stroke_width(2)));
        }
        if let Some(t) = self.tau_cross {
            chart
                .draw_series(DashedLineSeries::new(vline(t), 6, 4, BLACK.stroke_width(2)))?
                .label(format!("measured crossing τ = {t:.4}"))
                .legend(key(BLACK.stroke_width(2)));
        }
        legend(&mut chart, SeriesLabelPosition::UpperLeft, 14)?;
        Ok(())
    }
}
