//! OpenSim's WrapEllipsoid (semi-axes along x, y, z, centred at the origin). In coordinates
//! scaled by 3 / (sum of the radii) it
//!
//! 1. wraps only where the straight segment passes through the ellipsoid (always "mandatory");
//! 2. finds a surface point c1 that fixes the wrapping plane through p1, p2 and c1: for the
//!    `hybrid` method the nearest surface point of where the chord through the ellipsoid
//!    crosses the coordinate plane most across the line (Frans' technique) when the line is
//!    within about 26 degrees of a coordinate axis, the "fan" (the mean direction of 298 blades
//!    from chord points to their nearest surface points) when it is more than 45 degrees from
//!    every axis, a blend between; for `midpoint` the surface point nearest the chord's
//!    midpoint. A quadrant mirrors c1 onto its side;
//! 3. finds each tangent point in that plane by a damped Gauss-Newton search from c1;
//! 4. measures the surface part as a polyline of chords of at most 1 mm (at most 499) on the
//!    plane section, through the ellipse's points at equal angles about the plane's point on
//!    the axis most along its normal; with a quadrant, a wrap whose first or last chord turns
//!    back towards its end point is redone the far way round.
//!
//! The plane section is not the geodesic; this reproduces OpenSim's numbers, not the geometry.

use std::f64::consts::PI;

use nalgebra::{Matrix4, Point3, Vector4};

use super::line_math::{sign, unit, ROUNDOFF, V3};
use super::{EllipsoidMethod, SegmentWrap, WrapAction};

const TINY: f64 = 1e-8;
const MU_BLEND_MIN: f64 = 0.7073;
const MU_BLEND_MAX: f64 = 0.9;
const FAN_SAMPLES: usize = 300;
const SV_BOUNDARY_BLEND: f64 = 0.3;
/// Surface chord (m, unscaled) of the polyline.
const CHORD: f64 = 0.001;

fn near_zero(x: f64) -> bool {
    x.abs() <= ROUNDOFF
}

/// The nearest point of the ellipse (x/a)^2 + (y/b)^2 = 1 to (u, v) (Eberly's Newton
/// iteration on the Lagrange multiplier, with the axes handled apart).
fn nearest_on_ellipse(a: f64, b: f64, u: f64, v: f64) -> (f64, f64) {
    let (a2, b2) = (a * a, b * b);
    let (a2u2, b2v2) = (a2 * u * u, b2 * v * v);
    let (near_x, near_y) = (near_zero(u), near_zero(v));
    if near_x && near_y {
        return if a < b {
            (if u < 0.0 { -a } else { a }, v)
        } else {
            (u, if v < 0.0 { -b } else { b })
        };
    }
    if near_x {
        if a >= b || v.abs() >= b - a2 / b {
            return (u, if v >= 0.0 { b } else { -b });
        }
        let y = b2 * v / (b2 - a2);
        let ydb = y / b;
        return (a * (1.0 - ydb * ydb).abs().sqrt(), y);
    }
    if near_y {
        if b >= a || u.abs() >= a - b2 / a {
            return (if u >= 0.0 { a } else { -a }, v);
        }
        let x = a2 * u / (a2 - b2);
        let xda = x / a;
        return (x, b * (1.0 - xda * xda).abs().sqrt());
    }
    let mut t = if (u / a).powi(2) + (v / b).powi(2) < 1.0 {
        0.0
    } else {
        a.max(b) * u.hypot(v)
    };
    let (mut p, mut q) = (t + a2, t + b2);
    for _ in 0..64 {
        p = t + a2;
        q = t + b2;
        let f = p * p * q * q - a2u2 * q * q - b2v2 * p * p;
        if f.abs() < 1e-9 {
            break;
        }
        let fp = 2.0 * (p * q * (p + q) - a2u2 * q - b2v2 * p);
        t -= f / fp;
    }
    (a2 * u / p, b2 * v / q)
}

