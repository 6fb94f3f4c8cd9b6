//! OpenSim's Thelen 2003 and Schutte 1993 muscles against OpenSim 4.6's own numbers
//! (tests/data/opensim_muscles/, made by make_reference.py there), their static mode as
//! OpenSim's static optimisation, and their dynamic form's discrete step and inverse.

use myoinverse::inverse::{solve, InverseOptions, SampleStatus};
use myoinverse::muscle::{Interval, Musculotendon};
use myoinverse::{Model, Motion};

const DATA: &str = "tests/data/opensim_muscles";
const DAS3_PASSIVE: &str = "Some(SimmSpline(x: [-5, 0.998, 0.999, 1, 1.1, 1.2, 1.3, 1.4, 1.5, 1.6, 1.601, 1.602, 5], \
                            y: [0, 0, 0, 0, 0.035, 0.12, 0.26, 0.55, 1.17, 2, 2, 2, 2]))";

/// One reference file: the RON dynamics of its muscle and its rows.
struct Reference {
    dynamics: String,
    rows: Vec<[f64; 9]>,
}

fn reference(file: &str, variant: &str) -> Reference {
    let text = std::fs::read_to_string(format!("{DATA}/{file}.csv")).unwrap();
    let mut fields = Vec::new();
    let mut rows = Vec::new();
    for line in text.lines() {
        if let Some(p) = line.strip_prefix("# ") {
            if let Some((k, v)) = p.split_once(" = ") {
                if k == "passive_force_length_curve" {
                    fields.push(format!("{k}: {DAS3_PASSIVE}"));
                } else if k == "min_control" && variant == "Thelen2003" {
                    // optional: its default is minimum_activation
                    fields.push(format!("{k}: Some({})", v.trim()));
                } else {
                    fields.push(format!("{k}: {}", v.trim()));
                }
            }
        } else if !line.starts_with("length") && !line.is_empty() {
            let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
            rows.push(v.try_into().unwrap());
        }
    }
    Reference {
        dynamics: format!("{variant}({})", fields.join(", ")),
        rows,
    }
}

/// A one-DOF model with muscles of these dynamics (RON), each with moment arm `arms[i]` (m).
fn model(dynamics: &[(&str, f64, f64)], criterion: &str) -> Model {
    let muscles: Vec<String> = dynamics
        .iter()
        .enumerate()
        .map(|(i, (d, l0, r))| {
            format!(
                "(name: \"m{i}\", path: ConstantMomentArms(length_at_zero: {l0}, moment_arms: {{\"q\": {r}}}), \
                 dynamics: {d})"
            )
        })
        .collect();
    let text = format!(
        "(name: \"opensim_muscles\", skeleton: SingleJoint(dof: \"q\", inertia: 0.1), muscles: [{}], criterion: {criterion})",
        muscles.join(", ")
    );
    Model::from_ron(&text, "<opensim_muscles test>").unwrap()
}

fn close(ours: f64, theirs: f64, relative: f64, floor: f64) -> bool {
    (ours - theirs).abs() <= relative * theirs.abs().max(floor)
}

/// Our continuous model and static force against OpenSim's at every reference row; returns the
/// largest differences (tendon force N, fibre velocity m/s, activation rate 1/s, static force N).
fn compare(file: &str, variant: &str, static_tolerance: (f64, f64)) -> [f64; 4] {
    let r = reference(file, variant);
    let m = model(&[(&r.dynamics, 0.3, 0.02)], "power(p: 2.0, normalise: activation)");
    let d = &m.muscles[0].dynamics;
    let mut worst = [0.0f64; 4];
    let mut state = [0.0; 2];
    for row in &r.rows {
        let [length, velocity, u, a, lce, force, dlce, dadt, fopt] = *row;
        let mt = Musculotendon { length, velocity };
        let ours_force = d.force(mt, &[a, lce]);
        let mut rates = [0.0; 2];
        d.derivatives(u, mt, &[a, lce], &mut rates);
        let ours_opt = d.static_force(1.0, mt, &mut state);
        let diffs = [ours_force - force, rates[1] - dlce, rates[0] - dadt, ours_opt - fopt];
        for (w, x) in worst.iter_mut().zip(diffs) {
            *w = w.max(x.abs());
        }
        let at = format!("{file} l_m {length} v {velocity} u {u} a {a} l_ce {lce}");
        assert!(
            close(ours_force, force, 1e-9, 1e-3),
            "{at}: force {ours_force} vs {force}"
        );
        assert!(
            close(rates[1], dlce, 1e-9, 1e-6),
            "{at}: fibre velocity {} vs {dlce}",
            rates[1]
        );
        assert!(
            close(rates[0], dadt, 1e-9, 1e-6),
            "{at}: activation rate {} vs {dadt}",
            rates[0]
        );
        assert!(
            (ours_opt - fopt).abs() <= (static_tolerance.0 * fopt.abs()).max(static_tolerance.1),
            "{at}: static force {ours_opt} vs {fopt}"
        );
    }
    println!(
        "{file}: {} rows; largest differences: tendon force {:.1e} N, fibre velocity {:.1e} m/s, activation rate \
         {:.1e} 1/s, static force at a = 1 {:.1e} N",
        r.rows.len(),
        worst[0],
        worst[1],
        worst[2],
        worst[3]
    );
    worst
}

