//! The trajectory of G/|G| on the unit sphere with the separatrices ([`Sphere`]), and the view
//! and separatrix geometry it is drawn with ([`view_basis`], [`separatrix_circle`]).

use super::{key, legend, DrawResult, Figure, AFTER, BEFORE, GREY};
use crate::rigid::Moments;
use nalgebra::Vector3;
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