/// The nearest point of the ellipsoid with semi-axes `a` to `x`; `plane` = Some(i) solves the
/// ellipse of the coordinate plane i (x[i] kept); None picks such a plane when x lies on one
/// (the one whose ellipse has the smallest radii), else solves the 3-D problem.
fn nearest_on_ellipsoid(a: &V3, x: &V3, plane: Option<usize>) -> V3 {
    let plane = plane.or_else(|| {
        let mut best = None;
        let mut smallest = f64::INFINITY;
        for i in 0..3 {
            if near_zero(x[i]) {
                let sum: f64 = (0..3).filter(|&j| j != i).map(|j| a[j]).sum();
                if smallest > sum {
                    best = Some(i);
                    smallest = sum;
                }
            }
        }
        best
    });
    match plane {
        Some(0) => {
            let (y, z) = nearest_on_ellipse(a.y, a.z, x.y, x.z);
            V3::new(x.x, y, z)
        }
        Some(1) => {
            let (z, xx) = nearest_on_ellipse(a.z, a.x, x.z, x.x);
            V3::new(xx, x.y, z)
        }
        Some(_) => {
            let (xx, y) = nearest_on_ellipse(a.x, a.y, x.x, x.y);
            V3::new(xx, y, x.z)
        }
        None => {
            let a2 = a.component_mul(a);
            let au = a2.component_mul(&x.component_mul(x));
            let mut t = multiplier_start(a, x);
            for _ in 0..MULTIPLIER_ITERATIONS {
                let Some(next) = multiplier_step(t, &a2, &au) else {
                    return point_of_multiplier(t, &a2, x);
                };
                t = next;
            }
            point_of_multiplier(t, &a2, x)
        }
    }
}

/// Most Newton steps on the 3-D problem's multiplier.
const MULTIPLIER_ITERATIONS: usize = 64;

/// The 3-D problem's first multiplier t: 0 inside the ellipsoid, else max(a) |x|.
#[inline(always)]
fn multiplier_start(a: &V3, x: &V3) -> f64 {
    if x.component_div(a).norm_squared() < 1.0 {
        0.0
    } else {
        a.max() * x.norm()
    }
}

/// One Newton step on the multiplier t of the nearest point, f(t) = p^2 q^2 r^2 - a_x^2 x^2
/// q^2 r^2 - ... (p = t + a_x^2, ...; `a2` the squared semi-axes, `au` a^2 x^2 by component):
/// None where |f| < 1e-9 (t is the answer), else the next t.
#[inline(always)]
fn multiplier_step(t: f64, a2: &V3, au: &V3) -> Option<f64> {
    let (p, q, r) = (t + a2.x, t + a2.y, t + a2.z);
    let (p2, q2, r2) = (p * p, q * q, r * r);
    let f = p2 * q2 * r2 - au.x * q2 * r2 - au.y * p2 * r2 - au.z * p2 * q2;
    if f.abs() < 1e-9 {
        return None;
    }
    let (pq, pr, qr) = (p * q, p * r, q * r);
    let fp = 2.0 * (p * q * r * (qr + pr + pq) - au.x * qr * (q + r) - au.y * pr * (p + r) - au.z * pq * (p + q));
    Some(t - f / fp)
}

/// The surface point of multiplier t nearest to `x`: a^2 x / (t + a^2) by component.
#[inline(always)]
fn point_of_multiplier(t: f64, a2: &V3, x: &V3) -> V3 {
    V3::new(
        a2.x * x.x / (t + a2.x),
        a2.y * x.y / (t + a2.y),
        a2.z * x.z / (t + a2.z),
    )
}

/// Points of the fan: the chord's points e1 + chord i / 300 for i = 1 ..= 298.
const FAN_POINTS: usize = FAN_SAMPLES - 2;

/// The fan's blades summed in order: for each chord point sv, the unit vector from sv to
/// [`nearest_on_ellipsoid`]`(a, sv, None)`. The points off every coordinate plane (the 3-D
/// problem) take their Newton steps side by side, a step of each in turn, each with its own
/// operations and its own stop, so every nearest point is the same bits as one call at a time;
/// the points' chains of divisions are independent and the processor overlaps them, where one
/// call at a time waits on each step's quotient.
fn fan_blades(a: &V3, e1: &V3, chord: &V3) -> V3 {
    let a2 = a.component_mul(a);
    let mut chord_points = [V3::zeros(); FAN_POINTS];
    let mut nearest = [V3::zeros(); FAN_POINTS];
    // the 3-D problems still stepping: their index, multiplier and a^2 x^2
    let mut open = [(0usize, 0.0f64, V3::zeros()); FAN_POINTS];
    let mut n_open = 0;
    for (k, sv) in chord_points.iter_mut().enumerate() {
        *sv = e1 + chord * ((k + 1) as f64 / FAN_SAMPLES as f64);
        if (0..3).any(|i| near_zero(sv[i])) {
            nearest[k] = nearest_on_ellipsoid(a, sv, None);
        } else {
            open[n_open] = (k, multiplier_start(a, sv), a2.component_mul(&sv.component_mul(sv)));
            n_open += 1;
        }
    }
    for _ in 0..MULTIPLIER_ITERATIONS {
        if n_open == 0 {
            break;
        }
        // step every open problem once; those that stop leave the list (the order of the
        // others does not matter: each is its own computation)
        let mut kept = 0;
        for j in 0..n_open {
            let (k, t, au) = open[j];
            match multiplier_step(t, &a2, &au) {
                None => nearest[k] = point_of_multiplier(t, &a2, &chord_points[k]),
                Some(next) => {
                    open[kept] = (k, next, au);
                    kept += 1;
                }
            }
        }
        n_open = kept;
    }
    for &(k, t, _) in &open[..n_open] {
        nearest[k] = point_of_multiplier(t, &a2, &chord_points[k]);
    }
    let mut blades = V3::zeros();
    for (n, sv) in nearest.iter().zip(&chord_points) {
        blades += unit(&(n - sv));
    }
    blades
}

