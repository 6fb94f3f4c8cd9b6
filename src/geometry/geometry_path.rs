//! A path as OpenSim's GeometryPath computes it: via points, and PathWraps applied one after
//! the other over their ranges of points, each wrap's two tangent points inserted into the
//! path, with OpenSim's own wrap algorithms ([`super::opensim`]).
//!
//! For each PathWrap in order (its obstacle active): the segments of the current path between
//! its range's first and last point (which may by now include an earlier wrap's tangent
//! points) are tried in turn; the first segment whose straight line passes through the
//! obstacle ("mandatory") wraps, else the segment whose wrap lengthens the path least among
//! those a constrained quadrant lets wrap. With two or more PathWraps this is repeated (each
//! wrap removed and redone on the path the others left) until the length changes by less than
//! 0.5 mm, at most 8 times; if the first wrap did not wrap and the second had an end point
//! inside its obstacle, the two are swapped after the first pass (OpenSim's rules).
//!
//! Length: the straight segments plus each wrap's surface length. Moment arms: OpenSim's
//! (a unit tension along every straight segment between points of different bodies, its
//! tangent points held in the obstacle's body; the generalised force of each DOF), which is
//! -dl/dq wherever the wrap is a shortest path and otherwise close to it.

use nalgebra::Point3;

use super::attachment::{unit_or_zero, DofCoupling, PathPoint};
use super::opensim::{wrap_segment, EllipsoidMethod, WrapAction};
use super::polyline::{PolylineKind, PolylinePoint};
use super::wrap::WrapObstacle;
use super::MusclePath;
use crate::skeleton::{KinematicTree, SkeletonData};
use crate::Result;

/// A PathWrap of a [`GeometryPath`]: an obstacle over the points `first` to `last` (0-based,
/// inclusive; OpenSim's 1-based `range` minus one, -1 giving the first or last point).
#[derive(Debug, Clone, PartialEq)]
pub struct GeometryPathWrap {
    /// The obstacle (OpenSim's wrap object), with its quadrant and `active` flag.
    pub obstacle: WrapObstacle,
    /// First point of the range.
    pub first: usize,
    /// Last point of the range.
    pub last: usize,
    /// How an ellipsoid finds its wrapping plane (ignored by the other shapes).
    pub method: EllipsoidMethod,
}

/// One point of the current path.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Entry {
    /// Path point j.
    Point(usize),
    /// The first tangent point of wrap w.
    Enter(usize),
    /// The second tangent point of wrap w.
    Leave(usize),
}

/// The wrap of one PathWrap at a pose: tangent points in the world (m), surface length (m).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Placed {
    r1: Point3<f64>,
    r2: Point3<f64>,
    surface: f64,
}

/// OpenSim's GeometryPath over a [`KinematicTree`] (see the module documentation).
#[derive(Debug, Clone, PartialEq)]
pub struct GeometryPath {
    points: Vec<PathPoint>,
    wraps: Vec<GeometryPathWrap>,
    point_slots: Vec<usize>,
    wrap_slots: Vec<usize>,
    coupling: DofCoupling,
}

/// The current path at a pose: its points in order, each wrap's placement, and each tangent
/// point's position in the world as OpenSim first read it at this pose.
///
/// OpenSim caches a point's location in ground once per pose (Point::getLocationInGround) but
/// moves a wrap's tangent points (in their body) on every pass of a path with several wraps
/// without renewing that cache: its straight segment lengths and force directions then use
/// the tangent points where they were first read, while the wraps themselves, the forces'
/// points of application and the surface lengths use the latest ones. Reproduced here.
#[derive(Debug, Clone, Default)]
struct CurrentPath {
    entries: Vec<Entry>,
    placed: Vec<Option<Placed>>,
    read: Vec<[Option<Point3<f64>>; 2]>,
}

/// The work memory of [`GeometryPath::current`], one per thread: a path is evaluated through
/// `&self` (the model is shared between threads), and this keeps the per-sample loop free of
/// allocations once each buffer has grown to the longest path of the model.
#[derive(Debug, Default)]
struct Scratch {
    path: CurrentPath,
    order: Vec<usize>,
    actions: Vec<WrapAction>,
}

thread_local! {
    static SCRATCH: std::cell::RefCell<Scratch> = std::cell::RefCell::new(Scratch::default());
}

impl CurrentPath {
    /// The world position of a tangent point as OpenSim reads it from ground (the first
    /// reading at this pose), recording the reading; path points are read as they are.
    fn read_in_ground(&mut self, entry: Entry, fresh: Point3<f64>) -> Point3<f64> {
        match entry {
            Entry::Point(_) => fresh,
            Entry::Enter(w) => *self.read[w][0].get_or_insert(fresh),
            Entry::Leave(w) => *self.read[w][1].get_or_insert(fresh),
        }
    }
}

