//! Custom joints (coupled coordinates, OpenSim's CustomJoint) against derivations that do not use
//! the recursion: the DOF twists against finite differences of the body poses, inverse dynamics
//! against the Euler-Lagrange equations of L = T - V (by central differences), the energy
//! balance, the forward/inverse round trip, function derivatives, moment arms of a via-point
//! path across a custom joint, and the errors of the RON form.

use myoinverse::geometry::{MusclePath, PathPoint, ViaPointPath};
use myoinverse::skeleton::{Function, KinematicTree, Skeleton, TreeSpec};
use nalgebra::{Matrix3, Point3, Vector3};

fn tree(text: &str) -> KinematicTree {
    ron::from_str::<TreeSpec>(text).unwrap().build().unwrap()
}

/// (a) A knee: flexion about z, a small coupled ab/adduction (SimmSpline) and a rolling and
/// gliding translation of the shank (natural cubic splines of the flexion angle).
const KNEE: &str = r#"(
    gravity: (0.0, -9.81, 0.0),
    bodies: [
        (name: "femur"),
        (name: "tibia", mass: 3.5, com: (0.01, -0.18, 0.005), inertia: (0.05, 0.002, 0.0, 0.006, 0.001, 0.05)),
    ],
    joints: [
        (name: "knee", parent: "femur", child: "tibia", xyz: (0.0, -0.4, 0.0),
         kind: Custom(
            coordinates: ["knee_angle"],
            rotations: [
                (axis: (0.0, 0.0, 1.0), coordinate: "knee_angle", function: Linear(slope: -1.0)),
                (axis: (1.0, 0.0, 0.0), coordinate: "knee_angle",
                 function: SimmSpline(x: [-2.1, -1.2, -0.5, 0.0, 0.4], y: [0.05, 0.08, 0.03, 0.0, -0.02])),
            ],
            translations: [
                (axis: (1.0, 0.0, 0.0), coordinate: "knee_angle",
                 function: NaturalCubicSpline(x: [-2.09, -1.22, -0.52, -0.17, 0.0, 0.17],
                                              y: [-0.0032, 0.00179, 0.00411, 0.0041, 0.00212, -0.001])),
                (axis: (0.0, 1.0, 0.0), coordinate: "knee_angle",
                 function: NaturalCubicSpline(x: [-2.09, -1.22, -0.52, -0.17, 0.0],
                                              y: [-0.4226, -0.4082, -0.399, -0.3976, -0.3966])),
                (axis: (0.0, 0.0, 1.0), function: Constant(0.002)),
            ],
         )),
    ],
)"#;

/// (b) A ball joint as three coupled rotations (one oblique axis) on a pendulum.
const BALL: &str = r#"(
    gravity: (0.0, 0.0, -9.81),
    bodies: [
        (name: "ground"),
        (name: "bob", mass: 2.0, com: (0.03, -0.02, -0.4), inertia: (0.03, 0.001, -0.002, 0.025, 0.003, 0.01)),
    ],
    joints: [
        (name: "ball", parent: "ground", child: "bob", xyz: (0.1, 0.0, 1.0), rpy: (0.2, -0.1, 0.3),
         kind: Custom(
            coordinates: ["rx", "ry", "rz"],
            rotations: [
                (axis: (1.0, 0.0, 0.0), coordinate: "rx"),
                (axis: (0.0, 1.0, 0.0), coordinate: "ry"),
                (axis: (0.3, 0.2, 1.0), coordinate: "rz"),
            ],
         )),
    ],
)"#;

