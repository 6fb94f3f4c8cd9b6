//! OpenSim's WrapCylinder (about the z axis, centred at the origin): preliminary tangent points
//! in the planes across the axis through each end point, slid along the axis to the plane of
//! the end points and an apex on the surface, a helix between them; with several wraps on the
//! path the tangent points are refined until the end segments are tangent to 0.1 degree.

use std::f64::consts::PI;

use nalgebra::{Point3, Rotation3, Unit};

use super::line_math::{
    closest_between_lines, closest_on_line, distance_squared_to_line, segment_meets_plane, sign, unit, unit_or_zero, V3,
};
use super::{SegmentWrap, WrapAction};

/// OpenSim's tangency threshold (rad): 0.1 degree.
const TANGENCY_THRESHOLD: f64 = 0.1 * PI / 180.0;
/// Refinement passes at most.
const MAX_ITERATIONS: usize = 100;
/// Surface chord (m) that sets the refinement's first helix point.
const CHORD: f64 = 0.002;

fn axis_point() -> V3 {
    V3::new(0.0, 0.0, -1.0)
}

fn axis() -> V3 {
    V3::z()
}

/// The two tangent points from p on the circle of the plane across the axis through p, and
/// p's foot on the axis with its distance (m).
fn tangent_candidates(r: f64, p: &V3) -> (V3, V3, V3, f64) {
    let (foot, _) = closest_on_line(p, &axis_point(), &axis());
    let (out, dist_p) = unit_or_zero(&(p - foot));
    let d = r * (r / dist_p);
    let centre = foot + out * d;
    let half = (r * r - d * d).sqrt();
    let across = axis().cross(&out);
    (centre + across * half, centre - across * half, foot, dist_p)
}

/// The wrap of p1-p2 over a cylinder of radius `r` and length `length` (m; infinite allowed),
/// quadrant `q` = (axis, sign), in the cylinder frame.
pub(super) fn wrap_line(
    r: f64,
    length: f64,
    q: Option<(usize, i32)>,
    single_wrap: bool,
    p1: &V3,
    p2: &V3,
) -> SegmentWrap {
    let r2 = r * r;
    if distance_squared_to_line(p1, &axis_point(), &axis()) < r2
        || distance_squared_to_line(p2, &axis_point(), &axis()) < r2
    {
        return SegmentWrap::none(WrapAction::InsideRadius);
    }
    let half = if length.is_finite() { 0.5 * length } else { 0.5 };
    let (near12, t12, near00, _) = closest_between_lines(p1, p2, &V3::new(0.0, 0.0, -half), &V3::new(0.0, 0.0, half));
    let crosses = (near12 - near00).norm_squared() < r2 && t12 > 0.0 && t12 < 1.0;
    let mut action = WrapAction::Wrapped;
    if q.is_none() {
        if crosses {
            action = WrapAction::Mandatory;
        } else {
            return SegmentWrap::none(WrapAction::NoWrap);
        }
    }
    let (r1a, r1b, p11, p11_dist) = tangent_candidates(r, p1);
    let (r2a, r2b, p22, p22_dist) = tangent_candidates(r, p2);
    let (mut r1, mut rr2);
    let mut far_side = false;
    let mut long_wrap = false;
    if let Some((ax, sg)) = q {
        let on = |v: &V3| sign(v[ax]) == sg;
        if on(p1) || on(p2) {
            if crosses {
                action = WrapAction::Mandatory;
            } else if sign(p1[ax]) != sign(p2[ax]) && sign(near12[ax]) != sg {
                action = WrapAction::Wrapped;
            } else {
                return SegmentWrap::none(WrapAction::NoWrap);
            }
        }
        let angle = |u: V3, v: V3| (u.dot(&v) / (u.norm() * v.norm())).acos();
        let alpha = angle(r1a - p11, r2b - p22);
        let beta = angle(r1b - p11, r2a - p22);
        // (r1a, r2b) is the pair "a", (r1b, r2a) the pair "b"; far side as OpenSim decides
        let pair_a = (r1a, r2b, alpha > beta);
        let pair_b = (r1b, r2a, !(alpha > beta));
        let pick = match (on(&r1a), on(&r1b)) {
            (true, true) => {
                if on(&r2a) {
                    pair_b
                } else {
                    pair_a
                }
            }
            (true, false) => pair_a,
            (false, true) => pair_b,
            (false, false) => {
                if on(&r2a) {
                    pair_b
                } else if on(&r2b) {
                    pair_a
                } else if alpha > beta {
                    (r1a, r2b, true)
                } else {
                    (r1b, r2a, true)
                }
            }
        };
        (r1, rr2, far_side) = pick;
        let sum_musc = (r1 - p1) + (rr2 - p2);
        let sum_r = (r1 - p11) + (rr2 - p22);
        long_wrap = sum_r.dot(&sum_musc) < 0.0;
    } else {
        let (u1a, u1b, u2a, u2b) = (
            unit(&(r1a - p11)),
            unit(&(r1b - p11)),
            unit(&(r2a - p22)),
            unit(&(r2b - p22)),
        );
        let (d1, d2, d3, d4) = (u1a.dot(&u2a), u1a.dot(&u2b), u1b.dot(&u2a), u1b.dot(&u2b));
        (r1, rr2) = if d1 > d2 && d1 > d3 && d1 > d4 {
            (r1a, r2a)
        } else if d2 > d3 && d2 > d4 {
            (r1a, r2b)
        } else if d3 > d4 {
            (r1b, r2a)
        } else {
            (r1b, r2b)
        };
    }

    // the apex: on the surface, in the plane of p1, p2 and the axis point below the muscle
    // line's point that divides it as the end points' distances from the axis
    let t = p11_dist / (p11_dist + p22_dist);
    let mpt = p1 + (p2 - p1) * t;
    let (axispt, _) = closest_on_line(&mpt, &axis_point(), &axis());
    let normal = unit(&unit(&(p1 - axispt)).cross(&unit(&(p2 - axispt))));
    let apex1 = axispt + unit(&axis().cross(&normal)) * r;
    let apex2 = axispt + unit(&normal.cross(&axis())) * r;
    let nearer_is_1 = (mpt - apex1).norm_squared() < (mpt - apex2).norm_squared();
    let apex = if nearer_is_1 != far_side { apex1 } else { apex2 };

    // slide r1 and r2 along the axis onto the plane of p1, p2 and the apex
    let normal = unit(&unit(&(p1 - apex)).cross(&unit(&(p2 - apex))));
    let d = -p1.dot(&normal);
    let slide = |rk: &V3| segment_meets_plane(&(rk - axis() * 10.0), &(rk + axis() * 10.0), &normal, d);
    let (s1, s2) = (slide(&r1), slide(&rr2));
    if let Some(r1p) = s1 {
        let (foot, _) = closest_on_line(&r1p, &p11, &p22);
        if (foot - p22).norm_squared() < (p11 - p22).norm_squared() {
            r1 = r1p;
        }
    }
    if let Some(r2p) = s2 {
        let (foot, _) = closest_on_line(&r2p, &p11, &p22);
        if (foot - p11).norm_squared() < (p22 - p11).norm_squared() {
            rr2 = r2p;
        }
    }
    let half = 0.5 * length;
    let beyond = |v: &V3| v.z < -half || v.z > half;
    if beyond(&r1) && beyond(&rr2) {
        return SegmentWrap::none(WrapAction::NoWrap);
    }
    let surface_length = spiral(r, p1, p2, long_wrap, single_wrap, &mut r1, &mut rr2);
    SegmentWrap {
        action,
        r1: Point3::from(r1),
        r2: Point3::from(rr2),
        surface_length,
    }
}

