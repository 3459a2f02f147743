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
//! - [`DriftFigure`]: conservation and convergence against the rapier step;
//! - [`BodyFigure`]: a body's parts projected on two planes at a few τ;
//! - the studies' own figures (the gain of Sobol starts, the rapier evidence, the finite-ε
//!   law) live with their studies (`studies`).
//!
//! One file per figure; this module holds what they share: [`Figure`], [`render`], [`pixels`],
//! the font, the legend and its keys, and the colours.

mod action;
mod compare;
pub mod convergence;
mod drift;
pub mod evidence;
mod outline;
mod portrait;
pub mod sampling;
mod sawtooth;
mod sphere;
pub mod steps;

pub use action::ActionFigure;
pub use compare::CompareFigure;
pub use drift::DriftFigure;
pub use outline::{convex_hull, BodyFigure, PartOutline};
pub use portrait::{DepritPoint, PortraitPanel, Portraits};
pub use sawtooth::{CapturePoint, Sawtooth};
pub use sphere::{separatrix_circle, view_basis, Sphere};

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

/// What drawing returns: the backend's errors, boxed.
pub type DrawResult = Result<(), Box<dyn std::error::Error>>;

/// `Figure::size` of a figure that keeps its size in its field `size`.
macro_rules! size_in_field {
    () => {
        fn size(&self) -> (u32, u32) {
            self.size
        }
    };
}
pub(crate) use size_in_field;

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

/// The two panels of a figure side by side, left and right.
type Halves<DB> = (DrawingArea<DB, Shift>, DrawingArea<DB, Shift>);

/// The left and right halves of a two-panel figure `width` px wide, below its `title`: fills
/// `root` white and writes the title in a 40 px band along the top.
pub(crate) fn titled_halves<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    width: u32,
) -> Result<Halves<DB>, Box<dyn std::error::Error>>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let (top, body) = root.split_vertically(40);
    top.draw(&Text::new(
        title.to_owned(),
        (12, 10),
        ("sans-serif", 20).into_font().color(&BLACK),
    ))?;
    Ok(body.split_horizontally(width / 2))
}

/// Colours of series that are not before/after the crossing (ε values, dt and Richardson).
const SERIES: [RGBColor; 3] = [
    RGBColor(148, 103, 189),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
];

/// The legend of a chart, in a framed box at `pos` with labels of `size` px.
pub(crate) fn legend<'a, DB, CT>(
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
pub(crate) fn key<S: Into<ShapeStyle>>(style: S) -> impl Fn((i32, i32)) -> PathElement<(i32, i32)> {
    let style: ShapeStyle = style.into();
    move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style)
}

/// Keeps the points whose coordinates are finite (a NaN would be drawn at the edge).
pub(crate) fn finite_points(pts: impl IntoIterator<Item = (f64, f64)>) -> Vec<(f64, f64)> {
    pts.into_iter()
        .filter(|p| p.0.is_finite() && p.1.is_finite())
        .collect()
}

/// Before the crossing (blue) and after it (orange), as everywhere in these figures.
pub(crate) const BEFORE: RGBColor = RGBColor(31, 119, 180);
pub(crate) const AFTER: RGBColor = RGBColor(230, 110, 0);
pub(crate) const GREY: RGBColor = RGBColor(150, 150, 150);
/// The three components G1, G2, G3.
pub(crate) const COMPONENT: [RGBColor; 3] = [
    RGBColor(31, 119, 180),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
];

/// (min, max) of finite values; (0, 1) if there are none.
pub(crate) fn bounds(v: impl Iterator<Item = f64>) -> (f64, f64) {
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

/// The axes of a chart whose x is the log of a quantity on a linear axis (labelled by the
/// quantity itself: a log axis labels only 10^k) and whose y is a log axis over whole decades.
pub(crate) struct LogAxes<'a> {
    /// The x range (log of the quantity).
    pub(crate) x: std::ops::Range<f64>,
    /// log₁₀ of the y range's ends, widened to whole decades.
    pub(crate) y_log10: (f64, f64),
    /// The x axis's description.
    pub(crate) x_desc: &'a str,
    /// The y axis's description.
    pub(crate) y_desc: &'a str,
    /// How many x labels (none: plotters' default).
    pub(crate) x_labels: Option<usize>,
    /// The width of the y labels' area, pixels.
    pub(crate) y_label_area: u32,
    /// An x label from x.
    pub(crate) x_label: &'a dyn Fn(&f64) -> String,
    /// A y label from y.
    pub(crate) y_label: &'a dyn Fn(&f64) -> String,
}

/// A chart of [`log_chart`]: x linear, y logarithmic.
pub(crate) type LogChart<'a, DB> =
    ChartContext<'a, DB, Cartesian2d<plotters::coord::types::RangedCoordf64, LogCoord<f64>>>;

/// A chart on `area` with `axes`, its mesh drawn (no light lines): the one builder of the
/// log-axis panels (convergence, sampling gain, step study).
pub(crate) fn log_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    axes: &LogAxes<'_>,
) -> Result<LogChart<'a, DB>, Box<dyn std::error::Error>>
where
    DB::ErrorType: 'static,
{
    let (ylo, yhi) = axes.y_log10;
    let mut chart = ChartBuilder::on(area)
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(axes.y_label_area)
        .build_cartesian_2d(
            axes.x.clone(),
            (10f64.powf(ylo.floor())..10f64.powf(yhi.ceil())).log_scale(),
        )?;
    let mut mesh = chart.configure_mesh();
    mesh.x_desc(axes.x_desc).y_desc(axes.y_desc);
    if let Some(n) = axes.x_labels {
        mesh.x_labels(n);
    }
    mesh.x_label_formatter(axes.x_label)
        .y_label_formatter(axes.y_label)
        .light_line_style(WHITE.mix(0.0))
        .draw()?;
    Ok(chart)
}
