//! The criteria: each optimum checked against a closed form, a bisection on the multiplier or
//! a pairwise-exchange search, independently of clarabel, and the torque met to 1e-9 N m.

mod common;

use myoinverse::criterion::{CriterionSpec, MuscleTerms};
use myoinverse::forward::{simulate, Inputs, SimulationOptions};
use myoinverse::inverse::{solve, InverseOptions, SampleStatus};
use myoinverse::load_sharing::{LoadSharing, LoadSharingSettings, MomentArms, SharingStatus};
use myoinverse::Model;

/// The variable u = a + b F of a muscle: (a, b).
type Map = dyn Fn(&MuscleTerms) -> (f64, f64);
/// A criterion's value at the forces, written from its definition.
type Cost = dyn Fn(&[f64]) -> f64;

fn model() -> Model {
    Model::from_file(concat!(env!("CARGO_MANIFEST_DIR"), "/models/four_synergists.ron")).unwrap()
}

/// One sample of load sharing: moment arms r (m), muscle terms.
struct Problem {
    r: Vec<f64>,
    terms: Vec<MuscleTerms>,
}

/// The first-sample (static) problem of the model at q = 0.
fn static_problem(model: &Model) -> Problem {
    let data = model.skeleton.new_data();
    let (mut r, mut terms) = (Vec::new(), Vec::new());
    for (i, m) in model.muscles.iter().enumerate() {
        let mut arm = [0.0];
        let l = m.path.evaluate(&[0.0], &data, &mut arm);
        r.push(arm[0]);
        let mut state = vec![0.0; m.dynamics.layout().len()];
        let lb = m.dynamics.stationary_force(0.0, l, &mut state);
        let ub = m.dynamics.stationary_force(1.0, l, &mut state);
        terms.push(model.criterion_terms(i, lb, ub));
    }
    Problem { r, terms }
}

/// A dynamic sample: bounds and states as the inverse loop would give them (made up, with the
/// signs of a shortening muscle).
fn dynamic_problem(model: &Model) -> Problem {
    let mut p = static_problem(model);
    for (i, t) in p.terms.iter_mut().enumerate() {
        let k = i as f64;
        t.lower = 0.05 * t.fmax + 10.0 * k;
        t.upper = 0.6 * t.fmax - 20.0 * k;
        t.active_state = [0.04 + 0.01 * k, 0.55 - 0.02 * k];
        t.previous_contractile_length = 0.28;
        t.contractile_length = [0.2802 + 0.0001 * k, 0.2790 - 0.0002 * k];
        t.previous_force = 0.3 * t.fmax;
        t.lengths = [0.3, 0.2995];
        t.interval = 0.01;
    }
    p
}

/// Solves `criterion` for torque `torque` (N m); checks the torque, the bounds and the status.
fn share(model: &Model, p: &Problem, criterion: &str, torque: f64) -> Vec<f64> {
    let c = CriterionSpec::parse(criterion)
        .unwrap()
        .build(&model.muscle_names(), model.dof_names())
        .unwrap();
    let n = p.r.len();
    let spans = vec![&[0usize][..]; n];
    let mut arms = MomentArms::with_pattern(1, &spans);
    for i in 0..n {
        arms.set_column(i, &[p.r[i]]);
    }
    let mut sharing = LoadSharing::new(&arms, c.as_ref(), LoadSharingSettings::default()).unwrap();
    let (mut forces, mut reserves) = (vec![0.0; n], vec![0.0]);
    let out = sharing
        .solve(&arms, &[torque], &p.terms, c.as_ref(), &mut forces, &mut reserves)
        .unwrap();
    assert_eq!(out.status, SharingStatus::Solved, "{criterion}");
    let delivered: f64 = forces.iter().zip(&p.r).map(|(f, r)| f * r).sum();
    assert!(
        (delivered - torque).abs() < 1e-9,
        "{criterion}: residual {}",
        delivered - torque
    );
    for (f, t) in forces.iter().zip(&p.terms) {
        assert!(
            *f >= t.lower && *f <= t.upper,
            "{criterion}: {f} outside [{}, {}]",
            t.lower,
            t.upper
        );
    }
    forces
}

/// Muscles above their lower bound by more than 1 N.
fn active(p: &Problem, forces: &[f64]) -> Vec<usize> {
    (0..forces.len())
        .filter(|&i| forces[i] > p.terms[i].lower + 1.0)
        .collect()
}

