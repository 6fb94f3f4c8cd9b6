//! The checks of a solution against its data: the round trip compares at the motion's own
//! times (also non-uniform ones), a ratio or RMS that does not exist is an error, not NaN, and
//! a simulation that fails part-way keeps what it reached when asked (as the round trip asks).

mod common;

use myoinverse::compare::{force_ratios, input_rms, round_trip};
use myoinverse::forward::{simulate, SimulationOptions};
use myoinverse::inverse::{solve, InverseOptions};
use myoinverse::{Model, Motion};

/// The rows `keep` of `motion`.
fn rows(motion: &Motion, keep: &[usize]) -> Motion {
    let n = motion.dofs();
    let pick = |v: &[f64]| keep.iter().flat_map(|&j| v[j * n..(j + 1) * n].to_vec()).collect();
    Motion {
        dof_names: motion.dof_names.clone(),
        time: keep.iter().map(|&j| motion.time[j]).collect(),
        position: pick(&motion.position),
        velocity: pick(&motion.velocity),
        acceleration: pick(&motion.acceleration),
        external: pick(&motion.external),
    }
}

#[test]
fn the_round_trip_compares_a_non_uniform_motion_at_its_own_times() {
    let model = Model::happee1994_arm();
    let fine = common::demo_movement(&model, 0.001).motion;
    let solution = solve(&model, &fine, &InverseOptions::default()).unwrap();
    let uniform = round_trip(&model, &solution, &fine).unwrap().max_position_error;
    // the same movement at uneven times: 1 ms steps, then 7 ms, then 23 ms (the mean interval
    // and the row indices no longer give the times)
    let mut keep: Vec<usize> = (0..20).collect();
    keep.extend((20..300).step_by(7));
    keep.extend((300..fine.samples()).step_by(23));
    let uneven = rows(&fine, &keep);
    let trip = round_trip(&model, &solution, &uneven).unwrap();
    assert!(uniform < 1e-3, "uniform round trip {uniform} rad");
    // the uneven samples are a subset of the fine ones: no larger an error (the grid differs)
    assert!(
        trip.max_position_error <= uniform + 1e-5,
        "uneven {} rad against uniform {uniform} rad",
        trip.max_position_error
    );
    assert!(trip.max_position_error > 0.0);
}

#[test]
fn ratios_and_rms_that_do_not_exist_are_errors() {
    let model = Model::happee1994_arm();
    let sim = common::demo_movement(&model, 0.01);
    let solution = solve(&model, &sim.motion, &InverseOptions::default()).unwrap();
    // a reference of the wrong size (the old code indexed past it or paired the wrong rows)
    let e = force_ratios(&solution, &sim.force[..sim.force.len() - 2])
        .unwrap_err()
        .to_string();
    assert!(e.contains("reference forces for"), "{e}");
    // a reference that is nowhere positive: the ratio would be NaN or infinite
    let zero = vec![0.0; sim.force.len()];
    let e = force_ratios(&solution, &zero).unwrap_err().to_string();
    assert!(
        e.contains("anteflexor") && e.contains("expected positive forces"),
        "{e}"
    );
    let ratios = force_ratios(&solution, &sim.force).unwrap();
    assert!(ratios.iter().all(|(s, p)| s.is_finite() && p.is_finite()));
    // three samples: the input lag is three, so no input is determined and there is no RMS
    let short = rows(&sim.motion, &[0, 1, 2]);
    let s = solve(&model, &short, &InverseOptions::default()).unwrap();
    assert!(s.input.iter().all(|u| u.is_nan()));
    let inputs = common::triphasic_inputs(&model);
    let e = input_rms(&s, &inputs).unwrap_err().to_string();
    assert!(e.contains("no determined input"), "{e}");
}

/// A simulation whose integration fails part-way (here: an interval needing more steps than
/// allowed, where the triphasic inputs' first block sets in) is an error by default; with
/// `keep_partial` it returns the samples reached, every series as long as its time, and says
/// why it stopped, so a round trip that diverges late still reports its errors up to there.
#[test]
fn a_simulation_that_fails_part_way_keeps_its_samples_when_asked() {
    let model = Model::happee1994_arm();
    let inputs = common::triphasic_inputs(&model);
    let mut options = SimulationOptions::new(1, 0.01, 0.7);
    let full = simulate(&model, &inputs, &options).unwrap();
    options.tolerances.max_steps = 12;
    let message = simulate(&model, &inputs, &options).unwrap_err().to_string();
    options.keep_partial = true;
    let part = simulate(&model, &inputs, &options).unwrap();
    let reached = part.motion.time.len();
    let (n, total) = (model.muscles.len(), full.motion.time.len());
    println!("stopped after {reached} of {total} samples: {message}");
    assert!(reached > 1 && reached < total, "{reached} of {total}");
    assert_eq!(part.stopped.as_deref(), Some(message.as_str()));
    assert!(full.stopped.is_none());
    assert_eq!(
        (part.motion.position.len(), part.motion.external.len()),
        (reached, reached)
    );
    assert_eq!((part.force.len(), part.input.len()), (reached * n, reached * n));
    assert!(part.states.values.iter().all(|v| v.len() == reached * n));
    // the samples reached are the full simulation's (the same steps up to the failure)
    assert_eq!(part.motion.position[..], full.motion.position[..reached]);
}

