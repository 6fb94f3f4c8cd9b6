//! Constraint elements through the whole inverse: a bar on a hinge, held up by one muscle and
//! resting on a cushion (a point on an ellipsoid). The contact's normal force is an unknown of
//! every sample's programme, written to the solution, and the equation of motion holds with it.

mod common;

use myoinverse::inverse::{solve, InverseOptions, SampleStatus};
use myoinverse::{Model, Motion};

use common::bar::{bar_alone, bar_on_a_cushion};

const G: f64 = 9.81;

#[test]
fn a_contact_force_is_solved_with_the_muscles_at_every_sample() {
    let model = Model::from_ron(&bar_on_a_cushion(""), "bar.ron").unwrap();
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
    let text = bar_alone();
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