#[test]
fn thelen2003_agrees_with_opensim() {
    // OpenSim inverts the force-velocity curve by Newton's method to 1e-6 (and one more step);
    // ours is the closed form: equal to rounding
    compare("thelen2003", "Thelen2003", (1e-9, 1e-9));
}

#[test]
fn thelen2003_deprecated_agrees_with_opensim() {
    // the static force at a = 1 is OpenSim's isometric force of a compliant tendon, which OpenSim
    // finds to 0.01 N (ERROR_LIMIT of computeIsometricForce); ours is the exact equilibrium
    // (0.01 N, times the force-velocity factor of at most 1.8)
    compare("thelen2003_deprecated", "Thelen2003Deprecated", (0.0, 0.018));
}

#[test]
fn schutte1993_agrees_with_opensim() {
    compare("schutte1993", "Schutte1993", (0.0, 0.018));
}

/// Three synergists of different kinds on one joint, with a slow and a fast part of a motion.
fn synergists(criterion: &str) -> Model {
    let thelen = reference("thelen2003", "Thelen2003").dynamics;
    let deprecated = reference("thelen2003_deprecated", "Thelen2003Deprecated").dynamics;
    let schutte = reference("schutte1993", "Schutte1993").dynamics;
    model(
        &[
            (&thelen, 0.30, 0.02),
            (&deprecated, 0.29, 0.03),
            (&schutte, 0.19, -0.05),
        ],
        criterion,
    )
}

#[test]
fn static_mode_is_opensims_static_optimisation() {
    // sum a^2 with F = a F_opt(l_m, dl_m/dt): the muscles that help (r_i T > 0) and are not on a
    // bound have a_i = lambda r_i F_opt,i (the Lagrange condition), one lambda for all of them
    let model = synergists("power(p: 2.0, normalise: activation)");
    let motion = Motion::sinusoid(model.dof_names(), &[0.3], &[0.5], 1.0, 0.01, 2.0).unwrap();
    let options = InverseOptions {
        static_mode: true,
        ..Default::default()
    };
    let s = solve(&model, &motion, &options).unwrap();
    let n = model.muscles.len();
    let mut checked = 0;
    let mut state = [0.0; 2];
    assert!(s.torque.iter().any(|&t| t > 1.0) && s.torque.iter().any(|&t| t < -1.0));
    for j in 0..s.samples() {
        assert_eq!(s.status[j], SampleStatus::Ok, "sample {j}");
        let torque = s.torque[j];
        let mut lambdas = Vec::new();
        for (i, muscle) in model.muscles.iter().enumerate() {
            // the musculotendon of the sample: l_m = l0 - r q, dl_m/dt = -r q'
            let r = [0.02, 0.03, -0.05][i];
            let l0 = [0.30, 0.29, 0.19][i];
            let mt = Musculotendon {
                length: l0 - r * motion.q(j)[0],
                velocity: -r * motion.qd(j)[0],
            };
            let fopt = muscle.dynamics.static_force(1.0, mt, &mut state);
            let (f, a) = (s.force[j * n + i], s.input[j * n + i]);
            assert!(
                (f - a * fopt).abs() <= 1e-9 * fopt,
                "sample {j} muscle {i}: F {f} != a {a} F_opt {fopt}"
            );
            let [lo, hi] = muscle.dynamics.static_activation_range();
            if r * torque > 0.0 && a > lo + 1e-6 && a < hi - 1e-6 {
                lambdas.push(a / (r * fopt));
            }
        }
        if lambdas.len() >= 2 {
            let spread = lambdas.iter().fold(0.0f64, |m, l| m.max((l - lambdas[0]).abs()));
            assert!(spread <= 1e-7 * lambdas[0], "sample {j}: lambdas {lambdas:?}");
            checked += 1;
        }
    }
    assert!(
        checked > 20,
        "only {checked} samples with every muscle inside its bounds"
    );
    // the activation is written beside the force
    let table = s.to_table();
    let col = |name: &str| {
        table
            .names
            .iter()
            .position(|c| c == name)
            .unwrap_or_else(|| panic!("no column {name}"))
    };
    let (force, activation) = (col("m0.force"), col("m0.activation"));
    assert_eq!(activation, force + 1);
    assert_eq!(table.names.iter().filter(|c| *c == "m0.activation").count(), 1);
}

