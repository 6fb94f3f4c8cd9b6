//! The time-step study in brief (the full table: `cargo run --release --example
//! 03_time_step_study`): on the demo movement, simulated at 0.5 ms and resampled, the inverse
//! works at every DT from 0.5 to 20 ms, its inputs are most precise at a few ms and worse at
//! 20 ms, and the one-stage inversion gives the same inputs as the three-stage one.

use std::path::Path;

use myoinverse::compare::input_rms;
use myoinverse::forward::{simulate, Inputs, SimulationOptions};
use myoinverse::inverse::{solve, InverseOptions, Inversion};
use myoinverse::io::Table;
use myoinverse::Model;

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
    // 0.5, 2, 10, 20 ms: measured 0.0120, 0.0106, 0.0256, 0.0833
    assert!(rms[1] < rms[2] && rms[2] < rms[3], "RMS {rms:?}");
    assert!(rms[2] < 0.03, "RMS at 10 ms {}", rms[2]);
    assert!(rms[0] < 0.02, "RMS at 0.5 ms {}", rms[0]);
}
