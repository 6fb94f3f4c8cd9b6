//! Per-sample cost of the skeleton and the muscle paths on the bundled planar arm: forward
//! kinematics + recursive Newton-Euler inverse dynamics, and the lengths and moment arms of its
//! six muscles (via points, one wrapping cylinder).

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use myoinverse::geometry::{MusclePath, ObstacleSpec, PathSpec};
use myoinverse::skeleton::{KinematicTree, Skeleton};

const URDF: &str = include_str!("../models/planar_arm/planar_arm.urdf");

/// The elbow obstacle of the planar arm (see models/planar_arm/muscles_draft.md).
const ELBOW: &str = r#"(name: "elbow", body: "humerus", xyz: (0.0, 0.0, -0.3),
    rpy: (1.5707963267948966, 0.0, 0.0), shape: Cylinder(radius: 0.018, length: Some(0.08)),
    side: Some("-x"))"#;

/// The six muscle paths of the planar arm (see models/planar_arm/muscles_draft.md).
const PLANAR_ARM_PATHS: [&str; 6] = [
    r#"ViaPoints(points: [(body: "thorax", position: (0.03, 0.0, 0.05)),
        (body: "humerus", position: (0.02, 0.0, -0.12))])"#,
    r#"ViaPoints(points: [(body: "thorax", position: (-0.04, 0.0, 0.05)),
        (body: "humerus", position: (-0.02, 0.0, -0.12))])"#,
    r#"ViaPoints(points: [(body: "humerus", position: (0.02, 0.0, -0.18)),
        (body: "forearm", position: (0.015, 0.0, -0.04))])"#,
    r#"Wrapped(points: [(body: "humerus", position: (-0.02, 0.0, -0.12)),
        (body: "humerus", position: (-0.025, 0.0, -0.26)),
        (body: "forearm", position: (-0.025, 0.0, 0.02))],
        wraps: [(obstacle: "elbow", range: (1, 2))])"#,
    r#"ViaPoints(points: [(body: "thorax", position: (0.02, 0.0, 0.02)),
        (body: "humerus", position: (0.03, 0.0, -0.05)),
        (body: "humerus", position: (0.03, 0.0, -0.25)),
        (body: "forearm", position: (0.015, 0.0, -0.05))])"#,
    r#"Wrapped(points: [(body: "thorax", position: (-0.03, 0.0, -0.02)),
        (body: "humerus", position: (-0.03, 0.0, -0.15)),
        (body: "humerus", position: (-0.025, 0.0, -0.26)),
        (body: "forearm", position: (-0.025, 0.0, 0.02))],
        wraps: [(obstacle: "elbow", range: (2, 3))])"#,
];

fn planar_arm() -> (KinematicTree, Vec<Box<dyn MusclePath>>) {
    let tree = KinematicTree::from_urdf_str(URDF, "planar_arm.urdf").expect("bundled URDF");
    let elbow = ron::from_str::<ObstacleSpec>(ELBOW)
        .expect("obstacle spec")
        .build(&tree)
        .expect("obstacle");
    let paths = PLANAR_ARM_PATHS
        .iter()
        .map(|text| {
            ron::from_str::<PathSpec>(text)
                .expect("path spec")
                .build(&tree, std::slice::from_ref(&elbow))
                .expect("path")
        })
        .collect();
    (tree, paths)
}

/// 100 samples of a reaching movement: shoulder 0 -> 1.2 rad, elbow 0.3 -> 2.3 rad.
fn samples() -> Vec<([f64; 2], [f64; 2], [f64; 2])> {
    (0..100)
        .map(|i| {
            let t = i as f64 / 99.0;
            let s = 0.5 - 0.5 * (std::f64::consts::PI * t).cos();
            let sd = 0.5 * std::f64::consts::PI * (std::f64::consts::PI * t).sin();
            let sdd = 0.5 * std::f64::consts::PI.powi(2) * (std::f64::consts::PI * t).cos();
            ([1.2 * s, 0.3 + 2.0 * s], [1.2 * sd, 2.0 * sd], [1.2 * sdd, 2.0 * sdd])
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let (tree, paths) = planar_arm();
    let motion = samples();
    let mut data = tree.new_data();
    let mut tau = [0.0; 2];
    let mut arms = [0.0; 2];
    let mut group = c.benchmark_group("planar_arm_per_100_samples");
    group.bench_function("inverse_dynamics", |b| {
        b.iter(|| {
            for (q, qd, qdd) in &motion {
                tree.inverse_dynamics(q, qd, qdd, &[0.0; 2], &mut data, &mut tau);
                black_box(&tau);
            }
        })
    });
    group.bench_function("six_paths", |b| {
        b.iter(|| {
            for (q, _, _) in &motion {
                tree.kinematics(q, &mut data);
                for path in &paths {
                    black_box(path.evaluate(q, &data, &mut arms));
                }
            }
        })
    });
    group.bench_function("inverse_dynamics_and_six_paths", |b| {
        b.iter(|| {
            for (q, qd, qdd) in &motion {
                // the inverse dynamics leaves the kinematics of q in data for the paths
                tree.inverse_dynamics(q, qd, qdd, &[0.0; 2], &mut data, &mut tau);
                for path in &paths {
                    black_box(path.evaluate(q, &data, &mut arms));
                }
            }
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
