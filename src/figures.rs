//! Figures rendered headless to PNG and SVG with plotters and a bundled font (DejaVu Sans from
//! the `dejavu` crate, Bitstream Vera licence): no system fonts are read.
//!
//! Each figure is a plain struct of data implementing [`Figure`]; [`render`] writes it as PNG and
//! SVG, [`pixels`] draws it into memory for checks. The data come from the tables the commands
//! write (see `overturn paper`), so every figure can be redrawn from `results/`.
//!
//! - [`Portraits`]: the Euler–Poinsot phase portrait on the Deprit cylinder at several τ, with a
//!   trajectory across its crossing;
//! - [`Sphere`]: the trajectory of G on the angular-momentum sphere with the separatrices;
//! - [`ActionFigure`]: the action against τ with τ* marked;
//! - [`Sawtooth`]: P₁,₂ against 2ρ*/Θ* with Monte Carlo points and intervals;
//! - [`CompareFigure`]: rapier against the reduced model;
//! - [`DriftFigure`]: conservation and convergence against the rapier step.

use crate::theory::portrait::Moments;
use nalgebra::Vector3;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// Failures of rendering.
#[derive(Debug, thiserror::Error)]
pub enum FigureError {
    /// The plotting backend failed (a file that cannot be written, a bad size).
    #[error("{path}: cannot render the figure: {message}")]
    Render {
        /// The output file.
        path: String,
        /// The backend's message.
        message: String,
    },
}

/// Registers the bundled font once, under the family the default labels use.
fn font() -> Result<(), FigureError> {
    static DONE: std::sync::OnceLock<Result<(), String>> = std::sync::OnceLock::new();
    DONE.get_or_init(|| {
        plotters::style::register_font(
            "sans-serif",
            plotters::style::FontStyle::Normal,
            dejavu::sans::regular(),
        )
        .map_err(|_| "the bundled font is not a valid font".to_owned())
    })
    .clone()
    .map_err(|message| FigureError::Render {
        path: "(font)".to_owned(),
        message,
    })
}

/// 2E/G² at (l, L) on the sphere of radius `g`.
fn energy(m: &Moments, g: f64, l: f64, big_l: f64) -> f64 {
    let s2 = (g * g - big_l * big_l).max(0.0);
    let g1 = s2.sqrt() * l.sin();
    (m.q() * big_l * big_l - m.p() * g1 * g1) / (g * g)
}

/// Line segments of the level set {f = level} on a grid (marching squares).
fn contour(
    f: &dyn Fn(f64, f64) -> f64,
    x: (f64, f64),
    y: (f64, f64),
    n: (usize, usize),
    level: f64,
) -> Vec<[(f64, f64); 2]> {
    let (dx, dy) = ((x.1 - x.0) / n.0 as f64, (y.1 - y.0) / n.1 as f64);
    let at = |i: usize, j: usize| (x.0 + dx * i as f64, y.0 + dy * j as f64);
    let vals: Vec<Vec<f64>> = (0..=n.0)
        .map(|i| {
            (0..=n.1)
                .map(|j| {
                    let (a, b) = at(i, j);
                    f(a, b) - level
                })
                .collect()
        })
        .collect();
    let mut segs = Vec::new();
    for i in 0..n.0 {
        for j in 0..n.1 {
            let corners = [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)];
            let mut pts = Vec::with_capacity(4);
            for k in 0..4 {
                // Each edge interpolated from its lower corner, so the two cells sharing it get
                // the same point, bit for bit.
                let (p, q) = {
                    let (a, b) = (corners[k], corners[(k + 1) % 4]);
                    if a <= b {
                        (a, b)
                    } else {
                        (b, a)
                    }
                };
                let (vp, vq) = (vals[p.0][p.1], vals[q.0][q.1]);
                if (vp < 0.0) != (vq < 0.0) {
                    let t = vp / (vp - vq);
                    let (a, b) = (at(p.0, p.1), at(q.0, q.1));
                    pts.push((a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1)));
                }
            }
            if pts.len() >= 2 {
                segs.push([pts[0], pts[1]]);
            }
            if pts.len() == 4 {
                segs.push([pts[2], pts[3]]);
            }
        }
    }
    segs
}