/// min sum w_i u_i^p, u_i = a_i + b_i F_i, one DOF, by bisection on the multiplier lambda of
/// the KKT conditions p w u^(p-1) b = lambda r (p > 1); muscles with r <= 0 rest on F_lb.
fn power_by_bisection(
    p: &Problem,
    exponent: f64,
    map: &dyn Fn(&MuscleTerms) -> (f64, f64),
    w: &[f64],
    t: f64,
) -> Vec<f64> {
    let forces = |lambda: f64| -> Vec<f64> {
        (0..p.r.len())
            .map(|i| {
                let m = &p.terms[i];
                if p.r[i] <= 0.0 {
                    return m.lower;
                }
                let (a, b) = map(m);
                let u = (lambda * p.r[i] / (exponent * w[i] * b)).powf(1.0 / (exponent - 1.0));
                ((u - a) / b).clamp(m.lower, m.upper)
            })
            .collect()
    };
    let torque = |f: &[f64]| f.iter().zip(&p.r).map(|(f, r)| f * r).sum::<f64>();
    let (mut lo, mut hi) = (1e-30f64, 1e30f64);
    for _ in 0..400 {
        let mid = (lo * hi).sqrt();
        if torque(&forces(mid)) < t {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    forces((lo * hi).sqrt())
}

fn assert_close(a: &[f64], b: &[f64], tol: f64, what: &str) {
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        assert!(
            (x - y).abs() <= tol * (1.0 + y.abs()),
            "{what}: muscle {i}: {x} vs {y}\n{a:?}\n{b:?}"
        );
    }
}

#[test]
fn p_1_recruits_only_the_largest_moment_arm_and_matches_the_greedy_answer() {
    let m = model();
    let p = static_problem(&m);
    let forces = share(&m, &p, "power(p: 1.0)", 30.0);
    assert_eq!(active(&p, &forces), [0], "{forces:?}");
    // greedy: every other muscle rests, flexor_a (5 cm) takes the rest of the torque
    let rest: f64 = (1..5).map(|i| p.r[i] * p.terms[i].lower).sum();
    assert!((forces[0] - (30.0 - rest) / p.r[0]).abs() < 1e-6);
    // past flexor_a's capacity the next largest arm is recruited, still no more
    let forces = share(&m, &p, "power(p: 1.0)", 70.0);
    assert_eq!(active(&p, &forces), [0, 1]);
    assert_eq!(forces[0], p.terms[0].upper);
}

#[test]
fn p_2_and_p_3_recruit_every_synergist_and_match_the_multiplier_bisection() {
    let m = model();
    let p = static_problem(&m);
    let force = |_: &MuscleTerms| (0.0, 1.0);
    let fmax = |t: &MuscleTerms| (0.0, 1.0 / t.fmax);
    let stress = |t: &MuscleTerms| (0.0, 1.0 / t.pcsa.unwrap());
    let uniform = vec![1.0; 5];
    let by_pcsa: Vec<f64> = p.terms.iter().map(|t| t.pcsa.unwrap()).collect();
    let mean = by_pcsa.iter().sum::<f64>() / 5.0;
    let by_pcsa: Vec<f64> = by_pcsa.iter().map(|v| v / mean).collect();
    let cases: [(&str, f64, &Map, &Vec<f64>); 6] = [
        ("power(p: 2.0)", 2.0, &force, &uniform),
        ("power(p: 3.0)", 3.0, &force, &uniform),
        ("power(p: 3.0, normalise: stress)", 3.0, &stress, &uniform),
        ("power(p: 1.5, normalise: fmax)", 1.5, &fmax, &uniform),
        ("power(p: 4.5, normalise: fmax, weights: pcsa)", 4.5, &fmax, &by_pcsa),
        (
            "power(p: 2.0, normalise: stress, weights: pcsa)",
            2.0,
            &stress,
            &by_pcsa,
        ),
    ];
    for (text, exponent, map, w) in cases {
        let forces = share(&m, &p, text, 40.0);
        let expected = power_by_bisection(&p, exponent, map, w, 40.0);
        assert_close(&forces, &expected, 1e-9, text);
        assert_eq!(active(&p, &forces), [0, 1, 2, 3], "{text}: {forces:?}");
    }
    // the higher the power, the more evenly the synergists share (relative spread of F/Fmax)
    let spread = |text: &str| {
        let f = share(&m, &p, text, 40.0);
        let u: Vec<f64> = (0..4).map(|i| f[i] / p.terms[i].fmax).collect();
        u.iter().cloned().fold(0.0, f64::max) / u.iter().cloned().fold(f64::MAX, f64::min)
    };
    assert!(spread("power(p: 3.0, normalise: fmax)") < spread("power(p: 2.0, normalise: fmax)"));
}

#[test]
fn min_max_equalises_the_normalised_forces_of_the_active_muscles() {
    let m = model();
    let p = static_problem(&m);
    for (text, s) in [
        (
            "min_max()",
            Box::new(|t: &MuscleTerms| t.fmax) as Box<dyn Fn(&MuscleTerms) -> f64>,
        ),
        (
            "min_max(normalise: stress)",
            Box::new(|t: &MuscleTerms| t.pcsa.unwrap()),
        ),
    ] {
        let forces = share(&m, &p, text, 40.0);
        // closed form: F_i = t s_i for the synergists, the antagonist at rest
        let t = (40.0 - p.r[4] * p.terms[4].lower) / (0..4).map(|i| p.r[i] * s(&p.terms[i])).sum::<f64>();
        let expected: Vec<f64> = (0..5)
            .map(|i| if i < 4 { t * s(&p.terms[i]) } else { p.terms[4].lower })
            .collect();
        assert_close(&forces, &expected, 1e-6, text);
        assert_eq!(active(&p, &forces), [0, 1, 2, 3]);
    }
}

#[test]
fn activation_on_a_dynamic_sample_matches_the_multiplier_bisection() {
    let m = model();
    let p = dynamic_problem(&m);
    let map = |t: &MuscleTerms| t.activation_map();
    let volume: Vec<f64> = p.terms.iter().map(|t| t.volume.unwrap()).collect();
    let mean = volume.iter().sum::<f64>() / 5.0;
    let volume: Vec<f64> = volume.iter().map(|v| v / mean).collect();
    for (text, exponent, w) in [
        ("activation()", 2.0, vec![1.0; 5]),
        ("activation(p: 3.0, weights: volume)", 3.0, volume.clone()),
        ("power(p: 2.5, normalise: activation, weights: volume)", 2.5, volume),
    ] {
        let forces = share(&m, &p, text, 40.0);
        assert_close(&forces, &power_by_bisection(&p, exponent, &map, &w, 40.0), 1e-9, text);
    }
    // the active state at the bounds is exact, and the full-activation force lies on the line
    let t = &p.terms[1];
    let (a, b) = t.activation_map();
    assert!((a + b * t.lower - t.active_state[0]).abs() < 1e-12 && (a + b * t.upper - t.active_state[1]).abs() < 1e-12);
    assert!((a + b * t.full_activation_force() - 1.0).abs() < 1e-12);
    // at the first sample the variable is the stationary activation: A = 1 at Fmax
    assert!((static_problem(&m).terms[1].full_activation_force() - 2000.0).abs() < 1e-9);
}

/// The mechanical power of muscle i (W) at force f, written from its definition.
fn power_of(t: &MuscleTerms, contractile: bool, f: f64) -> f64 {
    if !contractile {
        return 0.5 * (t.previous_force + f) * (t.lengths[0] - t.lengths[1]) / t.interval;
    }
    let lce = |f: f64| {
        t.contractile_length[0]
            + (f - t.lower) * (t.contractile_length[1] - t.contractile_length[0]) / (t.upper - t.lower)
    };
    let work = |f: f64| 0.5 * (t.previous_force + f) * (t.previous_contractile_length - lce(f));
    // linearised at the previous force
    let (f0, h) = (t.previous_force.clamp(t.lower, t.upper), 1e-3);
    (work(f0) + (work(f0 + h) - work(f0 - h)) / (2.0 * h) * (f - f0)) / t.interval
}

/// No exchange of force between two muscles that keeps the torque lowers `cost` by more
/// than `tol`: for a separable convex criterion with one torque this is optimality.
fn assert_no_better_exchange(p: &Problem, forces: &[f64], cost: &Cost, tol: f64, what: &str) {
    let j0 = cost(forces);
    let n = forces.len();
    for a in 0..n {
        for b in 0..n {
            if a == b || p.r[a] == 0.0 {
                continue;
            }
            for step in [1e-3, 1e-2, 0.1, 1.0, 10.0, 100.0] {
                // move b by +step, a by -step r_b / r_a: the torque stays
                let mut f = forces.to_vec();
                f[b] += step;
                f[a] -= step * p.r[b] / p.r[a];
                if f[a] < p.terms[a].lower || f[a] > p.terms[a].upper || f[b] > p.terms[b].upper {
                    continue;
                }
                assert!(
                    cost(&f) >= j0 - tol,
                    "{what}: moving {step} N from {a} to {b} lowers J by {}",
                    j0 - cost(&f)
                );
            }
        }
    }
}

#[test]
fn mechanical_power_and_sums_admit_no_better_exchange() {
    let m = model();
    let p = dynamic_problem(&m);
    let terms = p.terms.clone();
    let squares = move |f: &[f64]| f.iter().map(|f| f * f).sum::<f64>();
    let ce = {
        let terms = terms.clone();
        move |f: &[f64], pos: f64, neg: f64| -> f64 {
            (0..f.len())
                .map(|i| {
                    let w = power_of(&terms[i], true, f[i]);
                    pos * w.max(0.0) + neg * (-w).max(0.0)
                })
                .sum()
        }
    };
    let mt = {
        let terms = terms.clone();
        move |f: &[f64]| -> f64 { (0..f.len()).map(|i| power_of(&terms[i], false, f[i]).max(0.0)).sum() }
    };
    let ce2 = ce.clone();
    let cases: Vec<(&str, Box<Cost>)> = vec![
        (
            "sum([(1e-4, power(p: 2.0)), (1.0, mechanical_power())])",
            Box::new(move |f| 1e-4 * squares(f) + ce(f, 1.0, 0.0)),
        ),
        (
            "sum([(1e-4, power(p: 2.0)), (1.0, mechanical_power(positive: 1.0, negative: 0.3))])",
            Box::new(move |f| 1e-4 * squares(f) + ce2(f, 1.0, 0.3)),
        ),
        (
            "sum([(1e-4, power(p: 2.0)), (1.0, mechanical_power(element: musculotendon))])",
            Box::new(move |f| 1e-4 * squares(f) + mt(f)),
        ),
        (
            "sum([(1.0, power(p: 3.0, normalise: fmax)), (0.5, activation(p: 2.0))])",
            Box::new(move |f| {
                (0..5)
                    .map(|i| {
                        let (a, b) = terms[i].activation_map();
                        (f[i] / terms[i].fmax).powi(3) + 0.5 * (a + b * f[i]).powi(2)
                    })
                    .sum()
            }),
        ),
    ];
    for (text, cost) in cases {
        let forces = share(&m, &p, text, 40.0);
        assert_no_better_exchange(&p, &forces, cost.as_ref(), 1e-7 * cost(&forces).abs().max(1e-3), text);
    }
}

#[test]
fn reserves_in_the_criterion_take_what_the_muscles_cannot_deliver_at_their_weight() {
    let m = model();
    let p = static_problem(&m);
    let n = p.r.len();
    let spans = vec![&[0usize][..]; n];
    let mut arms = MomentArms::with_pattern(1, &spans);
    (0..n).for_each(|i| arms.set_column(i, &[p.r[i]]));
    let capacity: f64 = (0..4).map(|i| p.r[i] * p.terms[i].upper).sum::<f64>() + p.r[4] * p.terms[4].lower;
    let reserve_at = |weight: f64| {
        let text = format!("sum([(1.0, power(p: 2.0, normalise: fmax)), (1.0, reserves(weight: {weight:e}))])");
        let c = CriterionSpec::parse(&text)
            .unwrap()
            .build(&m.muscle_names(), m.dof_names())
            .unwrap();
        let mut sharing = LoadSharing::new(&arms, c.as_ref(), LoadSharingSettings::default()).unwrap();
        let (mut forces, mut reserves) = (vec![0.0; n], vec![0.0]);
        let out = sharing
            .solve(
                &arms,
                &[capacity + 10.0],
                &p.terms,
                c.as_ref(),
                &mut forces,
                &mut reserves,
            )
            .unwrap();
        assert_eq!(out.status, SharingStatus::Infeasible { dofs: vec![0] });
        let delivered: f64 = forces.iter().zip(&p.r).map(|(f, r)| f * r).sum();
        assert!((delivered + reserves[0] - capacity - 10.0).abs() < 1e-9);
        reserves[0]
    };
    assert!(
        (reserve_at(1e6) - 10.0).abs() < 1e-3,
        "a dear reserve takes only the shortfall"
    );
    assert!(reserve_at(1e-3) > 15.0, "a cheap reserve takes more than the shortfall");
}

#[test]
fn every_criterion_meets_the_torque_on_a_simulated_motion() {
    let sim = flexion(&model());
    for text in [
        "power(p: 2.0)",
        "power(p: 1.0)",
        "power(p: 3.0, normalise: stress)",
        "min_max()",
        "activation(p: 2.0, weights: volume)",
        "sum([(1.0, activation()), (0.001, mechanical_power())])",
    ] {
        let model = model().with_criterion(CriterionSpec::parse(text).unwrap()).unwrap();
        let s = solve(&model, &sim.motion, &InverseOptions::default()).unwrap();
        assert!(
            s.diagnostics.max_residual < 1e-9,
            "{text}: residual {}",
            s.diagnostics.max_residual
        );
        assert!(
            s.status.iter().all(|st| *st == SampleStatus::Ok),
            "{text}: {:?}",
            s.status.iter().find(|st| **st != SampleStatus::Ok)
        );
    }
}

#[test]
fn the_fast_path_reaches_clarabels_optimum_for_quadratic_and_power_criteria() {
    let sim = flexion(&model());
    for text in [
        "power(p: 2.0, normalise: fmax)",
        "power(p: 3.0, normalise: stress)",
        "power(p: 1.5)",
    ] {
        let model = model().with_criterion(CriterionSpec::parse(text).unwrap()).unwrap();
        let (fast, slow) = common::fast_and_clarabel(&model, &sim.motion);
        assert!(
            fast.diagnostics.fast_path_solves > fast.samples() as u64 / 2,
            "{text}: {:?}",
            fast.diagnostics
        );
        assert!(fast.diagnostics.max_residual < 1e-9, "{text}");
        common::assert_same_forces(&fast, &slow, 1e-6, text);
    }
}

/// A flexion burst then a hold on the four synergists: flexors on, the extensor low.
fn flexion(m: &Model) -> myoinverse::forward::Simulation {
    let time = vec![0.0, 0.05, 0.15, 0.3, 0.4];
    let mut values = Vec::new();
    for l in [0.02, 0.4, 0.25, 0.15, 0.15] {
        values.extend([l, l * 0.8, l * 0.6, l * 0.4, 0.03]);
    }
    let inputs = Inputs {
        muscle_names: m.muscle_names(),
        time,
        values,
    };
    simulate(m, &inputs, &SimulationOptions::new(1, 0.005, 0.4)).unwrap()
}

#[test]
fn the_syntax_is_readable_and_mistakes_are_clear_errors() {
    let m = model();
    let build = |text: &str| CriterionSpec::parse(text).and_then(|c| c.build(&m.muscle_names(), m.dof_names()));
    for ok in [
        "power(p: 3.0, normalise: stress)",
        "power(p: 3, weights: explicit({\"flexor_a\": 2.0}))",
        "min_max(normalise: fmax, secondary: 1e-4)",
        "activation()",
        "mechanical_power(element: musculotendon, positive: 1.0, negative: 0.25, weights: volume)",
        "sum([(1.0, power(p: 2.0)), (0.1, activation(p: 2.0)), (1.0, reserves(weight: 1e4, per_dof: {\"elbow\": 1e5}))])",
    ] {
        let c = build(ok).unwrap_or_else(|e| panic!("{ok}: {e}"));
        assert!(!c.describe().is_empty());
    }
    let message = |text: &str| build(text).unwrap_err().to_string();
    assert!(
        message("power(q: 2.0)").contains("unknown field `q`"),
        "{}",
        message("power(q: 2.0)")
    );
    assert!(message("power(p: 0.5)").contains("p must be a number >= 1"));
    assert!(
        message("powr(p: 2.0)").contains("expected one of"),
        "{}",
        message("powr(p: 2.0)")
    );
    assert!(message("power(weights: explicit({\"biceps\": 2.0}))").contains("`biceps`, which is not a muscle"));
    assert!(message("reserves(weight: 1.0)").contains("write it in a sum"));
    assert!(
        message("sum([(1.0, power()), (1.0, reserves(weight: 1.0, per_dof: {\"knee\": 1.0}))])").contains("`knee`")
    );
    assert!(message("sum([(-1.0, power())])").contains(">= 0"));
    // a criterion that needs a PCSA on a model without one, from the model file and from code
    let arm = Model::happee1994_arm();
    let e = arm
        .with_criterion(CriterionSpec::parse("power(normalise: stress)").unwrap())
        .unwrap_err();
    assert!(e.to_string().contains("`pcsa`"), "{e}");
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/models/four_synergists.ron")).unwrap();
    let text = text.replace(
        "criterion: power(p: 2.0, normalise: force, weights: uniform)",
        "criterion: power(p: 3.0, normalise: stress)",
    );
    assert!(Model::from_ron(&text, "x.ron")
        .unwrap()
        .criterion
        .describe()
        .starts_with("power(p: 3.0, normalise: stress"));
}