impl GeometryPath {
    /// A path through `points` (at least two) with `wraps` in order, on the bodies of `tree`.
    pub fn new(tree: &KinematicTree, points: Vec<PathPoint>, wraps: Vec<GeometryPathWrap>) -> Result<Self> {
        let ranges: Vec<_> = wraps.iter().map(|w| (&w.obstacle, w.first, w.last)).collect();
        let (point_slots, wrap_slots, coupling) =
            super::wrapped_path::couple_wrapped_path(tree, "a path", &points, &ranges)?;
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

    /// The PathWraps, in order.
    pub fn wraps(&self) -> &[GeometryPathWrap] {
        &self.wraps
    }

    /// For each PathWrap: whether it wraps at the pose in `data`.
    pub fn wrapping(&self, data: &SkeletonData) -> Vec<bool> {
        self.with_current(data, |path| path.placed.iter().map(Option::is_some).collect())
    }

    /// Runs `f` on the current path at the pose in `data`, built in this thread's scratch
    /// (in fresh memory if the scratch is in use further up the stack).
    fn with_current<R>(&self, data: &SkeletonData, f: impl FnOnce(&mut CurrentPath) -> R) -> R {
        SCRATCH.with(|cell| match cell.try_borrow_mut() {
            Ok(mut scratch) => {
                let Scratch { path, order, actions } = &mut *scratch;
                self.current(data, path, order, actions);
                f(path)
            }
            Err(_) => {
                let mut scratch = Scratch::default();
                let Scratch { path, order, actions } = &mut scratch;
                self.current(data, path, order, actions);
                f(path)
            }
        })
    }

    fn world(&self, entry: Entry, current: &[Option<Placed>], data: &SkeletonData) -> Point3<f64> {
        match entry {
            Entry::Point(j) => self.points[j].world(data),
            Entry::Enter(w) => current[w].map_or_else(Point3::origin, |p| p.r1),
            Entry::Leave(w) => current[w].map_or_else(Point3::origin, |p| p.r2),
        }
    }

    fn slot(&self, entry: Entry) -> usize {
        match entry {
            Entry::Point(j) => self.point_slots[j],
            Entry::Enter(w) | Entry::Leave(w) => self.wrap_slots[w],
        }
    }

    /// The position of `entry` in the world as OpenSim reads it from ground.
    fn ground(&self, entry: Entry, path: &mut CurrentPath, data: &SkeletonData) -> Point3<f64> {
        let fresh = self.world(entry, &path.placed, data);
        path.read_in_ground(entry, fresh)
    }

    /// OpenSim's calcLengthAfterPathComputation.
    fn length_of(&self, path: &mut CurrentPath, data: &SkeletonData) -> f64 {
        let mut length = 0.0;
        for i in 1..path.entries.len() {
            let (e, f) = (path.entries[i - 1], path.entries[i]);
            let a = self.ground(e, path, data);
            let b = self.ground(f, path, data);
            length += match (e, f) {
                (Entry::Enter(v), Entry::Leave(u)) if u == v => path.placed[u].map_or(0.0, |p| p.surface),
                _ => (b - a).norm(),
            };
        }
        length
    }

    /// Applies the wraps as OpenSim's GeometryPath::applyWrapObjects does, into `path` (with
    /// `order` and `actions` as work memory; all three overwritten).
    fn current(
        &self,
        data: &SkeletonData,
        path: &mut CurrentPath,
        order: &mut Vec<usize>,
        actions: &mut Vec<WrapAction>,
    ) {
        let nw = self.wraps.len();
        path.entries.clear();
        path.entries.extend((0..self.points.len()).map(Entry::Point));
        path.placed.clear();
        path.placed.resize(nw, None);
        path.read.clear();
        path.read.resize(nw, [None; 2]);
        if nw == 0 {
            return;
        }
        let single = nw == 1;
        order.clear();
        order.extend(0..nw);
        actions.clear();
        actions.resize(nw, WrapAction::NoWrap);
        let mut last_length = f64::INFINITY;
        let passes = if single { 1 } else { 8 };
        for pass in 0..passes {
            for (i, &w) in order.iter().enumerate() {
                actions[i] = WrapAction::NoWrap;
                path.entries
                    .retain(|e| !matches!(e, Entry::Enter(v) | Entry::Leave(v) if *v == w));
                path.placed[w] = None;
                let wrap = &self.wraps[w];
                if !wrap.obstacle.active {
                    continue;
                }
                let find = |j: usize| path.entries.iter().position(|e| *e == Entry::Point(j)).unwrap_or(0);
                let (start, end) = (find(wrap.first), find(wrap.last));
                let frame = data.body_poses[wrap.obstacle.body] * wrap.obstacle.pose;
                let mut best: Option<(usize, Placed)> = None;
                let mut least_change = f64::INFINITY;
                for pt1 in start..end {
                    let (e1, e2) = (path.entries[pt1], path.entries[pt1 + 1]);
                    let same_object = match (e1, e2) {
                        (Entry::Enter(a) | Entry::Leave(a), Entry::Enter(b) | Entry::Leave(b)) => {
                            self.wraps[a].obstacle.name == self.wraps[b].obstacle.name
                        }
                        _ => false,
                    };
                    if same_object {
                        continue;
                    }
                    let a = self.world(e1, &path.placed, data);
                    let b = self.world(e2, &path.placed, data);
                    let local = wrap_segment(
                        &wrap.obstacle,
                        wrap.method,
                        single,
                        &frame.inverse_transform_point(&a),
                        &frame.inverse_transform_point(&b),
                    );
                    actions[i] = local.action;
                    let placed = Placed {
                        r1: frame * local.r1,
                        r2: frame * local.r2,
                        surface: local.surface_length,
                    };
                    match local.action {
                        WrapAction::Mandatory => {
                            best = Some((pt1 + 1, placed));
                            break;
                        }
                        WrapAction::Wrapped => {
                            let ga = self.ground(e1, path, data);
                            let gb = self.ground(e2, path, data);
                            let change =
                                (placed.r1 - ga).norm() + placed.surface + (gb - placed.r2).norm() - (gb - ga).norm();
                            if change < least_change {
                                best = Some((pt1 + 1, placed));
                                least_change = change;
                            }
                        }
                        WrapAction::NoWrap | WrapAction::InsideRadius => {}
                    }
                }
                if let Some((at, placed)) = best {
                    path.entries.insert(at, Entry::Enter(w));
                    path.entries.insert(at + 1, Entry::Leave(w));
                    path.placed[w] = Some(placed);
                }
            }
            let length = self.length_of(path, data);
            if (length - last_length).abs() < 0.0005 {
                break;
            }
            last_length = length;
            if pass == 0 && nw > 1 && actions[0] == WrapAction::NoWrap && actions[1] == WrapAction::InsideRadius {
                order.swap(0, 1);
                path.entries.retain(|e| !matches!(e, Entry::Enter(0) | Entry::Leave(0)));
                path.placed[0] = None;
            }
        }
    }
}

impl MusclePath for GeometryPath {
    fn spanned_dofs(&self) -> &[usize] {
        &self.coupling.dofs
    }