/// Joins segments that share end points (to 1e-12 of the domain) into polylines, so that a
/// closed level curve is one path instead of hundreds.
fn polylines(segs: Vec<[(f64, f64); 2]>, scale: f64) -> Vec<Vec<(f64, f64)>> {
    use std::collections::HashMap;
    let key = |p: (f64, f64)| {
        (
            (p.0 / scale * 1e9).round() as i64,
            (p.1 / scale * 1e9).round() as i64,
        )
    };
    // A grid node exactly on the level gives zero-length segments: nothing to draw.
    let segs: Vec<[(f64, f64); 2]> = segs
        .into_iter()
        .filter(|s| key(s[0]) != key(s[1]))
        .collect();
    let mut ends: HashMap<(i64, i64), Vec<usize>> = HashMap::new();
    for (i, s) in segs.iter().enumerate() {
        ends.entry(key(s[0])).or_default().push(i);
        ends.entry(key(s[1])).or_default().push(i);
    }
    let mut used = vec![false; segs.len()];
    let mut out = Vec::new();
    for start in 0..segs.len() {
        if used[start] {
            continue;
        }
        used[start] = true;
        let mut line = std::collections::VecDeque::from(vec![segs[start][0], segs[start][1]]);
        // Extend at the back, then at the front.
        for back in [true, false] {
            loop {
                let tip = if back {
                    *line.back().unwrap()
                } else {
                    *line.front().unwrap()
                };
                let next = ends
                    .get(&key(tip))
                    .and_then(|v| v.iter().copied().find(|&j| !used[j]));
                let Some(j) = next else { break };
                used[j] = true;
                let other = if key(segs[j][0]) == key(tip) {
                    segs[j][1]
                } else {
                    segs[j][0]
                };
                if back {
                    line.push_back(other);
                } else {
                    line.push_front(other);
                }
            }
        }
        out.push(line.into_iter().collect());
    }
    out
}

/// What drawing returns: the backend's errors, boxed.
pub type DrawResult = Result<(), Box<dyn std::error::Error>>;

/// A figure: its size in pixels and how to draw it on any plotters backend.
pub trait Figure {
    /// Width and height in pixels (the SVG's user units).
    fn size(&self) -> (u32, u32);
    /// Draws the whole figure on `root`.
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static;
}

/// Renders `fig` to `png` and `svg`.
pub fn render<F: Figure>(fig: &F, png: &Path, svg: &Path) -> Result<(), FigureError> {
    font()?;
    let err = |path: &Path| {
        let path = path.display().to_string();
        move |e: Box<dyn std::error::Error>| FigureError::Render {
            path: path.clone(),
            message: e.to_string(),
        }
    };
    for p in [png, svg] {
        if let Some(dir) = p.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|e| FigureError::Render {
                path: dir.display().to_string(),
                message: e.to_string(),
            })?;
        }
    }
    let size = fig.size();
    {
        let root = BitMapBackend::new(png, size).into_drawing_area();
        fig.draw(&root)
            .and_then(|()| root.present().map_err(Into::into))
            .map_err(err(png))?;
    }
    {
        let root = SVGBackend::new(svg, size).into_drawing_area();
        fig.draw(&root)
            .and_then(|()| root.present().map_err(Into::into))
            .map_err(err(svg))?;
    }
    Ok(())
}

/// The same figure as RGB pixels (3 bytes each, row by row), for checks.
pub fn pixels<F: Figure>(fig: &F) -> Result<Vec<u8>, FigureError> {
    font()?;
    let size = fig.size();
    let mut buf = vec![0u8; 3 * size.0 as usize * size.1 as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, size).into_drawing_area();
        fig.draw(&root)
            .and_then(|()| root.present().map_err(Into::into))
            .map_err(|e| FigureError::Render {
                path: "(buffer)".to_owned(),
                message: e.to_string(),
            })?;
    }
    Ok(buf)
}