/// (c) A chain: revolute, a two-coordinate custom joint with coupled translations, a revolute
/// child of it, a weld, and a custom joint whose one coordinate both rotates and slides.
const CHAIN: &str = r#"(
    gravity: (0.4, -9.81, 0.3),
    bodies: [
        (name: "base"),
        (name: "a", mass: 2.0, com: (0.05, 0.1, -0.02), inertia: (0.03, 0.002, -0.001, 0.02, 0.003, 0.025)),
        (name: "b", mass: 1.2, com: (0.0, -0.15, 0.03), inertia: (0.012, -0.001, 0.0, 0.004, 0.001, 0.011)),
        (name: "c", mass: 0.8, com: (0.02, 0.01, 0.1), inertia: (0.005, 0.0, 0.0005, 0.006, 0.0, 0.003)),
        (name: "d", mass: 0.5, com: (0.0, 0.04, 0.0), inertia: (0.001, 0.0, 0.0, 0.001, 0.0, 0.0015)),
        (name: "e", mass: 0.3, com: (0.03, 0.0, -0.01), inertia: (0.0004, 0.0, 0.0, 0.0005, 0.0, 0.0003)),
    ],
    joints: [
        (name: "j1", parent: "base", child: "a", xyz: (0.1, 0.0, 0.2), rpy: (0.3, -0.2, 0.1),
         kind: Revolute(axis: (0.0, 0.0, 1.0))),
        (name: "shoulder", parent: "a", child: "b", xyz: (0.0, 0.3, 0.0), rpy: (0.0, 0.5, 0.0),
         kind: Custom(
            coordinates: ["flexion", "abduction"],
            rotations: [
                (axis: (0.0, 0.0, 1.0), coordinate: "flexion"),
                (axis: (1.0, 0.0, 0.0), coordinate: "abduction", function: Linear(slope: 0.8, intercept: 0.1)),
                (axis: (0.0, 1.0, 0.0), coordinate: "flexion",
                 function: NaturalCubicSpline(x: [-1.0, 0.0, 1.0, 2.0], y: [0.2, 0.0, -0.3, 0.1])),
            ],
            translations: [
                (axis: (0.0, 1.0, 0.0), coordinate: "flexion",
                 function: NaturalCubicSpline(x: [-1.0, 0.0, 1.0], y: [0.02, 0.0, 0.03])),
                (axis: (1.0, 0.0, 1.0), coordinate: "abduction", function: Linear(slope: 0.05)),
            ],
         )),
        (name: "j3", parent: "b", child: "c", xyz: (0.0, -0.3, 0.05), rpy: (0.2, 0.0, -0.4),
         kind: Revolute(axis: (1.0, 1.0, 0.0))),
        (name: "weld", parent: "c", child: "d", xyz: (0.05, 0.0, 0.1), rpy: (0.0, 0.0, 1.0), kind: Fixed),
        (name: "screw", parent: "a", child: "e", xyz: (0.1, 0.0, 0.0), rpy: (-0.3, 0.0, 0.0),
         kind: Custom(
            coordinates: ["twist"],
            rotations: [(axis: (0.3, -1.0, 0.4), coordinate: "twist")],
            translations: [(axis: (0.3, -1.0, 0.4), coordinate: "twist",
                            function: SimmSpline(x: [-2.0, -0.5, 0.5, 2.0], y: [-0.05, -0.01, 0.02, 0.04]))],
         )),
    ],
)"#;

/// A smooth trajectory of `n` coordinates: q, qd, qdd at time t.
fn motion(n: usize, t: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    for k in 0..n {
        let (amp, w, ph, mid) = (0.6 + 0.15 * k as f64, 1.3 + 0.7 * k as f64, 0.4 - 0.9 * k as f64, -0.5);
        let (s, c) = (w * t + ph).sin_cos();
        q[k] = mid + amp * s;
        qd[k] = amp * w * c;
        qdd[k] = -amp * w * w * s;
    }
    (q, qd, qdd)
}

/// Kinetic and potential energy (J) at q, qd, from the body poses and the DOF twists.
fn energies(tree: &KinematicTree, q: &[f64], qd: &[f64]) -> (f64, f64) {
    let mut data = tree.new_data();
    tree.kinematics(q, &mut data);
    let (mut t, mut v) = (0.0, 0.0);
    for (b, bd) in tree.bodies().iter().enumerate() {
        let pose = data.body_poses[b];
        let com = pose * Point3::from(bd.com);
        let (mut w, mut vel) = (Vector3::zeros(), Vector3::zeros());
        for (k, twist) in data.dof_motions.iter().enumerate() {
            if tree.dof_moves_body(k, b) {
                w += twist.angular * qd[k];
                vel += twist.point_velocity(&com) * qd[k];
            }
        }
        let r = pose.rotation.to_rotation_matrix();
        let inertia: Matrix3<f64> = r.matrix() * bd.inertia * r.matrix().transpose();
        t += 0.5 * bd.mass * vel.norm_squared() + 0.5 * w.dot(&(inertia * w));
        v -= bd.mass * tree.gravity().dot(&com.coords);
    }
    (t, v)
}

