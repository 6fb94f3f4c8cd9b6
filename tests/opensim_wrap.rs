//! OpenSim's wrap algorithms reproduced: lengths and moment arms of `GeometryPath`s against
//! OpenSim 4.6's own numbers (tests/data/opensim_wrap, made by make_references.py), for every
//! wrap kind with and without quadrants, on ground and on the moving body, an inactive wrap,
//! PathWrap ranges, and paths with two wraps.

use std::collections::BTreeMap;

use myoinverse::geometry::{MusclePath, ObstacleSpec, PathSpec, PathWrapSpec, PointSpec, ShapeSpec};
use myoinverse::skeleton::{KinematicTree, Skeleton, TreeSpec};
use nalgebra::{Rotation3, Vector3};
use serde::Deserialize;

const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/opensim_wrap");

#[derive(Deserialize)]
struct Case {
    name: String,
    /// Orientation of the pin's parent frame, body-fixed XYZ (rad).
    pin: [f64; 3],
    points: Vec<PointSpec>,
    wraps: Vec<WrapObject>,
    uses: Vec<Use>,
}

#[derive(Deserialize)]
struct WrapObject {
    name: String,
    body: String,
    shape: ShapeSpec,
    xyz_body_rotation: [f64; 3],
    translation: [f64; 3],
    quadrant: String,
    active: bool,
}

#[derive(Deserialize)]
struct Use {
    wrap: String,
    /// OpenSim's range: 1-based, -1 = first / last point.
    range: (i64, i64),
    method: String,
}

/// URDF roll-pitch-yaw of OpenSim's body-fixed XYZ rotation.
fn rpy(body_fixed_xyz: [f64; 3]) -> [f64; 3] {
    let [a, b, c] = body_fixed_xyz;
    let r = Rotation3::from_axis_angle(&Vector3::x_axis(), a)
        * Rotation3::from_axis_angle(&Vector3::y_axis(), b)
        * Rotation3::from_axis_angle(&Vector3::z_axis(), c);
    let (roll, pitch, yaw) = r.euler_angles();
    [roll, pitch, yaw]
}

fn tree(case: &Case) -> KinematicTree {
    let [r, p, y] = rpy(case.pin);
    let text = format!(
        "(gravity: (0.0, 0.0, 0.0), bodies: [(name: \"ground\"), (name: \"arm\", mass: 1.0, \
         inertia: (0.01, 0.0, 0.0, 0.01, 0.0, 0.01))], joints: [(name: \"pin\", parent: \"ground\", \
         child: \"arm\", rpy: ({r:e}, {p:e}, {y:e}), kind: Revolute(axis: (0.0, 0.0, 1.0)))])"
    );
    ron::from_str::<TreeSpec>(&text).unwrap().build().unwrap()
}

fn path(case: &Case, tree: &KinematicTree) -> Box<dyn MusclePath> {
    let obstacles: Vec<_> = case
        .wraps
        .iter()
        .map(|w| {
            ObstacleSpec {
                name: w.name.clone(),
                body: w.body.clone(),
                xyz: w.translation,
                rpy: rpy(w.xyz_body_rotation),
                shape: w.shape.clone(),
                side: Some(w.quadrant.clone()),
                active: w.active,
            }
            .build(tree)
            .unwrap()
        })
        .collect();
    let n = case.points.len();
    let index = |k: i64, default: usize| if k < 1 { default } else { k as usize - 1 };
    let wraps = case
        .uses
        .iter()
        .map(|u| PathWrapSpec {
            obstacle: u.wrap.clone(),
            range: Some((index(u.range.0, 0), index(u.range.1, n - 1))),
            method: Some(u.method.clone()),
        })
        .collect();
    PathSpec::GeometryPath {
        points: case.points.clone(),
        wraps,
    }
    .build(tree, &obstacles)
    .unwrap()
}

struct Row {
    q: f64,
    length: f64,
    moment_arm: f64,
    path_points: usize,
}

