//! Property tests of the numerical core (few cases each, fast): the discrete Winters-Stark
//! step and its inverse, the dynamic bounds, load sharing on random small problems, and moment
//! arms against finite differences of the path lengths on every bundled model.

use myoinverse::criterion::{CriterionSpec, MuscleTerms};
use myoinverse::load_sharing::{LoadSharing, LoadSharingSettings, MomentArms, SharingStatus};
use myoinverse::muscle::{Interval, MuscleDynamics};
use myoinverse::Model;
use proptest::prelude::*;
use proptest::test_runner::{FileFailurePersistence, RngAlgorithm, TestRng};

/// The paper's anteflexor (Happee 1994, Table 2) as the model holds it.
fn paper_muscle() -> (Model, usize) {
    (Model::happee1994_arm(), 0)
}

/// An admissible history [E, A, l_ce] in the layout's order: excitation `e`, active state `a`
/// (A_min up to 1), the contractile length stationary at `a` and musculotendon length `l` (m).
fn history(m: &dyn MuscleDynamics, e: f64, a: f64, l: f64) -> Vec<f64> {
    let layout = m.layout();
    let mut h = vec![0.0; layout.len()];
    m.stationary_state(a, l, &mut h);
    h[layout.index("excitation").unwrap()] = e;
    h
}

proptest! {
    // failures are printed with their input, not written next to the tests
    #![proptest_config(ProptestConfig { cases: 24, failure_persistence: Some(Box::new(FileFailurePersistence::Off)), ..ProptestConfig::default() })]

    /// discrete_step then dynamic_bounds + invert returns the input (1e-6) and the states (1e-9);
    /// the bounds contain the force of the input.
    #[test]
    fn the_inverse_of_a_discrete_step_returns_its_input_and_states(
        e in 0.0..1.0f64,
        a in 0.005..1.0f64,
        u in 0.02..0.98f64,
        dl in -0.004..0.004f64,
        dt in prop::sample::select(vec![0.001, 0.005, 0.01]),
    ) {
        let (model, i) = paper_muscle();
        let m = model.muscles[i].dynamics.as_ref();
        let h = history(m, e, a, 0.3);
        let interval = Interval { history: &h, lengths: [0.3, 0.3 + dl], dt };
        let mut work = m.new_work();
        let (mut next, mut inverse) = (vec![0.0; h.len()], vec![0.0; h.len()]);
        let force = m.discrete_step(&interval, u, &mut work, &mut next).unwrap();
        let bounds = m.dynamic_bounds(&interval, &mut work).unwrap();
        prop_assert!(bounds.lower <= force + 1e-9 && force <= bounds.upper + 1e-9, "{force} not in {bounds:?}");
        let step = m.invert(&interval, &bounds, force, &mut work, &mut inverse).unwrap();
        prop_assert!((step.input - u).abs() < 1e-6, "input {} for {u}", step.input);
        // E_{i-2} follows from A_{i-1} by the activation equation solved for E, which
        // multiplies A's error by about T_act / DT (+1): 1e-9 on A and l_ce, 1e-9 (1 + T_act / DT)
        // on E (T_act = 10 ms)
        let e_index = m.layout().index("excitation").unwrap();
        for (k, (x, y)) in inverse.iter().zip(&next).enumerate() {
            let tolerance = if k == e_index { 1e-9 * (1.0 + 0.010 / dt) } else { 1e-9 };
            prop_assert!((x - y).abs() < tolerance, "state {k}: {x} vs {y} (DT {dt} s)");
        }
    }

    /// The bounds are the forces of u = 0 and u = 1 and contain the force of any input.
    #[test]
    fn the_bounds_contain_the_force_of_any_admissible_input(
        e in 0.0..1.0f64,
        a in 0.005..1.0f64,
        u in 0.0..=1.0f64,
        dl in -0.004..0.004f64,
    ) {
        let (model, i) = paper_muscle();
        let m = model.muscles[i].dynamics.as_ref();
        let h = history(m, e, a, 0.3);
        let interval = Interval { history: &h, lengths: [0.3, 0.3 + dl], dt: 0.01 };
        let mut work = m.new_work();
        let mut next = vec![0.0; h.len()];
        let bounds = m.dynamic_bounds(&interval, &mut work).unwrap();
        let force = m.discrete_step(&interval, u, &mut work, &mut next).unwrap();
        prop_assert!(bounds.lower <= bounds.upper);
        prop_assert!(bounds.lower - 1e-9 <= force && force <= bounds.upper + 1e-9, "u {u}: {force} not in {bounds:?}");
    }

    /// Whenever the torque is reachable (it is R F* for some F* in the box), load sharing
    /// returns forces inside their bounds that deliver it.
    #[test]
    fn load_sharing_delivers_a_reachable_torque_within_the_bounds(
        dofs in 1usize..=2,
        problem in prop::collection::vec((-0.06..0.06f64, -0.06..0.06f64, 0.0..200.0f64, 1.0..2000.0f64, 0.0..=1.0f64), 2..=5),
    ) {
        let n = problem.len();
        let names: Vec<String> = (0..n).map(|i| format!("m{i}")).collect();
        let dof_names: Vec<String> = (0..dofs).map(|k| format!("q{k}")).collect();
        let criterion = CriterionSpec::parse("power(p: 2.0)").unwrap().build(&names, &dof_names).unwrap();
        let all: Vec<usize> = (0..dofs).collect();
        let spans = vec![&all[..]; n];
        let mut arms = MomentArms::with_pattern(dofs, &spans);
        let mut torque = vec![0.0; dofs];
        let mut terms = Vec::with_capacity(n);
        for (i, &(r0, r1, lower, width, s)) in problem.iter().enumerate() {
            let r = [r0, r1];
            arms.set_column(i, &r[..dofs]);
            let chosen = lower + s * width;
            for k in 0..dofs {
                torque[k] += r[k] * chosen;
            }
            terms.push(MuscleTerms::stationary(2500.0, None, None, lower, lower + width));
        }
        let mut sharing = LoadSharing::new(&arms, criterion.as_ref(), LoadSharingSettings::default()).unwrap();
        let (mut forces, mut reserves) = (vec![0.0; n], vec![0.0; dofs]);
        let out = sharing.solve(&arms, &torque, &terms, criterion.as_ref(), &mut forces, &mut reserves).unwrap();
        prop_assert!(
            out.status == SharingStatus::Solved || matches!(out.status, SharingStatus::Inaccurate(_)),
            "{:?}", out.status
        );
        prop_assert!(out.status == SharingStatus::Solved, "a reachable torque: {:?}", out.status);
        for (f, t) in forces.iter().zip(&terms) {
            prop_assert!(*f >= t.lower - 1e-9 && *f <= t.upper + 1e-9, "{f} outside [{}, {}]", t.lower, t.upper);
        }
        for k in 0..dofs {
            let delivered: f64 = problem.iter().zip(&forces).map(|(p, f)| [p.0, p.1][k] * f).sum();
            let scale = 1.0 + torque[k].abs();
            prop_assert!((delivered - torque[k]).abs() < 1e-6 * scale, "DOF {k}: {delivered} for {}", torque[k]);
        }
    }
}

