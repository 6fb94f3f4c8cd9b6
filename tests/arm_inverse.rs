//! The inverse method on the paper's arm: torque delivered, bounds respected, KKT conditions,
//! the active-state search, the staggered inputs, and the round trip.

mod common;

use myoinverse::compare::{input_rms, round_trip};
use myoinverse::inverse::{solve, InverseOptions, SampleStatus, Solution};
use myoinverse::{Model, Motion};

fn solve_demo(dt: f64) -> (Model, Motion, Solution) {
    let model = Model::happee1994_arm();
    let sim = common::demo_movement(&model, dt);
    let solution = solve(&model, &sim.motion, &InverseOptions::default()).unwrap();
    (model, sim.motion, solution)
}

#[test]
fn the_net_torque_is_delivered_within_the_bounds_on_every_sample() {
    let (_, _, s) = solve_demo(0.01);
    assert!(s.status.iter().all(|st| *st == SampleStatus::Ok));
    for j in 0..s.samples() {
        assert!(s.residual[j].abs() < 1e-9, "sample {j}: residual {}", s.residual[j]);
        for i in 0..2 {
            let (f, lb, ub) = (s.at(&s.force, j, i), s.at(&s.force_lb, j, i), s.at(&s.force_ub, j, i));
            assert!(lb <= f && f <= ub, "sample {j} muscle {i}: {f} not in [{lb}, {ub}]");
        }
    }
    assert!(s.diagnostics.max_residual < 1e-9);
}

#[test]
fn load_sharing_satisfies_the_kkt_conditions() {
    // min F1^2 + F2^2, r1 F1 + r2 F2 = T, lb <= F <= ub: with one multiplier lambda,
    // 2 F_i = lambda r_i for a free muscle, 2 F_i - lambda r_i >= 0 at a lower bound, <= 0 at an upper
    let (model, _, s) = solve_demo(0.01);
    let r = [0.04, -0.04];
    let _ = model;
    for j in 0..s.samples() {
        let f = [s.at(&s.force, j, 0), s.at(&s.force, j, 1)];
        let lb = [s.at(&s.force_lb, j, 0), s.at(&s.force_lb, j, 1)];
        let ub = [s.at(&s.force_ub, j, 0), s.at(&s.force_ub, j, 1)];
        let free: Vec<usize> = (0..2).filter(|&i| f[i] > lb[i] && f[i] < ub[i]).collect();
        assert!(
            free.len() <= 1,
            "sample {j}: both muscles strictly inside their bounds cannot be optimal here"
        );
        let lambda = free.first().map_or(0.0, |&i| 2.0 * f[i] / r[i]);
        for i in 0..2 {
            let slope = 2.0 * f[i] - lambda * r[i];
            let scale = 1e-7 * (1.0 + 2.0 * f[i].abs());
            if f[i] == lb[i] && !free.contains(&i) {
                if free.is_empty() {
                    continue; // both on bounds: a vertex; any lambda between the two ratios works
                }
                assert!(
                    slope >= -scale,
                    "sample {j} muscle {i}: pushed below its lower bound ({slope})"
                );
            } else if f[i] == ub[i] && !free.contains(&i) {
                if free.is_empty() {
                    continue;
                }
                assert!(
                    slope <= scale,
                    "sample {j} muscle {i}: wants above its upper bound ({slope})"
                );
            } else {
                assert!(slope.abs() <= scale, "sample {j} muscle {i}: stationarity {slope}");
            }
        }
    }
}

#[test]
fn the_first_sample_has_the_stationary_isometric_bounds() {
    let (_, _, s) = solve_demo(0.01);
    for i in 0..2 {
        assert!((s.at(&s.force_lb, 0, i) - 12.5).abs() < 1e-9);
        assert!((s.at(&s.force_ub, 0, i) - 2500.0).abs() < 1e-9);
    }
}