fn reference(name: &str) -> Vec<Row> {
    let text = std::fs::read_to_string(format!("{DATA}/{name}.csv")).unwrap();
    text.lines()
        .skip(1)
        .map(|line| {
            let f: Vec<&str> = line.split(',').collect();
            Row {
                q: f[0].parse().unwrap(),
                length: f[1].parse().unwrap(),
                moment_arm: f[2].parse().unwrap(),
                path_points: f[3].parse().unwrap(),
            }
        })
        .collect()
}

/// Worst |length error| and |moment-arm error| (m) of a case over its sweep, and the frames
/// where the number of wrapping PathWraps differs from OpenSim's.
fn compare(case: &Case) -> (f64, f64, Vec<f64>) {
    let tree = tree(case);
    let path = path(case, &tree);
    let mut data = tree.new_data();
    let mut r = vec![0.0; 1];
    let (mut worst_l, mut worst_r, mut wrong_wraps) = (0.0_f64, 0.0_f64, Vec::new());
    for row in reference(&case.name) {
        let q = [row.q];
        tree.kinematics(&q, &mut data);
        let l = path.evaluate(&q, &data, &mut r);
        let mut polyline = Vec::new();
        path.polyline(&data, &mut polyline);
        if polyline.len() != row.path_points {
            wrong_wraps.push(row.q);
        }
        // OpenSim's ellipsoid can give a NaN length (its surface polyline); so must this
        let error = |ours: f64, theirs: f64| {
            if theirs.is_nan() && ours.is_nan() {
                0.0
            } else if (ours - theirs).is_nan() {
                f64::INFINITY
            } else {
                (ours - theirs).abs()
            }
        };
        worst_l = worst_l.max(error(l, row.length));
        worst_r = worst_r.max(error(r[0], row.moment_arm));
    }
    (worst_l, worst_r, wrong_wraps)
}

fn cases() -> Vec<Case> {
    let text = std::fs::read_to_string(format!("{DATA}/cases.ron")).unwrap();
    ron::from_str(&text).unwrap()
}

/// All cases of one kind (name prefix) within `tol` (m) of OpenSim, wrapping where it does.
fn check(prefix: &str, tol: f64) {
    let mut report = BTreeMap::new();
    for case in cases().iter().filter(|c| c.name.starts_with(prefix)) {
        report.insert(case.name.clone(), compare(case));
    }
    assert!(!report.is_empty(), "no case named {prefix}*");
    for (name, (l, r, wrong)) in &report {
        println!("{name:28} length {l:9.2e} m, moment arm {r:9.2e} m, wrap on/off differs at {wrong:?}");
    }
    for (name, (l, r, wrong)) in &report {
        assert!(wrong.is_empty(), "{name}: OpenSim wraps differently at q = {wrong:?}");
        assert!(
            *l < tol && *r < tol,
            "{name}: length error {l:e} m, moment arm error {r:e} m"
        );
    }
}

#[test]
fn cylinders_match_opensim() {
    check("cylinder", 1e-6);
}

#[test]
fn spheres_match_opensim() {
    check("sphere", 1e-6);
}

#[test]
fn ellipsoids_match_opensim() {
    check("ellipsoid", 1e-6);
}

#[test]
fn ranges_match_opensim() {
    check("range", 1e-6);
}

#[test]
fn two_wraps_match_opensim() {
    check("two", 1e-6);
}

