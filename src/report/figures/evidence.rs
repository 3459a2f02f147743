//! A full engine's evidence ([`EvidenceFigure`]): for each body and ε, the capture fraction P₁,₂
//! of the full ensemble (rapier or MuJoCo) and of the reduced model on the same starts, with their intervals, beside
//! the formula at the disc's centre and averaged over the disc.

use super::{bounds, key, legend, DrawResult, Figure, AFTER, BEFORE, GREY};
use plotters::coord::Shift;
use plotters::prelude::*;

/// A fraction with its 95% interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interval {
    /// The fraction.
    pub p: f64,
    /// Lower end of the fraction's interval.
    pub lo: f64,
    /// Upper end of the fraction's interval.
    pub hi: f64,
}

/// One body and ε of the evidence.
#[derive(Debug, Clone, PartialEq)]
pub struct EvidenceEntry {
    /// What it is (body, case, ε), written under it.
    pub label: String,
    /// The formula at the disc's centre.
    pub theory: f64,
    /// The formula averaged over the starts.
    pub theory_disc: f64,
    /// The full engine's ensemble, plain.
    pub full: Interval,
    /// The full fraction with the reduced model as control variate.
    pub full_cv: Interval,
    /// The reduced model (its large run, whose first starts are the full engine's).
    pub reduced: Interval,
}

/// P₁,₂ by a full engine, by the reduced model and by the formula, side by side per body and ε.
#[derive(Debug, Clone)]
pub struct EvidenceFigure {
    /// Figure title.
    pub title: String,
    /// The full engine's name in the legend (`rapier`, `MuJoCo`).
    pub engine: String,
    /// The entries, left to right.
    pub entries: Vec<EvidenceEntry>,
    /// Size in pixels.
    pub size: (u32, u32),
}

impl Figure for EvidenceFigure {
    super::size_in_field!();

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE)?;
        let (lo, hi) = bounds(self.entries.iter().flat_map(|e| {
            [
                e.theory,
                e.theory_disc,
                e.full.lo,
                e.full.hi,
                e.full_cv.lo,
                e.full_cv.hi,
                e.reduced.lo,
                e.reduced.hi,
            ]
        }));
        let pad = 0.15 * (hi - lo).max(0.05);
        let n = self.entries.len().max(1) as f64;
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(50)
            .y_label_area_size(60)
            .build_cartesian_2d(-0.5..n - 0.5, (lo - pad).max(0.0)..1.0)?;
        let labels: Vec<String> = self.entries.iter().map(|e| e.label.clone()).collect();
        chart
            .configure_mesh()
            .x_labels(self.entries.len().max(1))
            .x_label_formatter(&|x| {
                let i = x.round();
                if (x - i).abs() < 1e-9 && i >= 0.0 {
                    labels.get(i as usize).cloned().unwrap_or_default()
                } else {
                    String::new()
                }
            })
            .y_desc("P₁,₂ (fraction ending in D2)")
            .light_line_style(WHITE.mix(0.0))
            .draw()?;
        let xs = |i: usize, dx: f64| i as f64 + dx;
        chart
            .draw_series(self.entries.iter().enumerate().map(|(i, e)| {
                PathElement::new(
                    vec![(xs(i, -0.35), e.theory), (xs(i, 0.35), e.theory)],
                    BLACK.stroke_width(2),
                )
            }))?
            .label("formula at the disc's centre (eqs. 12–14)")
            .legend(key(BLACK.stroke_width(2)));
        for (i, e) in self.entries.iter().enumerate() {
            chart.draw_series(DashedLineSeries::new(
                vec![(xs(i, -0.35), e.theory_disc), (xs(i, 0.35), e.theory_disc)],
                4,
                3,
                GREY.stroke_width(2),
            ))?;
        }
        chart
            .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())?
            .label("formula averaged over the starts")
            .legend(key(GREY.stroke_width(2)));
        for (name, dx, colour, pick) in [
            (
                "reduced model, the large run (95% interval)".to_owned(),
                -0.15,
                BEFORE,
                (|e: &EvidenceEntry| e.reduced) as fn(&EvidenceEntry) -> Interval,
            ),
            (
                format!("{}, plain fraction (95% interval)", self.engine),
                0.0,
                GREY,
                |e: &EvidenceEntry| e.full,
            ),
            (
                format!(
                    "{}, reduced model as control variate (95% interval)",
                    self.engine
                ),
                0.15,
                AFTER,
                |e: &EvidenceEntry| e.full_cv,
            ),
        ] {
            chart.draw_series(self.entries.iter().enumerate().map(|(i, e)| {
                let q = pick(e);
                ErrorBar::new_vertical(xs(i, dx), q.lo, q.p, q.hi, colour.stroke_width(2), 8)
            }))?;
            chart
                .draw_series(
                    self.entries
                        .iter()
                        .enumerate()
                        .map(|(i, e)| Circle::new((xs(i, dx), pick(e).p), 4, colour.filled())),
                )?
                .label(name)
                .legend(move |(x, y)| Circle::new((x + 10, y), 4, colour.filled()));
        }
        // The axis runs up to 1 so that the legend has the room above the data.
        legend(&mut chart, SeriesLabelPosition::UpperMiddle, 14)?;
        Ok(())
    }
}