    fn evaluate(&self, _q: &[f64], data: &SkeletonData, moment_arms: &mut [f64]) -> f64 {
        self.with_current(data, |path| self.length_and_arms(path, data, moment_arms))
    }

    fn evaluate_with_polyline(
        &self,
        _q: &[f64],
        data: &SkeletonData,
        moment_arms: &mut [f64],
        out: &mut Vec<PolylinePoint>,
    ) -> f64 {
        self.with_current(data, |path| {
            self.polyline_of(path, data, out);
            self.length_and_arms(path, data, moment_arms)
        })
    }

    fn polyline(&self, data: &SkeletonData, out: &mut Vec<PolylinePoint>) {
        self.with_current(data, |path| self.polyline_of(path, data, out))
    }
}

impl GeometryPath {
    /// The length of `path` (m) and the moment arms (dim DOFs) at the pose in `data`.
    fn length_and_arms(&self, path: &mut CurrentPath, data: &SkeletonData, moment_arms: &mut [f64]) -> f64 {
        moment_arms.iter_mut().for_each(|r| *r = 0.0);
        {
            for i in 1..path.entries.len() {
                let (e, f) = (path.entries[i - 1], path.entries[i]);
                let (sa, sb) = (self.slot(e), self.slot(f));
                if sa == sb {
                    continue;
                }
                // the direction from the points as read in ground, applied at the latest points
                let (_, u) = unit_or_zero(&self.ground(e, path, data), &self.ground(f, path, data));
                let a = self.world(e, &path.placed, data);
                let b = self.world(f, &path.placed, data);
                self.coupling.add(sa, None, &a, &-u, data, moment_arms);
                self.coupling.add(sb, None, &b, &u, data, moment_arms);
            }
        }
        self.length_of(path, data)
    }

    /// The polyline of `path` (see [`MusclePath::polyline`]).
    fn polyline_of(&self, path: &CurrentPath, data: &SkeletonData, out: &mut Vec<PolylinePoint>) {
        out.clear();
        {
            for &e in &path.entries {
                let (body, kind) = match e {
                    Entry::Point(j) => (self.points[j].body, PolylineKind::Attachment),
                    Entry::Enter(w) => (self.wraps[w].obstacle.body, PolylineKind::WrapEntry { wrap: w }),
                    Entry::Leave(w) => (self.wraps[w].obstacle.body, PolylineKind::WrapExit { wrap: w }),
                };
                out.push(PolylinePoint {
                    position: self.world(e, &path.placed, data),
                    body,
                    kind,
                });
            }
        }
    }
}