#[test]
fn the_dynamic_form_inverts_its_discrete_step_and_its_bounds_are_u_0_and_1() {
    let model = synergists("power(p: 2.0)");
    let mut inside = 0;
    for (i, muscle) in model.muscles.iter().enumerate() {
        let d = &muscle.dynamics;
        let mut work = d.new_work();
        let l0 = [0.30, 0.29, 0.19][i];
        for &(a, dl, dt) in &[
            (0.3, 0.0, 0.01),
            (0.05, -0.002, 0.005),
            (0.8, 0.003, 0.01),
            (0.5, 0.001, 0.002),
        ] {
            let mut history = [0.0; 2];
            d.stationary_state(a, l0, &mut history);
            let interval = Interval {
                history: &history,
                lengths: [l0, l0 + dl],
                dt,
            };
            let (mut next, mut back) = ([0.0; 2], [0.0; 2]);
            let bounds = d.dynamic_bounds(&interval, &mut work).unwrap();
            let f0 = d.discrete_step(&interval, 0.0, &mut work, &mut next).unwrap();
            let f1 = d.discrete_step(&interval, 1.0, &mut work, &mut next).unwrap();
            assert_eq!(
                (f0, f1),
                (bounds.lower, bounds.upper),
                "muscle {i}: bounds are the steps of u = 0 and 1"
            );
            for u in [0.1, 0.35, 0.6, 0.9] {
                let force = d.discrete_step(&interval, u, &mut work, &mut next).unwrap();
                assert!(force >= bounds.lower && force <= bounds.upper);
                let bounds = d.dynamic_bounds(&interval, &mut work).unwrap();
                let step = d.invert(&interval, &bounds, force, &mut work, &mut back).unwrap();
                if force - bounds.lower < 1e-9 {
                    // a slack tendon: u = 0 gives the same force, and the inverse its states
                    assert_eq!(step.iterations, 0);
                    continue;
                }
                inside += 1;
                assert!(
                    (step.input - u).abs() < 1e-10,
                    "muscle {i} a {a} dl {dl} dt {dt}: u {u} came back as {}",
                    step.input
                );
                assert!(
                    (back[0] - next[0]).abs() < 1e-12 && (back[1] - next[1]).abs() < 1e-12,
                    "muscle {i} a {a} dl {dl} dt {dt} u {u}: states {back:?} vs {next:?}"
                );
            }
        }
    }
    assert!(inside >= 40, "only {inside} forces strictly inside their bounds");
}

#[test]
fn a_dynamic_solve_round_trips_through_the_forward_simulation() {
    // solve a motion with the three OpenSim muscles, simulate the inputs found, and meet the
    // motion again; the discrete analogue holds each activation over its interval, so the
    // error is of first order in DT (as the paper's)
    let model = synergists("power(p: 2.0, normalise: activation)");
    let mut errors = Vec::new();
    for dt in [0.002, 0.001] {
        let motion = Motion::sinusoid(model.dof_names(), &[0.3], &[0.5], 0.5, dt, 2.0).unwrap();
        let s = solve(&model, &motion, &InverseOptions::default()).unwrap();
        assert!(s.diagnostics.faults.is_empty(), "{s}");
        assert!(s.diagnostics.infeasible.is_empty(), "{s}");
        let trip = myoinverse::compare::round_trip(&model, &s, &motion).unwrap();
        println!("DT {dt}: {s}\nlargest angle error {:.2e} rad", trip.max_position_error);
        errors.push(trip.max_position_error);
    }
    assert!(
        errors[0] < 2e-3 && errors[1] < 0.6 * errors[0],
        "angle errors {errors:?} rad"
    );
}