#[test]
fn the_active_state_search_takes_at_most_seven_simulations_and_is_counted() {
    let (_, _, s) = solve_demo(0.01);
    let d = &s.diagnostics;
    assert!(d.searches > 10, "{d:?}");
    assert!(d.max_search_iterations <= 7, "{d:?}");
    assert!(s.search_iterations.iter().all(|&k| k <= 7));
    // per muscle and sample after the first, the bounds take 2 CE/SE simulations (one adaptive,
    // one replayed on its grid) or 5 (where the grid is refined); then the search
    let intervals = 2 * (s.samples() as u64 - 1);
    let bounds = d.muscle_simulations - d.search_iterations;
    assert!(bounds >= 2 * intervals && bounds <= 5 * intervals, "{d:?}");
    assert_eq!((bounds - 2 * intervals) % 3, 0, "{d:?}");
    assert_eq!(d.load_sharing_solves, s.samples() as u64);
    assert_eq!(d.limb_evaluations, s.samples() as u64);
}

#[test]
fn the_last_inputs_are_missing_not_invented_and_shifted_by_one_and_a_half_steps() {
    let (_, _, s) = solve_demo(0.01);
    let n = s.samples();
    for i in 0..2 {
        for k in 0..n {
            let determined = s.at(&s.input, k, i).is_finite();
            assert_eq!(determined, k + 3 < n, "input row {k}");
            assert_eq!(
                s.at(s.state("excitation").unwrap(), k, i).is_finite(),
                k + 2 < n,
                "excitation row {k}"
            );
            assert_eq!(
                s.at(s.state("active_state").unwrap(), k, i).is_finite(),
                k + 1 < n,
                "active state row {k}"
            );
            if determined {
                let u = s.at(&s.input, k, i);
                assert!((-1e-9..=1.0 + 1e-9).contains(&u), "row {k}: u = {u}");
            }
        }
    }
    assert!((s.input_time[5] - (s.time[5] + 0.015)).abs() < 1e-12);
}

#[test]
fn the_round_trip_reproduces_the_angle_at_10_ms_and_1_ms() {
    for (dt, tolerance) in [(0.01, 0.03), (0.001, 1e-3)] {
        let (model, motion, s) = solve_demo(dt);
        let trip = round_trip(&model, &s, &motion).unwrap();
        assert!(
            trip.max_position_error < tolerance,
            "DT {dt}: {} rad",
            trip.max_position_error
        );
        let inputs = common::triphasic_inputs(&model);
        let rms = input_rms(&s, &inputs).unwrap();
        assert!(rms < 0.05, "DT {dt}: input RMS {rms}");
    }
}

#[test]
fn the_solve_works_from_half_a_millisecond_to_twenty_without_nan() {
    let model = Model::happee1994_arm();
    let fine = common::demo_movement(&model, 0.0005).motion;
    for dt in [0.0005, 0.001, 0.002, 0.005, 0.01, 0.02] {
        let s = solve(
            &model,
            &fine,
            &InverseOptions {
                dt: Some(dt),
                ..Default::default()
            },
        )
        .unwrap();
        assert!(s.force.iter().all(|f| f.is_finite()), "DT {dt}");
        assert!(s.state("lce").unwrap().iter().all(|f| f.is_finite()), "DT {dt}");
        // an input is NaN exactly where the method cannot determine it: the last input_lag
        // rows (u_k is fixed by F_{k + input_lag}); everywhere else it is a finite number
        let lag = model.muscles[0].dynamics.layout().input_lag;
        let rows = s.samples();
        for k in 0..rows {
            for i in 0..model.muscles.len() {
                let u = s.at(&s.input, k, i);
                if k + lag >= rows {
                    assert!(
                        u.is_nan(),
                        "DT {dt}: row {k} of {rows}, muscle {i}: an undeterminable input {u}"
                    );
                } else {
                    assert!(u.is_finite(), "DT {dt}: row {k}, muscle {i}: input {u}");
                }
            }
        }
        // any infeasible sample is reported, with its DOF
        for (j, _, dofs) in &s.diagnostics.infeasible {
            assert_eq!(dofs, &["shoulder"]);
            assert!(s.status_text(*j).starts_with("infeasible"));
        }
        assert!(
            s.diagnostics.max_residual < 1e-9,
            "DT {dt}: {}",
            s.diagnostics.max_residual
        );
    }
}