/// The muscles alone along a movement the whole model made: driven by the inputs that made
/// it, from the states it started in, they give the simulation's own forces (the skeleton
/// prescribed by the quintic Hermite interpolant of its samples, so to about 1e-7 N, not to
/// the bit). On the arm and on the planar arm's 6 muscles over 2 DOFs.
#[test]
fn the_muscles_along_a_simulated_movement_give_its_own_forces() {
    use myoinverse::forward::{simulate_muscles_along, Inputs};
    let planar = Model::from_file("models/planar_arm/planar_arm.ron").unwrap();
    let arm = Model::happee1994_arm();
    let planar_inputs = {
        // each muscle its own burst, so the forces differ from muscle to muscle
        let n = planar.muscles.len();
        let time = vec![0.0, 0.1, 0.2, 0.35, 0.5];
        let values = (0..time.len())
            .flat_map(|j| (0..n).map(move |i| [0.02, 0.4, 0.1, 0.3, 0.05][j] * (1.0 + i as f64) / n as f64))
            .collect();
        Inputs {
            muscle_names: planar.muscle_names(),
            time,
            values,
        }
    };
    for (model, inputs) in [(&arm, common::triphasic_inputs(&arm)), (&planar, planar_inputs)] {
        let sim = simulate(
            model,
            &inputs,
            &SimulationOptions::new(model.dof_names().len(), 0.002, 0.5),
        )
        .unwrap();
        let first: Vec<f64> = (0..model.muscles.len())
            .flat_map(|i| sim.states.of_muscle(i).map(move |(_, v)| v[i]))
            .collect();
        let along = simulate_muscles_along(model, &inputs, &sim.motion, Some(&first), Default::default()).unwrap();
        let peak = sim.force.iter().fold(0.0f64, |a, f| a.max(f.abs()));
        let worst = along
            .force
            .iter()
            .zip(&sim.force)
            .fold(0.0f64, |a, (x, y)| a.max((x - y).abs()));
        println!(
            "{} muscles: worst {worst:.2e} N of a peak {peak:.1} N",
            model.muscles.len()
        );
        assert!(peak > 10.0 && worst < 1e-6 * peak, "worst {worst} N, peak {peak} N");
    }
}

/// The muscle round trip on the paper's arm: the inputs found reproduce the torque along the
/// motion without a bias (the error is timing within a sample, zero-mean over the movement, so
/// the skeleton's double integral of it stays small: the round trip's 0.024 rad), the error
/// falls with the sample interval, and inputs 10 % off show as a bias (the check can fail).
#[test]
fn the_muscle_round_trip_reproduces_the_arms_torque_and_sees_inputs_off_by_ten_percent() {
    use myoinverse::compare::muscle_round_trip;
    let model = Model::happee1994_arm();
    let trip_at = |dt: f64, scale: f64| {
        let motion = common::demo_movement(&model, dt).motion;
        let mut solution = solve(&model, &motion, &InverseOptions::default()).unwrap();
        solution.input.iter_mut().for_each(|u| *u *= scale);
        let trip = muscle_round_trip(&model, &solution, &motion).unwrap();
        assert!(
            trip.samples + 3 >= motion.samples(),
            "{} samples compared",
            trip.samples
        );
        assert!(trip.torque_max[0] >= trip.torque_rms[0] && trip.force_rms.iter().all(|f| f.is_finite()));
        let scale = trip.muscle_torque_rms[0];
        (trip.torque_rms[0] / scale, trip.torque_mean[0] / scale)
    };
    // a motion that is not the one solved is an error, not a comparison of other samples
    let motion = common::demo_movement(&model, 0.01).motion;
    let solution = solve(&model, &motion, &InverseOptions::default()).unwrap();
    let shorter = motion.window(None, Some(0.5)).unwrap();
    let e = muscle_round_trip(&model, &solution, &shorter).unwrap_err().to_string();
    assert!(e.contains("samples"), "{e}");
    let (rms10, bias10) = trip_at(0.01, 1.0);
    let (rms2, bias2) = trip_at(0.002, 1.0);
    let (_, bias_off) = trip_at(0.01, 0.9);
    println!(
        "torque error / muscle torque, RMS and mean: DT 10 ms {rms10:.2e}, {bias10:+.2e}; 2 ms {rms2:.2e}, {bias2:+.2e}; inputs 10 % low {bias_off:+.2e}"
    );
    assert!(bias10.abs() < 1e-3 && bias2.abs() < 1e-3, "bias {bias10}, {bias2}");
    assert!(
        rms10 < 0.15 && rms2 < 0.5 * rms10,
        "RMS {rms10} at 10 ms, {rms2} at 2 ms"
    );
    assert!(
        bias_off.abs() > 10.0 * bias10.abs(),
        "inputs 10 % low: bias {bias_off} against {bias10}"
    );
}
