//! The kinematic tree against derivations that do not use its recursion: the closed-form
//! Lagrange equations of a double pendulum, the energy balance of a 3-D chain, the virtual
//! work of an external force, and URDF import with its error messages.

use myoinverse::skeleton::{BodySpec, JointSpec, JointTypeSpec, KinematicTree, Skeleton, SpatialForce, TreeSpec};
use nalgebra::{Point3, Vector3};

fn body(name: &str, mass: f64, com: [f64; 3], inertia: [f64; 6]) -> BodySpec {
    BodySpec {
        name: name.into(),
        mass,
        com,
        inertia,
    }
}

fn joint(name: &str, parent: &str, child: &str, xyz: [f64; 3], rpy: [f64; 3], kind: JointTypeSpec) -> JointSpec {
    JointSpec {
        name: name.into(),
        parent: parent.into(),
        child: child.into(),
        xyz,
        rpy,
        kind,
        limits: None,
    }
}

fn rev(axis: [f64; 3]) -> JointTypeSpec {
    JointTypeSpec::Revolute { axis }
}

#[test]
fn double_pendulum_matches_lagrange_equations() {
    let (m1, m2, l1, c1, c2, i1, i2, g) = (2.0, 1.5, 0.3, 0.13, 0.12, 0.017, 0.011, 9.81);
    let spec = TreeSpec {
        gravity: [0.0, -g, 0.0],
        bodies: vec![
            body("ground", 0.0, [0.0; 3], [0.0; 6]),
            body("upper", m1, [c1, 0.0, 0.0], [0.003, 0.0, 0.0, 0.015, 0.0, i1]),
            body("lower", m2, [c2, 0.0, 0.0], [0.003, 0.0, 0.0, 0.009, 0.0, i2]),
        ],
        joints: vec![
            joint("q1", "ground", "upper", [0.0; 3], [0.0; 3], rev([0.0, 0.0, 1.0])),
            joint("q2", "upper", "lower", [l1, 0.0, 0.0], [0.0; 3], rev([0.0, 0.0, 1.0])),
        ],
        inertia_as_given: Vec::new(),
    };
    let tree = spec.build().unwrap();
    let mut data = tree.new_data();
    let mut tau = [0.0; 2];
    for &(q, qd, qdd) in &[
        ([0.3, -0.7], [1.2, -2.5], [3.0, 4.0]),
        ([-1.9, 2.2], [-0.4, 3.1], [-5.0, 0.5]),
        ([0.0, 0.0], [0.0, 0.0], [0.0, 0.0]),
    ] {
        tree.inverse_dynamics(&q, &qd, &qdd, &[0.0; 2], &mut data, &mut tau);
        let (s2, co2) = q[1].sin_cos();
        let m11 = i1 + i2 + m1 * c1 * c1 + m2 * (l1 * l1 + c2 * c2 + 2.0 * l1 * c2 * co2);
        let m12 = i2 + m2 * (c2 * c2 + l1 * c2 * co2);
        let m22 = i2 + m2 * c2 * c2;
        let h = m2 * l1 * c2 * s2;
        let g1 = (m1 * c1 + m2 * l1) * g * q[0].cos() + m2 * c2 * g * (q[0] + q[1]).cos();
        let g2 = m2 * c2 * g * (q[0] + q[1]).cos();
        let t1 = m11 * qdd[0] + m12 * qdd[1] - h * (2.0 * qd[0] * qd[1] + qd[1] * qd[1]) + g1;
        let t2 = m12 * qdd[0] + m22 * qdd[1] + h * qd[0] * qd[0] + g2;
        assert!((tau[0] - t1).abs() < 1e-9, "{} vs {t1}", tau[0]);
        assert!((tau[1] - t2).abs() < 1e-9, "{} vs {t2}", tau[1]);
    }
}

