//! Muscle paths on a 3-D arm: moment arms against central differences of the length on random
//! poses for every path kind, continuity at wrap on/off, tangency, degenerate points, side
//! switching, and the errors of path specifications.

use std::f64::consts::FRAC_PI_2;

use myoinverse::geometry::wrap::{WrapCylinder, WrapEllipsoid, WrapObstacle, WrapShape, WrapSide, WrapSphere};
use myoinverse::geometry::{
    MusclePath, ObstacleSpec, PathPoint, PathSpec, PathWrap, PathWrapSpec, PointSpec, ShapeSpec, ViaPointPath,
    WrappedPath,
};
use myoinverse::skeleton::{pose_from_xyz_rpy, KinematicTree, Skeleton, TreeSpec};
use nalgebra::{Point3, Vector3};

/// A small deterministic generator (xorshift64*), uniform in [0, 1).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

/// A sliding trunk, a two-axis shoulder through a massless frame, an elbow and forearm rotation.
fn arm() -> KinematicTree {
    let text = r#"(
        gravity: (0.0, 0.0, -9.81),
        bodies: [
            (name: "ground"),
            (name: "trunk", mass: 30.0, com: (0.0, 0.0, 0.2), inertia: (1.0, 0.0, 0.0, 1.0, 0.0, 0.5)),
            (name: "shoulder_frame"),
            (name: "humerus", mass: 2.0, com: (0.0, 0.0, -0.13), inertia: (0.0187, 0.0, 0.0, 0.0187, 0.0, 0.0023)),
            (name: "ulna", mass: 1.0, com: (0.0, 0.0, -0.12), inertia: (0.008, 0.0, 0.0, 0.008, 0.0, 0.001)),
            (name: "radius", mass: 0.5, com: (0.01, 0.0, -0.12), inertia: (0.004, 0.0, 0.0, 0.004, 0.0, 0.0005)),
        ],
        joints: [
            (name: "trunk_slide", parent: "ground", child: "trunk", kind: Prismatic(axis: (1.0, 0.0, 0.0))),
            (name: "shoulder_abduction", parent: "trunk", child: "shoulder_frame", xyz: (0.0, -0.2, 0.4),
             kind: Revolute(axis: (1.0, 0.0, 0.0))),
            (name: "shoulder_flexion", parent: "shoulder_frame", child: "humerus", rpy: (0.05, 0.0, 0.1),
             kind: Revolute(axis: (0.0, -1.0, 0.0))),
            (name: "elbow_flexion", parent: "humerus", child: "ulna", xyz: (0.0, 0.0, -0.3),
             kind: Revolute(axis: (0.1, -1.0, 0.05))),
            (name: "pronation", parent: "ulna", child: "radius", xyz: (0.0, 0.0, 0.0),
             kind: Revolute(axis: (0.05, 0.0, -1.0))),
        ],
    )"#;
    ron::from_str::<TreeSpec>(text).unwrap().build().unwrap()
}

fn random_pose(rng: &mut Rng) -> Vec<f64> {
    vec![
        rng.range(-0.2, 0.2),
        rng.range(-0.5, 1.0),
        rng.range(-0.5, 2.0),
        rng.range(0.0, 2.5),
        rng.range(-1.2, 1.2),
    ]
}

fn point(tree: &KinematicTree, body: &str, p: [f64; 3]) -> PathPoint {
    PathPoint::new(tree.body_index(body).unwrap(), Point3::from(p))
}

/// Length, moment arms, and the largest deviation from -dl/dq by central differences (m).
fn moment_arm_error(tree: &KinematicTree, path: &dyn MusclePath, q: &[f64]) -> (f64, Vec<f64>, f64) {
    let n = tree.dof_count();
    let mut data = tree.new_data();
    let mut r = vec![0.0; n];
    let mut scratch = vec![0.0; n];
    tree.kinematics(q, &mut data);
    let l = path.evaluate(q, &data, &mut r);
    let h = 1e-6;
    let mut worst: f64 = 0.0;
    for k in 0..n {
        let mut qp = q.to_vec();
        qp[k] += h;
        tree.kinematics(&qp, &mut data);
        let lp = path.evaluate(&qp, &data, &mut scratch);
        qp[k] -= 2.0 * h;
        tree.kinematics(&qp, &mut data);
        let lm = path.evaluate(&qp, &data, &mut scratch);
        let fd = -(lp - lm) / (2.0 * h);
        assert!(r[k].is_finite() && l.is_finite());
        worst = worst.max((r[k] - fd).abs());
        if !path.spanned_dofs().contains(&k) {
            assert_eq!(r[k], 0.0, "DOF {k} is not spanned but has a moment arm");
        }
    }
    (l, r, worst)
}

