//! Many-synergist planar arms (each muscle copied k times, made by tests/common/synergists.rs):
//! the core must carry many elements sharing a load, most near their lower bound at a low
//! active state, where the CE/SE equation is stiffest. 30, 138 and 276 muscles, a slow motion
//! (10 s of 0.5 Hz flexion-extension at 100 Hz) and a fast one (a minimum-jerk reach in 0.5 s).

mod common;

use common::synergists::{fast_reach, planar_arm_copies, slow_flexion_extension};
use myoinverse::compare::round_trip;
use myoinverse::inverse::{solve, InverseOptions, SampleStatus, Solution};
use myoinverse::{Model, Motion};

/// Every sample feasible, no fault, the torque met to 1e-9 N m.
fn assert_clean(s: &Solution, what: &str) {
    assert!(
        s.diagnostics.faults.is_empty(),
        "{what}: {:?}",
        &s.diagnostics.faults[..1]
    );
    assert!(s.diagnostics.infeasible.is_empty(), "{what}: {s}");
    assert!(s.status.iter().all(|st| *st == SampleStatus::Ok), "{what}: {s}");
    assert!(
        s.diagnostics.max_residual < 1e-9,
        "{what}: {}",
        s.diagnostics.max_residual
    );
    assert!(
        s.input.iter().all(|u| u.is_nan() || (-1e-6..=1.0 + 1e-6).contains(u)),
        "{what}: an input outside [0, 1]"
    );
}

fn solve_clean(model: &Model, motion: &Motion, what: &str) -> Solution {
    let s = solve(model, motion, &InverseOptions::default()).unwrap();
    assert_clean(&s, what);
    s
}

#[test]
fn thirty_synergists_solve_both_motions_and_their_inputs_reproduce_them() {
    let model = planar_arm_copies(5, 0.003, 7);
    assert_eq!(model.muscles.len(), 30);
    let fast = fast_reach(&model);
    let s = solve_clean(&model, &fast, "30 muscles, fast");
    let error = round_trip(&model, &s, &fast).unwrap().max_position_error;
    println!("30 muscles, fast reach: round trip {error:.4} rad");
    assert!(error < 0.05, "round trip {error} rad");
    let slow = slow_flexion_extension(&model);
    let s = solve_clean(&model, &slow, "30 muscles, slow");
    // the synergists share the load: many strictly inside their bounds at once
    let n = model.muscles.len();
    let inside = (1..s.samples())
        .map(|j| {
            (0..n)
                .filter(|&i| {
                    let f = s.at(&s.force, j, i);
                    f > s.at(&s.force_lb, j, i) + 1e-6 && f < s.at(&s.force_ub, j, i) - 1e-6
                })
                .count()
        })
        .max()
        .unwrap();
    assert!(inside >= 10, "at most {inside} muscles strictly inside their bounds");
}

#[test]
fn a_hundred_and_thirty_eight_synergists_solve_both_motions() {
    let model = planar_arm_copies(23, 0.003, 11);
    assert_eq!(model.muscles.len(), 138);
    let fast = fast_reach(&model);
    let s = solve_clean(&model, &fast, "138 muscles, fast");
    let error = round_trip(&model, &s, &fast).unwrap().max_position_error;
    println!("138 muscles, fast reach: round trip {error:.4} rad");
    assert!(error < 0.05, "round trip {error} rad");
    solve_clean(&model, &slow_flexion_extension(&model), "138 muscles, slow");
}

#[test]
fn two_hundred_and_seventy_six_synergists_solve_both_motions() {
    let model = planar_arm_copies(46, 0.003, 13);
    assert_eq!(model.muscles.len(), 276);
    let fast = fast_reach(&model);
    let s = solve_clean(&model, &fast, "276 muscles, fast");
    let error = round_trip(&model, &s, &fast).unwrap().max_position_error;
    println!("276 muscles, fast reach: round trip {error:.4} rad");
    assert!(error < 0.05, "round trip {error} rad");
    solve_clean(&model, &slow_flexion_extension(&model), "276 muscles, slow");
}

/// The slow motion's round trip over its first flexion (1 s): the inputs found reproduce it,
/// better as DT falls (the discrete analogue converges to the continuous model). Over longer
/// spans open-loop inputs drift (measured in docs/validation.md), as any feedforward control
/// of a limb without co-contraction does.
#[test]
fn the_slow_motions_inputs_reproduce_its_flexion_and_converge_with_dt() {
    let model = planar_arm_copies(5, 0.003, 7);
    let mut errors = Vec::new();
    for dt in [0.01, 0.002] {
        let slow = Motion::sinusoid(model.dof_names(), &[0.6, 0.9], &[0.4, 0.5], 0.5, dt, 1.0).unwrap();
        let s = solve_clean(&model, &slow, "30 muscles, one flexion");
        errors.push(round_trip(&model, &s, &slow).unwrap().max_position_error);
    }
    println!("30 muscles, slow flexion: round trip {errors:.4?} rad at DT = 10, 2 ms");
    assert!(errors[0] < 0.1 && errors[1] < 0.01, "{errors:?}");
    assert!(errors[1] < errors[0] / 5.0, "{errors:?}");
}
