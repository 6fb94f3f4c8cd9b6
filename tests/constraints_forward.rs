//! Constraint elements in the forward model: a bar on a hinge resting on a cushion (a point on
//! an ellipsoid) under gravity, with one muscle and a tie whose tension is prescribed. The
//! contact's multiplier is the hand-computed normal force, the point stays on the surface, and
//! a lifted bar leaves the cushion and lands on it again.

mod common;

use myoinverse::forward::{simulate, unknowns_without_law, Inputs, PrescribedForce, SimulationOptions};
use myoinverse::Model;
use nalgebra::Vector3;

use common::bar::bar_on_a_cushion;

const G: f64 = 9.81;

const TIE: &str = r#"Ligament(name: "tie", from: (body: "bar", position: (0.8, 0.0, 0.0)), to: (body: "ground", position: (0.0, 0.0, 0.5))),"#;

/// |moment arm| (m) about the hinge (y) of a pull from bar point `b` towards ground point `a`.
fn arm(a: [f64; 3], b: [f64; 3]) -> f64 {
    let (a, b) = (Vector3::from(a), Vector3::from(b));
    b.cross(&(a - b).normalize()).y.abs()
}

fn inputs(model: &Model, time: &[f64], u: &[f64]) -> Inputs {
    Inputs {
        muscle_names: model.muscle_names(),
        time: time.to_vec(),
        values: u.to_vec(),
    }
}

#[test]
fn a_bar_resting_on_a_cushion_is_held_by_the_hand_computed_normal_force() {
    let model = Model::from_ron(&bar_on_a_cushion(""), "bar.ron").unwrap();
    let options = SimulationOptions::new(1, 0.01, 0.3);
    let sim = simulate(&model, &inputs(&model, &[0.0], &[0.0]), &options).unwrap();
    assert_eq!(sim.constraint_names, ["cushion.normal"]);
    assert_eq!(sim.contact_names, ["cushion"]);
    let r = arm([0.0, 0.0, 0.3], [0.2, 0.0, 0.0]);
    for j in 0..sim.motion.samples() {
        // statics about the hinge: M g 0.3 = r F + 0.8 lambda
        let f = sim.force[j];
        let expected = (2.0 * G * 0.3 - r * f) / 0.8;
        let lambda = sim.constraint_force[j];
        assert!(
            (lambda - expected).abs() < 1e-6 * expected,
            "sample {j}: lambda {lambda} N, by hand {expected} N (muscle {f} N)"
        );
        assert!(sim.contact_active[j]);
        assert!(sim.contact_gap[j].abs() < 1e-9, "gap {}", sim.contact_gap[j]);
        assert!(sim.motion.q(j)[0].abs() < 1e-8, "q {}", sim.motion.q(j)[0]);
    }
    assert_eq!(sim.contact_switches, 0);
    let table = sim.to_table();
    assert_eq!(table.column("cushion.normal.force").unwrap(), &sim.constraint_force[..]);
    assert!(table.column("cushion.gap").is_some() && table.column("cushion.active").is_some());
}

#[test]
fn a_start_off_the_surface_is_pulled_onto_it_at_the_baumgarte_rate() {
    // 0.5 mm into the cushion at rest (the bar's point at 0.8 m: q = 0.5e-3 / 0.8 lowers it)
    let model = Model::from_ron(&bar_on_a_cushion(""), "bar.ron").unwrap();
    let mut options = SimulationOptions::new(1, 0.005, 0.1);
    options.initial_position = vec![0.5e-3 / 0.8];
    let sim = simulate(&model, &inputs(&model, &[0.0], &[0.0]), &options).unwrap();
    let gap0 = sim.contact_gap[0];
    assert!((gap0 + 0.5e-3).abs() < 1e-6, "{gap0}");
    // critically damped at omega = 100 1/s: gap(t) = gap0 (1 + omega t) e^(-omega t)
    for j in 0..sim.motion.samples() {
        let t = sim.motion.time[j];
        let w = options.contact_stabilisation * t;
        let expected = gap0 * (1.0 + w) * (-w).exp();
        assert!(
            (sim.contact_gap[j] - expected).abs() < 2e-3 * gap0.abs(),
            "t {t}: gap {} expected {expected}",
            sim.contact_gap[j]
        );
    }
}

#[test]
fn a_lifted_bar_leaves_the_cushion_and_lands_on_it_again() {
    let model = Model::from_ron(&bar_on_a_cushion(""), "bar.ron").unwrap();
    // a burst of full input lifts the bar; then it falls back
    let time = [0.0, 0.01, 0.011, 0.03, 0.031, 1.0];
    let u = [0.0, 0.0, 0.2, 0.2, 0.0, 0.0];
    let options = SimulationOptions::new(1, 0.005, 1.0);
    let sim = simulate(&model, &inputs(&model, &time, &u), &options).unwrap();
    let lifted = (0..sim.motion.samples()).filter(|&j| !sim.contact_active[j]).count();
    assert!(lifted > 3, "the bar never left the cushion");
    let highest = sim.contact_gap.iter().cloned().fold(0.0f64, f64::max);
    assert!(highest > 1e-3, "lifted by {highest} m only");
    // no impact impulse: a landing is caught by the stabilisation alone, critically damped, so
    // the point sinks at most v / (e omega) for a landing speed v (the point's 0.8 m q')
    let speed = 0.8 * sim.motion.velocity.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let depth = speed / (std::f64::consts::E * options.contact_stabilisation);
    for j in 0..sim.motion.samples() {
        let (gap, lambda) = (sim.contact_gap[j], sim.constraint_force[j]);
        assert!(lambda >= 0.0, "a pulling contact at sample {j}");
        if !sim.contact_active[j] {
            assert_eq!(lambda, 0.0);
        }
        assert!(
            gap > -1.05 * depth,
            "deep in the cushion at sample {j}: {gap} (bound {depth})"
        );
    }
    // it leaves once and lands once, and ends at rest on the cushion with the static force
    assert!(sim.contact_switches >= 2, "{} switches", sim.contact_switches);
    let last = sim.motion.samples() - 1;
    assert!(sim.contact_active[last] && sim.contact_gap[last].abs() < 1e-6);
    let r = arm([0.0, 0.0, 0.3], [0.2, 0.0, 0.0]);
    let expected = (2.0 * G * 0.3 - r * sim.force[last]) / 0.8;
    assert!((sim.constraint_force[last] - expected).abs() < 1e-3 * expected);
    eprintln!(
        "lifted {highest:.4} m, {} switches, {} inexact evaluations, deepest {:.2e} m (bound {depth:.2e})",
        sim.contact_switches,
        sim.contact_inexact,
        sim.contact_gap.iter().cloned().fold(0.0f64, f64::min)
    );
}