fn biceps_like(tree: &KinematicTree) -> Vec<PathPoint> {
    vec![
        point(tree, "trunk", [0.03, -0.18, 0.42]),
        point(tree, "humerus", [0.025, 0.0, -0.05]),
        point(tree, "humerus", [0.03, 0.005, -0.25]),
        point(tree, "radius", [0.02, 0.0, -0.04]),
    ]
}

#[test]
fn via_point_moment_arms_are_minus_dl_dq() {
    let tree = arm();
    let mut points = biceps_like(&tree);
    points.insert(0, point(&tree, "ground", [0.1, -0.1, 0.3]));
    let path = ViaPointPath::new(&tree, points).unwrap();
    // the ground point makes the path span the slide as well; every DOF is spanned
    assert_eq!(path.spanned_dofs(), &[0, 1, 2, 3, 4]);
    let mut rng = Rng(0x1234_5678);
    for _ in 0..200 {
        let q = random_pose(&mut rng);
        let (_, _, err) = moment_arm_error(&tree, &path, &q);
        assert!(err < 1e-7, "moment arm error {err} m at {q:?}");
    }
    // a muscle within one body spans nothing
    let within = ViaPointPath::new(
        &tree,
        vec![
            point(&tree, "humerus", [0.0; 3]),
            point(&tree, "humerus", [0.0, 0.0, -0.2]),
        ],
    )
    .unwrap();
    assert!(within.spanned_dofs().is_empty());
}

#[test]
fn a_degenerate_via_point_gives_no_nan() {
    let tree = arm();
    let points = biceps_like(&tree);
    let mut doubled = points.clone();
    doubled.insert(2, doubled[2]);
    let plain = ViaPointPath::new(&tree, points).unwrap();
    let degenerate = ViaPointPath::new(&tree, doubled).unwrap();
    let mut rng = Rng(99);
    for _ in 0..50 {
        let q = random_pose(&mut rng);
        let (l1, r1, _) = moment_arm_error(&tree, &plain, &q);
        let (l2, r2, err) = moment_arm_error(&tree, &degenerate, &q);
        assert!((l1 - l2).abs() < 1e-15 && err < 1e-7);
        for (a, b) in r1.iter().zip(&r2) {
            assert!((a - b).abs() < 1e-15);
        }
    }
}

/// An elbow obstacle in the humerus frame, axis (for a cylinder) along the elbow axis.
fn elbow_obstacle(shape: WrapShape, side: Option<WrapSide>) -> WrapObstacle {
    let humerus = arm().body_index("humerus").unwrap();
    WrapObstacle::new(
        "elbow",
        humerus,
        pose_from_xyz_rpy([0.002, 0.0, -0.3], [-FRAC_PI_2, 0.08, 0.0]),
        shape,
        side,
    )
    .unwrap()
}

fn triceps_like(tree: &KinematicTree, obstacle: WrapObstacle) -> WrappedPath {
    let points = vec![
        point(tree, "shoulder_frame", [-0.03, 0.01, -0.02]),
        point(tree, "humerus", [-0.028, 0.004, -0.15]),
        point(tree, "ulna", [-0.022, -0.006, -0.03]),
        point(tree, "ulna", [-0.01, 0.0, -0.1]),
    ];
    WrappedPath::new(
        tree,
        points,
        vec![PathWrap {
            obstacle,
            first: 1,
            last: 3,
        }],
    )
    .unwrap()
}

fn shapes() -> Vec<(&'static str, WrapShape)> {
    vec![
        ("sphere", WrapShape::Sphere(WrapSphere { radius: 0.02 })),
        (
            "cylinder",
            WrapShape::Cylinder(WrapCylinder {
                radius: 0.02,
                length: 0.08,
            }),
        ),
        (
            "ellipsoid",
            WrapShape::Ellipsoid(WrapEllipsoid {
                radii: Vector3::new(0.02, 0.025, 0.035),
            }),
        ),
    ]
}