#[test]
fn bad_properties_are_errors_at_their_line_and_column() {
    let text = |dynamics: &str| {
        format!(
            "(\n  name: \"bad\",\n  skeleton: SingleJoint(dof: \"q\", inertia: 0.1),\n  muscles: [(\n    name: \"m\",\n    \
             path: ConstantMomentArms(length_at_zero: 0.3, moment_arms: {{\"q\": 0.02}}),\n    dynamics: {dynamics},\n  )],\n)"
        )
    };
    let at = |t: &str, needle: &str| {
        let offset = t.find(needle).unwrap();
        let line_start = t[..offset].rfind('\n').map_or(0, |p| p + 1);
        format!(
            "bad.ron:{}:{}: ",
            t[..offset].matches('\n').count() + 1,
            offset - line_start + 1
        )
    };
    for (dynamics, needle, fragment) in [
        (
            "Thelen2003(minimum_activation: 0.0)",
            "minimum_activation",
            "at least 0.01",
        ),
        ("Thelen2003(Flen: 0.9)", "Flen", "greater than 1"),
        (
            "Thelen2003(minimum_activation: 0.05, min_control: Some(0.02))",
            "min_control",
            "cannot be less",
        ),
        (
            "Thelen2003Deprecated(pennation_angle_at_optimal: 1.6)",
            "pennation_angle_at_optimal",
            "pi/2",
        ),
        (
            "Schutte1993(active_force_length_curve: SimmSpline(x: [0.0, 0.0], y: [1.0, 1.0]))",
            "active_force_length_curve",
            "strictly increasing",
        ),
        (
            "Schutte1993(min_control: 0.5, max_control: 0.4)",
            "max_control",
            "min_control < max_control",
        ),
    ] {
        let t = text(dynamics);
        let e = Model::from_ron(&t, "bad.ron").unwrap_err().to_string();
        assert!(
            e.starts_with(&at(&t, needle)) && e.contains(fragment),
            "{dynamics}: {e}"
        );
    }
    // a number out of its range is refused while parsing, at the number
    let t = text("Thelen2003(max_isometric_force: -5.0)");
    let e = Model::from_ron(&t, "bad.ron").unwrap_err().to_string();
    assert!(e.contains("greater than zero"), "{e}");
}

/// A target closer to a bound than the load sharing resolves (BOUND_SNAP_RELATIVE of the gap) is
/// that bound: its states, no search (DAS3's abduction asked for 7e-9 N above a lower bound of
/// 0 N, where the force does not depend on the activation and the search found no root); a
/// target ten times further in is searched for and met.
#[test]
fn a_target_within_the_force_resolution_of_a_bound_is_that_bound() {
    use myoinverse::muscle::{BOUND_SNAP, BOUND_SNAP_RELATIVE};
    let model = synergists("power(p: 2.0)");
    let muscle = &model.muscles[0].dynamics;
    let fmax = muscle.max_isometric_force();
    let mut work = muscle.new_work();
    let mut history = [0.0; 2];
    muscle.stationary_state(0.3, 0.30, &mut history);
    let interval = Interval {
        history: &history,
        lengths: [0.30, 0.30],
        dt: 0.01,
    };
    let bounds = muscle.dynamic_bounds(&interval, &mut work).unwrap();
    let snap = BOUND_SNAP + BOUND_SNAP_RELATIVE * (bounds.upper - bounds.lower);
    let (mut at_lower, mut at_upper, mut next) = ([0.0; 2], [0.0; 2], [0.0; 2]);
    muscle.discrete_step(&interval, 0.0, &mut work, &mut at_lower).unwrap();
    muscle.discrete_step(&interval, 1.0, &mut work, &mut at_upper).unwrap();
    for (force, states, input) in [
        (bounds.lower + 0.5 * snap, at_lower, 0.0),
        (bounds.upper - 0.5 * snap, at_upper, 1.0),
    ] {
        let bounds = muscle.dynamic_bounds(&interval, &mut work).unwrap();
        let step = muscle.invert(&interval, &bounds, force, &mut work, &mut next).unwrap();
        assert_eq!((step.iterations, step.input), (0, input), "F = {force} N");
        assert_eq!(next, states, "F = {force} N: the bound's states");
    }
    let force = bounds.lower + 10.0 * snap;
    let bounds = muscle.dynamic_bounds(&interval, &mut work).unwrap();
    let step = muscle.invert(&interval, &bounds, force, &mut work, &mut next).unwrap();
    assert!(
        step.iterations > 0 && step.input > 0.0,
        "F = {force} N is searched for: {step:?}"
    );
    let met = muscle
        .discrete_step(&interval, step.input, &mut work, &mut next)
        .unwrap();
    assert!((met - force).abs() < 1e-9 * fmax, "{met} vs {force}");
}