/// A level of 2E/G² this close to 0 is the separatrix, drawn bold separately (the levels are
/// O(0.1) apart, so only the one meant to be 0 can fall below this).
const LEVEL_IS_SEPARATRIX: f64 = 1e-9;
/// Differences below this are not drawn on the log axis (the first rows are exactly 0, and
/// 1e-12 is below any difference the runs resolve: their rounding is ~1e-13 of |G|).
const LOG_FLOOR: f64 = 1e-12;
/// Colours of series that are not before/after the crossing (ε values, dt and Richardson).
const SERIES: [RGBColor; 2] = [RGBColor(148, 103, 189), RGBColor(44, 160, 44)];

/// The legend of a chart, in a framed box at `pos` with labels of `size` px.
fn legend<'a, DB, CT>(
    chart: &mut ChartContext<'a, DB, CT>,
    pos: SeriesLabelPosition,
    size: u32,
) -> DrawResult
where
    DB: DrawingBackend + 'a,
    DB::ErrorType: 'static,
    CT: plotters::coord::CoordTranslate,
{
    chart
        .configure_series_labels()
        .position(pos)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", size))
        .draw()?;
    Ok(())
}

/// A legend key: a short line in `style`.
fn key<S: Into<ShapeStyle>>(style: S) -> impl Fn((i32, i32)) -> PathElement<(i32, i32)> {
    let style: ShapeStyle = style.into();
    move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style)
}

/// Keeps the points whose coordinates are finite (a NaN would be drawn at the edge).
fn finite_points(pts: impl IntoIterator<Item = (f64, f64)>) -> Vec<(f64, f64)> {
    pts.into_iter()
        .filter(|p| p.0.is_finite() && p.1.is_finite())
        .collect()
}

/// Before the crossing (blue) and after it (orange), as everywhere in these figures.
const BEFORE: RGBColor = RGBColor(31, 119, 180);
const AFTER: RGBColor = RGBColor(230, 110, 0);
const GREY: RGBColor = RGBColor(150, 150, 150);
/// The three components G1, G2, G3.
const COMPONENT: [RGBColor; 3] = [
    RGBColor(31, 119, 180),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
];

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
    fn size(&self) -> (u32, u32) {
        self.size
    }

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
        for line in polylines(contour(&f, (0.0, 2.0), (-g, g), grid, level), g) {
            chart.draw_series(std::iter::once(PathElement::new(line, GREY)))?;
        }
    }
    for line in polylines(contour(&f, (0.0, 2.0), (-g, g), grid, 0.0), g) {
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

/// The trajectory of G/|G| on the unit sphere in principal axes (G1 along the major axis A, G3
/// along the minor axis C), in an orthographic view, with the separatrices (the two great
/// circles q G3² = p G1² through ±G2) at the τ given: the near side solid, the far side faint.
#[derive(Debug, Clone)]
pub struct Sphere {
    /// Figure title.
    pub title: String,
    /// (τ, G/|G|) along the trajectory.
    pub trajectory: Vec<(f64, Vector3<f64>)>,
    /// τ of the first crossing, if any.
    pub tau_cross: Option<f64>,
    /// Separatrices to draw: moments, legend label, bold (black) or light (grey).
    pub separatrices: Vec<(Moments, String, bool)>,
    /// View direction: azimuth and elevation (rad) of the eye in principal axes.
    pub view: (f64, f64),
    /// Size in pixels.
    pub size: (u32, u32),
}

/// The orthographic view from azimuth `az` and elevation `el` (rad): the screen's right and up
/// directions and the direction to the eye, a right-handed orthonormal triple (r × u = d) with
/// +G3 pointing up the screen (u·e3 > 0) for |el| < π/2. Looking straight down or up (|el| = π/2,
/// where "up" is undefined) the screen's up is taken along the azimuth's direction instead.
pub fn view_basis(az: f64, el: f64) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
    let d = Vector3::new(el.cos() * az.cos(), el.cos() * az.sin(), el.sin());
    let reference = if Vector3::z().cross(&d).norm() > 1e-9 {
        Vector3::z()
    } else {
        Vector3::new(-az.cos(), -az.sin(), 0.0) * el.signum()
    };
    let r = reference.cross(&d).normalize();
    let u = d.cross(&r);
    (r, u, d)
}

