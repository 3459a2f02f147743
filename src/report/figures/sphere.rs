//! The trajectory of G/|G| on the unit sphere with the separatrices ([`Sphere`]), and the view
//! and separatrix geometry it is drawn with ([`view_basis`], [`separatrix_circle`]).

use super::{key, legend, DrawResult, Figure, AFTER, BEFORE, GREY};
use crate::rigid_body::Moments;
use nalgebra::Vector3;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;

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

/// The chart of the sphere: the screen's right and up coordinates of the projection.
type SphereChart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// An orthographic view of the unit sphere ([`view_basis`]).
struct View {
    /// The screen's right direction.
    right: Vector3<f64>,
    /// The screen's up direction.
    up: Vector3<f64>,
    /// The direction to the eye.
    eye: Vector3<f64>,
}

impl View {
    /// The point's place on the screen.
    fn project(&self, p: &Vector3<f64>) -> (f64, f64) {
        (p.dot(&self.right), p.dot(&self.up))
    }

    /// Whether the point is on the near side of the sphere.
    fn in_front(&self, p: &Vector3<f64>) -> bool {
        p.dot(&self.eye) >= 0.0
    }

    /// A polyline on the sphere, projected and split where it passes behind the sphere: its
    /// pieces in order, each with whether it is on the near side (a piece starts at the last
    /// point of the one before, so the line stays joined).
    fn sides(&self, pts: &[Vector3<f64>]) -> Vec<(bool, Vec<(f64, f64)>)> {
        let mut out: Vec<(bool, Vec<(f64, f64)>)> = Vec::new();
        for p in pts {
            let front = self.in_front(p);
            match out.last_mut() {
                Some((f, line)) if *f == front => line.push(self.project(p)),
                _ => {
                    let mut line = Vec::new();
                    if let Some((_, prev)) = out.last() {
                        line.push(*prev.last().unwrap_or(&self.project(p)));
                    }
                    line.push(self.project(p));
                    out.push((front, line));
                }
            }
        }
        out
    }
}

/// Draws the pieces of a polyline from [`View::sides`], the near ones in `near` and the far
/// ones in `far`. The first near piece carries the legend entry `label` (keyed in `colour`)
/// unless `labelled` says an earlier line already did; it is set once one has.
fn draw_sides<DB: DrawingBackend>(
    chart: &mut SphereChart<'_, DB>,
    pieces: Vec<(bool, Vec<(f64, f64)>)>,
    near: ShapeStyle,
    far: ShapeStyle,
    label: &str,
    colour: RGBColor,
    labelled: &mut bool,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    for (front, line) in pieces {
        let style = if front { near } else { far };
        let s = chart.draw_series(std::iter::once(PathElement::new(line, style)))?;
        if !*labelled && front {
            s.label(label).legend(key(colour.stroke_width(2)));
            *labelled = true;
        }
    }
    Ok(())
}

impl Sphere {
    /// The poles ±G1, ±G2, ±G3 with their names: filled on the near side, hollow and grey on
    /// the far side.
    fn draw_poles<DB: DrawingBackend>(chart: &mut SphereChart<'_, DB>, view: &View) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        for (k, name) in ["G1 (A)", "G2 (B)", "G3 (C)"].iter().enumerate() {
            for sign in [1.0, -1.0] {
                let mut e = Vector3::zeros();
                e[k] = sign;
                let front = view.in_front(&e);
                let colour = if front { BLACK } else { GREY };
                let style = if front {
                    colour.filled()
                } else {
                    colour.stroke_width(1)
                };
                chart.draw_series(std::iter::once(Circle::new(view.project(&e), 4, style)))?;
                let (x, y) = view.project(&e);
                let label = format!("{}{name}", if sign > 0.0 { "+" } else { "−" });
                chart.draw_series(std::iter::once(Text::new(
                    label,
                    (x + 0.03, y + 0.03),
                    ("sans-serif", 15).into_font().color(&colour),
                )))?;
            }
        }
        Ok(())
    }

    /// Both separatrices of every moments given, bold ones black and light ones grey.
    fn draw_separatrices<DB: DrawingBackend>(
        &self,
        chart: &mut SphereChart<'_, DB>,
        view: &View,
    ) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        for (m, label, bold) in &self.separatrices {
            let colour = if *bold { BLACK } else { GREY };
            let mut labelled = false;
            for sign in [1.0, -1.0] {
                draw_sides(
                    chart,
                    view.sides(&separatrix_circle(m, sign, 720)),
                    colour.stroke_width(2),
                    colour.mix(0.35).stroke_width(1),
                    label,
                    colour,
                    &mut labelled,
                )?;
            }
        }
        Ok(())
    }

    /// The trajectory's finite points with τ in `keep`.
    fn trajectory_where(&self, keep: impl Fn(f64) -> bool) -> Vec<Vector3<f64>> {
        self.trajectory
            .iter()
            .filter(|(t, p)| t.is_finite() && p.iter().all(|x| x.is_finite()))
            .filter(|(t, _)| keep(*t))
            .map(|(_, p)| *p)
            .collect()
    }

    /// The trajectory, blue before the crossing and orange after it.
    fn draw_trajectory<DB: DrawingBackend>(
        &self,
        chart: &mut SphereChart<'_, DB>,
        view: &View,
    ) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let cross = self.tau_cross;
        let before = self.trajectory_where(|t| cross.is_none_or(|c| t < c));
        let after = self.trajectory_where(|t| cross.is_some_and(|c| t >= c));
        for (pts, colour, label) in [
            (&before, BEFORE, "G/|G| before the crossing"),
            (&after, AFTER, "G/|G| after the crossing"),
        ] {
            draw_sides(
                chart,
                view.sides(pts),
                colour.stroke_width(1),
                colour.mix(0.25).stroke_width(1),
                label,
                colour,
                &mut false,
            )?;
        }
        Ok(())
    }
}

impl Figure for Sphere {
    super::size_in_field!();

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE)?;
        let (right, up, eye) = view_basis(self.view.0, self.view.1);
        let view = View { right, up, eye };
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
        Self::draw_poles(&mut chart, &view)?;
        self.draw_separatrices(&mut chart, &view)?;
        self.draw_trajectory(&mut chart, &view)?;
        legend(&mut chart, SeriesLabelPosition::LowerLeft, 14)?;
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
}