/// The helix from r1 to r2 (the long way round if `long_wrap`): its length (m); unless
/// `single_wrap`, r1 and r2 are first slid along the axis until the lines from p1 and p2 are
/// tangent to the helix within 0.1 degree.
fn spiral(r: f64, p1: &V3, p2: &V3, long_wrap: bool, single_wrap: bool, r1: &mut V3, r2: &mut V3) -> f64 {
    let sense = if long_wrap { -1.0 } else { 1.0 };
    let dn = Unit::new_unchecked(axis());
    let mut iterations = 0;
    loop {
        let (f1, _) = closest_on_line(r1, &axis_point(), &axis());
        let (f2, _) = closest_on_line(r2, &axis_point(), &axis());
        let axial = (f2 - f1).dot(&axis());
        let (u, v) = (*r1 - f1, *r2 - f2);
        let mut theta = u.cross(&v).dot(&axis()).atan2(u.dot(&v));
        if long_wrap {
            theta = 2.0 * PI - theta;
        }
        let length = (r * theta).hypot(axial);
        if single_wrap {
            return length;
        }
        let segments = ((length / CHORD) as i64).max(1);
        if segments < 2 || iterations >= MAX_ITERATIONS {
            return length;
        }
        let at = |from: &V3, t: f64| Rotation3::from_axis_angle(&dn, sense * t * theta) * from + axis() * (t * axial);
        let t = 1.0 / segments as f64;
        let w1 = at(r1, t);
        let moved1 = adjust_tangent_point(p1, r1, &w1);
        let w2 = at(r1, 1.0 - t);
        let moved2 = adjust_tangent_point(p2, r2, &w2);
        if !(moved1 || moved2) {
            return length;
        }
        iterations += 1;
    }
}

/// Slides r1 along the axis when the line from p1 and the helix from r1 towards w1 meet the
/// axis at angles more than 0.1 degree apart (OpenSim's over-relaxed step of 1.5).
fn adjust_tangent_point(p1: &V3, r1: &mut V3, w1: &V3) -> bool {
    let alpha = unit(&(*r1 - p1)).dot(&axis()).acos();
    let omega = unit(&(w1 - *r1)).dot(&axis()).acos();
    if (alpha - omega).abs() <= TANGENCY_THRESHOLD {
        return false;
    }
    let (p1a, _) = closest_on_line(p1, r1, &axis());
    let (w1a, _) = closest_on_line(w1, r1, &axis());
    let (_, _, on_axis_line, _) = closest_between_lines(p1, w1, &p1a, &w1a);
    *r1 += (on_axis_line - *r1) * 1.5;
    true
}