fn lagrangian(tree: &KinematicTree, q: &[f64], qd: &[f64]) -> f64 {
    let (t, v) = energies(tree, q, qd);
    t - v
}

/// Fourth-order central difference of f at x with step h.
fn d4(f: impl Fn(f64) -> f64, x: f64, h: f64) -> f64 {
    (-f(x + 2.0 * h) + 8.0 * f(x + h) - 8.0 * f(x - h) + f(x - 2.0 * h)) / (12.0 * h)
}

/// tau_k = d/dt dL/dqd_k - dL/dq_k along `motion`, by central differences only.
fn lagrange_torques(tree: &KinematicTree, t: f64) -> Vec<f64> {
    let n = tree.dof_count();
    let (q, qd, _) = motion(n, t);
    (0..n)
        .map(|k| {
            // L is quadratic in qd, so a central difference with a unit step is exact
            let momentum = |time: f64| {
                let (q, mut qd, _) = motion(n, time);
                qd[k] += 1.0;
                let lp = lagrangian(tree, &q, &qd);
                qd[k] -= 2.0;
                (lp - lagrangian(tree, &q, &qd)) / 2.0
            };
            let dl_dq = d4(
                |x| {
                    let mut qx = q.clone();
                    qx[k] = x;
                    lagrangian(tree, &qx, &qd)
                },
                q[k],
                1e-4,
            );
            d4(momentum, t, 1e-3) - dl_dq
        })
        .collect()
}

fn check_lagrange(tree: &KinematicTree, label: &str) -> f64 {
    let n = tree.dof_count();
    let mut data = tree.new_data();
    let mut tau = vec![0.0; n];
    let mut worst: f64 = 0.0;
    for i in 0..8 {
        let t = 0.21 * i as f64;
        let (q, qd, qdd) = motion(n, t);
        tree.inverse_dynamics(&q, &qd, &qdd, &vec![0.0; n], &mut data, &mut tau);
        let lag = lagrange_torques(tree, t);
        for k in 0..n {
            let err = (tau[k] - lag[k]).abs();
            worst = worst.max(err / (1.0 + lag[k].abs()));
            assert!(
                err < 1e-7 * (1.0 + lag[k].abs()),
                "{label}, t = {t}, DOF {k}: RNEA {} vs Lagrange {}",
                tau[k],
                lag[k]
            );
        }
    }
    worst
}

#[test]
fn dof_twists_are_the_derivatives_of_the_body_poses() {
    for (label, text) in [("knee", KNEE), ("ball", BALL), ("chain", CHAIN)] {
        let tree = tree(text);
        let n = tree.dof_count();
        let nb = tree.bodies().len();
        let (mut data, mut plus, mut minus) = (tree.new_data(), tree.new_data(), tree.new_data());
        for i in 0..6 {
            let (q, _, _) = motion(n, 0.37 * i as f64);
            tree.kinematics(&q, &mut data);
            let h = 1e-6;
            for k in 0..n {
                let (mut qp, mut qm) = (q.clone(), q.clone());
                qp[k] += h;
                qm[k] -= h;
                tree.kinematics(&qp, &mut plus);
                tree.kinematics(&qm, &mut minus);
                let twist = data.dof_motions[k];
                for b in 0..nb {
                    let origin = Point3::from(data.body_poses[b].translation.vector);
                    let dp =
                        (plus.body_poses[b].translation.vector - minus.body_poses[b].translation.vector) / (2.0 * h);
                    let (rp, rm) = (
                        plus.body_poses[b].rotation.to_rotation_matrix(),
                        minus.body_poses[b].rotation.to_rotation_matrix(),
                    );
                    let r = data.body_poses[b].rotation.to_rotation_matrix();
                    let skew = (rp.matrix() - rm.matrix()) / (2.0 * h) * r.matrix().transpose();
                    let w = Vector3::new(skew[(2, 1)], skew[(0, 2)], skew[(1, 0)]);
                    let (w_want, v_want) = if tree.dof_moves_body(k, b) {
                        (twist.angular, twist.point_velocity(&origin))
                    } else {
                        (Vector3::zeros(), Vector3::zeros())
                    };
                    assert!(
                        (w - w_want).norm() < 1e-8 && (dp - v_want).norm() < 1e-8,
                        "{label}: DOF {k}, body {b}: w {w:?} vs {w_want:?}, v {dp:?} vs {v_want:?}"
                    );
                }
            }
        }
    }
}