/// A 3-D chain with oblique axes, a prismatic joint, a fixed joint and general inertias.
fn chain() -> KinematicTree {
    TreeSpec {
        gravity: [0.3, -9.81, 0.5],
        bodies: vec![
            body("base", 5.0, [0.0; 3], [1.0, 0.0, 0.0, 1.0, 0.0, 1.0]),
            body("a", 2.0, [0.05, 0.1, -0.02], [0.03, 0.002, -0.001, 0.02, 0.003, 0.025]),
            body("b", 1.2, [0.0, -0.15, 0.03], [0.012, -0.001, 0.0, 0.004, 0.001, 0.011]),
            body("c", 0.8, [0.02, 0.01, 0.1], [0.005, 0.0, 0.0005, 0.006, 0.0, 0.003]),
            body("d", 0.5, [0.0, 0.04, 0.0], [0.001, 0.0, 0.0, 0.001, 0.0, 0.0015]),
            body("e", 0.3, [0.03, 0.0, -0.01], [0.0004, 0.0, 0.0, 0.0005, 0.0, 0.0003]),
        ],
        joints: vec![
            joint(
                "j1",
                "base",
                "a",
                [0.1, 0.0, 0.2],
                [0.3, -0.2, 0.1],
                rev([0.0, 0.0, 1.0]),
            ),
            joint("j2", "a", "b", [0.0, 0.3, 0.0], [0.0, 0.5, 0.0], rev([1.0, 1.0, 0.0])),
            joint(
                "slide",
                "b",
                "c",
                [0.0, -0.3, 0.05],
                [0.2, 0.0, -0.4],
                JointTypeSpec::Prismatic { axis: [0.2, 0.0, 1.0] },
            ),
            joint(
                "weld",
                "c",
                "d",
                [0.05, 0.0, 0.1],
                [0.0, 0.0, 1.0],
                JointTypeSpec::Fixed,
            ),
            joint("j3", "a", "e", [0.1, 0.0, 0.0], [-0.3, 0.0, 0.0], rev([0.3, -1.0, 0.4])),
        ],
        inertia_as_given: Vec::new(),
    }
    .build()
    .unwrap()
}

fn motion(t: f64) -> ([f64; 4], [f64; 4], [f64; 4]) {
    let amp = [1.1, 0.8, 0.05, 1.3];
    let w = [2.0, 3.1, 4.3, 1.7];
    let ph = [0.2, -0.5, 1.0, 0.7];
    let mut q = [0.0; 4];
    let mut qd = [0.0; 4];
    let mut qdd = [0.0; 4];
    for k in 0..4 {
        let s = (w[k] * t + ph[k]).sin();
        let c = (w[k] * t + ph[k]).cos();
        q[k] = amp[k] * s;
        qd[k] = amp[k] * w[k] * c;
        qdd[k] = -amp[k] * w[k] * w[k] * s;
    }
    (q, qd, qdd)
}

/// Kinetic plus potential energy (J) from the kinematics alone (body poses and DOF twists).
fn energy(tree: &KinematicTree, q: &[f64], qd: &[f64]) -> f64 {
    let mut data = tree.new_data();
    tree.kinematics(q, &mut data);
    let mut e = 0.0;
    for (b, bd) in tree.bodies().iter().enumerate() {
        let pose = data.body_poses[b];
        let com = pose * Point3::from(bd.com);
        let mut w = Vector3::zeros();
        let mut v = Vector3::zeros();
        for (k, twist) in data.dof_motions.iter().enumerate() {
            if tree.dof_moves_body(k, b) {
                w += twist.angular * qd[k];
                v += twist.point_velocity(&com) * qd[k];
            }
        }
        let r = pose.rotation.to_rotation_matrix();
        let inertia = r.matrix() * bd.inertia * r.matrix().transpose();
        e += 0.5 * bd.mass * v.norm_squared() + 0.5 * w.dot(&(inertia * w));
        e -= bd.mass * tree.gravity().dot(&com.coords);
    }
    e
}

#[test]
fn three_d_chain_satisfies_the_energy_balance() {
    let tree = chain();
    assert_eq!(tree.dof_names(), ["j1", "j2", "j3", "slide"].map(String::from));
    let mut data = tree.new_data();
    let h = 2.5e-4;
    let e_at = |t: f64| {
        let (q, qd, _) = motion(t);
        energy(&tree, &q, &qd)
    };
    for i in 0..20 {
        let t = 0.137 * i as f64;
        let de = (-e_at(t + 2.0 * h) + 8.0 * e_at(t + h) - 8.0 * e_at(t - h) + e_at(t - 2.0 * h)) / (12.0 * h);
        let (q, qd, qdd) = motion(t);
        let mut tau = [0.0; 4];
        tree.inverse_dynamics(&q, &qd, &qdd, &[0.0; 4], &mut data, &mut tau);
        let power: f64 = tau.iter().zip(&qd).map(|(a, b)| a * b).sum();
        assert!((power - de).abs() < 1e-9, "t = {t}: {power} W vs dE/dt {de} W");
    }
}