#[test]
fn wrapped_moment_arms_are_minus_dl_dq_on_random_poses() {
    let tree = arm();
    for (name, shape) in shapes() {
        for side in [
            None,
            Some(WrapSide {
                axis: 0,
                positive: false,
            }),
        ] {
            let path = triceps_like(&tree, elbow_obstacle(shape.clone(), side));
            let mut rng = Rng(0xBEEF);
            let mut data = tree.new_data();
            let (mut wrapped, mut straight) = (0, 0);
            for _ in 0..300 {
                let q = random_pose(&mut rng);
                let (_, _, err) = moment_arm_error(&tree, &path, &q);
                assert!(err < 1e-7, "{name} {side:?}: moment arm error {err} m at {q:?}");
                tree.kinematics(&q, &mut data);
                if path.active_wrap(1, &data).is_some() || path.active_wrap(2, &data).is_some() {
                    wrapped += 1;
                } else {
                    straight += 1;
                }
            }
            assert!(
                wrapped > 30 && straight > 30,
                "{name}: {wrapped} wrapped, {straight} straight"
            );
        }
    }
}

/// Sweeps the elbow and checks that the length never jumps and the moment arm never jumps,
/// in particular where the wrap switches on or off; returns the number of switches.
fn sweep(tree: &KinematicTree, path: &WrappedPath, base: &[f64], from: f64, to: f64, name: &str) -> usize {
    let steps = 20_000;
    let dq = (to - from) / steps as f64;
    let mut data = tree.new_data();
    let mut r = vec![0.0; tree.dof_count()];
    let mut q = base.to_vec();
    let mut last: Option<(f64, f64, bool)> = None;
    let mut switches = 0;
    for i in 0..=steps {
        q[3] = from + dq * i as f64;
        tree.kinematics(&q, &mut data);
        let l = path.evaluate(&q, &data, &mut r);
        let on = path.active_wrap(1, &data).is_some() || path.active_wrap(2, &data).is_some();
        if let Some((l0, r0, on0)) = last {
            let bound = f64::max(r0.abs(), r[3].abs()) * dq.abs() * 1.001 + 1e-12;
            assert!(
                (l - l0).abs() <= bound,
                "{name}: length jumps by {} m at q = {:?}",
                l - l0,
                q
            );
            assert!(
                (r[3] - r0).abs() < 1e-4,
                "{name}: moment arm jumps by {} m at {q:?}",
                r[3] - r0
            );
            if on != on0 {
                switches += 1;
            }
        }
        last = Some((l, r[3], on));
    }
    switches
}

#[test]
fn length_and_moment_arm_are_continuous_at_wrap_on_and_off() {
    let tree = arm();
    // the line sweeps into the obstacle from extension; near q = 0.88 it would cross the
    // obstacle's centre, where the shorter way round flips (a kink in the length by nature)
    for (name, shape) in shapes() {
        let path = triceps_like(&tree, elbow_obstacle(shape, None));
        let switches = sweep(&tree, &path, &[0.0, 0.2, 0.3, 0.0, 0.4], 0.0, 0.8, name);
        assert!(switches >= 1, "{name}: the sweep never switched the wrap");
    }
}

#[test]
fn a_path_touching_its_obstacle_tangentially() {
    // a sphere on the ground touched at one point by the straight line between two points
    let tree = arm();
    let ground = tree.body_index("ground").unwrap();
    let r = 0.05;
    for (name, shape) in [
        ("sphere", WrapShape::Sphere(WrapSphere { radius: r })),
        (
            "cylinder",
            WrapShape::Cylinder(WrapCylinder {
                radius: r,
                length: f64::INFINITY,
            }),
        ),
        (
            "ellipsoid",
            WrapShape::Ellipsoid(WrapEllipsoid {
                radii: Vector3::new(r, r, 2.0 * r),
            }),
        ),
    ] {
        let obstacle = WrapObstacle::new("ball", ground, pose_from_xyz_rpy([0.0; 3], [0.0; 3]), shape, None).unwrap();
        for offset in [0.0, 1e-12, -1e-12, 1e-7, -1e-7] {
            let y = r + offset;
            let a = Point3::new(-0.2, y, 0.01);
            let b = Point3::new(0.3, y, -0.02);
            let straight = (b - a).norm();
            let wrapped = obstacle.wrap_local(&a, &b);
            let l = wrapped.map_or(straight, |w| w.length);
            assert!(l.is_finite() && l >= straight - 1e-15);
            // the extra length over a depth d is of order d^1.5: nothing at tangency
            assert!(
                l - straight < 1e-9,
                "{name}: {} m extra at offset {offset}",
                l - straight
            );
        }
    }
}

