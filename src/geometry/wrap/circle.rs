//! The planar core of sphere and cylinder wrapping: the shortest path from p to s around a
//! circle of radius r at the origin (two tangent lines and an arc).

use std::f64::consts::PI;

use nalgebra::Vector2;

/// A path around a circle: tangent from p, arc, tangent to s.
#[derive(Debug, Clone, Copy)]
pub(crate) struct CircleWrap {
    /// Angle (rad) of the first contact point.
    pub start: f64,
    /// Direction of travel around the circle: +1 counter-clockwise, -1 clockwise.
    pub direction: f64,
    /// Arc angle (rad) between the contact points, >= 0.
    pub arc: f64,
    /// Length of the tangent from p (m).
    pub tangent_p: f64,
    /// Length of the tangent to s (m).
    pub tangent_s: f64,
}

impl CircleWrap {
    /// The contact point at angle `start + direction * t` on the circle of radius r.
    pub fn point(&self, r: f64, t: f64) -> Vector2<f64> {
        let a = self.start + self.direction * t;
        Vector2::new(r * a.cos(), r * a.sin())
    }
}

/// True when the segment p-s passes through the open disc of radius r.
pub(crate) fn segment_cuts_disc(p: &Vector2<f64>, s: &Vector2<f64>, r: f64) -> bool {
    let d = s - p;
    let dd = d.norm_squared();
    let t = if dd > 0.0 {
        (-p.dot(&d) / dd).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p + d * t).norm() < r
}

/// The wrap of the segment p-s over the circle, or `None` when the segment does not pass
/// through the disc or an end point lies inside it. `side`, if given, picks the way around
/// whose arc midpoint lies on that side (`side . midpoint > 0`); otherwise the shorter way.
pub(crate) fn wrap_circle(
    p: &Vector2<f64>,
    s: &Vector2<f64>,
    r: f64,
    side: Option<&Vector2<f64>>,
) -> Option<CircleWrap> {
    let (dp, ds) = (p.norm(), s.norm());
    if dp <= r || ds <= r || !segment_cuts_disc(p, s, r) {
        return None;
    }
    let alpha_p = (r / dp).acos();
    let alpha_s = (r / ds).acos();
    let theta_p = p.y.atan2(p.x);
    let phi = (p.x * s.y - p.y * s.x).atan2(p.dot(s));
    let ccw = if phi > 0.0 { phi } else { phi + 2.0 * PI };
    let candidate = |direction: f64| {
        let total = if direction > 0.0 { ccw } else { 2.0 * PI - ccw };
        CircleWrap {
            start: theta_p + direction * alpha_p,
            direction,
            arc: (total - alpha_p - alpha_s).max(0.0),
            tangent_p: (dp * dp - r * r).sqrt(),
            tangent_s: (ds * ds - r * r).sqrt(),
        }
    };
    let (a, b) = (candidate(1.0), candidate(-1.0));
    let (short, long) = if a.arc <= b.arc { (a, b) } else { (b, a) };
    if let Some(side) = side {
        let on_side = |w: &CircleWrap| w.point(1.0, 0.5 * w.arc).dot(side) > 0.0;
        if !on_side(&short) && on_side(&long) {
            return Some(long);
        }
    }
    Some(short)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn symmetric_wrap_over_the_top() {
        let (p, s) = (Vector2::new(-2.0, 0.5), Vector2::new(2.0, 0.5));
        let w = wrap_circle(&p, &s, 1.0, None).unwrap();
        // the contact points are where the tangents from p and s touch the circle
        let t1 = w.point(1.0, 0.0);
        let t2 = w.point(1.0, w.arc);
        assert!((t1 - p).dot(&t1).abs() < 1e-12 && (t2 - s).dot(&t2).abs() < 1e-12);
        assert!(t1.y > 0.0 && t2.y > 0.0 && (t1.x + t2.x).abs() < 1e-12);
        // forcing the lower side takes the long way round
        let low = wrap_circle(&p, &s, 1.0, Some(&Vector2::new(0.0, -1.0))).unwrap();
        assert!(low.arc > w.arc && low.point(1.0, 0.5 * low.arc).y < 0.0);
        assert!(wrap_circle(&p, &Vector2::new(2.0, 2.5), 1.0, None).is_none());
    }
}
