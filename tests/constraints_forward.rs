//! Constraint elements in the forward model: a bar on a hinge resting on a cushion (a point on
//! an ellipsoid) under gravity, with one muscle and a tie whose tension is prescribed or held
//! at a length limit. The contact's multiplier is the hand-computed normal force, the point
//! stays on the surface, and a lifted bar leaves the cushion and lands on it again; a bar
//! hanging on the tie is held by the hand-computed tension, a slack tie carries nothing, and a
//! tie whose limit L(t) changes lowers and raises the bar along the pose that length gives.

mod common;

use myoinverse::forward::{simulate, unknowns_without_law, Inputs, LengthLimit, PrescribedForce, SimulationOptions};
use myoinverse::{Model, Motion};
use nalgebra::Vector3;

use common::bar::{bar_on_a_cushion, bar_with};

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

/// The tie's length (m) at hinge angle q: from the bar's point (0.8 cos q, 0, -0.8 sin q) to
/// the ground's (0, 0, 0.5), l^2 = 0.89 + 0.8 sin q.
fn tie_length(q: f64) -> f64 {
    (0.89 + 0.8 * q.sin()).sqrt()
}

/// A constant limit L on the tie.
fn constant_limit(length: f64) -> LengthLimit {
    LengthLimit::new("tie.tension", &[0.0], &[length], &[0.0], &[0.0]).unwrap()
}

#[test]
fn a_bar_hanging_on_a_tie_at_its_length_limit_is_held_by_the_hand_computed_tension() {
    // no cushion: the tie alone holds the bar horizontal against gravity, as long as it may
    // not get longer than it is at q = 0
    let model = Model::from_ron(&bar_with(TIE), "hanging.ron").unwrap();
    let mut options = SimulationOptions::new(1, 0.01, 0.3);
    options.length_limits = vec![constant_limit(tie_length(0.0))];
    let sim = simulate(&model, &inputs(&model, &[0.0], &[0.0]), &options).unwrap();
    assert_eq!(sim.constraint_names, ["tie.tension"]);
    assert_eq!(sim.contact_names, ["tie"]);
    let (r, rt) = (
        arm([0.0, 0.0, 0.3], [0.2, 0.0, 0.0]),
        arm([0.0, 0.0, 0.5], [0.8, 0.0, 0.0]),
    );
    // rt = 0.8 x 0.5 / l(0): the tie's moment arm about the hinge
    assert!((rt - 0.4 / tie_length(0.0)).abs() < 1e-15);
    for j in 0..sim.motion.samples() {
        // statics about the hinge: M g 0.3 = r F + rt T
        let expected = (2.0 * G * 0.3 - r * sim.force[j]) / rt;
        let tension = sim.constraint_force[j];
        assert!(
            (tension - expected).abs() < 1e-6 * expected,
            "sample {j}: tension {tension} N, by hand {expected} N"
        );
        assert!(sim.contact_active[j], "slack at sample {j}");
        assert!(sim.contact_gap[j].abs() < 1e-9, "gap {}", sim.contact_gap[j]);
        assert!(sim.motion.q(j)[0].abs() < 1e-8, "q {}", sim.motion.q(j)[0]);
    }
    let table = sim.to_table();
    assert!(table.column("tie.gap").is_some() && table.column("tie.active").is_some());
}

#[test]
fn a_tie_shorter_than_its_limit_is_slack_and_carries_nothing() {
    // on the cushion, the tie 0.5 mm short of its limit (inside the 1 mm in which it takes part
    // in the complementarity problem): released, tension 0, the cushion carries the bar alone
    let model = Model::from_ron(&bar_on_a_cushion(TIE), "bar.ron").unwrap();
    let mut options = SimulationOptions::new(1, 0.01, 0.2);
    options.length_limits = vec![constant_limit(tie_length(0.0) + 5e-4)];
    let sim = simulate(&model, &inputs(&model, &[0.0], &[0.0]), &options).unwrap();
    assert_eq!(sim.contact_names, ["cushion", "tie"]);
    let r = arm([0.0, 0.0, 0.3], [0.2, 0.0, 0.0]);
    for j in 0..sim.motion.samples() {
        let (normal, tension) = (sim.constraint_force[2 * j], sim.constraint_force[2 * j + 1]);
        assert_eq!(tension, 0.0, "sample {j}");
        assert!(!sim.contact_active[2 * j + 1] && sim.contact_active[2 * j]);
        assert!((sim.contact_gap[2 * j + 1] - 5e-4).abs() < 1e-9);
        let expected = (2.0 * G * 0.3 - r * sim.force[j]) / 0.8;
        assert!(
            (normal - expected).abs() < 1e-6 * expected,
            "sample {j}: {normal} vs {expected}"
        );
    }
}

