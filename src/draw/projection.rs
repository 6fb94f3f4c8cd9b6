//! Orthographic views of the world and their projection onto a figure panel.
//!
//! World frame: x forward, y left, z up (the URDF convention). A view names what lies right,
//! up and towards the viewer on the page; a [`Projection`] maps a world point (m) to figure
//! coordinates (pixels, x to the right, y downwards) with a scale (pixels per metre) and a
//! centre, and gives its depth (m towards the viewer) for the painter's order.

use std::fmt;

use nalgebra::{Point3, Vector3};

use crate::{Error, Result};

/// An orthographic view of the world (x forward, y left, z up).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum View {
    /// From the front (viewer on +x): y to the right, z up; the subject's left is on the
    /// viewer's right.
    Front,
    /// From the subject's right (viewer on -y): x (forward) to the right, z up; the sagittal
    /// plane, where the planar arm moves.
    Side,
    /// From above (viewer on +z): -y to the right, x (forward) up the page.
    Top,
}

impl View {
    /// All three views, in the order `all` draws them.
    pub const ALL: [View; 3] = [View::Front, View::Side, View::Top];

    /// Parses `front`, `side`, `top` or `all` (any case); a comma-separated list gives several.
    pub fn parse_list(text: &str) -> Result<Vec<View>> {
        let mut views = Vec::new();
        for word in text.split(',').map(str::trim) {
            let found: &[View] = match word.to_ascii_lowercase().as_str() {
                "front" => &[View::Front],
                "side" => &[View::Side],
                "top" => &[View::Top],
                "all" => &View::ALL,
                _ => {
                    return Err(Error::invalid(format!(
                        "unknown view `{word}`: expected front, side, top or all"
                    )))
                }
            };
            for v in found {
                if !views.contains(v) {
                    views.push(*v);
                }
            }
        }
        Ok(views)
    }

    /// The world directions to the right of the page, up the page and towards the viewer
    /// (unit vectors; right x up = towards).
    pub fn axes(self) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        match self {
            View::Front => (Vector3::y(), Vector3::z(), Vector3::x()),
            View::Side => (Vector3::x(), Vector3::z(), -Vector3::y()),
            View::Top => (-Vector3::y(), Vector3::x(), Vector3::z()),
        }
    }

    /// How the world axes lie on the page, e.g. `x →  z ↑` (for the panel's caption).
    pub fn caption(self) -> &'static str {
        match self {
            View::Front => "front (from +x): y →, z ↑",
            View::Side => "side (from −y): x →, z ↑",
            View::Top => "top (from +z): −y →, x ↑",
        }
    }
}

impl fmt::Display for View {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            View::Front => "front",
            View::Side => "side",
            View::Top => "top",
        })
    }
}

/// The map from world points (m) to a panel's figure coordinates (pixels).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Projection {
    /// The view.
    pub view: View,
    /// Pixels per metre.
    pub scale: f64,
    /// The point of the view plane (m: right, up) drawn at `centre_px`.
    pub centre: (f64, f64),
    /// Where `centre` is drawn (pixels: x to the right, y downwards).
    pub centre_px: (f64, f64),
}

impl Projection {
    /// The view-plane coordinates (m: right, up) of world point `p` (m).
    pub fn plane(&self, p: &Point3<f64>) -> (f64, f64) {
        let (right, up, _) = self.view.axes();
        (p.coords.dot(&right), p.coords.dot(&up))
    }

    /// The figure coordinates (pixels, y downwards) of world point `p` (m).
    pub fn project(&self, p: &Point3<f64>) -> (f64, f64) {
        let (u, v) = self.plane(p);
        (
            self.centre_px.0 + self.scale * (u - self.centre.0),
            self.centre_px.1 - self.scale * (v - self.centre.1),
        )
    }

    /// The depth of world point `p` (m towards the viewer): larger is nearer.
    pub fn depth(&self, p: &Point3<f64>) -> f64 {
        p.coords.dot(&self.view.axes().2)
    }

    /// The scale (pixels per metre) at which the view-plane extent of `points` fits a panel of
    /// `size` pixels with `margin` pixels on each side (at most 1e6; 1000 when the points
    /// have no extent).
    pub fn fitting_scale(view: View, points: &[Point3<f64>], size: (f64, f64), margin: f64) -> f64 {
        let probe = Projection {
            view,
            scale: 1.0,
            centre: (0.0, 0.0),
            centre_px: (0.0, 0.0),
        };
        let ((u0, u1), (v0, v1)) = extent(points.iter().map(|p| probe.plane(p)));
        let room = ((size.0 - 2.0 * margin).max(1.0), (size.1 - 2.0 * margin).max(1.0));
        let fit = |room: f64, span: f64| if span > 1e-9 { room / span } else { f64::INFINITY };
        let scale = fit(room.0, u1 - u0).min(fit(room.1, v1 - v0));
        if scale.is_finite() {
            scale.min(1e6)
        } else {
            1000.0
        }
    }

    /// The projection of `view` at `scale` (pixels per metre) that centres the view-plane
    /// extent of `points` in the panel whose top-left corner is `origin` and size `size`
    /// (pixels).
    pub fn centred(view: View, scale: f64, points: &[Point3<f64>], origin: (f64, f64), size: (f64, f64)) -> Self {
        let probe = Projection {
            view,
            scale: 1.0,
            centre: (0.0, 0.0),
            centre_px: (0.0, 0.0),
        };
        let ((u0, u1), (v0, v1)) = extent(points.iter().map(|p| probe.plane(p)));
        Projection {
            view,
            scale,
            centre: (0.5 * (u0 + u1), 0.5 * (v0 + v1)),
            centre_px: (origin.0 + 0.5 * size.0, origin.1 + 0.5 * size.1),
        }
    }
}

/// The extent ((min, max) right, (min, max) up) of plane points; zero for none.
fn extent(points: impl Iterator<Item = (f64, f64)>) -> ((f64, f64), (f64, f64)) {
    let mut e = ((f64::INFINITY, f64::NEG_INFINITY), (f64::INFINITY, f64::NEG_INFINITY));
    for (u, v) in points.filter(|p| p.0.is_finite() && p.1.is_finite()) {
        e.0 = (e.0 .0.min(u), e.0 .1.max(u));
        e.1 = (e.1 .0.min(v), e.1 .1.max(v));
    }
    if e.0 .0 > e.0 .1 {
        ((0.0, 0.0), (0.0, 0.0))
    } else {
        e
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn views_are_right_handed_and_parse() {
        for v in View::ALL {
            let (r, u, t) = v.axes();
            assert!((r.cross(&u) - t).norm() < 1e-15, "{v}");
        }
        assert_eq!(View::parse_list("all").unwrap(), View::ALL);
        assert_eq!(View::parse_list("Side, top").unwrap(), [View::Side, View::Top]);
        assert!(View::parse_list("back").is_err());
        let p = Projection {
            view: View::Side,
            scale: 100.0,
            centre: (0.0, 0.0),
            centre_px: (50.0, 50.0),
        };
        // forward is to the right, up is up the page (smaller pixel y)
        assert_eq!(p.project(&Point3::new(0.1, 0.3, 0.2)), (60.0, 30.0));
        assert_eq!(p.depth(&Point3::new(0.0, -0.5, 0.0)), 0.5);
    }
}