#[test]
fn a_knee_with_spline_translations_satisfies_lagrange() {
    let tree = tree(KNEE);
    assert_eq!(tree.dof_names(), ["knee_angle".to_string()]);
    let worst = check_lagrange(&tree, "knee");
    eprintln!("knee: worst relative deviation from Lagrange {worst:.1e}");
}

#[test]
fn a_ball_joint_of_three_rotations_satisfies_lagrange() {
    let tree = tree(BALL);
    assert_eq!(tree.dof_names(), ["rx", "ry", "rz"].map(String::from));
    assert_eq!(tree.body_dofs(1), 0..3);
    let worst = check_lagrange(&tree, "ball");
    eprintln!("ball: worst relative deviation from Lagrange {worst:.1e}");
}

#[test]
fn a_chain_of_custom_and_revolute_joints_satisfies_lagrange() {
    let tree = tree(CHAIN);
    assert_eq!(
        tree.dof_names(),
        ["j1", "flexion", "abduction", "twist", "j3"].map(String::from)
    );
    let worst = check_lagrange(&tree, "chain");
    eprintln!("chain: worst relative deviation from Lagrange {worst:.1e}");
}

#[test]
fn custom_joints_satisfy_the_energy_balance() {
    for (label, text) in [("knee", KNEE), ("ball", BALL), ("chain", CHAIN)] {
        let tree = tree(text);
        let n = tree.dof_count();
        let mut data = tree.new_data();
        let energy = |t: f64| {
            let (q, qd, _) = motion(n, t);
            let (kin, pot) = energies(&tree, &q, &qd);
            kin + pot
        };
        let mut tau = vec![0.0; n];
        for i in 0..20 {
            let t = 0.137 * i as f64;
            let de = d4(energy, t, 2.5e-4);
            let (q, qd, qdd) = motion(n, t);
            tree.inverse_dynamics(&q, &qd, &qdd, &vec![0.0; n], &mut data, &mut tau);
            let power: f64 = tau.iter().zip(&qd).map(|(a, b)| a * b).sum();
            assert!(
                (power - de).abs() < 1e-8 * (1.0 + de.abs()),
                "{label}, t = {t}: {power} W vs dE/dt {de} W"
            );
        }
    }
}

#[test]
fn forward_dynamics_inverts_inverse_dynamics_with_custom_joints() {
    for (label, text) in [("knee", KNEE), ("ball", BALL), ("chain", CHAIN)] {
        let tree = tree(text);
        let n = tree.dof_count();
        let mut data = tree.new_data();
        for i in 0..4 {
            let (q, qd, qdd) = motion(n, 0.9 * i as f64 + 0.1);
            let ext: Vec<f64> = (0..n).map(|k| 0.3 - 0.2 * k as f64).collect();
            let mut tau = vec![0.0; n];
            tree.inverse_dynamics(&q, &qd, &qdd, &ext, &mut data, &mut tau);
            let mut back = vec![0.0; n];
            tree.forward_dynamics(&q, &qd, &tau, &ext, &mut data, &mut back)
                .unwrap();
            for k in 0..n {
                assert!(
                    (back[k] - qdd[k]).abs() < 1e-8,
                    "{label}: DOF {k}: {} vs {}",
                    back[k],
                    qdd[k]
                );
            }
        }
    }
}