#[test]
fn an_external_force_enters_as_its_virtual_work() {
    let tree = chain();
    let mut data = tree.new_data();
    let (q, qd, qdd) = motion(0.4);
    let nb = tree.bodies().len();
    let mut wrenches = vec![SpatialForce::zero(); nb];
    let mut free = [0.0; 4];
    tree.inverse_dynamics_with_wrenches(&q, &qd, &qdd, &wrenches, &mut data, &mut free)
        .unwrap();
    let b = tree.body_index("d").unwrap();
    tree.kinematics(&q, &mut data);
    let point = data.body_poses[b] * Point3::new(0.02, -0.03, 0.05);
    let (force, moment) = (Vector3::new(3.0, -2.0, 7.0), Vector3::new(0.1, 0.4, -0.2));
    wrenches[b] = SpatialForce::at_point(force, &point, moment);
    let mut loaded = [0.0; 4];
    tree.inverse_dynamics_with_wrenches(&q, &qd, &qdd, &wrenches, &mut data, &mut loaded)
        .unwrap();
    for k in 0..4 {
        let twist = data.dof_motions[k];
        let work = if tree.dof_moves_body(k, b) {
            force.dot(&twist.point_velocity(&point)) + moment.dot(&twist.angular)
        } else {
            0.0
        };
        assert!((free[k] - loaded[k] - work).abs() < 1e-12, "DOF {k}");
    }
    // wrong dimensions are errors, not panics
    assert!(tree
        .inverse_dynamics_with_wrenches(&q, &qd, &qdd, &wrenches[1..], &mut data, &mut loaded)
        .is_err());
}

#[test]
fn forward_dynamics_inverts_inverse_dynamics() {
    let tree = chain();
    let mut data = tree.new_data();
    let (q, qd, qdd) = motion(1.3);
    let ext = [0.3, -0.2, 0.1, 2.0];
    let mut tau = [0.0; 4];
    tree.inverse_dynamics(&q, &qd, &qdd, &ext, &mut data, &mut tau);
    let mut back = [0.0; 4];
    tree.forward_dynamics(&q, &qd, &tau, &ext, &mut data, &mut back)
        .unwrap();
    for k in 0..4 {
        assert!((back[k] - qdd[k]).abs() < 1e-9);
    }
}

const ARM: &str = include_str!("../models/planar_arm/planar_arm.urdf");

#[test]
fn the_planar_arm_urdf_hangs_and_holds_against_gravity() {
    let tree = KinematicTree::from_urdf_str(ARM, "planar_arm.urdf").unwrap();
    assert_eq!(
        tree.dof_names(),
        ["shoulder_flexion", "elbow_flexion"].map(String::from)
    );
    assert_eq!(tree.body_names(), ["thorax", "humerus", "forearm"].map(String::from));
    let mut data = tree.new_data();
    let mut tau = [0.0; 2];
    // arm horizontal forward (shoulder 90 deg, elbow straight): static torques by hand
    let q = [std::f64::consts::FRAC_PI_2, 0.0];
    tree.inverse_dynamics(&q, &[0.0; 2], &[0.0; 2], &[0.0; 2], &mut data, &mut tau);
    let g = 9.80665;
    let elbow = 1.5 * g * 0.129;
    let shoulder = 2.0 * g * 0.1308 + 1.5 * g * (0.3 + 0.129);
    assert!((tau[1] - elbow).abs() < 1e-9, "{} vs {elbow}", tau[1]);
    assert!((tau[0] - shoulder).abs() < 1e-9, "{} vs {shoulder}", tau[0]);
    // flexion moves the hand forward (+x)
    let hand = data.body_poses[2] * Point3::new(0.0, 0.0, -0.3);
    assert!((hand - Point3::new(0.6, 0.0, 0.0)).norm() < 1e-12);
}

fn urdf_error(text: &str) -> String {
    match KinematicTree::from_urdf_str(text, "bad.urdf") {
        Ok(_) => panic!("accepted a bad URDF"),
        Err(e) => e.to_string(),
    }
}

const INERTIAL: &str =
    r#"<inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>"#;

