//! Constraint elements through the whole inverse: a bar on a hinge, held up by one muscle and
//! resting on a cushion (a point on an ellipsoid). The contact's normal force is an unknown of
//! every sample's programme, written to the solution, and the equation of motion holds with it.

use myoinverse::inverse::{solve, InverseOptions, SampleStatus};
use myoinverse::{Model, Motion};

const G: f64 = 9.81;

/// The bar (2 kg, centre of mass 0.3 m out) horizontal at q = 0; the cushion's top at the bar's
/// point (0.8, 0, 0) with its normal straight up; the muscle from (0, 0, 0.3) above the hinge to
/// the bar's point (0.2, 0, 0).
const MODEL: &str = r#"(
    name: "bar_on_a_cushion",
    skeleton: Tree(
        gravity: (0.0, 0.0, -9.81),
        bodies: [
            (name: "ground"),
            (name: "bar", mass: 2.0, com: (0.3, 0.0, 0.0), inertia: (0.001, 0.0, 0.0, 0.05, 0.0, 0.05)),
        ],
        joints: [(name: "hinge", parent: "ground", child: "bar", kind: Revolute(axis: (0.0, 1.0, 0.0)))],
    ),
    muscles: [
        (
            name: "lifter",
            path: ViaPoints(points: [(body: "ground", position: (0.0, 0.0, 0.3)), (body: "bar", position: (0.2, 0.0, 0.0))]),
            dynamics: WintersStark(
                fmax: 1000.0,
                force_velocity: Tangent(max_shortening_velocity: 1.0),
                series_elastic: Exponential(stretch_at_fmax: 0.02),
            ),
        ),
    ],
    constraints: [
        Contact(
            name: "cushion",
            point: (body: "bar", position: (0.8, 0.0, 0.0)),
            surface: (body: "ground", xyz: (0.8, 0.0, -0.1), radii: (0.3, 0.2, 0.1)),
        ),
    ],
)"#;

#[test]
fn a_contact_force_is_solved_with_the_muscles_at_every_sample() {
    let model = Model::from_ron(MODEL, "bar.ron").unwrap();
    // held still: inverse dynamics gives the gravity torque at every sample
    let motion = Motion::minimum_jerk(model.dof_names(), &[0.0], &[0.0], 0.1, 0.2, 0.01, 0.3).unwrap();
    let s = solve(&model, &motion, &InverseOptions::default()).unwrap();
    assert!(s.status.iter().all(|st| *st == SampleStatus::Ok), "{s}");
    assert_eq!(s.constraint_names, ["cushion.normal"]);
    // statics about the hinge (y up the page, positive q lowers the bar: q about +y turns x to
    // -z): gravity's torque is M g 0.3; the cushion's normal force lambda at 0.8 m and the
    // muscle's pull with moment arm r both hold it. The contact is cheap (weight 1e-6 against
    // the muscle's squared force), so the muscle sits on its lower bound and the cushion takes
    // the rest: lambda = (M g 0.3 - r F_lb) / 0.8.
    let (a, b) = (
        nalgebra::Vector3::<f64>::new(0.0, 0.0, 0.3),
        nalgebra::Vector3::<f64>::new(0.2, 0.0, 0.0),
    );
    let pull = (a - b).normalize();
    let r = b.cross(&pull).y.abs();
    let gravity = 2.0 * G * 0.3;
    for j in 0..s.samples() {
        let f = s.force[j];
        assert_eq!(f, s.force_lb[j], "sample {j}: the muscle on its lower bound");
        let lambda = s.constraint_force[j];
        let expected = (gravity - r * f) / 0.8;
        assert!(
            (lambda - expected).abs() < 1e-9 * gravity,
            "sample {j}: {lambda} vs {expected}"
        );
        assert!(lambda > 0.0);
        // the residual counts the contact's torque: the equation of motion holds with it
        assert!(s.residual[j].abs() < 1e-9, "sample {j}: residual {}", s.residual[j]);
    }
    let table = s.to_table();
    assert_eq!(table.column("cushion.normal.force").unwrap(), &s.constraint_force[..]);
}

#[test]
fn without_the_cushion_the_muscle_carries_the_bar_alone() {
    let text = MODEL.replace(
        "    constraints: [\n        Contact(\n            name: \"cushion\",\n            point: (body: \"bar\", position: (0.8, 0.0, 0.0)),\n            surface: (body: \"ground\", xyz: (0.8, 0.0, -0.1), radii: (0.3, 0.2, 0.1)),\n        ),\n    ],\n",
        "",
    );
    assert_ne!(text, MODEL);
    let model = Model::from_ron(&text, "bar.ron").unwrap();
    let motion = Motion::minimum_jerk(model.dof_names(), &[0.0], &[0.0], 0.1, 0.2, 0.01, 0.3).unwrap();
    let s = solve(&model, &motion, &InverseOptions::default()).unwrap();
    let (a, b) = (
        nalgebra::Vector3::<f64>::new(0.0, 0.0, 0.3),
        nalgebra::Vector3::<f64>::new(0.2, 0.0, 0.0),
    );
    let r = b.cross(&(a - b).normalize()).y.abs();
    assert!(s.constraint_names.is_empty());
    assert!((s.force[0] - 2.0 * G * 0.3 / r).abs() < 1e-6, "{}", s.force[0]);
}