#[test]
fn a_custom_joint_of_one_identity_rotation_is_a_revolute_joint() {
    let pendulum = |kind: &str| {
        tree(&format!(
            r#"(bodies: [(name: "ground"), (name: "bob", mass: 2.0, com: (0.03, -0.02, -0.4),
                inertia: (0.03, 0.001, -0.002, 0.025, 0.003, 0.01))],
                joints: [(name: "hinge", parent: "ground", child: "bob", xyz: (0.1, 0.0, 1.0),
                          rpy: (0.2, -0.1, 0.3), kind: {kind})])"#
        ))
    };
    let revolute = pendulum("Revolute(axis: (0.3, 0.2, 1.0))");
    let custom =
        pendulum(r#"Custom(coordinates: ["hinge"], rotations: [(axis: (0.3, 0.2, 1.0), coordinate: "hinge")])"#);
    let (mut d1, mut d2) = (revolute.new_data(), custom.new_data());
    let (mut t1, mut t2) = ([0.0], [0.0]);
    for &(q, qd, qdd) in &[(0.3, -1.2, 4.0), (-2.0, 3.0, -0.5)] {
        revolute.inverse_dynamics(&[q], &[qd], &[qdd], &[0.1], &mut d1, &mut t1);
        custom.inverse_dynamics(&[q], &[qd], &[qdd], &[0.1], &mut d2, &mut t2);
        assert!((t1[0] - t2[0]).abs() < 1e-12, "{} vs {}", t1[0], t2[0]);
    }
}

#[test]
fn a_ball_joint_equals_three_revolute_joints_through_massless_frames() {
    // successive body-fixed rotations are what a chain of hinges does
    let ball = tree(BALL);
    let hinges = tree(
        r#"(gravity: (0.0, 0.0, -9.81), bodies: [(name: "ground"), (name: "f1"), (name: "f2"),
        (name: "bob", mass: 2.0, com: (0.03, -0.02, -0.4), inertia: (0.03, 0.001, -0.002, 0.025, 0.003, 0.01))],
        joints: [(name: "rx", parent: "ground", child: "f1", xyz: (0.1, 0.0, 1.0), rpy: (0.2, -0.1, 0.3),
                  kind: Revolute(axis: (1.0, 0.0, 0.0))),
                 (name: "ry", parent: "f1", child: "f2", kind: Revolute(axis: (0.0, 1.0, 0.0))),
                 (name: "rz", parent: "f2", child: "bob", kind: Revolute(axis: (0.3, 0.2, 1.0)))])"#,
    );
    let (mut d1, mut d2) = (ball.new_data(), hinges.new_data());
    let (mut t1, mut t2) = ([0.0; 3], [0.0; 3]);
    for i in 0..10 {
        let (q, qd, qdd) = motion(3, 0.31 * i as f64);
        ball.inverse_dynamics(&q, &qd, &qdd, &[0.0; 3], &mut d1, &mut t1);
        hinges.inverse_dynamics(&q, &qd, &qdd, &[0.0; 3], &mut d2, &mut t2);
        for k in 0..3 {
            assert!(
                (t1[k] - t2[k]).abs() < 1e-12 * (1.0 + t2[k].abs()),
                "DOF {k}: {} vs {}",
                t1[k],
                t2[k]
            );
        }
        let (p1, p2) = (d1.body_poses[1], d2.body_poses[3]);
        assert!((p1.translation.vector - p2.translation.vector).norm() < 1e-14);
        assert!(p1.rotation.angle_to(&p2.rotation) < 1e-12);
    }
}

#[test]
fn the_pose_follows_opensims_convention() {
    // Simbody's FunctionBased mobilizer (OpenSim's CustomJoint): R = R(n1, f1) R(n2, f2) R(n3, f3)
    // (body-fixed, each axis listed in the joint frame), then p = sum s_b t_b in the joint frame
    let t = tree(
        r#"(bodies: [(name: "g"), (name: "b", mass: 1.0, inertia: (0.01, 0.0, 0.0, 0.01, 0.0, 0.01))],
            joints: [(name: "j", parent: "g", child: "b", xyz: (0.0, 0.0, 0.5), kind: Custom(
                coordinates: ["a", "s"],
                rotations: [(axis: (1.0, 0.0, 0.0), coordinate: "a"),
                            (axis: (0.0, 1.0, 0.0), coordinate: "a", function: Linear(slope: 2.0))],
                translations: [(axis: (1.0, 0.0, 0.0), coordinate: "s"),
                               (axis: (0.0, 0.0, 1.0), function: Constant(0.1))]))])"#,
    );
    let mut data = t.new_data();
    let (a, s) = (0.4, 0.07);
    t.kinematics(&[a, s], &mut data);
    let want_r = nalgebra::Rotation3::from_axis_angle(&Vector3::x_axis(), a)
        * nalgebra::Rotation3::from_axis_angle(&Vector3::y_axis(), 2.0 * a);
    let pose = data.body_poses[1];
    assert!((pose.rotation.to_rotation_matrix().matrix() - want_r.matrix()).norm() < 1e-14);
    assert!((pose.translation.vector - Vector3::new(s, 0.0, 0.6)).norm() < 1e-14);
    // a child point x sits at R x + p
    let x = Point3::new(0.1, 0.2, -0.3);
    assert!(((pose * x).coords - (want_r * x.coords + Vector3::new(s, 0.0, 0.6))).norm() < 1e-14);
}

