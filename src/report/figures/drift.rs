//! Conservation and convergence against the rapier step ([`DriftFigure`]), on log–log axes
//! with a first-order reference line.

use super::{bounds, key, legend, DrawResult, Figure, COMPONENT, GREY, SERIES};
use plotters::coord::Shift;
use plotters::prelude::*;

/// Conservation and convergence against the rapier step: each quantity's error at dt, dt/2,
/// dt/4 on log–log axes, with a first-order reference line.
#[derive(Debug, Clone)]
pub struct DriftFigure {
    /// Figure title.
    pub title: String,
    /// (legend label, [(dt, error)]) per quantity.
    pub series: Vec<(String, Vec<(f64, f64)>)>,
    /// Size in pixels.
    pub size: (u32, u32),
}

impl Figure for DriftFigure {
    super::size_in_field!();

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE)?;
        let pts = || self.series.iter().flat_map(|(_, p)| p.iter());
        let (xlo, xhi) = bounds(pts().map(|p| p.0.log10()));
        let (ylo, yhi) = bounds(pts().filter(|p| p.1 > 0.0).map(|p| p.1.log10()));
        let x = (10f64.powf(xlo - 0.15), 10f64.powf(xhi + 0.15));
        let y = (10f64.powf(ylo.floor()), 10f64.powf(yhi.ceil()));
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(65)
            .build_cartesian_2d((x.0..x.1).log_scale(), (y.0..y.1).log_scale())?;
        chart
            .configure_mesh()
            .x_desc("rapier time step dt")
            .y_desc("relative drift, or relative change when dt is halved")
            .x_label_formatter(&|v| format!("{v:.1e}"))
            .y_label_formatter(&|v| format!("{v:.0e}"))
            .light_line_style(WHITE.mix(0.0))
            .draw()?;
        let palette = [
            COMPONENT[0],
            SERIES[0],
            COMPONENT[1],
            COMPONENT[2],
            BLACK,
            GREY,
        ];
        for (k, (label, p)) in self.series.iter().enumerate() {
            let colour = palette[k % palette.len()];
            let p: Vec<(f64, f64)> = p.iter().copied().filter(|q| q.1 > 0.0).collect();
            chart.draw_series(LineSeries::new(p.clone(), colour.stroke_width(2)))?;
            chart
                .draw_series(p.iter().map(|q| Circle::new(*q, 4, colour.filled())))?
                .label(label.clone())
                .legend(move |(x, y)| Circle::new((x + 10, y), 4, colour.filled()));
        }
        // First order through the geometric middle of the data.
        let xm = 10f64.powf(0.5 * (xlo + xhi));
        let ym = 10f64.powf(0.5 * (ylo + yhi));
        chart
            .draw_series(DashedLineSeries::new(
                vec![(x.0, ym * x.0 / xm), (x.1, ym * x.1 / xm)],
                6,
                4,
                GREY.stroke_width(1),
            ))?
            .label("slope 1 (first order)")
            .legend(key(GREY));
        legend(&mut chart, SeriesLabelPosition::UpperLeft, 14)?;
        Ok(())
    }
}
