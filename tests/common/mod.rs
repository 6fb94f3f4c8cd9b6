//! Shared set-up of the integration tests: the bundled arm and its demo movement.
#![allow(dead_code)]

pub mod bar;
pub mod cli;
pub mod synergists;

use std::path::Path;

use myoinverse::forward::{simulate, Inputs, Simulation, SimulationOptions};
use myoinverse::inverse::{solve, InverseOptions, Solution};
use myoinverse::io::Table;
use myoinverse::load_sharing::LoadSharingSettings;
use myoinverse::{Model, Motion};

/// The bundled triphasic inputs of the arm.
pub fn triphasic_inputs(model: &Model) -> Inputs {
    let table = Table::read(Path::new("models/happee1994_arm.triphasic_inputs.csv")).unwrap();
    Inputs::from_table(&table, &model.muscle_names()).unwrap()
}

/// The arm's fast anteflexion, simulated at `dt` over 0.7 s.
pub fn demo_movement(model: &Model, dt: f64) -> Simulation {
    simulate(model, &triphasic_inputs(model), &SimulationOptions::new(1, dt, 0.7)).unwrap()
}

/// The independent reference movement (../shared/paper/reference_movement.csv, copied to
/// tests/data) with columns renamed to the bundled arm's names.
pub fn reference_movement() -> (Table, Motion, Inputs) {
    let mut t = Table::read(Path::new("tests/data/happee1994_reference_movement.csv")).unwrap();
    for (a, b) in [
        ("theta", "shoulder"),
        ("omega", "shoulder.vel"),
        ("alpha", "shoulder.acc"),
        ("u1", "anteflexor"),
        ("u2", "retroflexor"),
    ] {
        let i = t.index(a).unwrap();
        t.names[i] = b.into();
    }
    let model = Model::happee1994_arm();
    let motion = Motion::from_table(&t, model.dof_names()).unwrap();
    let mut inputs = Table::with_names(&["time", "anteflexor", "retroflexor"]);
    for j in 0..t.rows() {
        inputs.push_row(&[
            t.columns[0][j],
            t.column("anteflexor").unwrap()[j],
            t.column("retroflexor").unwrap()[j],
        ]);
    }
    let inputs = Inputs::from_table(&inputs, &model.muscle_names()).unwrap();
    (t, motion, inputs)
}

/// The same solve with the load-sharing fast path (the default) and with clarabel alone.
pub fn fast_and_clarabel(model: &Model, motion: &Motion) -> (Solution, Solution) {
    let run = |fast_path: bool| {
        let load_sharing = LoadSharingSettings {
            fast_path,
            ..Default::default()
        };
        solve(
            model,
            motion,
            &InverseOptions {
                load_sharing,
                ..Default::default()
            },
        )
        .unwrap()
    };
    let (fast, slow) = (run(true), run(false));
    assert_eq!(slow.diagnostics.fast_path_solves, 0);
    (fast, slow)
}

/// Forces of two solutions agree to `tolerance` relative (plus 1 N absolute scale).
pub fn assert_same_forces(a: &Solution, b: &Solution, tolerance: f64, what: &str) {
    for (x, y) in a.force.iter().zip(&b.force) {
        assert!((x - y).abs() <= tolerance * (1.0 + y.abs()), "{what}: {x} vs {y}");
    }
}