#[test]
fn a_tie_whose_limit_changes_over_time_moves_the_bar_along_the_pose_that_length_gives() {
    // the bar hanging on the tie, its limit L(t) = L0 + A (1 - cos w t): let out by 2 A and
    // taken in again twice a second; the bar must follow q(t) = asin((L^2 - 0.89) / 0.8), and
    // the tension must close the equations of motion (inverse dynamics of the forward q, q',
    // q'' = the muscle's torque + T C with C = -dl/dq)
    let model = Model::from_ron(&bar_with(TIE), "hanging.ron").unwrap();
    let (l0, a, w) = (tie_length(0.0), 0.01, 4.0 * std::f64::consts::PI);
    let time: Vec<f64> = (0..=200).map(|j| j as f64 * 2.5e-3).collect();
    let series = |f: &dyn Fn(f64) -> f64| time.iter().map(|&t| f(t)).collect::<Vec<_>>();
    let limit = LengthLimit::new(
        "tie.tension",
        &time,
        &series(&|t| l0 + a * (1.0 - (w * t).cos())),
        &series(&|t| a * w * (w * t).sin()),
        &series(&|t| a * w * w * (w * t).cos()),
    )
    .unwrap();
    let mut options = SimulationOptions::new(1, 0.005, 0.5);
    options.length_limits = vec![limit];
    let sim = simulate(&model, &inputs(&model, &[0.0], &[0.0]), &options).unwrap();
    let mut data = model.skeleton.new_data();
    let (mut worst_q, mut worst_gap) = (0.0f64, 0.0f64);
    for j in 0..sim.motion.samples() {
        let t = sim.motion.time[j];
        let length = l0 + a * (1.0 - (w * t).cos());
        let by_hand = ((length * length - 0.89) / 0.8).asin();
        let (q, qd, qdd) = (sim.motion.q(j)[0], sim.motion.qd(j)[0], sim.motion.acceleration[j]);
        worst_q = worst_q.max((q - by_hand).abs());
        worst_gap = worst_gap.max(sim.contact_gap[j].abs());
        let tension = sim.constraint_force[j];
        assert!(sim.contact_active[j] && tension > 0.0, "slack at {t} s");
        let mut tau = [0.0];
        model
            .skeleton
            .inverse_dynamics(&[q], &[qd], &[qdd], &[0.0], &mut data, &mut tau);
        let h = 1e-6;
        let dl = (tie_length(q + h) - tie_length(q - h)) / (2.0 * h);
        let delivered = sim.torque[j] - tension * dl;
        assert!(
            (tau[0] - delivered).abs() < 1e-6 * (1.0 + tau[0].abs()),
            "{t} s: ID {} delivered {delivered}",
            tau[0]
        );
    }
    // the rheonomic terms L' and L'' keep the tie on its limit (without them it would lag by
    // about 2 L' / omega = 2.5 mm at the fastest)
    assert!(worst_gap < 1e-6, "gap up to {worst_gap} m");
    assert!(worst_q < 2e-6, "q off the pose of L(t) by up to {worst_q} rad");
    let travel = sim.motion.position.iter().cloned().fold(0.0f64, f64::max);
    assert!(travel > 0.02, "the bar moved by {travel} rad only");
    eprintln!("tie at L(t): q within {worst_q:.1e} rad of the pose, gap within {worst_gap:.1e} m");
}

