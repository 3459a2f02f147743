//! The phase portrait on the Deprit cylinder ([`Portraits`]): level curves of the energy, the
//! separatrices, the domains D1–D4 and one trajectory across its crossing.

use super::{DrawResult, Figure, AFTER, BEFORE, GREY};
use crate::report::contour::{polylines, trace};
use crate::rigid_body::Moments;
use plotters::coord::Shift;
use plotters::prelude::*;

/// 2E/G² at (l, L) on the sphere of radius `g`.
fn energy(m: &Moments, g: f64, l: f64, big_l: f64) -> f64 {
    let s2 = (g * g - big_l * big_l).max(0.0);
    let g1 = s2.sqrt() * l.sin();
    (m.q() * big_l * big_l - m.p() * g1 * g1) / (g * g)
}

/// A level of 2E/G² this close to 0 is the separatrix, drawn bold separately (the levels are
/// O(0.1) apart, so only the one meant to be 0 can fall below this).
const LEVEL_IS_SEPARATRIX: f64 = 1e-9;

/// The colour of a trajectory point at `tau`: before the crossing `cross` or after it.
fn phase_colour(tau: f64, cross: Option<f64>) -> RGBColor {
    match cross {
        Some(c) if tau >= c => AFTER,
        _ => BEFORE,
    }
}

/// One point of a trajectory in Deprit variables.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DepritPoint {
    /// Slow time τ.
    pub tau: f64,
    /// Angle l.
    pub l: f64,
    /// L = G3.
    pub big_l: f64,
}

/// One panel of [`Portraits`]: the portrait at one τ.
#[derive(Debug, Clone)]
pub struct PortraitPanel {
    /// Principal moments at the panel's τ.
    pub moments: Moments,
    /// The panel's caption (say which τ).
    pub caption: String,
    /// The part of the trajectory drawn bold: τ in this window.
    pub bold: (f64, f64),
}

/// The Euler–Poinsot phase portrait on the Deprit cylinder (l ∈ [0, 2π], L ∈ [−G, G]) at one or
/// more τ side by side: level curves of E (grey), the separatrices E = 0 (black), the domains
/// D1–D4 labelled, and one trajectory overlaid (faint in full, bold in each panel's window;
/// blue before the crossing, orange after, the crossing marked ×).
#[derive(Debug, Clone)]
pub struct Portraits {
    /// Figure title.
    pub title: String,
    /// |G|.
    pub g: f64,
    /// The panels, left to right.
    pub panels: Vec<PortraitPanel>,
    /// The trajectory.
    pub trajectory: Vec<DepritPoint>,
    /// τ of the first crossing of the trajectory, if any.
    pub tau_cross: Option<f64>,
    /// Size in pixels.
    pub size: (u32, u32),
}

impl Figure for Portraits {
    super::size_in_field!();

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE)?;
        let root = root.titled(&self.title, ("sans-serif", 22))?;
        let n = self.panels.len().max(1);
        let areas = root.split_evenly((1, n));
        for (area, panel) in areas.iter().zip(&self.panels) {
            portrait_panel(area, self, panel)?;
        }
        Ok(())
    }
}

fn portrait_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    fig: &Portraits,
    panel: &PortraitPanel,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    use std::f64::consts::PI;
    let (g, m) = (fig.g, &panel.moments);
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.caption, ("sans-serif", 17))
        .margin(10)
        .x_label_area_size(38)
        .y_label_area_size(50)
        .build_cartesian_2d(0.0..2.0, -g..g)?;
    chart
        .configure_mesh()
        .x_desc("l/π")
        .y_desc("L = G3")
        .x_labels(5)
        .disable_mesh()
        .draw()?;
    // Plotted in units of π along l, so that the ticks fall on 0, π/2, π, …
    let f = |x: f64, big_l: f64| energy(m, g, x * PI, big_l);
    let (lo, hi) = (-m.p(), m.q());
    let grid = (360, 180);
    for k in 1..10 {
        let level = lo + (hi - lo) * k as f64 / 10.0;
        if level.abs() < LEVEL_IS_SEPARATRIX {
            continue;
        }
        for line in polylines(trace(&f, (0.0, 2.0), (-g, g), grid, level), g) {
            chart.draw_series(std::iter::once(PathElement::new(line, GREY)))?;
        }
    }
    for line in polylines(trace(&f, (0.0, 2.0), (-g, g), grid, 0.0), g) {
        chart.draw_series(std::iter::once(PathElement::new(
            line,
            BLACK.stroke_width(2),
        )))?;
    }
    let cross = fig.tau_cross;
    let traj: Vec<&DepritPoint> = fig
        .trajectory
        .iter()
        .filter(|p| p.tau.is_finite() && p.l.is_finite() && p.big_l.is_finite())
        .collect();
    chart.draw_series(traj.iter().map(|p| {
        Circle::new(
            (p.l / PI, p.big_l),
            1,
            phase_colour(p.tau, cross).mix(0.3).filled(),
        )
    }))?;
    chart.draw_series(
        traj.iter()
            .filter(|p| p.tau >= panel.bold.0 && p.tau <= panel.bold.1)
            .map(|p| Circle::new((p.l / PI, p.big_l), 2, phase_colour(p.tau, cross).filled())),
    )?;
    if let Some(c) = cross {
        if let Some(p) = traj
            .iter()
            .min_by(|a, b| (a.tau - c).abs().total_cmp(&(b.tau - c).abs()))
        {
            chart.draw_series(std::iter::once(Cross::new(
                (p.l / PI, p.big_l),
                7,
                BLACK.stroke_width(3),
            )))?;
        }
    }
    for (text, l, big_l) in [
        ("D1", 1.0, 0.85 * g),
        ("D4", 1.0, -0.85 * g),
        ("D2", 0.5, 0.0),
        ("D3", 1.5, 0.0),
    ] {
        chart.draw_series(std::iter::once(Text::new(
            text,
            (l, big_l),
            ("sans-serif", 18).into_font().color(&RED),
        )))?;
    }
    Ok(())
}
