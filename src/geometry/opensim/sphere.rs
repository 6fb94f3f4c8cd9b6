//! OpenSim's WrapSphere (centred at the origin): wraps only where the straight segment passes
//! through the sphere; the tangent points lie in the plane of the centre and both end points,
//! the pair with the shorter arc, or with a quadrant the pair OpenSim's side rules pick. A
//! far-side wrap's surface length is OpenSim's `-(2 pi - angle) r` (negative: OpenSim's own
//! arithmetic, kept so that lengths agree with it).

use std::f64::consts::PI;

use nalgebra::Point3;

use super::line_math::{closest_on_line, sign, unit, unit_or_zero, V3};
use super::{SegmentWrap, WrapAction};

/// The two tangent points from p in the plane with normal n through the centre.
fn tangent_candidates(r: f64, n: &V3, p: &V3) -> (V3, V3) {
    let y = unit(&-p);
    let z = n.cross(&y);
    let dist = p.norm();
    let a = (r / dist).asin();
    let reach = dist * a.cos();
    (
        p + (y * a.cos() - z * a.sin()) * reach,
        p + (y * a.cos() + z * a.sin()) * reach,
    )
}

/// The wrap of p1-p2 over a sphere of radius `r` (m), quadrant `q` = (axis, sign).
pub(super) fn wrap_line(r: f64, q: Option<(usize, i32)>, p1: &V3, p2: &V3) -> SegmentWrap {
    if p1.norm() < r || p2.norm() < r {
        return SegmentWrap::none(WrapAction::InsideRadius);
    }
    let ri = p1 - p2;
    let mp = -p2;
    let a = ri.dot(&ri);
    let b = -2.0 * mp.dot(&ri);
    let c = mp.dot(&mp) - r * r;
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 {
        return SegmentWrap::none(WrapAction::NoWrap);
    }
    let l1 = (-b + disc.sqrt()) / (2.0 * a);
    let l2 = (-b - disc.sqrt()) / (2.0 * a);
    if !(0.0 < l1 && l1 < 1.0 && 0.0 < l2 && l2 < 1.0) || l1 < l2 {
        return SegmentWrap::none(WrapAction::NoWrap);
    }
    let p1p2 = unit(&ri);
    let hp2 = p1p2.cross(&unit(p2));
    if hp2.norm() < 1e-5 {
        // OpenSim reuses the previous frame's tangent points here (a line through the centre)
        return SegmentWrap::none(WrapAction::NoWrap);
    }
    let n = unit(&hp2);
    let (r1a, r1b) = tangent_candidates(r, &n, p1);
    let (r2a, r2b) = tangent_candidates(r, &n, p2);
    let (u1a, u1b, u2a, u2b) = (unit(&r1a), unit(&r1b), unit(&r2a), unit(&r2b));
    let (j1, j2, j3, j4) = (u1a.dot(&u2a), u1a.dot(&u2b), u1b.dot(&u2a), u1b.dot(&u2b));
    // the chosen pair, and the other candidate of each
    let (mut r1, mut r2) = if j1 > j2 && j1 > j3 && j1 > j4 {
        (r1a, r2a)
    } else if j2 > j3 && j2 > j4 {
        (r1a, r2b)
    } else if j3 > j4 {
        (r1b, r2a)
    } else {
        (r1b, r2b)
    };
    let mut action = WrapAction::Wrapped;
    let mut far_side = false;
    if let Some((ax, sg)) = q {
        let on = |v: &V3| sign(v[ax]) == sg;
        if on(p1) || on(p2) {
            let (mm, tt) = closest_on_line(&V3::zeros(), p1, &p1p2);
            let tt = -tt;
            if mm.norm_squared() < r * r && tt > 0.0 && tt < 1.0 {
                action = WrapAction::Mandatory;
            } else if sign(p1[ax]) != sign(p2[ax]) && sign(mm[ax]) != sg {
                action = WrapAction::Wrapped;
            } else {
                return SegmentWrap::none(WrapAction::NoWrap);
            }
        }
        if !on(p1) || !on(p2) {
            let mut wrap_axis = V3::zeros();
            wrap_axis[ax] = f64::from(sg);
            let towards = unit(&(-p1 - p2));
            let (r11, r22);
            (r1, r11) = if u1a.dot(&towards) > u1b.dot(&towards) {
                (r1a, r1b)
            } else {
                (r1b, r1a)
            };
            (r2, r22) = if u2a.dot(&towards) > u2b.dot(&towards) {
                (r2a, r2b)
            } else {
                (r2b, r2a)
            };
            if unit(&((r1 - p1) + (r2 - p2))).dot(&wrap_axis) < 0.0 {
                (r1, r2) = (r11, r22);
            }
            let sum_musc = (r1 - p1) + (r2 - p2);
            far_side = (r1 + r2).dot(&sum_musc) < 0.0;
        }
    }
    let (n1, _) = unit_or_zero(&r1);
    let (n2, _) = unit_or_zero(&r2);
    let mut angle = n1.dot(&n2).acos();
    if far_side {
        angle = -(2.0 * PI - angle);
    }
    SegmentWrap {
        action,
        r1: Point3::from(r1),
        r2: Point3::from(r2),
        surface_length: r * angle,
    }
}