#[test]
fn a_length_limit_from_a_motion_has_the_hand_computed_length_rate_and_acceleration() {
    // q = 0.3 sin 2t: with u = l^2 = 0.89 + 0.8 sin q, L = sqrt u, L' = u' / 2L and L'' =
    // u'' / 2L - u'^2 / 4L^3
    let model = Model::from_ron(&bar_with(TIE), "hanging.ron").unwrap();
    let time: Vec<f64> = (0..=20).map(|j| j as f64 * 0.05).collect();
    let q: Vec<f64> = time.iter().map(|t| 0.3 * (2.0 * t).sin()).collect();
    let qd: Vec<f64> = time.iter().map(|t| 0.6 * (2.0 * t).cos()).collect();
    let qdd: Vec<f64> = time.iter().map(|t| -1.2 * (2.0 * t).sin()).collect();
    let motion = Motion {
        dof_names: model.dof_names().to_vec(),
        time: time.clone(),
        position: q.clone(),
        velocity: qd.clone(),
        acceleration: qdd.clone(),
        external: vec![0.0; time.len()],
    };
    let limit = LengthLimit::from_motion(&model, "tie.tension", &motion).unwrap();
    for j in 0..time.len() {
        let l = tie_length(q[j]);
        let du = 0.8 * q[j].cos() * qd[j];
        let ddu = 0.8 * (-q[j].sin() * qd[j] * qd[j] + q[j].cos() * qdd[j]);
        let (rate, acceleration) = (du / (2.0 * l), ddu / (2.0 * l) - du * du / (4.0 * l * l * l));
        assert!((limit.length[j] - l).abs() < 1e-14);
        assert!((limit.rate[j] - rate).abs() < 1e-13, "{j}: {} vs {rate}", limit.rate[j]);
        assert!(
            (limit.acceleration[j] - acceleration).abs() < 1e-7,
            "{j}: {} vs {acceleration}",
            limit.acceleration[j]
        );
    }
    // only a ligament's tension has a length; a contact's normal force has none
    let tied = Model::from_ron(&bar_on_a_cushion(TIE), "bar.ron").unwrap();
    let err = LengthLimit::from_motion(&tied, "cushion.normal", &motion)
        .unwrap_err()
        .to_string();
    assert!(err.contains("no length"), "{err}");
    assert!(LengthLimit::from_motion(&tied, "nothing.tension", &motion).is_err());
    // a limit must name a tie of the model, and a tie is limited or prescribed, not both
    let input = inputs(&tied, &[0.0], &[0.0]);
    let mut options = SimulationOptions::new(1, 0.01, 0.1);
    options.length_limits = vec![LengthLimit::new("cushion.normal", &[0.0], &[1.0], &[0.0], &[0.0]).unwrap()];
    let err = simulate(&tied, &input, &options).unwrap_err().to_string();
    assert!(err.contains("`cushion.normal`") && err.contains("no length"), "{err}");
    options.length_limits = vec![constant_limit(1.0)];
    options.prescribed = vec![PrescribedForce::new("tie.tension", &[0.0], &[1.0]).unwrap()];
    let err = simulate(&tied, &input, &options).unwrap_err().to_string();
    assert!(err.contains("both"), "{err}");
    // (the tie prescribed, the limit naming no unknown)
    options.length_limits = vec![LengthLimit::new("nothing.tension", &[0.0], &[1.0], &[0.0], &[0.0]).unwrap()];
    let err = simulate(&tied, &input, &options).unwrap_err().to_string();
    assert!(err.contains("length limit `nothing.tension`"), "{err}");
}

#[test]
fn the_command_line_holds_a_tie_at_its_length_in_a_motion_and_rejects_bad_tie_input() {
    use std::process::Command;
    let dir = std::env::temp_dir().join(format!("myoinverse-forward-ties-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let hanging = dir.join("hanging.ron");
    std::fs::write(&hanging, bar_with(TIE)).unwrap();
    std::fs::write(dir.join("inputs.csv"), "time,lifter\n0,0\n0.1,0\n").unwrap();
    // the bar held horizontal: the tie's length at q = 0 throughout
    std::fs::write(
        dir.join("held.csv"),
        "time,hinge,hinge.vel,hinge.acc\n0,0,0,0\n0.05,0,0,0\n0.1,0,0,0\n",
    )
    .unwrap();
    std::fs::write(dir.join("positions.csv"), "time,hinge\n0,0\n0.1,0\n").unwrap();
    std::fs::write(dir.join("solution.csv"), "time,tie.tension.force\n0,5\n0.1,5\n").unwrap();
    let path = |name: &str| dir.join(name).to_str().unwrap().to_string();
    let run = |extra: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_myoinverse"))
            .arg("simulate")
            .arg(&hanging)
            .arg("--inputs")
            .arg(dir.join("inputs.csv"))
            .arg("-o")
            .arg(dir.join("out.csv"))
            .args(["--duration", "0.1"])
            .args(extra)
            .output()
            .unwrap()
    };
    let out = run(&["--tie-lengths", &path("held.csv")]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let table = myoinverse::io::Table::read(&dir.join("out.csv")).unwrap();
    let (q, tension) = (
        table.column("hinge").unwrap(),
        table.column("tie.tension.force").unwrap(),
    );
    assert!(q.iter().all(|v| v.abs() < 1e-8), "the tie let the bar fall");
    assert!(tension.iter().all(|&t| t > 10.0), "{tension:?}");
    // bad input: a motion without derivatives, both treatments, neither
    let out = run(&["--tie-lengths", &path("positions.csv")]);
    assert_eq!(out.status.code(), Some(3));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("hinge.vel"), "{err}");
    let out = run(&["--tie-lengths", &path("held.csv"), "--prescribe", &path("solution.csv")]);
    assert_eq!(out.status.code(), Some(3));
    assert!(String::from_utf8_lossy(&out.stderr).contains("not both"));
    let out = run(&[]);
    assert_eq!(out.status.code(), Some(3));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--tie-lengths") && err.contains("--prescribe"), "{err}");
    // `solve --ties` takes `length` or `force`, and only with --round-trip
    let solve = |extra: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_myoinverse"))
            .arg("solve")
            .arg(&hanging)
            .arg(dir.join("held.csv"))
            .arg("-o")
            .arg(dir.join("solved.csv"))
            .args(extra)
            .output()
            .unwrap()
    };
    let out = solve(&["--round-trip", &path("trip.csv"), "--ties", "spring"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("spring"));
    let out = solve(&["--ties", "force"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--round-trip"));
    std::fs::remove_dir_all(&dir).ok();
}