#[test]
fn a_cylinder_wrap_switches_side_without_a_length_jump() {
    // end points on either side of an unbounded cylinder about z; the line sweeps across the
    // axis, so the shorter way round switches from +y to -y
    let tree = arm();
    let ground = tree.body_index("ground").unwrap();
    let cylinder = WrapShape::Cylinder(WrapCylinder {
        radius: 0.02,
        length: f64::INFINITY,
    });
    let obstacle = WrapObstacle::new("c", ground, pose_from_xyz_rpy([0.0; 3], [0.0; 3]), cylinder, None).unwrap();
    let length_and_side = |y: f64| {
        let w = obstacle
            .wrap_local(&Point3::new(-0.1, y, 0.0), &Point3::new(0.1, y, 0.03))
            .unwrap();
        (w.length, (w.first_contact.y + w.last_contact.y).signum())
    };
    let (l_up, side_up) = length_and_side(1e-9);
    let (l_down, side_down) = length_and_side(-1e-9);
    assert_eq!((side_up, side_down), (1.0, -1.0));
    assert!((l_up - l_down).abs() < 1e-9);
    // a side constraint keeps the path on -y even when +y is shorter
    let forced = WrapObstacle::new(
        "c",
        ground,
        obstacle.pose,
        obstacle.shape.clone(),
        Some(WrapSide {
            axis: 1,
            positive: false,
        }),
    )
    .unwrap();
    let w = forced
        .wrap_local(&Point3::new(-0.1, 0.005, 0.0), &Point3::new(0.1, 0.005, 0.03))
        .unwrap();
    assert!(w.first_contact.y < 0.0 && w.last_contact.y < 0.0 && w.length > l_up);
}

#[test]
fn sphere_and_cylinder_wraps_match_closed_forms() {
    // over a sphere, symmetric end points at distance d: 2 sqrt(d^2 - r^2) + r (pi - 2 acos(r/d))
    let sphere = WrapSphere { radius: 0.03 };
    let d: f64 = 0.1;
    let w = sphere
        .wrap(&Point3::new(-d, 0.0, 0.0), &Point3::new(d, 0.0, 1e-14), None)
        .unwrap();
    let expected = 2.0 * (d * d - 0.0009).sqrt() + 0.03 * (std::f64::consts::PI - 2.0 * (0.03 / d).acos());
    assert!((w.length - expected).abs() < 1e-12);
    // a cylinder unrolls: the helix length is the hypotenuse of the planar length and the rise
    let cyl = WrapCylinder {
        radius: 0.03,
        length: f64::INFINITY,
    };
    let flat = cyl
        .wrap(&Point3::new(-d, 0.001, 0.0), &Point3::new(d, 0.001, 0.0), None)
        .unwrap();
    let rising = cyl
        .wrap(&Point3::new(-d, 0.001, 0.0), &Point3::new(d, 0.001, 0.05), None)
        .unwrap();
    assert!((rising.length - flat.length.hypot(0.05)).abs() < 1e-12);
    // a finite cylinder does not wrap a line passing beyond its end
    let short = WrapCylinder {
        radius: 0.03,
        length: 0.04,
    };
    assert!(short
        .wrap(&Point3::new(-d, 0.0, 0.05), &Point3::new(d, 0.0, 0.05), None)
        .is_none());
    assert!(short
        .wrap(&Point3::new(-d, 0.0, 0.01), &Point3::new(d, 0.0, 0.01), None)
        .is_some());
}

#[test]
fn an_ellipsoid_with_equal_radii_is_the_sphere() {
    let r = 0.03;
    let sphere = WrapSphere { radius: r };
    let ellipsoid = WrapEllipsoid {
        radii: Vector3::new(r, r, r),
    };
    let mut rng = Rng(7);
    let mut checked = 0;
    for _ in 0..100 {
        let p = Point3::new(rng.range(-0.1, -0.04), rng.range(-0.03, 0.03), rng.range(-0.03, 0.03));
        let s = Point3::new(rng.range(0.04, 0.1), rng.range(-0.03, 0.03), rng.range(-0.03, 0.03));
        if let Some(exact) = sphere.wrap(&p, &s, None) {
            let numeric = ellipsoid.wrap(&p, &s, None).unwrap();
            // same length and contacts; the differenced gradient matches the analytic one
            assert!((numeric.length - exact.length).abs() < 1e-12);
            assert!((numeric.first_contact - exact.first_contact).norm() < 1e-12);
            assert!((numeric.grad_first - exact.grad_first).norm() < 1e-7);
            assert!((numeric.grad_last - exact.grad_last).norm() < 1e-7);
            checked += 1;
        }
    }
    assert!(checked > 20);
}

