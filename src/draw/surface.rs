//! Wrap surfaces in a drawing: the arc a path runs on between its two contacts, and the
//! outline of each obstacle as seen from a view.
//!
//! Arcs follow the geometry's own surface curve: on a sphere the great circle (a geodesic), on
//! a cylinder the helix (a geodesic: the unrolled surface is flat), on an ellipsoid the image
//! of the great circle under the scaling that maps the ellipsoid to the unit sphere (the
//! plane section the path length is integrated along; close to, not exactly, a geodesic).
//! The direction round the obstacle is that of the tangent from the point before the entry.

use std::f64::consts::TAU;

use nalgebra::{Isometry3, Point3, Vector2, Vector3};

use crate::geometry::wrap::{WrapObstacle, WrapShape};

/// Largest angle (rad) between two samples of an arc or outline.
const STEP: f64 = 4.0 * std::f64::consts::PI / 180.0;

/// The drawn length of an unbounded cylinder, in radii.
pub const UNBOUNDED_CYLINDER_RADII: f64 = 8.0;

/// The points strictly between the contacts `entry` and `exit` (world, m) of a path that
/// reaches `entry` from `before` and runs over `obstacle` (world frame `frame`); empty when
/// the arc is degenerate.
pub fn wrap_arc(
    obstacle: &WrapObstacle,
    frame: &Isometry3<f64>,
    before: &Point3<f64>,
    entry: &Point3<f64>,
    exit: &Point3<f64>,
) -> Vec<Point3<f64>> {
    let (p, c1, c2) = (
        frame.inverse_transform_point(before),
        frame.inverse_transform_point(entry),
        frame.inverse_transform_point(exit),
    );
    let local: Vec<Point3<f64>> = match &obstacle.shape {
        WrapShape::Sphere(s) => sphere_arc(&p, &c1, &c2, &Vector3::repeat(s.radius)),
        WrapShape::Ellipsoid(e) => sphere_arc(&p, &c1, &c2, &e.radii),
        WrapShape::Cylinder(c) => cylinder_arc(&p, &c1, &c2, c.radius),
    };
    local.iter().map(|q| frame * q).collect()
}

/// The arc on the ellipsoid with semi-axes `radii` (a sphere when equal): the great circle in
/// the space scaled by 1/radii, from `c1` in the direction of `c1 - p` to `c2`.
fn sphere_arc(p: &Point3<f64>, c1: &Point3<f64>, c2: &Point3<f64>, radii: &Vector3<f64>) -> Vec<Point3<f64>> {
    let scaled = |x: &Point3<f64>| x.coords.component_div(radii);
    let (p, u1, u2) = (scaled(p), scaled(c1), scaled(c2));
    let (Some(u1), Some(u2)) = (u1.try_normalize(1e-12), u2.try_normalize(1e-12)) else {
        return Vec::new();
    };
    let t = u1 - p;
    let Some(t) = (t - u1 * t.dot(&u1)).try_normalize(1e-12) else {
        return Vec::new();
    };
    let mut arc = u2.dot(&t).atan2(u2.dot(&u1));
    if arc < 0.0 {
        arc += TAU;
    }
    samples(arc)
        .map(|phi| Point3::from((u1 * phi.cos() + t * phi.sin()).component_mul(radii)))
        .collect()
}

/// The helix on the cylinder of radius `r` about z from `c1` (reached from `p`) to `c2`.
fn cylinder_arc(p: &Point3<f64>, c1: &Point3<f64>, c2: &Point3<f64>, r: f64) -> Vec<Point3<f64>> {
    let (a1, a2) = (c1.y.atan2(c1.x), c2.y.atan2(c2.x));
    let tangent = Vector2::new(c1.x - p.x, c1.y - p.y);
    let turn = c1.x * tangent.y - c1.y * tangent.x;
    if turn.abs() <= 1e-15 {
        return Vec::new();
    }
    let direction = turn.signum();
    let arc = ((a2 - a1) * direction).rem_euclid(TAU);
    samples(arc)
        .map(|phi| {
            let a = a1 + direction * phi;
            Point3::new(r * a.cos(), r * a.sin(), c1.z + (c2.z - c1.z) * phi / arc)
        })
        .collect()
}

/// Angles strictly inside (0, arc), at most [`STEP`] apart.
fn samples(arc: f64) -> impl Iterator<Item = f64> {
    let n = if arc.is_finite() && arc > 1e-9 {
        (arc / STEP).ceil() as usize
    } else {
        0
    };
    (1..n).map(move |k| arc * k as f64 / n as f64)
}

/// A closed curve of `n` points round `centre` in the plane of `e1`, `e2` (scaled by the
/// radii when given in the frame's own coordinates).
fn ring(e1: Vector3<f64>, e2: Vector3<f64>, map: impl Fn(Vector3<f64>) -> Vector3<f64>) -> Vec<Point3<f64>> {
    let n = (TAU / STEP).ceil() as usize;
    (0..=n)
        .map(|k| {
            let a = TAU * k as f64 / n as f64;
            Point3::from(map(e1 * a.cos() + e2 * a.sin()))
        })
        .collect()
}

/// Two unit vectors orthogonal to `n` and to each other.
fn basis(n: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let n = n.try_normalize(1e-12).unwrap_or_else(Vector3::z);
    let helper = if n.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
    let e1 = n.cross(&helper).normalize();
    (e1, n.cross(&e1))
}