#[test]
fn function_derivatives_match_finite_differences() {
    let x = [-1.3, -0.4, 0.1, 0.9, 1.6, 2.8];
    let y = [0.2, -0.5, 0.3, 0.35, -0.1, 0.6];
    let functions = [
        Function::Constant(0.4),
        Function::Linear {
            slope: -0.7,
            intercept: 0.2,
        },
        Function::natural_cubic_spline(&x, &y).unwrap(),
        Function::simm_spline(&x, &y).unwrap(),
        Function::natural_cubic_spline(&x[..2], &y[..2]).unwrap(),
        Function::simm_spline(&x[..3], &y[..3]).unwrap(),
    ];
    let h = 1e-5;
    for f in &functions {
        // inside, outside and around the knots (not on them: the Simm spline's second derivative
        // jumps at its end knots)
        for i in 0..200 {
            let t = -2.0 + 5.5 * (i as f64 + 0.5) / 200.0;
            let (_, d1, d2) = f.evaluate(t);
            let fd1 = (f.value(t + h) - f.value(t - h)) / (2.0 * h);
            let fd2 = (f.derivative(t + h) - f.derivative(t - h)) / (2.0 * h);
            assert!((d1 - fd1).abs() < 1e-8, "{f:?} at {t}: f' {d1} vs {fd1}");
            assert!((d2 - fd2).abs() < 1e-6, "{f:?} at {t}: f'' {d2} vs {fd2}");
        }
    }
    // the natural spline is C2 across its end knots (zero curvature there and beyond)
    let natural = &functions[2];
    for end in [x[0], x[5]] {
        assert!(natural.second_derivative(end).abs() < 1e-12);
        assert!((natural.derivative(end - 1e-9) - natural.derivative(end + 1e-9)).abs() < 1e-8);
    }
}

#[test]
fn via_point_moment_arms_across_custom_joints_are_minus_dl_dq() {
    for (label, text, points) in [
        (
            "knee",
            KNEE,
            vec![
                ("femur", [0.03, -0.2, 0.01]),
                ("femur", [0.04, -0.38, 0.0]),
                ("tibia", [0.035, -0.08, 0.0]),
            ],
        ),
        (
            "ball",
            BALL,
            vec![("ground", [0.2, 0.1, 1.1]), ("bob", [0.05, 0.02, -0.2])],
        ),
        (
            "chain",
            CHAIN,
            vec![
                ("base", [0.0, 0.1, 0.0]),
                ("a", [0.05, 0.2, 0.02]),
                ("b", [0.02, -0.1, 0.03]),
                ("d", [0.0, 0.02, 0.01]),
                ("e", [0.02, 0.0, 0.0]),
            ],
        ),
    ] {
        let tree = tree(text);
        let n = tree.dof_count();
        let points = points
            .into_iter()
            .map(|(b, p)| PathPoint::new(tree.body_index(b).unwrap(), Point3::from(p)))
            .collect();
        let path = ViaPointPath::new(&tree, points).unwrap();
        let (mut data, mut r, mut scratch) = (tree.new_data(), vec![0.0; n], vec![0.0; n]);
        for i in 0..25 {
            let (q, _, _) = motion(n, 0.29 * i as f64);
            tree.kinematics(&q, &mut data);
            path.evaluate(&q, &data, &mut r);
            let h = 1e-6;
            for k in 0..n {
                let mut qp = q.clone();
                qp[k] += h;
                tree.kinematics(&qp, &mut data);
                let lp = path.evaluate(&qp, &data, &mut scratch);
                qp[k] -= 2.0 * h;
                tree.kinematics(&qp, &mut data);
                let lm = path.evaluate(&qp, &data, &mut scratch);
                let fd = -(lp - lm) / (2.0 * h);
                assert!(
                    (r[k] - fd).abs() < 1e-8,
                    "{label}, DOF {k}: moment arm {} vs -dl/dq {fd}",
                    r[k]
                );
            }
        }
    }
}

