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
use myoinverse::muscle::{DiscreteAnalogue, ANALOGUES};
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
    for analogue in ANALOGUES {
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
    // every analogue (the paper's and the path one, with the paper's active-state stage, miss the
    // retroflexor's E = A switch near 0.237 s by 0.025)
    for (analogue, tolerance) in [
        (DiscreteAnalogue::Paper, 0.04),
        (DiscreteAnalogue::Switching, 0.02),
        (DiscreteAnalogue::Path, 0.04),
    ] {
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

// ---------------------------------------------------------------------------------------------
// The maximal-effort diagnosis, on one muscle held isometric (no skeleton, no length
// interpolation): where the inverse's input bias comes from, and why the closed-form analogue
// exact for an input held over each interval is no cure. docs/validation.md, "Maximal effort:
// the diagnosis".
// ---------------------------------------------------------------------------------------------

mod one_muscle {
    use myoinverse::integrate::{KuttaMerson, Tolerances};
    use myoinverse::muscle::{ActivationDynamics, Interval, MuscleDynamics, Musculotendon};

    /// The isometric musculotendon length (m).
    pub const LENGTH: f64 = 0.30;

    pub fn integrator(n: usize) -> KuttaMerson {
        KuttaMerson::new(
            n,
            Tolerances {
                abs_tol: 1e-13,
                rel_tol: 1e-13,
                min_step: 1e-16,
                max_steps: 100_000_000,
            },
        )
    }

    /// The paper's activation dynamics (the bundled arm's, models/happee1994_arm.ron).
    pub fn activation() -> ActivationDynamics {
        ActivationDynamics {
            excitation_time: 0.040,
            activation_time: 0.010,
            deactivation_time: 0.050,
            minimal_active_state: 0.005,
        }
    }

    /// The agonist at `level` from 0.101 s to 0.15 s (1 ms edges), else 0.
    pub fn input(level: f64, t: f64) -> f64 {
        ramp(level, 0.001, t)
    }

    /// The agonist rising linearly from 0 at 0.1 s to `level` at 0.1 s + `width`, held to
    /// 0.15 s and back to 0 over `width`.
    pub fn ramp(level: f64, width: f64, t: f64) -> f64 {
        level
            * if t <= 0.1 || t >= 0.15 + width {
                0.0
            } else if t < 0.1 + width {
                (t - 0.1) / width
            } else if t <= 0.15 {
                1.0
            } else {
                (0.15 + width - t) / width
            }
    }

    /// The continuous model at every sample: states [E, A, l_ce] and forces (N), from rest.
    pub fn continuous(mu: &dyn MuscleDynamics, level: f64, dt: f64, samples: usize) -> (Vec<[f64; 3]>, Vec<f64>) {
        continuous_ramp(mu, level, 0.001, dt, samples)
    }

    /// [`continuous`] with the edges of [`ramp`] `width` (s) long.
    pub fn continuous_ramp(
        mu: &dyn MuscleDynamics,
        level: f64,
        width: f64,
        dt: f64,
        samples: usize,
    ) -> (Vec<[f64; 3]>, Vec<f64>) {
        let still = Musculotendon::still(LENGTH);
        let mut x = [0.0; 3];
        mu.stationary_state(0.0, LENGTH, &mut x);
        let mut km = integrator(3);
        let (mut states, mut forces) = (vec![x], vec![mu.force(still, &x)]);
        for j in 1..samples {
            let (a, b) = ((j - 1) as f64 * dt, j as f64 * dt);
            let mut start = a;
            let kinks = [0.1, 0.1 + width, 0.15, 0.15 + width]
                .into_iter()
                .filter(|&k| k > a && k < b);
            for end in kinks.chain(std::iter::once(b)) {
                km.integrate(
                    |t, y, d| mu.derivatives(ramp(level, width, t), still, y, d),
                    start,
                    end,
                    &mut x,
                    dt / 10.0,
                )
                .unwrap();
                start = end;
            }
            states.push(x);
            forces.push(mu.force(still, &x));
        }
        (states, forces)
    }

    /// The library's inverse sample by sample on the continuous forces (clamped to the bounds):
    /// (input time, input, infeasible) per sample from the fourth.
    pub fn inverse(mu: &dyn MuscleDynamics, forces: &[f64], initial: [f64; 3], dt: f64) -> Vec<(f64, f64, bool)> {
        inverse_with_excess(mu, forces, initial, dt)
            .into_iter()
            .map(|(t, u, excess)| (t, u, excess != 0.0))
            .collect()
    }

    /// [`inverse`] with, per sample, the force beyond its bounds (N): F - F_ub above, F - F_lb
    /// below (negative), 0 within (to 1e-9 N).
    pub fn inverse_with_excess(
        mu: &dyn MuscleDynamics,
        forces: &[f64],
        initial: [f64; 3],
        dt: f64,
    ) -> Vec<(f64, f64, f64)> {
        inverse_along(mu, forces, &vec![LENGTH; forces.len()], initial, dt)
    }

    /// [`inverse_with_excess`] with the musculotendon at `lengths` (m) per sample.
    pub fn inverse_along(
        mu: &dyn MuscleDynamics,
        forces: &[f64],
        lengths: &[f64],
        initial: [f64; 3],
        dt: f64,
    ) -> Vec<(f64, f64, f64)> {
        let n = forces.len();
        let mut work = mu.new_work();
        // E_k, A_k, l_ce,k stored at k + 3 (the history of the first samples is the initial state)
        let (mut e, mut a, mut l) = (
            vec![initial[0]; n + 3],
            vec![initial[1]; n + 3],
            vec![initial[2]; n + 3],
        );
        let mut out = Vec::new();
        for i in 1..n {
            let history = [e[i], a[i + 1], l[i + 2]];
            let interval = Interval {
                history: &history,
                lengths: [lengths[i - 1], lengths[i]],
                dt,
            };
            let bounds = mu.dynamic_bounds(&interval, &mut work).unwrap();
            let force = forces[i].clamp(bounds.lower, bounds.upper);
            let mut next = [0.0; 3];
            let step = mu.invert(&interval, &bounds, force, &mut work, &mut next).unwrap();
            (e[i + 1], a[i + 2], l[i + 3]) = (next[0], next[1], next[2]);
            let excess = if forces[i] > bounds.upper + 1e-9 {
                forces[i] - bounds.upper
            } else if forces[i] < bounds.lower - 1e-9 {
                forces[i] - bounds.lower
            } else {
                0.0
            };
            if i >= 3 {
                out.push(((i - 3) as f64 * dt + 1.5 * dt, step.input, excess));
            }
        }
        out
    }
}

/// Maximal effort on one isometric muscle: the library's inverse (every analogue) declares the
/// plateau at u = 1 infeasible at 1 ms as on the arm, so the cause is in the muscle's discrete
/// analogue, not in the movement or the musculotendon length's interpolation.
#[test]
fn one_muscle_isometric_maximal_effort_reproduces_the_infeasibility() {
    for analogue in ANALOGUES {
        let model = Model::load_with_discrete("happee1994_arm", analogue).unwrap();
        let mu = model.muscles[0].dynamics.as_ref();
        let dt = 1e-3;
        let (states, forces) = one_muscle::continuous(mu, 1.0, dt, 301);
        let found = one_muscle::inverse(mu, &forces, states[0], dt);
        let infeasible: Vec<f64> = found.iter().filter(|s| s.2).map(|s| s.0).collect();
        // measured: paper and switching 46 at u = 1 (0.1045 to 0.1495 s), path 49; then at
        // u = 0 the decay's force falls below the lower bound to the end (3.1 N of 355 N at
        // 0.29 s): one muscle alone has no antagonist to take it, and at u = 0 nothing lets the
        // states catch up until the input rises again
        let plateau = infeasible.iter().filter(|t| (0.1..0.151).contains(*t)).count();
        assert!(plateau > 40, "{analogue:?}: {plateau} infeasible at u = 1");
        assert!(infeasible.iter().all(|t| *t > 0.1), "{analogue:?}: {infeasible:?}");
        for &(t, u, _) in found.iter().filter(|s| s.0 > 0.2) {
            assert!(
                (u - one_muscle::input(1.0, t)).abs() < 0.02,
                "{analogue:?}: u({t}) = {u}"
            );
        }
    }
}

/// Where the bias comes from: from the continuous active state at the middle of each interval,
/// the paper's two activation stages inverted give the constant input of the plateau exactly;
/// from the active state that the CE/SE stage, holding A over the interval, needs to reach the
/// continuous l_ce, they give an input biased upwards. So the excitation and active-state stages
/// are exact for a held input and the bias is the CE/SE stage's held A (Jensen: l_ce is convex
/// in A along a rising A, so a held A must sit above the middle one).
#[test]
fn the_input_bias_is_the_contraction_stage_holding_the_active_state() {
    let model = Model::load_with_discrete("happee1994_arm", DiscreteAnalogue::Paper).unwrap();
    let mu = model.muscles[0].dynamics.as_ref();
    let still = myoinverse::muscle::Musculotendon::still(one_muscle::LENGTH);
    let act = one_muscle::activation();
    let dt = 1e-3;
    let (states, _) = one_muscle::continuous(mu, 0.9, dt, 141);
    let (mut km1, mut km3) = (one_muscle::integrator(1), one_muscle::integrator(3));
    // A at the middle of [t_k, t_k+1], and the held A whose CE/SE simulation joins the
    // continuous l_ce,k to l_ce,k+1
    let mut middle = Vec::new();
    let mut held = Vec::new();
    for k in 0..140 {
        let t0 = k as f64 * dt;
        let mut x = states[k];
        km3.integrate(
            |t, y, d| mu.derivatives(one_muscle::input(0.9, t), still, y, d),
            t0,
            t0 + 0.5 * dt,
            &mut x,
            dt / 10.0,
        )
        .unwrap();
        middle.push(x[1]);
        let end = |a: f64, km: &mut myoinverse::integrate::KuttaMerson| {
            let mut y = [states[k][2]];
            km.integrate(
                |_, y, d| {
                    let mut rates = [0.0; 3];
                    mu.derivatives(0.0, still, &[0.0, a, y[0]], &mut rates);
                    d[0] = rates[2];
                },
                0.0,
                dt,
                &mut y,
                dt / 10.0,
            )
            .unwrap();
            y[0]
        };
        let (mut lo, mut hi) = (-0.004, 1.2);
        for _ in 0..90 {
            let mid = 0.5 * (lo + hi);
            if end(mid, &mut km1) > states[k + 1][2] {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        held.push(0.5 * (lo + hi));
    }
    // u_{k-1} from A_{k-1}, A_k, A_{k+1} by the paper's stage inverses
    let input = |a: &[f64], k: usize| {
        let e0 = act.excitation_for(a[k - 1], a[k], dt);
        let e1 = act.excitation_for(a[k], a[k + 1], dt);
        act.input_for(e0, e1, dt)
    };
    let (mut exact, mut biased, mut above) = (0.0f64, 0.0f64, f64::INFINITY);
    for k in 106..138 {
        // input times t_{k-1} + 1.5 DT inside the plateau (0.101 to 0.15 s)
        exact = exact.max((input(&middle, k) - 0.9).abs());
        biased = biased.max(input(&held, k) - 0.9);
        above = above.min(held[k] - middle[k]);
    }
    // measured 9e-12, 1.16e-3 and 1.16e-4 (A_eq - A_mid from 2.2e-4 down)
    assert!(exact < 1e-9, "the activation stages are not exact: {exact}");
    assert!(biased > 5e-4, "the held A gives no bias: {biased}");
    assert!(above > 5e-5, "the held A is not above the middle one: {above}");
}

/// The closed-form analogue exact for an input held over [t_{i-1}, t_i] (E, A and l_ce
/// integrated together over the interval, no lags) cannot be inverted sample by sample: its
/// inverse has the sampling zero of a relative-degree-3 system (-2 - sqrt 3 = -3.73 as DT falls),
/// so an error of rounding grows with alternating sign, by about 2.8 per sample at 1 ms (3.8 at
/// 0.25 ms).
#[test]
fn the_exact_held_input_analogue_has_an_unstable_inverse() {
    let model = Model::load_with_discrete("happee1994_arm", DiscreteAnalogue::Paper).unwrap();
    let mu = model.muscles[0].dynamics.as_ref();
    let still = myoinverse::muscle::Musculotendon::still(one_muscle::LENGTH);
    let dt = 1e-3;
    let (states, forces) = one_muscle::continuous(mu, 1.0, dt, 20);
    let mut km = one_muscle::integrator(3);
    let mut x = states[0];
    let mut errors = Vec::new();
    for (i, &force) in forces.iter().enumerate().skip(1) {
        let (a, b) = ((i - 1) as f64 * dt, i as f64 * dt);
        let mut step = |u: f64| {
            let mut y = x;
            km.integrate(|_, s, d| mu.derivatives(u, still, s, d), a, b, &mut y, dt / 10.0)
                .unwrap();
            (mu.force(still, &y), y)
        };
        let (mut lo, mut hi) = (-0.5, 1.5);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if step(mid).0 < force {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let u = 0.5 * (lo + hi);
        x = step(u).1;
        errors.push(u); // the input used is 0 before 0.1 s
    }
    // measured -2.7e-12, +5.8e-12, -2.3e-11, ... -4.4e-6 at the 15th sample: 2.75 per sample
    assert!(errors[1].abs() < 1e-9, "{errors:?}");
    let growth = (errors[16].abs() / errors[2].abs()).powf(1.0 / 14.0);
    assert!(growth > 2.5, "error growth per sample {growth}: {errors:?}");
    assert!(
        (2..16).all(|k| errors[k] * errors[k + 1] < 0.0),
        "no alternation: {errors:?}"
    );
}

/// The path analogue removes the bias: on one isometric muscle at u = 0.9, from a few samples
/// after the input's edge the paper analogue's inputs stay above 0.9 by up to 1.2e-3 for tens of
/// ms; the path analogue's are 0.9 to 2e-5. What is left is the edge itself: the staggered
/// analogue can answer an input change only a sample and a half late, so its inputs around an
/// edge swing (0.047, 0.440, 0.846, 0.922, 0.905 for 0, 0.45, 0.9, 0.9, 0.9), and at u = 1 the
/// swing above 1 is clipped and never made up: still infeasible (the test above).
#[test]
fn the_path_analogue_has_no_input_bias_between_input_edges() {
    let mut largest = Vec::new();
    for analogue in [DiscreteAnalogue::Paper, DiscreteAnalogue::Path] {
        let model = Model::load_with_discrete("happee1994_arm", analogue).unwrap();
        let mu = model.muscles[0].dynamics.as_ref();
        let dt = 1e-3;
        let (states, forces) = one_muscle::continuous(mu, 0.9, dt, 150);
        let found = one_muscle::inverse(mu, &forces, states[0], dt);
        assert!(
            found.iter().all(|s| !s.2),
            "{analogue:?}: an infeasible sample at u = 0.9"
        );
        largest.push(
            found
                .iter()
                .filter(|s| (0.1065..0.148).contains(&s.0))
                .map(|s| (s.1 - 0.9).abs())
                .fold(0.0f64, f64::max),
        );
    }
    // measured 1.16e-3 and 5.7e-6
    assert!(largest[0] > 5e-4 && largest[1] < 2e-5, "{largest:?}");
}

/// On the demo movement and the tests' triphasic one, simulated and solved at DT, the path
/// analogue's inputs are more precise than the paper analogue's at every DT from 0.5 to 10 ms,
/// with no more spikes. (Its round trip on the triphasic movement is not: docs/validation.md.)
#[test]
fn the_path_analogues_inputs_are_more_precise_than_the_papers_at_every_dt() {
    let paper = Model::load_with_discrete("happee1994_arm", DiscreteAnalogue::Paper).unwrap();
    let path = Model::load_with_discrete("happee1994_arm", DiscreteAnalogue::Path).unwrap();
    let names = paper.muscle_names();
    let demo = Inputs::from_table(
        &Table::read(Path::new("models/happee1994_arm.reference_inputs.csv")).unwrap(),
        &names,
    )
    .unwrap();
    let triphasic = Inputs::from_table(
        &Table::read(Path::new("models/happee1994_arm.triphasic_inputs.csv")).unwrap(),
        &names,
    )
    .unwrap();
    for (label, inputs, duration) in [("demo", &demo, 0.7), ("triphasic", &triphasic, 0.7)] {
        // at 20 ms the path analogue spikes once on the triphasic movement (0.31 s), where the
        // paper's does not: its held-input extrapolation over a 20 ms interval misses the 10 ms
        // edges of the triphasic blocks (docs/validation.md)
        for dt in &SMALL_TO_LARGE[1..6] {
            let old = simulated_and_solved(&paper, inputs, *dt, duration);
            let new = simulated_and_solved(&path, inputs, *dt, duration);
            assert!(new.diagnostics.infeasible.is_empty(), "{label}, DT = {dt}");
            let (found, before) = (spikes(&new, inputs), spikes(&old, inputs));
            assert!(
                found.len() <= before.len(),
                "{label}, DT = {dt}: spikes at {found:?}, the paper's at {before:?}"
            );
            let (rms_old, rms_new) = (input_rms(&old, inputs).unwrap(), input_rms(&new, inputs).unwrap());
            // demo at 10 ms: 0.0185 against 0.0256; triphasic 0.0295 against 0.0354
            assert!(
                rms_new < rms_old,
                "{label}, DT = {dt}: RMS {rms_new} against the paper's {rms_old}"
            );
        }
    }
}

/// Maximal effort on the arm (the agonist at u = 1 for 50 ms), simulated and solved at 1 and
/// 0.25 ms: the shortfall is a sliver (the reserve is at most 0.4 % of the net torque, the force
/// short of the bound at most 4e-4 Fmax, with the path analogue at 1 ms), and it starts at the
/// first sample whose agonist force is clipped to its upper bound and lasts the rest of the
/// plateau: once clipped, the states at u = 1 lag the continuous ones and cannot catch up while
/// the input stays at 1 (docs/validation.md, "Maximal effort: the shortfall").
#[test]
fn maximal_effort_the_shortfall_is_a_sliver_from_the_first_clipped_sample_to_the_plateaus_end() {
    for analogue in ANALOGUES {
        let model = Model::load_with_discrete("happee1994_arm", analogue).unwrap();
        let maximal = effort(&model, 1.0);
        for dt in [0.25e-3, 1e-3] {
            let simulation = simulate(&model, &maximal, &SimulationOptions::new(1, dt, 0.4)).unwrap();
            let solution = solve(&model, &simulation.motion, &InverseOptions::default()).unwrap();
            let (n, d) = (solution.muscle_names.len(), solution.dof_names.len());
            let label = format!("{analogue:?}, DT = {dt}");
            // the input found at sample j is u_{j-3}; the plateau: its input time at u = 1
            let plateau = |j: usize| j >= 3 && (0.101..=0.15).contains(&solution.input_time[j - 3]);
            let infeasible: Vec<usize> = solution.diagnostics.infeasible.iter().map(|r| r.0).collect();
            assert!(!infeasible.is_empty(), "{label}: maximal effort now feasible");
            let (mut reserve, mut short) = (0.0f64, 0.0f64);
            for &j in &infeasible {
                for k in 0..d {
                    reserve = reserve.max((solution.residual[j * d + k] / solution.torque[j * d + k]).abs());
                }
                let fmax = model.muscles[0].dynamics.max_isometric_force();
                short = short.max((simulation.force[j * n] - solution.force_ub[j * n]) / fmax);
            }
            // measured at most 4.0e-3 and 3.7e-4 (path, 1 ms), 3.3e-4 and 8.1e-5 (paper, 1 ms);
            // five times that and more would be a shortfall of another kind than the sliver
            assert!(reserve < 0.02, "{label}: reserve / net torque {reserve}");
            assert!(short < 2e-3, "{label}: force shortfall / Fmax {short}");
            // the first infeasible sample is the first plateau sample on the upper bound, and
            // every plateau sample after it is infeasible
            let clipped = (3..solution.samples())
                .find(|&j| plateau(j) && solution.force[j * n] >= solution.force_ub[j * n])
                .unwrap();
            assert_eq!(clipped, infeasible[0], "{label}");
            for j in (clipped..solution.samples()).filter(|&j| plateau(j)) {
                assert!(
                    infeasible.contains(&j),
                    "{label}: sample {j} feasible after the first clip"
                );
            }
        }
    }
}

/// Not the edge's steepness: with the input rising onto u = 1 over 20 ms (one isometric muscle,
/// 1 ms), every analogue's inverse is feasible on the ramp and infeasible from the first sample
/// after its corner to the end of the plateau, and the force short of the bound grows (measured
/// 1e-4 to 4e-4 N at the first, 3e-2 to 6e-2 N at the end). At u = 0.9 the same ramp shows what is
/// clipped at u = 1: the path analogue's input falls short at the first input time after the
/// corner (-1.1e-3 at 0.1205 s) and overshoots at the next (+7.9e-4 at 0.1215 s), then is 0.9 to
/// 2.4e-7 from 0.1245 s; at u = 1 that one overshoot is clipped and nothing lets the
/// states catch up.
#[test]
fn one_muscle_a_slow_ramp_onto_the_bound_is_infeasible_from_its_corner() {
    let dt = 1e-3;
    let width = 0.02;
    for analogue in ANALOGUES {
        let model = Model::load_with_discrete("happee1994_arm", analogue).unwrap();
        let mu = model.muscles[0].dynamics.as_ref();
        let (states, forces) = one_muscle::continuous_ramp(mu, 1.0, width, dt, 151);
        let found = one_muscle::inverse_with_excess(mu, &forces, states[0], dt);
        let on_ramp = found.iter().filter(|s| s.0 < 0.1 + width);
        assert!(
            on_ramp.clone().all(|s| s.2 == 0.0),
            "{analogue:?}: infeasible on the ramp"
        );
        let plateau: Vec<f64> = found
            .iter()
            .filter(|s| (0.1 + width + dt..0.15).contains(&s.0))
            .map(|s| s.2)
            .collect();
        assert!(
            plateau.iter().all(|&e| e > 0.0),
            "{analogue:?}: a feasible sample after the corner: {plateau:?}"
        );
        let (first, last) = (plateau[0], plateau[plateau.len() - 2]);
        assert!(
            last > 10.0 * first,
            "{analogue:?}: the shortfall does not grow: {first} N to {last} N"
        );
    }
    let model = Model::load_with_discrete("happee1994_arm", DiscreteAnalogue::Path).unwrap();
    let mu = model.muscles[0].dynamics.as_ref();
    let (states, forces) = one_muscle::continuous_ramp(mu, 0.9, width, dt, 151);
    let found = one_muscle::inverse(mu, &forces, states[0], dt);
    let after: Vec<f64> = found
        .iter()
        .filter(|s| (0.1 + width..0.149).contains(&s.0))
        .map(|s| s.1 - 0.9)
        .collect();
    assert!(
        after[0] < 0.0 && after[1] > 1e-4,
        "path, u = 0.9: not short then over after the corner: {:?}",
        &after[..4]
    );
    let settled = after[4..].iter().fold(0.0f64, |m, e| m.max(e.abs()));
    // the plateau's inputs from a few samples after the corner are exact to the CE/SE
    // integration (measured 2.4e-7; the existing plateau test at 1 ms edges holds 2e-5)
    assert!(settled < 1e-5, "path, u = 0.9: plateau off by {settled}");
}

/// Why the path analogue clips at a steep edge and the paper's does not: the staggered inverse
/// must bring the states onto the continuous trajectory, so an edge it first underestimates it
/// then overshoots. At u = 0.9 (one isometric muscle, 1 ms) the path analogue's inputs at the
/// edge's input times 0.1005 and 0.1015 s fall short of the inputs used (0.440 and 0.846 for 0.45
/// and 0.9) and the next overshoots (0.922); the paper analogue's first is ahead (0.503) and none
/// overshoots by more than its plateau bias (1.2e-3), as a linear chain's edge (1/6, 5/6, 1)
/// spreads ahead of the input. At u = 1 the overshoot is clipped, and the paper's plateau bias is.
#[test]
fn an_edge_the_inverse_first_underestimates_it_then_overshoots() {
    let dt = 1e-3;
    let edge = |analogue: DiscreteAnalogue| -> Vec<(f64, f64)> {
        let model = Model::load_with_discrete("happee1994_arm", analogue).unwrap();
        let mu = model.muscles[0].dynamics.as_ref();
        let (states, forces) = one_muscle::continuous(mu, 0.9, dt, 151);
        one_muscle::inverse(mu, &forces, states[0], dt)
            .into_iter()
            .filter(|s| (0.1..0.149).contains(&s.0))
            .map(|s| (s.1, one_muscle::input(0.9, s.0)))
            .collect()
    };
    let path = edge(DiscreteAnalogue::Path);
    assert!(path[0].0 < path[0].1 && path[1].0 < path[1].1, "path: {:?}", &path[..3]);
    assert!(path[2].0 > 0.9 + 0.01, "path: {:?}", &path[..3]);
    let paper = edge(DiscreteAnalogue::Paper);
    assert!(paper[0].0 > paper[0].1, "paper: {:?}", &paper[..3]);
    let over = paper.iter().map(|s| s.0 - 0.9).fold(f64::NEG_INFINITY, f64::max);
    assert!(over < 2e-3, "paper: largest overshoot {over}");
}

/// Where the 0.25 ms spikes of the demo movement come from: each muscle's own force from the
/// simulation of the reference inputs, inverted alone sample by sample (its bounds, the force
/// clamped to them, its stage inverses), gives its input back without a spike, the
/// retroflexor's at 0.4111 s to 1e-3 (in the full solve it spikes to 0.74 there); where a
/// muscle's own E crosses its A the paper analogue wobbles by a few hundredths (anteflexor
/// near 0.3789 s, retroflexor near 0.3574 s) but stays below the spike's 0.15. So the full
/// solve's three spikes are the load sharing's: the criterion puts the other muscle on its
/// lower bound, whose trajectory kinks at other times than the movement's own muscle
/// (docs/validation.md, "Solving at the rate of measurement").
#[test]
fn at_a_quarter_millisecond_each_muscles_own_force_inverted_alone_has_no_spike() {
    let model = Model::happee1994_arm();
    let table = Table::read(Path::new("models/happee1994_arm.reference_inputs.csv")).unwrap();
    let used = Inputs::from_table(&table, &model.muscle_names()).unwrap();
    let dt = 0.25e-3;
    let sim = simulate(&model, &used, &SimulationOptions::new(1, dt, 0.7)).unwrap();
    let (n, s) = (model.muscles.len(), sim.motion.samples());
    let full = solve(&model, &sim.motion, &InverseOptions::default()).unwrap();
    assert!(
        !spikes(&full, &used).is_empty(),
        "the full solve no longer spikes at 0.25 ms"
    );
    let data = model.skeleton.new_data();
    let mut arm = [0.0];
    for i in 0..n {
        let muscle = &model.muscles[i];
        let mu = &*muscle.dynamics;
        let length: Vec<f64> = (0..s)
            .map(|j| muscle.path.evaluate(sim.motion.q(j), &data, &mut arm))
            .collect();
        // E, A and l_ce at the first sample, in the muscle's layout order
        let first: Vec<f64> = sim.states.of_muscle(i).map(|(_, v)| v[i]).collect();
        let initial = [first[0], first[1], first[2]];
        let forces: Vec<f64> = (0..s).map(|k| sim.force[k * n + i]).collect();
        let estimated: Vec<(f64, f64)> = one_muscle::inverse_along(mu, &forces, &length, initial, dt)
            .into_iter()
            .map(|(t, u, _)| (t, u))
            .collect();
        let mut u = vec![0.0; n];
        let reference: Vec<f64> = estimated
            .iter()
            .map(|&(t, _)| {
                used.at(t, &mut u);
                u[i]
            })
            .collect();
        let stands_out =
            |x: f64, l: f64, r: f64| (x - l).abs() > 0.15 && (x - r).abs() > 0.15 && (x - l) * (x - r) > 0.0;
        for k in 1..estimated.len() - 1 {
            let (t, x) = estimated[k];
            assert!(
                !stands_out(x, estimated[k - 1].1, estimated[k + 1].1)
                    || stands_out(reference[k], reference[k - 1], reference[k + 1]),
                "{}: a spike at {t:.5} s alone",
                model.muscle_names()[i]
            );
            if i == 1 && (0.4100..0.4120).contains(&t) {
                assert!(
                    (x - reference[k]).abs() < 1e-3,
                    "retroflexor at {t:.5} s: {x} against {}",
                    reference[k]
                );
            }
        }
    }
}