/// The outline of `obstacle` (world frame `frame`) seen along `towards_viewer` (world unit
/// vector): the silhouette of a sphere or ellipsoid; a cylinder's two end circles and the two
/// generators on its silhouette. Each curve is a polyline of world points (m).
pub fn outline(
    obstacle: &WrapObstacle,
    frame: &Isometry3<f64>,
    towards_viewer: &Vector3<f64>,
) -> Vec<Vec<Point3<f64>>> {
    let d = frame.rotation.inverse() * towards_viewer;
    let local: Vec<Vec<Point3<f64>>> = match &obstacle.shape {
        WrapShape::Sphere(s) => {
            let (e1, e2) = basis(&d);
            vec![ring(e1, e2, |u| u * s.radius)]
        }
        WrapShape::Ellipsoid(e) => {
            // silhouette: normals A^-1 u orthogonal to the view, i.e. u orthogonal to A^-1 d
            let (e1, e2) = basis(&d.component_div(&e.radii));
            vec![ring(e1, e2, |u| u.component_mul(&e.radii))]
        }
        WrapShape::Cylinder(c) => {
            let half = if c.length.is_finite() {
                0.5 * c.length
            } else {
                0.5 * UNBOUNDED_CYLINDER_RADII * c.radius
            };
            let end = |z: f64| {
                ring(Vector3::x(), Vector3::y(), move |u| {
                    u * c.radius + Vector3::new(0.0, 0.0, z)
                })
            };
            let mut curves = vec![end(-half), end(half)];
            if let Some(across) = Vector2::new(d.x, d.y).try_normalize(1e-9) {
                for sign in [-1.0, 1.0] {
                    let s = Vector3::new(-across.y, across.x, 0.0) * (sign * c.radius);
                    curves.push(vec![
                        Point3::from(s - Vector3::z() * half),
                        Point3::from(s + Vector3::z() * half),
                    ]);
                }
            }
            curves
        }
    };
    local
        .into_iter()
        .map(|curve| curve.iter().map(|p| frame * p).collect())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::wrap::{WrapCylinder, WrapSphere};

    fn obstacle(shape: WrapShape) -> WrapObstacle {
        WrapObstacle::new("o", 0, Isometry3::identity(), shape, None).unwrap()
    }

    #[test]
    fn arcs_stay_on_the_surface_between_the_contacts() {
        let sphere = obstacle(WrapShape::Sphere(WrapSphere { radius: 0.5 }));
        let (p, s) = (Point3::new(-1.0, 0.2, 0.1), Point3::new(1.0, 0.3, -0.1));
        let hit = sphere.wrap_local(&p, &s).expect("wraps");
        let id = Isometry3::identity();
        let arc = wrap_arc(&sphere, &id, &p, &hit.first_contact, &hit.last_contact);
        assert!(arc.len() > 3);
        let mut length = 0.0;
        let mut previous = hit.first_contact;
        for q in arc.iter().chain([&hit.last_contact]) {
            assert!((q.coords.norm() - 0.5).abs() < 1e-12);
            length += (q - previous).norm();
            previous = *q;
        }
        let straight = (hit.first_contact - p).norm() + (s - hit.last_contact).norm();
        assert!(
            (length + straight - hit.length).abs() < 2e-3 * hit.length,
            "{length} {straight} {}",
            hit.length
        );

        let cylinder = obstacle(WrapShape::Cylinder(WrapCylinder {
            radius: 0.2,
            length: 2.0,
        }));
        let (p, s) = (Point3::new(-1.0, 0.1, -0.3), Point3::new(1.0, 0.05, 0.4));
        let hit = cylinder.wrap_local(&p, &s).expect("wraps");
        let arc = wrap_arc(&cylinder, &id, &p, &hit.first_contact, &hit.last_contact);
        assert!(!arc.is_empty());
        for q in &arc {
            assert!(
                (q.xy().coords.norm() - 0.2).abs() < 1e-12 && q.y > 0.0,
                "goes over the top: {q}"
            );
            assert!(q.z > hit.first_contact.z && q.z < hit.last_contact.z);
        }
        assert_eq!(outline(&cylinder, &id, &Vector3::x()).len(), 4);

        let radii = Vector3::new(0.3, 0.5, 0.2);
        let ellipsoid = obstacle(WrapShape::Ellipsoid(crate::geometry::wrap::WrapEllipsoid { radii }));
        let (p, s) = (Point3::new(-1.0, 0.2, 0.05), Point3::new(1.0, 0.1, -0.05));
        let hit = ellipsoid.wrap_local(&p, &s).expect("wraps");
        let arc = wrap_arc(&ellipsoid, &id, &p, &hit.first_contact, &hit.last_contact);
        assert!(arc.len() > 3);
        let mut length = (hit.first_contact - p).norm() + (s - hit.last_contact).norm();
        let mut previous = hit.first_contact;
        for q in arc.iter().chain([&hit.last_contact]) {
            assert!(
                (q.coords.component_div(&radii).norm() - 1.0).abs() < 1e-12,
                "on the ellipsoid"
            );
            length += (q - previous).norm();
            previous = *q;
        }
        assert!(
            (length - hit.length).abs() < 2e-3 * hit.length,
            "the geometry's own curve"
        );
        // a silhouette touches the outline of the view: here the x-z section seen from +y
        let ring = &outline(&ellipsoid, &id, &Vector3::y())[0];
        assert!(ring.iter().all(|q| q.y.abs() < 1e-12));
    }
}