fn spec_error(text: &str) -> String {
    match ron::from_str::<TreeSpec>(text) {
        Ok(spec) => match spec.build() {
            Ok(_) => panic!("accepted a bad custom joint:\n{text}"),
            Err(e) => e.to_string(),
        },
        Err(e) => e.to_string(),
    }
}

#[test]
fn custom_joint_errors_name_the_joint_and_what_is_wrong() {
    let cases: [(&str, &str, &[&str]); 8] = [
        (
            r#"coordinate: "knee_angle", function: Linear(slope: -1.0)"#,
            r#"coordinate: "knee_ang", function: Linear(slope: -1.0)"#,
            &["knee", "rotation 1", "knee_ang", "knee_angle"],
        ),
        (
            r#"y: [0.05, 0.08, 0.03, 0.0, -0.02]"#,
            r#"y: [0.05, 0.08, 0.03, 0.0]"#,
            &["knee", "rotation 2", "as many y"],
        ),
        (
            r#"x: [-2.1, -1.2, -0.5, 0.0, 0.4]"#,
            r#"x: [-2.1, -1.2, -1.2, 0.0, 0.4]"#,
            &["knee", "rotation 2", "strictly increasing"],
        ),
        (
            r#"(axis: (0.0, 0.0, 1.0), coordinate: "knee_angle""#,
            r#"(axis: (0.0, 0.0, 0.0), coordinate: "knee_angle""#,
            &["knee", "rotation 1", "zero vector"],
        ),
        (
            r#"coordinates: ["knee_angle"]"#,
            r#"coordinates: ["knee_angle", "spare"]"#,
            &["knee", "spare", "moves no axis"],
        ),
        (
            r#"(axis: (0.0, 0.0, 1.0), function: Constant(0.002))"#,
            r#"(axis: (0.0, 0.0, 1.0), function: Constant(0.002)), (axis: (1.0, 1.0, 0.0), function: Constant(0.0))"#,
            &["knee", "4 translations", "at most 3"],
        ),
        (
            r#"(axis: (0.0, 0.0, 1.0), function: Constant(0.002))"#,
            r#"(axis: (0.0, 0.0, 1.0), function: Linear(slope: 1.0))"#,
            &["knee", "translation 3", "no coordinate", "Constant"],
        ),
        (
            r#"(axis: (0.0, 0.0, 1.0), function: Constant(0.002))"#,
            r#"(axis: (0.0, 0.0, 1.0), functon: Constant(0.002))"#,
            &["functon"],
        ),
    ];
    for (from, to, words) in cases {
        assert!(KNEE.contains(from), "{from}");
        let msg = spec_error(&KNEE.replacen(from, to, 1));
        for w in words {
            assert!(msg.contains(w), "'{w}' missing from: {msg}");
        }
    }
    // four rotations
    let four = BALL.replace(
        r#"(axis: (0.3, 0.2, 1.0), coordinate: "rz"),"#,
        r#"(axis: (0.3, 0.2, 1.0), coordinate: "rz"), (axis: (1.0, 0.0, 0.0), coordinate: "rx"),"#,
    );
    let msg = spec_error(&four);
    assert!(msg.contains("ball") && msg.contains("4 rotations"), "{msg}");
    // a coordinate named like another joint's DOF
    let clash = CHAIN
        .replace(r#"coordinates: ["twist"]"#, r#"coordinates: ["j3"]"#)
        .replace(r#"coordinate: "twist""#, r#"coordinate: "j3""#);
    let msg = spec_error(&clash);
    assert!(
        msg.contains("'j3'") && msg.contains("twice") && msg.contains("screw"),
        "{msg}"
    );
}

#[test]
fn a_custom_joint_spec_round_trips_through_ron() {
    let spec: TreeSpec = ron::from_str(KNEE).unwrap();
    let text = ron::to_string(&spec).unwrap();
    // an axis without a coordinate writes none, one with a coordinate a plain string
    assert!(
        text.contains(r#"coordinate:"knee_angle""#) && !text.contains("Some("),
        "{text}"
    );
    let back: TreeSpec = ron::from_str(&text).unwrap();
    assert_eq!(back, spec);
}