/// The residuals of the tangent point r in the plane (vs, vs4) seen from p: in the plane, on
/// the surface, and (with the tangent plane's offset d) p in r's tangent plane.
fn residuals(r: &V3, d: f64, p: &V3, a: &V3, vs: &V3, vs4: f64) -> Vector4<f64> {
    let nr = (r * 2.0).component_div(&a.component_mul(a));
    Vector4::new(
        vs.dot(r) + vs4,
        r.component_div(a).norm_squared() - 1.0,
        nr.dot(r) + d,
        nr.dot(p) + d,
    )
}

/// OpenSim's damped Gauss-Newton search for the tangent point from p in the plane (vs, vs4),
/// starting at r (scaled coordinates).
fn tangent_point(pe: f64, r: &mut V3, p: &V3, a: &V3, vs: &V3, vs4: f64) {
    if pe.abs() < 1e-4 {
        *r = *p;
        return;
    }
    let a2 = a.component_mul(a);
    let mut d = -(*r * 2.0).component_div(&a2).dot(r);
    let sum = |e: &Vector4<f64>| e.norm_squared();
    let mut ssq = sum(&residuals(r, d, p, a, vs, vs4));
    let mut ssqo = ssq;
    let mut alpha = 0.01;
    let mut nit = 0;
    while ssq > TINY && nit < 50 {
        nit += 1;
        let ee = residuals(r, d, p, a, vs, vs4);
        let mut jac = Matrix4::zeros();
        for i in 0..3 {
            jac[(i, 0)] = vs[i];
            jac[(i, 1)] = 2.0 * r[i] / a2[i];
            jac[(i, 2)] = 2.0 * (2.0 * r[i]) / a2[i];
            jac[(i, 3)] = 2.0 * p[i] / a2[i];
        }
        jac[(3, 2)] = 1.0;
        jac[(3, 3)] = 1.0;
        let pcos = unit(&(p - *r)).dot(&unit(p));
        let dd = if pcos > 0.1 { 1.0 - pcos.powi(100) } else { 1.0 };
        let v = -(jac * ee);
        let mut normal = jac * jac.transpose();
        let diag = normal.diagonal();
        let mut vt = Vector4::zeros();
        let mut nit2 = 0;
        while ssq >= ssqo && nit2 < 1000 {
            for i in 0..4 {
                normal[(i, i)] = diag[i] * (1.0 + alpha);
            }
            let inverse = normal.try_inverse().unwrap_or_else(Matrix4::zeros);
            vt = inverse * v * (dd / 16.0);
            *r += vt.xyz();
            d += vt[3];
            ssqo = ssq;
            ssq = sum(&residuals(r, d, p, a, vs, vs4));
            alpha *= 4.0;
            nit2 += 1;
        }
        alpha /= 8.0;
        let mut fakt = 0.5;
        nit2 = 0;
        while ssq <= ssqo && nit2 < 1000 {
            fakt *= 2.0;
            *r += vt.xyz() * fakt;
            d += vt[3] * fakt;
            ssqo = ssq;
            ssq = sum(&residuals(r, d, p, a, vs, vs4));
            nit2 += 1;
        }
        *r -= vt.xyz() * fakt;
        d -= vt[3] * fakt;
        ssq = sum(&residuals(r, d, p, a, vs, vs4));
        ssqo = ssq;
    }
}