#[test]
fn an_unknown_tension_must_be_prescribed_and_then_acts_as_given() {
    let model = Model::from_ron(&bar_on_a_cushion(TIE), "bar.ron").unwrap();
    assert_eq!(unknowns_without_law(&model), ["tie.tension"]);
    let input = inputs(&model, &[0.0], &[0.0]);
    let mut options = SimulationOptions::new(1, 0.01, 0.1);
    let err = simulate(&model, &input, &options).unwrap_err().to_string();
    assert!(err.contains("`tie.tension`") && err.contains("prescribe"), "{err}");
    options.prescribed = vec![
        PrescribedForce::new("tie.tension", &[0.0], &[1.0]).unwrap(),
        PrescribedForce::new("nothing.tension", &[0.0], &[1.0]).unwrap(),
    ];
    let err = simulate(&model, &input, &options).unwrap_err().to_string();
    assert!(err.contains("`nothing.tension`"), "{err}");
    // a tension of 5 N at 0 s rising to 10 N at 0.1 s lightens the cushion's load by its moment
    options.prescribed = vec![PrescribedForce::new("tie.tension", &[0.0, 0.1], &[5.0, 10.0]).unwrap()];
    let sim = simulate(&model, &input, &options).unwrap();
    assert_eq!(sim.constraint_names, ["cushion.normal", "tie.tension"]);
    let (r, rt) = (
        arm([0.0, 0.0, 0.3], [0.2, 0.0, 0.0]),
        arm([0.0, 0.0, 0.5], [0.8, 0.0, 0.0]),
    );
    for j in 0..sim.motion.samples() {
        let tension = 5.0 + 50.0 * sim.motion.time[j];
        assert!((sim.constraint_force[2 * j + 1] - tension).abs() < 1e-12);
        let expected = (2.0 * G * 0.3 - r * sim.force[j] - rt * tension) / 0.8;
        let lambda = sim.constraint_force[2 * j];
        assert!(
            (lambda - expected).abs() < 1e-6 * expected,
            "sample {j}: {lambda} vs {expected}"
        );
    }
}

#[test]
fn the_command_line_simulates_a_model_with_contacts_and_asks_for_an_unknown_tension() {
    use std::process::Command;
    let dir = std::env::temp_dir().join(format!("myoinverse-forward-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (bar, tied) = (dir.join("bar.ron"), dir.join("tied.ron"));
    std::fs::write(&bar, bar_on_a_cushion("")).unwrap();
    std::fs::write(&tied, bar_on_a_cushion(TIE)).unwrap();
    std::fs::write(dir.join("inputs.csv"), "time,lifter\n0,0\n0.1,0\n").unwrap();
    // start 2 mm above the cushion (beyond the 1 mm in which a contact is in touch), falling
    // at 1 mm/s
    let q0 = -2e-3 / 0.8;
    std::fs::write(
        dir.join("start.csv"),
        format!("time,hinge,hinge.vel\n0,{q0},{}\n", 1e-3 / 0.8),
    )
    .unwrap();
    std::fs::write(dir.join("solution.csv"), "time,tie.tension.force\n0,5\n0.1,5\n").unwrap();
    let run = |model: &std::path::Path, extra: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_myoinverse"))
            .arg("simulate")
            .arg(model)
            .arg("--inputs")
            .arg(dir.join("inputs.csv"))
            .arg("-o")
            .arg(dir.join("out.csv"))
            .args(["--duration", "0.3"])
            .args(extra)
            .output()
            .unwrap()
    };
    let start = dir.join("start.csv");
    let out = run(&bar, &["--initial", start.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let table = myoinverse::io::Table::read(&dir.join("out.csv")).unwrap();
    assert_eq!(table.column("hinge").unwrap()[0], q0);
    let (gap, force) = (
        table.column("cushion.gap").unwrap(),
        table.column("cushion.normal.force").unwrap(),
    );
    assert!((gap[0] - 2e-3).abs() < 1e-8 && force[0] == 0.0, "apart at the start");
    let last = gap.len() - 1;
    assert!(gap[last].abs() < 1e-6 && force[last] > 5.0, "on the cushion at the end");
    // the tie's tension has no law: a clear error, then the solution's column is applied
    let out = run(&tied, &[]);
    assert_eq!(out.status.code(), Some(3));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("`tie.tension`") && err.contains("--prescribe"), "{err}");
    let solution = dir.join("solution.csv");
    let out = run(&tied, &["--prescribe", solution.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let table = myoinverse::io::Table::read(&dir.join("out.csv")).unwrap();
    assert!(table.column("tie.tension.force").unwrap().iter().all(|&t| t == 5.0));
    std::fs::remove_dir_all(&dir).ok();
}
