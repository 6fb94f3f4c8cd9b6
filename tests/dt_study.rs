//! The time-step study in brief (the full table: `cargo run --release --example
//! 03_time_step_study`): on the demo movement, simulated at 0.5 ms and resampled, the inverse
//! works at every DT from 0.5 to 20 ms, its inputs are most precise at a few ms and worse at
//! 20 ms, and the one-stage inversion gives the same inputs as the three-stage one. Then, as a
//! user who samples at 50 Hz to 4 kHz would test it (example 08): movements forward-simulated
//! at DT and solved at the same DT, with both discrete analogues of the activation dynamics.

use std::path::Path;

use myoinverse::compare::input_rms;
use myoinverse::forward::{simulate, Inputs, SimulationOptions};
use myoinverse::inverse::Solution;
use myoinverse::inverse::{solve, InverseOptions, Inversion};
use myoinverse::io::Table;
use myoinverse::muscle::DiscreteAnalogue;
use myoinverse::Model;

const SMALL_TO_LARGE: [f64; 7] = [0.25e-3, 0.5e-3, 1e-3, 2e-3, 5e-3, 10e-3, 20e-3];

/// Inputs of the bundled arm's two muscles from nodes (time s, anteflexor, retroflexor), linear
/// between them.
fn nodes(model: &Model, rows: &[(f64, f64, f64)]) -> Inputs {
    Inputs {
        muscle_names: model.muscle_names(),
        time: rows.iter().map(|r| r.0).collect(),
        values: rows.iter().flat_map(|r| [r.1, r.2]).collect(),
    }
}

/// A fast anteflexion and its brake, bursts as a dynamic optimisation makes them.
fn bursts(model: &Model) -> Inputs {
    nodes(
        model,
        &[
            (0.0, 0.0, 0.0),
            (0.10, 0.0, 0.0),
            (0.11, 0.85, 0.0),
            (0.14, 0.7, 0.0),
            (0.18, 0.35, 0.0),
            (0.20, 0.0, 0.0),
            (0.22, 0.0, 0.55),
            (0.25, 0.0, 0.8),
            (0.29, 0.0, 0.3),
            (0.32, 0.0, 0.0),
            (0.34, 0.1, 0.0),
            (0.40, 0.0, 0.0),
        ],
    )
}

/// A retroflexion and its brake.
fn reverse(model: &Model) -> Inputs {
    nodes(
        model,
        &[
            (0.0, 0.0, 0.0),
            (0.10, 0.0, 0.0),
            (0.12, 0.0, 0.7),
            (0.17, 0.0, 0.4),
            (0.21, 0.0, 0.0),
            (0.23, 0.6, 0.0),
            (0.28, 0.3, 0.0),
            (0.31, 0.0, 0.0),
        ],
    )
}

/// The agonist at `level` for 50 ms from 0.1 s, then an antagonist brake.
fn effort(model: &Model, level: f64) -> Inputs {
    nodes(
        model,
        &[
            (0.0, 0.0, 0.0),
            (0.10, 0.0, 0.0),
            (0.101, level, 0.0),
            (0.15, level, 0.0),
            (0.151, 0.0, 0.0),
            (0.17, 0.0, 0.6),
            (0.22, 0.0, 0.6),
            (0.26, 0.0, 0.0),
        ],
    )
}

/// The movement of `inputs` simulated at `dt` and solved at the same DT with `model`.
fn simulated_and_solved(model: &Model, inputs: &Inputs, dt: f64, duration: f64) -> Solution {
    let motion = simulate(model, inputs, &SimulationOptions::new(1, dt, duration))
        .unwrap()
        .motion;
    solve(model, &motion, &InverseOptions::default()).unwrap()
}

/// Input times (s) of the spikes: inputs more than 0.15 above or below both neighbours where
/// the input used is not.
fn spikes(solution: &Solution, used: &Inputs) -> Vec<f64> {
    let n = solution.muscle_names.len();
    let mut u = vec![0.0; n];
    let refs: Vec<Vec<f64>> = solution
        .input_time
        .iter()
        .map(|&t| {
            used.at(t, &mut u);
            u.clone()
        })
        .collect();
    let stands_out = |x: f64, l: f64, r: f64| (x - l).abs() > 0.15 && (x - r).abs() > 0.15 && (x - l) * (x - r) > 0.0;
    let mut found = Vec::new();
    for k in 1..solution.samples().saturating_sub(1) {
        for i in 0..n {
            let at = |k: usize| solution.input[k * n + i];
            if at(k - 1).is_finite()
                && at(k + 1).is_finite()
                && stands_out(at(k), at(k - 1), at(k + 1))
                && !stands_out(refs[k][i], refs[k - 1][i], refs[k + 1][i])
            {
                found.push(solution.input_time[k]);
            }
        }
    }
    found
}

