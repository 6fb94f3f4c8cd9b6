//! Static mode: classic static optimisation with the same models, criteria and load sharing —
//! every sample shared over the bounds of a stationary isometric muscle at u = 0 and 1, the
//! input the stationary activation of the chosen force, at its own sample.

mod common;

use myoinverse::inverse::{solve, InverseOptions, SampleStatus};
use myoinverse::muscle::Musculotendon;
use myoinverse::{Model, Motion};

fn static_options() -> InverseOptions {
    InverseOptions {
        static_mode: true,
        ..Default::default()
    }
}

#[test]
fn every_sample_is_a_stationary_state_that_holds_its_force() {
    let model = Model::from_file(common::synergists::PLANAR_ARM).unwrap();
    let motion = common::synergists::fast_reach(&model);
    let s = solve(&model, &motion, &static_options()).unwrap();
    assert!(s.static_mode);
    assert!(s.status.iter().all(|st| *st == SampleStatus::Ok), "{s}");
    assert!(s.diagnostics.max_residual < 1e-9);
    assert_eq!(
        s.diagnostics.muscle_simulations, 0,
        "no CE/SE simulation in static mode"
    );
    let n = model.muscles.len();
    let mut data = model.skeleton.new_data();
    let mut arms = vec![0.0; 2];
    for j in 0..s.samples() {
        model.skeleton.kinematics(motion.q(j), &mut data);
        assert_eq!(s.input_time[j], s.time[j], "an input belongs to its own sample");
        for (i, muscle) in model.muscles.iter().enumerate() {
            let u = s.input[j * n + i];
            assert!((0.0..=1.0).contains(&u), "sample {j} muscle {i}: input {u}");
            // the states written at row j hold the chosen force at that sample's length
            let state: Vec<f64> = s.states.of_muscle(i).map(|(_, v)| v[j * n + i]).collect();
            let l = muscle.path.evaluate(motion.q(j), &data, &mut arms);
            let f = muscle.dynamics.force(Musculotendon::still(l), &state);
            assert!(
                (f - s.force[j * n + i]).abs() < 1e-6,
                "sample {j} muscle {i}: {f} vs {}",
                s.force[j * n + i]
            );
            assert_eq!(state[0], u, "excitation = input in a stationary state");
        }
    }
}

#[test]
fn on_a_slow_motion_the_dynamic_solution_approaches_the_static_one() {
    // 4 s of 0.25 Hz flexion-extension: slow enough that the muscles' dynamics barely matter
    let model = Model::from_file(common::synergists::PLANAR_ARM).unwrap();
    let motion = Motion::sinusoid(model.dof_names(), &[0.6, 0.9], &[0.2, 0.2], 0.25, 0.01, 4.0).unwrap();
    let st = solve(&model, &motion, &static_options()).unwrap();
    let dy = solve(&model, &motion, &InverseOptions::default()).unwrap();
    let total = |v: &[f64]| v.iter().sum::<f64>();
    let (fs, fd) = (total(&st.force), total(&dy.force));
    println!("summed force: static {fs:.1} N, dynamic {fd:.1} N");
    assert!((fs - fd).abs() < 0.02 * fs, "static {fs} vs dynamic {fd}");
    // but on the fast reach the dynamics change the answer
    let fast = common::synergists::fast_reach(&model);
    let st = solve(&model, &fast, &static_options()).unwrap();
    let dy = solve(&model, &fast, &InverseOptions::default()).unwrap();
    let worst = st
        .force
        .iter()
        .zip(&dy.force)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(worst > 5.0, "the fast reach's forces differ by at most {worst} N");
}
