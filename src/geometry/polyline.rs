//! A muscle path as points in the world: what is drawn, and where the muscle pulls on bodies.

use nalgebra::{Point3, Vector3};

/// What a point of a path's polyline is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PolylineKind {
    /// An attachment fixed in a body: origin, via point or insertion.
    Attachment,
    /// Where the path meets wrap `wrap` (index into the path's wraps), first contact.
    WrapEntry {
        /// Index of the wrap in the path.
        wrap: usize,
    },
    /// Where the path leaves wrap `wrap`, last contact; the arc from the entry runs on the
    /// obstacle's surface.
    WrapExit {
        /// Index of the wrap in the path.
        wrap: usize,
    },
}

/// One point of a path's polyline at a pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PolylinePoint {
    /// World position (m).
    pub position: Point3<f64>,
    /// The body the muscle's force acts on at this point (an attachment's body, or the
    /// obstacle's body for wrap contacts).
    pub body: usize,
    /// What the point is.
    pub kind: PolylineKind,
}

/// The net force (per unit tension, dimensionless direction sum) and moment about the world
/// origin (m per unit tension) that a path pulls with on the bodies for which `selected` is
/// true, from its polyline: each segment pulls its two ends towards each other; segments with
/// both ends in the selection (or both outside) add nothing.
pub fn pull_on(points: &[PolylinePoint], selected: impl Fn(usize) -> bool) -> (Vector3<f64>, Vector3<f64>) {
    let mut force = Vector3::zeros();
    let mut moment = Vector3::zeros();
    for w in points.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        let (sa, sb) = (selected(a.body), selected(b.body));
        if sa == sb {
            continue;
        }
        let d = b.position - a.position;
        let l = d.norm();
        if l <= 1e-15 {
            continue;
        }
        let u = d / l;
        // the selected end is pulled towards the other
        let (p, pull) = if sa { (a.position, u) } else { (b.position, -u) };
        force += pull;
        moment += p.coords.cross(&pull);
    }
    (force, moment)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point(body: usize, x: f64, y: f64, z: f64) -> PolylinePoint {
        PolylinePoint {
            position: Point3::new(x, y, z),
            body,
            kind: PolylineKind::Attachment,
        }
    }

    #[test]
    fn a_muscle_pulls_its_insertion_towards_its_origin() {
        let path = [point(0, 0.0, 0.0, 1.0), point(1, 1.0, 0.0, 0.0)];
        let (f, m) = pull_on(&path, |b| b == 1);
        let u = Vector3::new(-1.0, 0.0, 1.0) / 2f64.sqrt();
        assert!((f - u).norm() < 1e-15);
        assert!((m - Vector3::new(1.0, 0.0, 0.0).cross(&u)).norm() < 1e-15);
        // the whole path on one side: no net pull
        let (f, m) = pull_on(&path, |_| true);
        assert!(f.norm() == 0.0 && m.norm() == 0.0);
    }
}