#[test]
fn a_torque_the_muscles_cannot_deliver_is_marked_infeasible_and_the_solve_goes_on() {
    let model = Model::happee1994_arm();
    let mut motion = common::demo_movement(&model, 0.01).motion;
    // a sudden demand of 500 N m at 0.15 s: far above what 10 ms of activation can give
    let j = 15;
    motion.acceleration[j] = 2000.0;
    let s = solve(&model, &motion, &InverseOptions::default()).unwrap();
    assert!(
        matches!(s.status[j], SampleStatus::Infeasible { .. }),
        "{:?}",
        s.status[j]
    );
    assert_eq!(s.status_text(j), "infeasible(shoulder)");
    assert_eq!(s.diagnostics.infeasible[0].0, j);
    // the anteflexor is at its upper bound and the reserve is what is left over
    assert_eq!(s.at(&s.force, j, 0), s.at(&s.force_ub, j, 0));
    let delivered = 0.04 * s.at(&s.force, j, 0) - 0.04 * s.at(&s.force, j, 1);
    assert!((s.residual[j] - (s.torque[j] - delivered)).abs() < 1e-9);
    assert!(s.residual[j] > 100.0);
    assert!(format!("{s}").contains("INFEASIBLE"));
    // later samples are solved
    assert_eq!(s.status[s.samples() - 1], SampleStatus::Ok);
}

#[test]
fn the_inverse_matches_an_independent_implementation_on_its_reference_movement() {
    // ../shared/paper/model-and-method.md section 11: input RMS 0.045, summed-force ratio 0.89,
    // round trip 0.024 rad, torque to 1.6e-10 N m (the CSV's 12 digits)
    let (table, motion, inputs) = common::reference_movement();
    let model = Model::happee1994_arm();
    let s = solve(&model, &motion, &InverseOptions::default()).unwrap();
    let rms = input_rms(&s, &inputs).unwrap();
    assert!((rms - 0.045).abs() < 0.005, "input RMS {rms}");
    let (f1, f2) = (table.column("F1").unwrap(), table.column("F2").unwrap());
    let reference: f64 = f1.iter().chain(f2).sum();
    let ours: f64 = s.force.iter().sum();
    assert!(
        (ours / reference - 0.89).abs() < 0.01,
        "force ratio {}",
        ours / reference
    );
    assert!(s.diagnostics.max_residual < 1e-9);
    let trip = round_trip(&model, &s, &motion).unwrap();
    assert!(trip.max_position_error < 0.03, "round trip {}", trip.max_position_error);
}

#[test]
fn the_fast_active_set_path_gives_clarabels_optimum() {
    let model = Model::happee1994_arm();
    let motion = common::demo_movement(&model, 0.005).motion;
    let (fast, slow) = common::fast_and_clarabel(&model, &motion);
    assert!(
        fast.diagnostics.fast_path_solves > fast.samples() as u64 / 2,
        "{:?}",
        fast.diagnostics
    );
    common::assert_same_forces(&fast, &slow, 1e-7, "arm");
    assert!(fast.diagnostics.max_residual < 1e-9);
}

#[test]
fn one_model_is_shared_by_solves_on_two_threads() {
    fn shareable<T: Send + Sync>(_: &T) {}
    let model = Model::happee1994_arm();
    shareable(&model);
    let motion = common::demo_movement(&model, 0.01).motion;
    let serial = solve(&model, &motion, &InverseOptions::default()).unwrap();
    let (a, b) = std::thread::scope(|scope| {
        let a = scope.spawn(|| solve(&model, &motion, &InverseOptions::default()).unwrap());
        let b = scope.spawn(|| solve(&model, &motion, &InverseOptions::default()).unwrap());
        (a.join().unwrap(), b.join().unwrap())
    });
    assert_eq!(a.force, serial.force);
    assert_eq!(b.force, serial.force);
}