/// |r - (-dl/dq)| (m, central differences of the length) over a case's sweep, at poses away
/// from wrap on/off: the largest and the median.
fn moment_arm_against_length(case: &Case) -> (f64, f64) {
    let tree = tree(case);
    let path = path(case, &tree);
    let mut data = tree.new_data();
    let (mut r, mut scratch) = (vec![0.0; 1], vec![0.0; 1]);
    let h = 1e-6;
    let mut errors = Vec::new();
    let points = |q: f64, data: &mut myoinverse::skeleton::SkeletonData| {
        tree.kinematics(&[q], data);
        let mut polyline = Vec::new();
        path.polyline(data, &mut polyline);
        polyline.len()
    };
    for row in reference(&case.name) {
        let (below, above) = (points(row.q - h, &mut data), points(row.q + h, &mut data));
        if below != row.path_points || above != row.path_points {
            continue;
        }
        let mut length = |q: f64| {
            tree.kinematics(&[q], &mut data);
            path.evaluate(&[q], &data, &mut scratch)
        };
        let dl = (length(row.q + h) - length(row.q - h)) / (2.0 * h);
        tree.kinematics(&[row.q], &mut data);
        path.evaluate(&[row.q], &data, &mut r);
        if dl.is_finite() {
            errors.push((r[0] + dl).abs());
        }
    }
    errors.sort_by(f64::total_cmp);
    (
        errors.last().copied().unwrap_or(0.0),
        errors.get(errors.len() / 2).copied().unwrap_or(0.0),
    )
}

/// Where OpenSim's wrap is a shortest path (its sphere, near side), its moment arm is -dl/dq;
/// elsewhere it differs, by as much as printed here (largest values are where OpenSim's length
/// jumps without a wrap switching on or off; docs/skeleton-and-paths.md).
#[test]
fn moment_arms_are_minus_dl_dq_where_the_wrap_is_a_shortest_path() {
    for case in cases() {
        let (worst, median) = moment_arm_against_length(&case);
        println!(
            "{:28} |r + dl/dq|: largest {worst:9.2e} m, median {median:9.2e} m",
            case.name
        );
    }
    for name in ["sphere_all", "range_all_points"] {
        let case = cases().into_iter().find(|c| c.name == name).unwrap();
        let (worst, _) = moment_arm_against_length(&case);
        assert!(worst < 1e-7, "{name}: moment arm differs from -dl/dq by {worst:e} m");
    }
}

/// The RON of a GeometryPath (OpenSim's method on a PathWrap, `active` on an obstacle), and
/// the errors: an unknown or unsupported method, a method on a `Wrapped` path.
#[test]
fn geometry_path_specs_and_their_errors() {
    let case = cases().into_iter().find(|c| c.name == "ellipsoid_midpoint").unwrap();
    let tree = tree(&case);
    let obstacle: ObstacleSpec = ron::from_str(
        "(name: \"ell\", body: \"ground\", shape: Ellipsoid(radii: (0.05, 0.035, 0.045)), side: Some(\"x\"), \
         active: false)",
    )
    .unwrap();
    assert!(!obstacle.active);
    let obstacles = vec![obstacle.build(&tree).unwrap()];
    let points =
        "points: [(body: \"ground\", position: (-0.15, 0.02, 0.0)), (body: \"arm\", position: (0.15, 0.0, 0.05))]";
    let build = |text: String| {
        ron::from_str::<PathSpec>(&text)
            .unwrap()
            .build(&tree, &obstacles)
            .map(|_| ())
            .map_err(|e| e.to_string())
    };
    build(format!(
        "GeometryPath({points}, wraps: [(obstacle: \"ell\", range: (0, 1), method: Some(\"midpoint\"))])"
    ))
    .unwrap();
    let axial = build(format!(
        "GeometryPath({points}, wraps: [(obstacle: \"ell\", method: Some(\"axial\"))])"
    ));
    assert!(axial.as_ref().unwrap_err().contains("axial"), "{axial:?}");
    let wrapped = build(format!(
        "Wrapped({points}, wraps: [(obstacle: \"ell\", method: Some(\"hybrid\"))])"
    ));
    assert!(wrapped.as_ref().unwrap_err().contains("GeometryPath"), "{wrapped:?}");
    let range = build(format!(
        "GeometryPath({points}, wraps: [(obstacle: \"ell\", range: (1, 2))])"
    ));
    assert!(range.as_ref().unwrap_err().contains("range"), "{range:?}");
}