/// `n` + 1 points around one separatrix of the moments `m` on the unit sphere: the great circle
/// in the plane √q G3 = `sign`·√p G1, through ±G2 (E = ½(q G3² − p G1²) = 0 on it).
pub fn separatrix_circle(m: &Moments, sign: f64, n: usize) -> Vec<Vector3<f64>> {
    let e1 = Vector3::new(m.q().sqrt(), 0.0, sign * m.p().sqrt()).normalize();
    let e2 = Vector3::y();
    (0..=n)
        .map(|k| {
            let a = 2.0 * std::f64::consts::PI * k as f64 / n.max(1) as f64;
            e1 * a.cos() + e2 * a.sin()
        })
        .collect()
}

impl Figure for Sphere {
    fn size(&self) -> (u32, u32) {
        self.size
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE)?;
        let (r, u, d) = view_basis(self.view.0, self.view.1);
        let proj = |p: &Vector3<f64>| (p.dot(&r), p.dot(&u));
        // Equal scales on both axes: the chart is drawn on a square area (no label areas, equal
        // margins), so the sphere's outline is a circle.
        let below = root.titled(&self.title, ("sans-serif", 20))?;
        let (w, h) = below.dim_in_pixel();
        let side = w.min(h);
        let square = below.shrink(((w - side) / 2, (h - side) / 2), (side, side));
        let span = 1.3;
        let mut chart = ChartBuilder::on(&square)
            .margin(10)
            .build_cartesian_2d(-span..span, -span..span)?;
        // The outline.
        let outline: Vec<(f64, f64)> = (0..=360)
            .map(|k| {
                let a = f64::from(k).to_radians();
                (a.cos(), a.sin())
            })
            .collect();
        chart.draw_series(std::iter::once(PathElement::new(outline, BLACK)))?;
        // Polylines split where they pass behind the sphere.
        let sides = |pts: &[Vector3<f64>]| -> Vec<(bool, Vec<(f64, f64)>)> {
            let mut out: Vec<(bool, Vec<(f64, f64)>)> = Vec::new();
            for p in pts {
                let front = p.dot(&d) >= 0.0;
                match out.last_mut() {
                    Some((f, line)) if *f == front => line.push(proj(p)),
                    _ => {
                        let mut line = Vec::new();
                        if let Some((_, prev)) = out.last() {
                            line.push(*prev.last().unwrap_or(&proj(p)));
                        }
                        line.push(proj(p));
                        out.push((front, line));
                    }
                }
            }
            out
        };
        // The poles ±G1, ±G2, ±G3: filled on the near side, hollow and grey on the far side.
        for (k, name) in ["G1 (A)", "G2 (B)", "G3 (C)"].iter().enumerate() {
            for sign in [1.0, -1.0] {
                let mut e = Vector3::zeros();
                e[k] = sign;
                let front = e.dot(&d) >= 0.0;
                let colour = if front { BLACK } else { GREY };
                let style = if front {
                    colour.filled()
                } else {
                    colour.stroke_width(1)
                };
                chart.draw_series(std::iter::once(Circle::new(proj(&e), 4, style)))?;
                let (x, y) = proj(&e);
                let label = format!("{}{name}", if sign > 0.0 { "+" } else { "−" });
                chart.draw_series(std::iter::once(Text::new(
                    label,
                    (x + 0.03, y + 0.03),
                    ("sans-serif", 15).into_font().color(&colour),
                )))?;
            }
        }
        // Separatrices.
        for (m, label, bold) in &self.separatrices {
            let colour = if *bold { BLACK } else { GREY };
            let mut first = true;
            for sign in [1.0, -1.0] {
                for (front, line) in sides(&separatrix_circle(m, sign, 720)) {
                    let style = if front {
                        colour.stroke_width(2)
                    } else {
                        colour.mix(0.35).stroke_width(1)
                    };
                    let s = chart.draw_series(std::iter::once(PathElement::new(line, style)))?;
                    if first && front {
                        s.label(label.clone()).legend(key(colour.stroke_width(2)));
                        first = false;
                    }
                }
            }
        }
        // The trajectory, before and after the crossing.
        let cross = self.tau_cross;
        let finite =
            |(t, p): &&(f64, Vector3<f64>)| t.is_finite() && p.iter().all(|x| x.is_finite());
        let before: Vec<Vector3<f64>> = self
            .trajectory
            .iter()
            .filter(finite)
            .filter(|(t, _)| cross.is_none_or(|c| *t < c))
            .map(|(_, p)| *p)
            .collect();
        let after: Vec<Vector3<f64>> = self
            .trajectory
            .iter()
            .filter(finite)
            .filter(|(t, _)| cross.is_some_and(|c| *t >= c))
            .map(|(_, p)| *p)
            .collect();
        for (pts, colour, label) in [
            (&before, BEFORE, "G/|G| before the crossing"),
            (&after, AFTER, "G/|G| after the crossing"),
        ] {
            let mut first = true;
            for (front, line) in sides(pts) {
                let style = if front {
                    colour.stroke_width(1)
                } else {
                    colour.mix(0.25).stroke_width(1)
                };
                let s = chart.draw_series(std::iter::once(PathElement::new(line, style)))?;
                if first && front {
                    s.label(label).legend(key(colour.stroke_width(2)));
                    first = false;
                }
            }
        }
        legend(&mut chart, SeriesLabelPosition::LowerLeft, 14)?;
        Ok(())
    }
}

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
    fn size(&self) -> (u32, u32) {
        self.size
    }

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