/// The polyline over the surface from r1 to r2 in the plane (vs, vs4) (scaled coordinates):
/// its length, and its first and last interior points if it has any.
fn surface_polyline(
    r1: &V3,
    r2: &V3,
    a: &V3,
    vs: &V3,
    vs4: f64,
    far_side: bool,
    factor: f64,
) -> (f64, Option<(V3, V3)>) {
    let len = (r1 - r2).norm() / factor;
    if len < CHORD {
        return (len * factor, None);
    }
    let segments = ((len / CHORD) as usize).min(499);
    let mut imax = 0;
    for i in 1..3 {
        if vs[i].abs() > vs[imax].abs() {
            imax = i;
        }
    }
    let mut u = V3::zeros();
    u[imax] = 1.0;
    let a0 = u * (-vs4 / vs.dot(&u));
    let ar1 = unit(&(r1 - a0));
    let ar2 = unit(&(r2 - a0));
    let phi0 = ar1.dot(&ar2).acos();
    let dphi = if far_side {
        -(2.0 * PI - phi0) / segments as f64
    } else {
        phi0 / segments as f64
    };
    let vsz = unit(&ar1.cross(&ar2));
    let vsy = vsz.cross(&ar1);
    let f2 = a0.component_div(a);
    let (mut length, mut previous) = (0.0, *r1);
    let mut ends = None::<(V3, V3)>;
    for i in 0..segments - 1 {
        let phi = (i + 1) as f64 * dphi;
        let ray = ar1 * phi.cos() + vsy * phi.sin();
        let f1 = ray.component_div(a);
        let (aa, bb, cc) = (f1.dot(&f1), 2.0 * f1.dot(&f2), f2.dot(&f2) - 1.0);
        let mu = (-bb + (bb * bb - 4.0 * aa * cc).sqrt()) / (2.0 * aa);
        let s = a0 + ray * mu;
        length += (s - previous).norm();
        previous = s;
        ends = Some(ends.map_or((s, s), |(first, _)| (first, s)));
    }
    length += (r2 - previous).norm();
    (length, ends)
}