#[test]
fn path_specs_build_and_name_what_is_missing() {
    let tree = arm();
    let ron_text = r#"Wrapped(
        points: [(body: "humerus", position: (-0.028, 0.0, -0.15)), (body: "ulna", position: (-0.022, 0.0, -0.03))],
        wraps: [(obstacle: "elbow", range: (0, 1))],
    )"#;
    let spec: PathSpec = ron::from_str(ron_text).unwrap();
    let obstacle_spec = ObstacleSpec {
        name: "elbow".into(),
        body: "humerus".into(),
        xyz: [0.0, 0.0, -0.3],
        rpy: [-FRAC_PI_2, 0.0, 0.0],
        shape: ShapeSpec::Cylinder {
            radius: 0.02,
            length: Some(0.1),
        },
        side: Some("-x".into()),
        active: true,
    };
    let obstacles = vec![obstacle_spec.build(&tree).unwrap()];
    let path = spec.build(&tree, &obstacles).unwrap();
    assert_eq!(path.spanned_dofs(), &[3]);
    let err = |e: myoinverse::Error| e.to_string();

    let missing_body = PathSpec::ViaPoints {
        points: vec![
            PointSpec {
                body: "humerus".into(),
                position: [0.0; 3],
            },
            PointSpec {
                body: "scapula".into(),
                position: [0.0; 3],
            },
        ],
    };
    let msg = err(missing_body.build(&tree, &[]).err().unwrap());
    assert!(msg.contains("scapula") && msg.contains("point 1"), "{msg}");

    let unknown = PathSpec::Wrapped {
        points: vec![
            PointSpec {
                body: "humerus".into(),
                position: [0.0; 3],
            },
            PointSpec {
                body: "ulna".into(),
                position: [0.0; 3],
            },
        ],
        wraps: vec![PathWrapSpec {
            obstacle: "olecranon".into(),
            range: None,
            method: None,
        }],
    };
    let msg = err(unknown.build(&tree, &obstacles).err().unwrap());
    assert!(msg.contains("olecranon") && msg.contains("elbow"), "{msg}");

    let negative = ObstacleSpec {
        shape: ShapeSpec::Sphere { radius: -0.01 },
        ..obstacle_spec.clone()
    };
    let msg = err(negative.build(&tree).err().unwrap());
    assert!(
        msg.contains("elbow") && msg.contains("radius") && msg.contains("-0.01"),
        "{msg}"
    );

    let bad_side = ObstacleSpec {
        side: Some("z".into()),
        ..obstacle_spec.clone()
    };
    assert!(err(bad_side.build(&tree).err().unwrap()).contains("elbow"));
    let bad_body = ObstacleSpec {
        body: "femur".into(),
        ..obstacle_spec
    };
    assert!(err(bad_body.build(&tree).err().unwrap()).contains("femur"));
    assert!(ron::from_str::<PathSpec>(&ron_text.replace("range", "rnage")).is_err());
}

/// The polyline's pull on the bodies a DOF moves does the virtual work of the moment arm:
/// `r_k = f . v_k + m . w_k` per unit tension, (w_k, v_k) the DOF's world twist, for straight
/// and wrapped paths on random poses. This is what the joint-reaction constraint relies on.
#[test]
fn the_polyline_pulls_with_the_moment_arms() {
    let tree = arm();
    let mut rng = Rng(0xF00D);
    let mut data = tree.new_data();
    let mut line = Vec::new();
    let mut arms = vec![0.0; tree.dof_count()];
    let paths: Vec<Box<dyn MusclePath>> = vec![
        Box::new(ViaPointPath::new(&tree, biceps_like(&tree)).unwrap()),
        Box::new(triceps_like(&tree, elbow_obstacle(shapes()[0].1.clone(), None))),
    ];
    let mut wrapped = 0;
    for path in &paths {
        for _ in 0..100 {
            let q = random_pose(&mut rng);
            tree.kinematics(&q, &mut data);
            path.evaluate(&q, &data, &mut arms);
            path.polyline(&data, &mut line);
            assert!(line.len() >= 2);
            wrapped += usize::from(line.len() > 4);
            for k in 0..tree.dof_count() {
                let (f, m) = myoinverse::geometry::pull_on(&line, |b| tree.dof_moves_body(k, b));
                let twist = &data.dof_motions[k];
                let work = f.dot(&twist.linear) + m.dot(&twist.angular);
                assert!(
                    (work - arms[k]).abs() < 1e-9,
                    "DOF {k}: pull does {work} m of work per rad, moment arm {} m",
                    arms[k]
                );
            }
        }
    }
    assert!(wrapped > 10, "only {wrapped} wrapped poses");
}
