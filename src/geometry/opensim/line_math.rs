//! The small line and plane constructions OpenSim's wrap objects are built from (its WrapMath),
//! with its conventions: a sign of 0 counts as positive, a vector shorter than machine epsilon
//! normalises to zero, a line is given by a point and a (not necessarily unit) direction.

use nalgebra::Vector3;

pub(crate) type V3 = Vector3<f64>;

/// Tolerance (m or dimensionless) of OpenSim's line-plane intersection.
const LINE_EPSILON: f64 = 1e-5;
/// OpenSim's ROUNDOFF_ERROR: "equal within error".
pub(crate) const ROUNDOFF: f64 = 2e-13;

/// +1 for a >= 0, else -1 (OpenSim's DSIGN).
pub(crate) fn sign(a: f64) -> i32 {
    if a >= 0.0 {
        1
    } else {
        -1
    }
}

/// The unit vector of `v` and its length, or zero (and the length) when shorter than epsilon.
pub(crate) fn unit_or_zero(v: &V3) -> (V3, f64) {
    let mag = v.norm();
    if mag >= f64::EPSILON {
        (v / mag, mag)
    } else {
        (V3::zeros(), mag)
    }
}

pub(crate) fn unit(v: &V3) -> V3 {
    unit_or_zero(v).0
}

/// The point of the line (through `line_point` along `direction`) closest to `point`, and its
/// parameter in units of |direction| from `line_point`.
pub(crate) fn closest_on_line(point: &V3, line_point: &V3, direction: &V3) -> (V3, f64) {
    let (v1, mag) = unit_or_zero(&(point - line_point));
    let (v2, mag2) = unit_or_zero(direction);
    let t = v1.dot(&v2) * mag;
    (line_point + v2 * t, t / mag2)
}

/// Squared distance (m^2) from `point` to the line through `line_point` along `direction`.
pub(crate) fn distance_squared_to_line(point: &V3, line_point: &V3, direction: &V3) -> f64 {
    let d = line_point - point;
    let n = direction.normalize();
    (d - n * d.dot(&n)).norm_squared()
}

/// The mutually closest points of the lines p1-p2 and p3-p4 and their parameters (0 at the
/// first point, 1 at the second); NaN for parallel lines.
pub(crate) fn closest_between_lines(p1: &V3, p2: &V3, p3: &V3, p4: &V3) -> (V3, f64, V3, f64) {
    let (vec1, mag1) = unit_or_zero(&(p2 - p1));
    let (vec2, mag2) = unit_or_zero(&(p4 - p3));
    let cross = vec1.cross(&vec2);
    let denom = cross.norm_squared();
    if denom.abs() <= ROUNDOFF {
        let nan = V3::repeat(f64::NAN);
        return (nan, f64::NAN, nan, f64::NAN);
    }
    let d = p3 - p1;
    let det =
        |row: &V3| nalgebra::Matrix3::from_rows(&[d.transpose(), row.transpose(), cross.transpose()]).determinant();
    let t = det(&vec1) / denom;
    let s = det(&vec2) / denom;
    (p1 + vec1 * s, s / mag1, p3 + vec2 * t, t / mag2)
}

/// Where the segment pt1-pt2 meets the plane `normal . x + d = 0` (within LINE_EPSILON of the
/// segment), if it does.
pub(crate) fn segment_meets_plane(pt1: &V3, pt2: &V3, normal: &V3, d: f64) -> Option<V3> {
    let v = pt2 - pt1;
    let dot = v.dot(normal);
    if dot.abs() < LINE_EPSILON {
        return None;
    }
    let t = (-d - normal.dot(pt1)) / dot;
    if !(-LINE_EPSILON..=1.0 + LINE_EPSILON).contains(&t) {
        return None;
    }
    Some(pt1 + v * t)
}