/// The wrap of p1-p2 over the ellipsoid with semi-axes `radii` (m), quadrant `q`.
pub(super) fn wrap_line(radii: &V3, q: Option<(usize, i32)>, method: EllipsoidMethod, p1: &V3, p2: &V3) -> SegmentWrap {
    let factor = 3.0 / radii.sum();
    let (p1, p2, a) = (p1 * factor, p2 * factor, radii * factor);
    let p1e = p1.component_div(&a).norm_squared() - 1.0;
    let p2e = p2.component_div(&a).norm_squared() - 1.0;
    if p1e < -1e-4 || p2e < -1e-4 {
        return SegmentWrap::none(WrapAction::InsideRadius);
    }
    let p1p2 = p1 - p2;
    if (unit(&p1).dot(&unit(&p2)) - 1.0).abs() < 1e-4 {
        return SegmentWrap::none(WrapAction::NoWrap);
    }
    let f1 = p1p2.component_div(&a);
    let f2 = p2.component_div(&a);
    let (aa, bb, cc) = (f1.dot(&f1), 2.0 * f1.dot(&f2), f2.dot(&f2) - 1.0);
    let disc = bb * bb - 4.0 * aa * cc;
    if disc < 0.0 {
        return SegmentWrap::none(WrapAction::NoWrap);
    }
    let l1 = (-bb + disc.sqrt()) / (2.0 * aa);
    let l2 = (-bb - disc.sqrt()) / (2.0 * aa);
    if !(0.0 < l1 && l1 < 1.0 && 0.0 < l2 && l2 < 1.0) {
        return SegmentWrap::none(WrapAction::NoWrap);
    }
    // entry and exit of the straight line
    let e1 = p2 + p1p2 * l1;
    let e2 = p2 + p1p2 * l2;
    let chord = e2 - e1;

    let mut fan_weight = f64::NEG_INFINITY;
    let mut mu = unit(&p1p2).abs();
    let mut best = 0;
    for i in 1..3 {
        if mu[i] > mu[best] {
            best = i;
        }
    }
    let mut c1;
    match method {
        EllipsoidMethod::Midpoint => {
            c1 = nearest_on_ellipsoid(&a, &(e1 + chord * 0.5), None);
        }
        EllipsoidMethod::Hybrid => {
            // Frans: where the chord crosses the coordinate plane most across the line
            let t_best = -e1[best] / chord[best];
            let sv_best = e1 + chord * t_best;
            let c1_frans = nearest_on_ellipsoid(&a, &sv_best, Some(best));
            c1 = V3::repeat(f64::NAN);
            if mu[best] > MU_BLEND_MIN {
                let s = if !(0.0..=1.0).contains(&t_best) {
                    0.0
                } else if t_best < SV_BOUNDARY_BLEND {
                    t_best / SV_BOUNDARY_BLEND
                } else if t_best > 1.0 - SV_BOUNDARY_BLEND {
                    (1.0 - t_best) / SV_BOUNDARY_BLEND
                } else {
                    1.0
                };
                if s < 1.0 {
                    mu[best] = MU_BLEND_MIN + s * (mu[best] - MU_BLEND_MIN);
                }
            }
            if mu[best] > MU_BLEND_MIN {
                c1 = c1_frans;
            }
            if mu[best] < MU_BLEND_MAX {
                // the fan: mean direction from chord points to their nearest surface points
                let middle = e1 + chord * 0.5;
                let blades = fan_blades(&a, &e1, &chord);
                let towards = middle + unit(&blades);
                if mu[best] <= MU_BLEND_MIN {
                    c1 = nearest_on_ellipsoid(&a, &towards, None);
                    fan_weight = 1.0;
                } else {
                    let tt = (mu[best] - MU_BLEND_MIN) / (MU_BLEND_MAX - MU_BLEND_MIN);
                    let fan_c1 = nearest_on_ellipsoid(&a, &towards, None);
                    c1 = nearest_on_ellipsoid(&a, &(c1 * tt + fan_c1 * (1.0 - tt)), None);
                    fan_weight = 1.0 - tt;
                }
            }
        }
    }
    let (mut r1, mut r2) = (c1, c1);
    if let Some((ax, sg)) = q {
        if sign(c1[ax]) != sg {
            let original = c1;
            c1[ax] = -c1[ax];
            r1 = c1;
            r2 = c1;
            // (OpenSim's test for "no fan weight yet" compares -inf with -inf within a
            // tolerance, which is never true: without the fan there is no bisection)
            let weight = fan_weight.min(1.0);
            if weight > 0.0 {
                let bisection = 0.5 * (original[ax] + c1[ax]);
                c1[ax] += weight * (bisection - c1[ax]);
                c1 = nearest_on_ellipsoid(&a, &c1, None);
            }
        }
    }
    let vs = unit(&p1p2.cross(&(p1 - c1)));
    let vs4 = -vs.dot(&c1);
    tangent_point(p1e, &mut r1, &p1, &a, &vs, vs4);
    tangent_point(p2e, &mut r2, &p2, &a, &vs, vs4);
    let mut far_side = false;
    let (mut length, ends) = surface_polyline(&r1, &r2, &a, &vs, vs4, far_side, factor);
    if let (Some(_), Some((w1, w2))) = (q, ends) {
        if unit(&(p1 - r1)).dot(&unit(&(w1 - r1))) > 0.0 || unit(&(p2 - r2)).dot(&unit(&(w2 - r2))) > 0.0 {
            far_side = true;
            length = surface_polyline(&r1, &r2, &a, &vs, vs4, far_side, factor).0;
        }
    }
    SegmentWrap {
        action: WrapAction::Mandatory,
        r1: Point3::from(r1 / factor),
        r2: Point3::from(r2 / factor),
        surface_length: length / factor,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The fan summed one nearest point at a time, as written before the batch.
    fn fan_one_at_a_time(a: &V3, e1: &V3, chord: &V3) -> V3 {
        let mut blades = V3::zeros();
        for i in 1..FAN_SAMPLES - 1 {
            let sv = e1 + chord * (i as f64 / FAN_SAMPLES as f64);
            blades += unit(&(nearest_on_ellipsoid(a, &sv, None) - sv));
        }
        blades
    }

    #[test]
    fn the_batched_fan_is_the_fan_one_point_at_a_time() {
        // chords through an ellipsoid (scaled radii about 1, as wrap_line takes them) in many
        // directions, some crossing a coordinate plane at a chord point exactly (a point solved
        // in its plane) and some starting inside (multiplier 0): the same bits
        let a = V3::new(1.05, 1.48, 0.47);
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        for case in 0..200 {
            let e1 = V3::new(next() * 1.5, next() * 2.0, next());
            let mut chord = V3::new(next(), next(), next()) * 2.0 - e1 * 0.5;
            if case % 10 == 0 {
                // the chord's 150th point on the plane x = 0
                chord.x = -e1.x * 2.0;
            }
            let (batched, single) = (fan_blades(&a, &e1, &chord), fan_one_at_a_time(&a, &e1, &chord));
            for i in 0..3 {
                assert_eq!(
                    batched[i].to_bits(),
                    single[i].to_bits(),
                    "case {case}: {batched} vs {single}"
                );
            }
        }
    }
}