/// Moment arms equal -dl/dq by central differences at random poses of `model`.
fn moment_arms_match_length_differences(model: &Model, ranges: &[(f64, f64)], seed: u64) {
    let n = model.dof_names().len();
    assert_eq!(ranges.len(), n);
    let mut rng = TestRng::from_seed(RngAlgorithm::ChaCha, &[seed as u8; 32]);
    let mut uniform = |lo: f64, hi: f64| lo + (hi - lo) * (rng.next_u64() as f64 / u64::MAX as f64);
    let mut data = model.skeleton.new_data();
    let (mut r, mut scratch) = (vec![0.0; n], vec![0.0; n]);
    let h = 1e-6;
    for _ in 0..16 {
        let q: Vec<f64> = ranges.iter().map(|&(lo, hi)| uniform(lo, hi)).collect();
        for muscle in &model.muscles {
            model.skeleton.kinematics(&q, &mut data);
            muscle.path.evaluate(&q, &data, &mut r);
            for k in 0..n {
                let mut length = |dq: f64| {
                    let mut p = q.clone();
                    p[k] += dq;
                    model.skeleton.kinematics(&p, &mut data);
                    muscle.path.evaluate(&p, &data, &mut scratch)
                };
                let slope = (length(h) - length(-h)) / (2.0 * h);
                assert!(
                    (r[k] + slope).abs() < 1e-6,
                    "{} `{}` at q = {q:?}: moment arm {} about DOF {k}, -dl/dq {}",
                    model.name,
                    muscle.name,
                    r[k],
                    -slope
                );
            }
        }
    }
}

#[test]
fn moment_arms_are_minus_the_length_derivative_on_every_bundled_model() {
    let arm = Model::happee1994_arm();
    moment_arms_match_length_differences(&arm, &[(-1.0, 2.0)], 1);
    let planar = Model::from_file("models/planar_arm/planar_arm.ron").unwrap();
    moment_arms_match_length_differences(&planar, &[(-0.5, 1.5), (0.05, 2.2)], 2);
    let four = Model::from_file("models/four_synergists.ron").unwrap();
    let ranges = vec![(-1.0, 1.0); four.dof_names().len()];
    moment_arms_match_length_differences(&four, &ranges, 3);
}
