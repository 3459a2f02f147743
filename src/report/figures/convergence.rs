//! The finite-ε law ([`ConvergenceFigure`]): on log–log axes, |measured − formula over the
//! disc| of the capture fraction against ε (left) and |mean overturn-time offset| against ε
//! (right), per body and δ, with 2σ error bars, open markers where the departure is not
//! resolved (drawn at |d| + 2σ, a bound), and the fitted power laws as lines.

use super::{bounds, legend, log_chart, titled_halves, DrawResult, Figure, LogAxes};
use plotters::coord::Shift;
use plotters::prelude::*;

/// One body and δ.
#[derive(Debug, Clone)]
pub struct ConvergenceSeries {
    /// Legend label.
    pub label: String,
    /// Whether this is the smaller δ (dashed fit, triangles).
    pub small_delta: bool,
    /// The colour index (one per body).
    pub colour: usize,
    /// Capture departures: (ε, |d|, se, resolved).
    pub capture: Vec<(f64, f64, f64, bool)>,
    /// The capture fit: (c, b, ε range).
    pub capture_fit: Option<(f64, f64, f64, f64)>,
    /// Offsets (slow time): (ε, |d|, se, resolved).
    pub offset: Vec<(f64, f64, f64, bool)>,
    /// The offset fit.
    pub offset_fit: Option<(f64, f64, f64, f64)>,
}

/// The two panels.
#[derive(Debug, Clone)]
pub struct ConvergenceFigure {
    /// Figure title.
    pub title: String,
    /// The series.
    pub series: Vec<ConvergenceSeries>,
    /// Size in pixels.
    pub size: (u32, u32),
}

/// One colour per body.
const BODY: [RGBColor; 4] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
];

/// The departures of one series: (ε, |d|, se, resolved) each.
type Points = [(f64, f64, f64, bool)];

/// A fitted law to draw: (c, b, smallest ε, largest ε) of c·ε^b.
type Law = Option<(f64, f64, f64, f64)>;

/// One panel: the departures that `pick` takes from every series against ε on log–log axes,
/// with their 2σ bars and fitted laws; `y_desc` names the y axis.
fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    series: &[ConvergenceSeries],
    pick: &dyn Fn(&ConvergenceSeries) -> (&Points, Law),
    y_desc: &str,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let all = || series.iter().flat_map(|s| pick(s).0.iter());
    let (xlo, xhi) = bounds(all().map(|p| p.0.log10()));
    let (ylo, yhi) = bounds(
        all()
            .flat_map(|p| [p.1, p.1 + 2.0 * p.2, (p.1 - 2.0 * p.2).max(p.1 / 10.0)])
            .filter(|v| *v > 0.0)
            .map(f64::log10),
    );
    // x is log₁₀ ε, labelled with ε.
    let mut chart = log_chart(
        area,
        &LogAxes {
            x: (xlo - 0.1)..(xhi + 0.1),
            y_log10: (ylo, yhi),
            x_desc: "ε",
            y_desc,
            x_labels: Some(8),
            y_label_area: 65,
            x_label: &|v| format!("{:.2e}", 10f64.powf(*v)),
            y_label: &|v| format!("{v:.0e}"),
        },
    )?;
    for s in series {
        let c = BODY[s.colour % BODY.len()];
        let (pts, fit) = pick(s);
        if let Some((coef, b, e0, e1)) = fit {
            let line: Vec<(f64, f64)> = (0..=20)
                .map(|i| {
                    let e = e0 * (e1 / e0).powf(f64::from(i) / 20.0);
                    (e.log10(), coef * e.powf(b))
                })
                .collect();
            if s.small_delta {
                chart.draw_series(DashedLineSeries::new(line, 6, 4, c.stroke_width(2)))?;
            } else {
                chart.draw_series(LineSeries::new(line, c.stroke_width(2)))?;
            }
        }
        chart.draw_series(pts.iter().filter(|p| p.3).map(|p| {
            ErrorBar::new_vertical(
                p.0.log10(),
                (p.1 - 2.0 * p.2).max(p.1 / 10.0),
                p.1,
                p.1 + 2.0 * p.2,
                c.stroke_width(1),
                5,
            )
        }))?;
        let filled = pts.iter().filter(|p| p.3).map(|p| (p.0.log10(), p.1));
        let open = pts
            .iter()
            .filter(|p| !p.3 && p.1 + 2.0 * p.2 > 0.0)
            .map(|p| (p.0.log10(), p.1 + 2.0 * p.2));
        let label = s.label.clone();
        if s.small_delta {
            chart.draw_series(open.map(|q| TriangleMarker::new(q, 5, c.stroke_width(1))))?;
            chart
                .draw_series(filled.map(|q| TriangleMarker::new(q, 5, c.filled())))?
                .label(label)
                .legend(move |(x, y)| TriangleMarker::new((x + 10, y), 5, c.filled()));
        } else {
            chart.draw_series(open.map(|q| Circle::new(q, 4, c.stroke_width(1))))?;
            chart
                .draw_series(filled.map(|q| Circle::new(q, 4, c.filled())))?
                .label(label)
                .legend(move |(x, y)| Circle::new((x + 10, y), 4, c.filled()));
        }
    }
    legend(&mut chart, SeriesLabelPosition::LowerRight, 12)?;
    Ok(())
}

impl Figure for ConvergenceFigure {
    super::size_in_field!();

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let (left, right) = titled_halves(root, &self.title, self.size.0)?;
        panel(
            &left,
            &self.series,
            &|s| (&s.capture[..], s.capture_fit),
            "|fraction in D2 − formula over the disc|",
        )?;
        panel(
            &right,
            &self.series,
            &|s| (&s.offset[..], s.offset_fit),
            "|mean τ − τ*| (slow time)",
        )?;
        Ok(())
    }
}