#[test]
fn urdf_errors_name_what_is_wrong() {
    let missing = format!(
        r#"<robot name="r"><link name="base"/><link name="arm">{INERTIAL}</link>
        <joint name="shoulder" type="revolute"><parent link="base"/><child link="humerus"/>
        <axis xyz="0 0 1"/><limit lower="0" upper="1" effort="1" velocity="1"/></joint></robot>"#
    );
    let msg = urdf_error(&missing);
    assert!(
        msg.contains("humerus") && msg.contains("shoulder") && msg.contains("bad.urdf"),
        "{msg}"
    );

    let two_parents = format!(
        r#"<robot name="r"><link name="base"/><link name="a">{INERTIAL}</link><link name="b">{INERTIAL}</link>
        <joint name="ja" type="continuous"><parent link="base"/><child link="a"/></joint>
        <joint name="jb" type="continuous"><parent link="base"/><child link="b"/></joint>
        <joint name="close" type="continuous"><parent link="a"/><child link="b"/></joint></robot>"#
    );
    let msg = urdf_error(&two_parents);
    assert!(
        msg.contains("loop") && msg.contains("jb") && msg.contains("close"),
        "{msg}"
    );

    let cycle = format!(
        r#"<robot name="r"><link name="base"/><link name="a">{INERTIAL}</link><link name="b">{INERTIAL}</link>
        <joint name="ab" type="continuous"><parent link="a"/><child link="b"/></joint>
        <joint name="ba" type="continuous"><parent link="b"/><child link="a"/></joint></robot>"#
    );
    let msg = urdf_error(&cycle);
    assert!(
        msg.contains("loop") && msg.contains("ab") && msg.contains("ba"),
        "{msg}"
    );

    let massless = r#"<robot name="r"><link name="base"/><link name="strut"/><link name="tip"/>
        <joint name="hinge" type="continuous"><parent link="base"/><child link="strut"/></joint>
        <joint name="weld" type="fixed"><parent link="strut"/><child link="tip"/></joint></robot>"#;
    let msg = urdf_error(massless);
    assert!(
        msg.contains("hinge") && msg.contains("strut") && msg.contains("tip") && msg.contains("massless"),
        "{msg}"
    );

    let negative = r#"<robot name="r"><link name="base"/><link name="a"><inertial><mass value="-1"/>
        <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
        <joint name="j" type="continuous"><parent link="base"/><child link="a"/></joint></robot>"#;
    let msg = urdf_error(negative);
    assert!(msg.contains("'a'") && msg.contains("mass"), "{msg}");

    let msg = urdf_error("<robot name=\"r\"><link name=");
    assert!(msg.contains("bad.urdf"), "{msg}");
}

#[test]
fn a_massless_link_with_massive_children_is_fine() {
    // intermediate frames without mass (as OpenSim's multi-axis joints need) must be accepted
    let ok = format!(
        r#"<robot name="r"><link name="base"/><link name="frame"/><link name="arm">{INERTIAL}</link>
        <joint name="abduction" type="continuous"><parent link="base"/><child link="frame"/><axis xyz="1 0 0"/></joint>
        <joint name="flexion" type="continuous"><parent link="frame"/><child link="arm"/><axis xyz="0 1 0"/></joint></robot>"#
    );
    let tree = KinematicTree::from_urdf_str(&ok, "ok.urdf").unwrap();
    assert_eq!(tree.dof_count(), 2);
}

#[test]
fn a_tree_spec_reads_from_ron() {
    let text = r#"(
        gravity: (0.0, -9.81, 0.0),
        bodies: [(name: "ground"), (name: "arm", mass: 2.0, com: (0.1, 0.0, 0.0),
                 inertia: (0.01, 0.0, 0.0, 0.01, 0.0, 0.01))],
        joints: [(name: "shoulder", parent: "ground", child: "arm",
                  kind: Revolute(axis: (0.0, 0.0, 1.0)), limits: Some((-1.0, 2.0)))],
    )"#;
    let spec: TreeSpec = ron::from_str(text).unwrap();
    let tree = spec.build().unwrap();
    assert_eq!(tree.dof_names(), ["shoulder".to_string()]);
    let bad = text.replace("mass: 2.0", "mas: 2.0");
    assert!(ron::from_str::<TreeSpec>(&bad).is_err());
}

/// The Skeleton contract the inverse relies on: inverse dynamics leaves the kinematics of q in
/// the data (body poses and DOF twists), so the paths need no second kinematics pass.
#[test]
fn inverse_dynamics_leaves_the_kinematics_of_q() {
    let tree = chain();
    let (q, qd, qdd) = motion(0.37);
    let mut a = tree.new_data();
    let mut b = tree.new_data();
    // start b from another pose, so stale poses would show
    tree.kinematics(&[0.9, -0.4, 0.2, 0.05], &mut b);
    tree.kinematics(&q, &mut a);
    let mut tau = [0.0; 4];
    tree.inverse_dynamics(&q, &qd, &qdd, &[0.0; 4], &mut b, &mut tau);
    for (pa, pb) in a.body_poses.iter().zip(&b.body_poses) {
        assert!((pa.translation.vector - pb.translation.vector).norm() < 1e-15);
        assert!(pa.rotation.angle_to(&pb.rotation) < 1e-15);
    }
    for (ta, tb) in a.dof_motions.iter().zip(&b.dof_motions) {
        assert!((ta.angular - tb.angular).norm() < 1e-15 && (ta.linear - tb.linear).norm() < 1e-15);
    }
}