/// (min, max) of finite values; (0, 1) if there are none.
fn bounds(v: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = v
        .filter(|x| x.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(x), b.max(x))
        });
    if lo.is_finite() && hi > lo {
        (lo, hi)
    } else if lo.is_finite() {
        (lo - 0.5, lo + 0.5)
    } else {
        (0.0, 1.0)
    }
}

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
    /// Upper end.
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
    fn size(&self) -> (u32, u32) {
        self.size
    }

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
                let p = crate::theory::capture::capture(1.0, x / 2.0, crate::theory::Domain::D1)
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
    /// t of the reduced model's first crossing.
    pub t_cross: Option<f64>,
    /// The window of the top panel.
    pub window: (f64, f64),
    /// Size in pixels.
    pub size: (u32, u32),
}

impl Figure for CompareFigure {
    fn size(&self) -> (u32, u32) {
        self.size
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let n = self.t.len();
        let rich_len = self.richardson_diff.as_ref().map_or(n, Vec::len);
        if [
            self.full.len(),
            self.reduced.len(),
            self.diff.len(),
            rich_len,
        ]
        .iter()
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
        root.fill(&WHITE)?;
        let root = root.titled(&self.title, ("sans-serif", 20))?;
        let (top, bottom) = root.split_vertically(root.dim_in_pixel().1 * 55 / 100);
        let (w0, w1) = self.window;
        let in_window: Vec<usize> = (0..self.t.len())
            .filter(|&i| {
                self.t[i] >= w0
                    && self.t[i] <= w1
                    && self.full[i]
                        .iter()
                        .chain(&self.reduced[i])
                        .all(|x| x.is_finite())
            })
            .collect();
        let (glo, ghi) = bounds(
            in_window
                .iter()
                .flat_map(|&i| self.full[i].iter().chain(&self.reduced[i]).copied()),
        );
        let mut chart = ChartBuilder::on(&top)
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
            chart.draw_series(std::iter::once(PathElement::new(
                vec![(tc, glo - 0.05), (tc, ghi + 0.05)],
                GREY.stroke_width(2),
            )))?;
        }
        legend(&mut chart, SeriesLabelPosition::UpperLeft, 12)?;
        // The difference, log scale.
        let floor = LOG_FLOOR;
        let rich = self.richardson_diff.as_deref().unwrap_or(&[]);
        let (dlo, dhi) = bounds(
            self.diff
                .iter()
                .chain(rich)
                .copied()
                .filter(|d| *d > floor)
                .map(f64::log10),
        );
        let (t0, t1) = bounds(self.t.iter().copied());
        let mut chart = ChartBuilder::on(&bottom)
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
        let series = |d: &[f64]| -> Vec<(f64, f64)> {
            self.t
                .iter()
                .zip(d)
                .filter(|(t, d)| t.is_finite() && **d > floor)
                .map(|(t, d)| (*t, *d))
                .collect()
        };
        chart
            .draw_series(LineSeries::new(
                series(&self.diff),
                SERIES[0].stroke_width(1),
            ))?
            .label("rapier at dt against reduced")
            .legend(key(SERIES[0].stroke_width(2)));
        if !rich.is_empty() {
            chart
                .draw_series(LineSeries::new(series(rich), SERIES[1].stroke_width(1)))?
                .label("Richardson (dt, dt/2, dt/4) against reduced")
                .legend(key(SERIES[1].stroke_width(2)));
        }
        if let Some(tc) = self.t_cross {
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(tc, 10f64.powf(dlo.floor())), (tc, 10f64.powf(dhi.ceil()))],
                    GREY.stroke_width(2),
                )))?
                .label("the reduced model's crossing")
                .legend(key(GREY.stroke_width(2)));
        }
        legend(&mut chart, SeriesLabelPosition::UpperLeft, 12)?;
        Ok(())
    }
}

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
    fn size(&self) -> (u32, u32) {
        self.size
    }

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

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    /// Orthonormality and handedness are exact up to rounding: a few ulps.
    const BASIS_TOL: f64 = 1e-12;

    /// The view: right-handed and orthonormal, the eye along (az, el), +G3 up the screen; also
    /// straight from above and below, where the default reference axis fails.
    #[test]
    fn view_basis_is_right_handed_with_g3_up() {
        for (az, el) in [
            (-0.5, 0.4),
            (1.0, -0.3),
            (3.0, 1.2),
            (0.2, FRAC_PI_2),
            (0.2, -FRAC_PI_2),
        ] {
            let (r, u, d) = view_basis(az, el);
            for v in [r, u, d] {
                assert!((v.norm() - 1.0).abs() < BASIS_TOL);
            }
            assert!(r.dot(&u).abs() < BASIS_TOL && r.dot(&d).abs() < BASIS_TOL);
            assert!(
                (r.cross(&u) - d).norm() < BASIS_TOL,
                "left-handed at {az}, {el}"
            );
            let eye = Vector3::new(el.cos() * az.cos(), el.cos() * az.sin(), el.sin());
            assert!((d - eye).norm() < BASIS_TOL);
            if el.abs() < 1.5 {
                assert!(u.z > 0.0, "+G3 not up at {az}, {el}");
            }
        }
    }

    /// Each separatrix circle lies on the unit sphere at E = 0, in its plane, through ±G2, and
    /// the two are different circles (exchanging p and q would fail the plane test).
    #[test]
    fn separatrix_circles_are_the_zero_energy_great_circles() {
        let m = Moments::new(1.772, 1.3425, 0.972).unwrap();
        for sign in [1.0, -1.0] {
            let pts = separatrix_circle(&m, sign, 360);
            for g in &pts {
                assert!((g.norm() - 1.0).abs() < BASIS_TOL);
                assert!(m.energy_offset(g).abs() < BASIS_TOL);
                assert!((m.q().sqrt() * g.z - sign * m.p().sqrt() * g.x).abs() < BASIS_TOL);
            }
            assert!((pts[90] - Vector3::y()).norm() < BASIS_TOL);
            assert!((pts[270] + Vector3::y()).norm() < BASIS_TOL);
        }
    }

    /// Marching squares on a circle x² + y² = r²: every vertex lies on it to the grid's
    /// interpolation error (h²/r for a grid step h: 1e-3 here). Radius √0.2 passes exactly
    /// through grid nodes such as (0.44, 0.08): their zero-length segments must not split the
    /// closed curve.
    #[test]
    fn contour_of_a_circle_lies_on_the_circle() {
        let f = |x: f64, y: f64| x * x + y * y;
        let segs = contour(&f, (-1.0, 1.0), (-1.0, 1.0), (200, 200), 0.2);
        assert!(segs.len() > 100);
        for s in &segs {
            for (x, y) in s {
                assert!(((x * x + y * y).sqrt() - 0.2f64.sqrt()).abs() < 1e-3);
            }
        }
        // Joined, the circle is one closed polyline.
        let n = segs.len();
        let lines = polylines(segs, 1.0);
        assert_eq!(lines.len(), 1);
        assert!(lines[0].len() > n / 2);
        let (a, b) = (lines[0][0], *lines[0].last().unwrap());
        assert!(
            (a.0 - b.0).abs() < 1e-12 && (a.1 - b.1).abs() < 1e-12,
            "not closed: {a:?} {b:?}"
        );
    }
}