#[test]
fn input_precision_against_the_time_step_and_the_one_stage_inversion() {
    let model = Model::happee1994_arm();
    let table = Table::read(Path::new("models/happee1994_arm.reference_inputs.csv")).unwrap();
    let reference = Inputs::from_table(&table, &model.muscle_names()).unwrap();
    let fine = simulate(&model, &reference, &SimulationOptions::new(1, 0.5e-3, 0.7))
        .unwrap()
        .motion;
    let mut rms = Vec::new();
    for dt in [0.5e-3, 2e-3, 10e-3, 20e-3] {
        let three = solve(
            &model,
            &fine,
            &InverseOptions {
                dt: Some(dt),
                ..Default::default()
            },
        )
        .unwrap();
        let options = InverseOptions {
            dt: Some(dt),
            inversion: Inversion::OneStage,
            ..Default::default()
        };
        let one = solve(&model, &fine, &options).unwrap();
        assert!(
            three.diagnostics.infeasible.is_empty() && one.diagnostics.infeasible.is_empty(),
            "DT = {dt}"
        );
        let n = three.muscle_names.len();
        // every input is determined except those of the last three samples
        let undetermined = three.input.iter().filter(|u| !u.is_finite()).count();
        assert_eq!(undetermined, 3 * n, "DT = {dt}");
        for (a, b) in three.input.iter().zip(&one.input).filter(|(a, _)| a.is_finite()) {
            // the three-stage search stops at 1e-10 in A, which DT-differencing amplifies to
            // ~1e-6 in u at 0.5 ms; the one-stage search stops at 1e-10 in u
            assert!((a - b).abs() < 2e-5, "DT = {dt}: three-stage {a}, one-stage {b}");
        }
        rms.push(input_rms(&three, &reference).unwrap());
    }
    // 0.5, 2, 10, 20 ms: measured 0.0120, 0.0106, 0.0256, 0.0833 with the paper's discrete analogue
    assert!(rms[1] < rms[2] && rms[2] < rms[3], "RMS {rms:?}");
    assert!(rms[2] < 0.03, "RMS at 10 ms {}", rms[2]);
    assert!(rms[0] < 0.02, "RMS at 0.5 ms {}", rms[0]);
}

#[test]
fn movements_made_at_every_dt_solve_at_that_dt_without_infeasibility_or_spikes() {
    for analogue in [DiscreteAnalogue::Paper, DiscreteAnalogue::Switching] {
        let model = Model::load_with_discrete("happee1994_arm", analogue).unwrap();
        for (label, inputs) in [("bursts", bursts(&model)), ("reverse", reverse(&model))] {
            let label = format!("{label} ({})", analogue.name());
            let mut rms = Vec::new();
            for dt in SMALL_TO_LARGE {
                let solution = simulated_and_solved(&model, &inputs, dt, 0.5);
                assert!(
                    solution.diagnostics.infeasible.is_empty(),
                    "{label}, DT = {dt}: {} infeasible samples",
                    solution.diagnostics.infeasible.len()
                );
                let found = spikes(&solution, &inputs);
                assert!(found.is_empty(), "{label}, DT = {dt}: spikes at {found:?}");
                rms.push(input_rms(&solution, &inputs).unwrap());
            }
            // the criterion recovers these inputs: the RMS falls with DT from 10 ms to 0.5 ms and
            // stays at that floor at 0.25 ms (bursts, switching: 0.0002, 0.0004, 0.0007, 0.0022,
            // 0.0073, 0.0177, 0.0593; reverse, paper: 0.0003 at 0.25 ms, 0.0002 at 0.5 ms)
            for k in 1..5 {
                assert!(rms[k] < rms[k + 1], "{label}: RMS {rms:?} does not fall with DT");
            }
            assert!(rms[0] < 5e-4 && rms[2] < 2e-3, "{label}: RMS {rms:?}");
        }
    }
}

