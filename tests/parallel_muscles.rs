//! Muscles in parallel within a sample (`InverseOptions::parallel_muscles`): the same bits as
//! the sequential solve whatever the number of threads, at the scale it is meant for (138
//! synergists of the planar arm, DAS3 with its constraints), with muscles that fail (faults in
//! the same order), and in static mode.

mod common;

use myoinverse::inverse::{solve, BoundsPolicy, InverseOptions, Solution};
use myoinverse::{Model, Motion};

/// Everything the solution holds but the timings, as text that keeps every bit of every number
/// (Rust's shortest round-trip float formatting).
fn fingerprint(s: &Solution) -> String {
    let table = s.to_table();
    format!(
        "{:?}\n{:?}\n{:?}\n{:?}\n{:?}\n{:?}\n{:?}",
        table.names,
        table.columns,
        s.status,
        s.search_iterations,
        s.diagnostics.faults,
        s.diagnostics.infeasible,
        s.diagnostics.muscle_simulations,
    )
}

/// The solve on a pool of `threads` threads.
fn solve_on(threads: usize, model: &Model, motion: &Motion, options: &InverseOptions) -> Solution {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    pool.install(|| solve(model, motion, options).unwrap())
}

/// The sequential solve's fingerprint against the parallel one's on 1, 2 and 3 threads.
fn assert_same_bits(model: &Model, motion: &Motion, options: InverseOptions, what: &str) -> Solution {
    let sequential = solve(model, motion, &options).unwrap();
    let expected = fingerprint(&sequential);
    let parallel = InverseOptions {
        parallel_muscles: true,
        ..options
    };
    for threads in [1, 2, 3] {
        let got = solve_on(threads, model, motion, &parallel);
        assert!(
            fingerprint(&got) == expected,
            "{what}: the parallel solve on {threads} threads differs from the sequential one"
        );
    }
    sequential
}

#[test]
fn on_138_synergists_every_thread_count_gives_the_sequential_bits() {
    let model = common::synergists::planar_arm_copies(23, 0.004, 7);
    let motion = common::synergists::fast_reach(&model);
    let solution = assert_same_bits(&model, &motion, InverseOptions::default(), "138 muscles");
    // a solve that did something: muscles searched, on and off their bounds
    let searched = solution.search_iterations.iter().filter(|&&k| k > 0).count();
    assert!(searched > 1000, "only {searched} searches");
    let on_bound = (0..solution.force.len())
        .filter(|&k| solution.force[k] == solution.force_lb[k])
        .count();
    assert!(on_bound > 1000, "only {on_bound} muscle-samples on a lower bound");
    assert_same_bits(
        &model,
        &motion,
        InverseOptions {
            static_mode: true,
            ..Default::default()
        },
        "138 muscles, static",
    );
    // the Needed rounds run in order, the other stages as Every's
    assert_same_bits(
        &model,
        &motion,
        InverseOptions {
            bounds: BoundsPolicy::Needed,
            ..Default::default()
        },
        "138 muscles, bounds where needed",
    );
}

#[test]
fn on_das3_with_its_constraints_every_thread_count_gives_the_sequential_bits() {
    let model = myoinverse::shoulder::shoulder().unwrap();
    let motion = myoinverse::shoulder::anteflexion(&model)
        .unwrap()
        .window(None, Some(0.1))
        .unwrap();
    let solution = assert_same_bits(&model, &motion, InverseOptions::default(), "DAS3");
    assert!(
        !solution.constraint_names.is_empty(),
        "DAS3 has its constraint unknowns"
    );
}
