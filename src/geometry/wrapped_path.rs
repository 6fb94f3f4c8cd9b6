//! A via-point path whose segments may wrap over obstacles (OpenSim's GeometryPath with
//! PathWraps over a range of points).

use super::attachment::{unit_or_zero, DofCoupling, PathPoint};
use super::polyline::{PolylineKind, PolylinePoint};
use super::wrap::{WrapObstacle, WrapResult};
use super::MusclePath;
use crate::skeleton::{KinematicTree, SkeletonData};
use crate::{Error, Result};

/// An obstacle applied to the segments between points `first` and `last` (0-based, inclusive).
#[derive(Debug, Clone, PartialEq)]
pub struct PathWrap {
    /// The obstacle.
    pub obstacle: WrapObstacle,
    /// First point of the range.
    pub first: usize,
    /// Last point of the range.
    pub last: usize,
}

/// Points fixed in bodies, with obstacles over ranges of segments. Each segment takes the first
/// wrap (in the given order) whose range covers it and whose obstacle its straight line passes
/// through; a segment wraps over one obstacle at most.
///
/// Moment arms are analytic: a wrapped segment's length is a shortest path (sphere, cylinder),
/// so its derivative is that of the straight tangents from its end points, taken relative to
/// the obstacle's body; for the ellipsoid the end-point gradient is a central difference.
#[derive(Debug, Clone, PartialEq)]
pub struct WrappedPath {
    points: Vec<PathPoint>,
    wraps: Vec<PathWrap>,
    point_slots: Vec<usize>,
    wrap_slots: Vec<usize>,
    coupling: DofCoupling,
}

impl WrappedPath {
    /// A path through `points` (at least two) with `wraps`, on the bodies of `tree`.
    pub fn new(tree: &KinematicTree, points: Vec<PathPoint>, wraps: Vec<PathWrap>) -> Result<Self> {
        let ranges: Vec<_> = wraps.iter().map(|w| (&w.obstacle, w.first, w.last)).collect();
        let (point_slots, wrap_slots, coupling) = couple_wrapped_path(tree, "a wrapped path", &points, &ranges)?;
        Ok(Self {
            point_slots,
            wrap_slots,
            points,
            wraps,
            coupling,
        })
    }

    /// The points, origin first.
    pub fn points(&self) -> &[PathPoint] {
        &self.points
    }

    /// The wraps.
    pub fn wraps(&self) -> &[PathWrap] {
        &self.wraps
    }

    /// For segment `j` (points j to j+1): the index of the wrap it runs over at the pose in
    /// `data`, with the wrap in world coordinates (contacts in m, gradients rotated to the
    /// world frame), or `None` for a straight segment.
    pub fn active_wrap(&self, j: usize, data: &SkeletonData) -> Option<(usize, WrapResult)> {
        let a = self.points[j].world(data);
        let b = self.points[j + 1].world(data);
        self.wraps.iter().enumerate().find_map(|(w, wrap)| {
            if !(wrap.first <= j && j < wrap.last) {
                return None;
            }
            let frame = data.body_poses[wrap.obstacle.body] * wrap.obstacle.pose;
            let hit = wrap
                .obstacle
                .wrap_local(&frame.inverse_transform_point(&a), &frame.inverse_transform_point(&b))?;
            Some((
                w,
                WrapResult {
                    length: hit.length,
                    first_contact: frame * hit.first_contact,
                    last_contact: frame * hit.last_contact,
                    grad_first: frame.rotation * hit.grad_first,
                    grad_last: frame.rotation * hit.grad_last,
                },
            ))
        })
    }
}

impl MusclePath for WrappedPath {
    fn spanned_dofs(&self) -> &[usize] {
        &self.coupling.dofs
    }

    fn evaluate(&self, _q: &[f64], data: &SkeletonData, moment_arms: &mut [f64]) -> f64 {
        moment_arms.iter_mut().for_each(|r| *r = 0.0);
        let mut length = 0.0;
        for j in 0..self.points.len() - 1 {
            let a = self.points[j].world(data);
            let b = self.points[j + 1].world(data);
            let (sa, sb) = (self.point_slots[j], self.point_slots[j + 1]);
            match self.active_wrap(j, data) {
                Some((w, hit)) => {
                    length += hit.length;
                    let obstacle = Some(self.wrap_slots[w]);
                    self.coupling.add(sa, obstacle, &a, &hit.grad_first, data, moment_arms);
                    self.coupling.add(sb, obstacle, &b, &hit.grad_last, data, moment_arms);
                }
                None => {
                    let (l, u) = unit_or_zero(&a, &b);
                    length += l;
                    self.coupling.add(sa, None, &a, &-u, data, moment_arms);
                    self.coupling.add(sb, None, &b, &u, data, moment_arms);
                }
            }
        }
        length
    }

    fn polyline(&self, data: &SkeletonData, out: &mut Vec<PolylinePoint>) {
        out.clear();
        let attachment = |p: &PathPoint| PolylinePoint {
            position: p.world(data),
            body: p.body,
            kind: PolylineKind::Attachment,
        };
        out.push(attachment(&self.points[0]));
        for j in 0..self.points.len() - 1 {
            if let Some((w, hit)) = self.active_wrap(j, data) {
                let body = self.wraps[w].obstacle.body;
                out.push(PolylinePoint {
                    position: hit.first_contact,
                    body,
                    kind: PolylineKind::WrapEntry { wrap: w },
                });
                out.push(PolylinePoint {
                    position: hit.last_contact,
                    body,
                    kind: PolylineKind::WrapExit { wrap: w },
                });
            }
            out.push(attachment(&self.points[j + 1]));
        }
    }
}

/// Checks a path with wraps (at least two points; each wrap's range two points in order among
/// them) and couples its bodies to the DOFs of `tree`: the coupling slot of each point's body and
/// of each wrap's obstacle body, and the coupling. `what` names the path in messages; `wraps`
/// gives each wrap's obstacle and range (0-based points).
pub(crate) fn couple_wrapped_path(
    tree: &KinematicTree,
    what: &str,
    points: &[PathPoint],
    wraps: &[(&WrapObstacle, usize, usize)],
) -> Result<(Vec<usize>, Vec<usize>, DofCoupling)> {
    if points.len() < 2 {
        return Err(Error::invalid(format!(
            "{what} needs at least 2 points (origin and insertion), got {}",
            points.len()
        )));
    }
    for (obstacle, first, last) in wraps {
        if !(first < last && *last < points.len()) {
            return Err(Error::invalid(format!(
                "wrap over '{}': range ({first}, {last}) must name two points in order among the \
                 path's {} points (0-based)",
                obstacle.name,
                points.len()
            )));
        }
    }
    let bodies: Vec<usize> = points
        .iter()
        .map(|p| p.body)
        .chain(wraps.iter().map(|(o, _, _)| o.body))
        .collect();
    let coupling = DofCoupling::new(tree, &bodies)?;
    let point_slots = points.iter().map(|p| coupling.slot(p.body)).collect();
    let wrap_slots = wraps.iter().map(|(o, _, _)| coupling.slot(o.body)).collect();
    Ok((point_slots, wrap_slots, coupling))
}