/// On the demo's movement simulated at DT, the paper's analogue spikes at 0.5 and 1 ms where a
/// muscle's E crosses its A; the switching one does not from 0.5 to 20 ms, and its inputs are
/// at least as precise. (At 0.25 ms both still spike three times: the CE/SE stage's held
/// active state, docs/validation.md.)
#[test]
fn the_switching_analogue_removes_the_papers_spikes_at_half_and_one_millisecond() {
    let paper = Model::load_with_discrete("happee1994_arm", DiscreteAnalogue::Paper).unwrap();
    let switching = Model::load_with_discrete("happee1994_arm", DiscreteAnalogue::Switching).unwrap();
    let table = Table::read(Path::new("models/happee1994_arm.reference_inputs.csv")).unwrap();
    let reference = Inputs::from_table(&table, &paper.muscle_names()).unwrap();
    for dt in &SMALL_TO_LARGE[1..] {
        let old = simulated_and_solved(&paper, &reference, *dt, 0.7);
        let new = simulated_and_solved(&switching, &reference, *dt, 0.7);
        assert!(new.diagnostics.infeasible.is_empty(), "DT = {dt}");
        let found = spikes(&new, &reference);
        assert!(found.is_empty(), "DT = {dt}: spikes at {found:?}");
        if *dt <= 1e-3 {
            assert!(
                !spikes(&old, &reference).is_empty(),
                "DT = {dt}: the paper's analogue no longer spikes"
            );
        }
        let (rms_old, rms_new) = (
            input_rms(&old, &reference).unwrap(),
            input_rms(&new, &reference).unwrap(),
        );
        assert!(
            rms_new <= rms_old,
            "DT = {dt}: RMS {rms_new} against the paper's {rms_old}"
        );
    }
}

/// Maximal effort: during a fast force rise the inverse's input carries a small positive bias
/// (cause open: not BOUND_SNAP, not the CE/SE tolerance, not the active-state stage; see
/// docs/validation.md). At u = 1 that bias is beyond the bound: samples of the 50 ms at u = 1
/// are declared infeasible at DT <= 5 ms. At u = 0.9 it shows as an overshoot that shrinks with
/// DT.
#[test]
fn maximal_effort_the_inputs_bias_is_small_and_shrinks_with_dt_and_never_cascades() {
    let model = Model::load_with_discrete("happee1994_arm", DiscreteAnalogue::Switching).unwrap();
    let near = effort(&model, 0.9);
    let mut overshoot = Vec::new();
    for dt in [0.25e-3, 1e-3, 5e-3] {
        let solution = simulated_and_solved(&model, &near, dt, 0.4);
        assert!(solution.diagnostics.infeasible.is_empty(), "u = 0.9, DT = {dt}");
        let n = solution.muscle_names.len();
        let largest = (0..solution.samples())
            .filter(|&k| (0.102..0.15).contains(&solution.input_time[k]))
            .map(|k| solution.input[k * n])
            .fold(f64::NEG_INFINITY, f64::max);
        overshoot.push(largest - 0.9);
    }
    // measured 9e-5, 1.1e-3, (5 ms) larger
    assert!(overshoot[0] > 0.0 && overshoot[0] < 3e-4, "overshoot {overshoot:?}");
    assert!(
        overshoot[1] > overshoot[0] && overshoot[1] < 2e-3,
        "overshoot {overshoot:?}"
    );
    // at u = 1: feasible at 10 ms; at 0.5 ms the infeasible samples stay inside the maximal
    // effort, and after it the inverse is back on the continuous trajectory (no cascade), with
    // either analogue (the paper's misses the retroflexor's E = A switch near 0.237 s by 0.025)
    for (analogue, tolerance) in [(DiscreteAnalogue::Paper, 0.04), (DiscreteAnalogue::Switching, 0.02)] {
        let model = Model::load_with_discrete("happee1994_arm", analogue).unwrap();
        let maximal = effort(&model, 1.0);
        let coarse = simulated_and_solved(&model, &maximal, 10e-3, 0.4);
        assert!(coarse.diagnostics.infeasible.is_empty(), "{analogue:?}: u = 1 at 10 ms");
        let fine = simulated_and_solved(&model, &maximal, 0.5e-3, 0.4);
        assert!(
            !fine.diagnostics.infeasible.is_empty(),
            "{analogue:?}: maximal effort now feasible at 0.5 ms"
        );
        for (_, t, _) in &fine.diagnostics.infeasible {
            assert!(
                (0.1..=0.16).contains(t),
                "{analogue:?}: an infeasible sample at {t} s, outside the maximal effort"
            );
        }
        let n = fine.muscle_names.len();
        let mut used = vec![0.0; n];
        for k in 0..fine.samples() {
            let u = &fine.input[k * n..(k + 1) * n];
            if fine.input_time[k] > 0.2 && u[0].is_finite() {
                maximal.at(fine.input_time[k], &mut used);
                for i in 0..n {
                    assert!(
                        (u[i] - used[i]).abs() < tolerance,
                        "{analogue:?}, t = {}: input {} against {} after the maximal effort",
                        fine.input_time[k],
                        u[i],
                        used[i]
                    );
                }
            }
        }
    }
}
