//! The dynamic optimisation: a short run that reaches and holds its target, bounds respected by
//! every step, finite-difference Jacobians against central differences and an analytic one, and
//! a cost that falls at every accepted iteration.

use myoinverse::optimise::{
    central_difference_jacobian, forward_difference_jacobian, minimise, optimise, DynamicOptimisation, LeastSquares,
    LevenbergMarquardt, NodalInputs,
};
use myoinverse::{Model, Result};

/// A small problem on the arm: 6 nodes x 2 muscles, a target of 0.5 rad held over 0.40-0.55 s.
fn small_problem() -> DynamicOptimisation {
    let mut spec = DynamicOptimisation::paper("shoulder", 0.5);
    spec.nodes = (0..6).map(|k| 0.21 + 0.03 * k as f64).collect();
    spec.to = 0.55;
    spec.initial_input = 0.1;
    spec.solver.max_iterations = 25;
    spec.tolerances.abs_tol = 1e-9;
    spec.tolerances.rel_tol = 1e-9;
    spec
}

#[test]
fn a_short_optimisation_reaches_and_holds_the_target() {
    let model = Model::happee1994_arm();
    let spec = small_problem();
    let mut seen = Vec::new();
    let report = optimise(&model, &spec, |p| {
        seen.push(*p);
        true
    })
    .unwrap();
    assert!(
        report.max_position_error < 5e-3,
        "position error {} rad ({})",
        report.max_position_error,
        report.termination
    );
    // every sample from `from` on, in the final simulation
    let sim = &report.simulation;
    for (j, &t) in sim.motion.time.iter().enumerate() {
        if t >= spec.from - 1e-9 {
            assert!(
                (sim.motion.q(j)[0] - 0.5).abs() < 5e-3,
                "q({t}) = {}",
                sim.motion.q(j)[0]
            );
        }
    }
    assert!(
        report.parameters.iter().all(|u| (0.0..=1.0).contains(u)),
        "{:?}",
        report.parameters
    );
    // the counters: every evaluation is one limb and two muscle simulations
    assert_eq!(report.limb_simulations, report.simulations);
    assert_eq!(report.muscle_simulations, 2 * report.simulations);
    assert!(
        report.simulations as usize >= report.iterations * 12,
        "{} simulations",
        report.simulations
    );
    assert_eq!(report.inputs.time.first(), Some(&0.0));
    assert_eq!(report.inputs.values.len(), report.inputs.time.len() * 2);
    // the observer saw the start and each accepted iteration, with a falling cost
    assert_eq!(seen.len(), report.cost_history.len());
    assert!(seen.windows(2).all(|w| w[1].cost < w[0].cost));
}

#[test]
fn the_cost_falls_at_every_accepted_iteration_and_the_gradient_matches_the_cost() {
    let model = Model::happee1994_arm();
    let mut spec = small_problem();
    spec.solver.max_iterations = 6;
    spec.tolerances.abs_tol = 1e-10;
    spec.tolerances.rel_tol = 1e-10;
    let problem = spec.problem(&model).unwrap();
    let report = minimise(&problem, &vec![0.1; problem.parameters()], &spec.solver, |_| true).unwrap();
    assert!(report.cost_history.len() >= 4, "{:?}", report.cost_history);
    for w in report.cost_history.windows(2) {
        assert!(w[1] < w[0], "the cost rose: {:?}", report.cost_history);
    }
    assert_eq!(report.cost, *report.cost_history.last().unwrap());

    // gradient check at an interior point: 2 J' r (forward-difference J) against the central
    // difference of the cost itself
    let x: Vec<f64> = (0..problem.parameters())
        .map(|j| 0.15 + 0.02 * (j % 5) as f64)
        .collect();
    let (m, n) = (problem.residuals(), problem.parameters());
    let mut r = vec![0.0; m];
    problem.evaluate(&x, &mut r).unwrap();
    let mut jac = vec![0.0; m * n];
    forward_difference_jacobian(&problem, &x, &r, 1e-5, &mut jac).unwrap();
    let cost = |x: &[f64]| -> f64 {
        let mut r = vec![0.0; m];
        problem.evaluate(x, &mut r).unwrap();
        r.iter().map(|v| v * v).sum()
    };
    let h = 1e-5;
    for j in [0, 3, n - 1] {
        let g: f64 = 2.0 * (0..m).map(|i| jac[j * m + i] * r[i]).sum::<f64>();
        let (mut xp, mut xm) = (x.clone(), x.clone());
        xp[j] += h;
        xm[j] -= h;
        let fd = (cost(&xp) - cost(&xm)) / (2.0 * h);
        assert!(
            (g - fd).abs() <= 1e-4 * fd.abs().max(1.0),
            "parameter {j}: 2 J'r = {g}, dJ/dx = {fd}"
        );
    }
}

/// r(x) = [x0 - 2, x1 + 1, 3 (x0 x1 - 0.25), exp(x0) - x2, sin(x1 x2)]: smooth, with an analytic
/// Jacobian, and an unconstrained optimum outside the box [0, 1]^3.
struct Toy {
    lower: Vec<f64>,
    upper: Vec<f64>,
}

impl Toy {
    fn new() -> Self {
        Self {
            lower: vec![0.0; 3],
            upper: vec![1.0; 3],
        }
    }
    fn analytic(x: &[f64]) -> Vec<f64> {
        // column-major 5 x 3
        let c = (x[1] * x[2]).cos();
        vec![
            1.0,
            0.0,
            3.0 * x[1],
            x[0].exp(),
            0.0,
            0.0,
            1.0,
            3.0 * x[0],
            0.0,
            x[2] * c,
            0.0,
            0.0,
            0.0,
            -1.0,
            x[1] * c,
        ]
    }
}

impl LeastSquares for Toy {
    fn parameters(&self) -> usize {
        3
    }
    fn residuals(&self) -> usize {
        5
    }
    fn lower(&self) -> &[f64] {
        &self.lower
    }
    fn upper(&self) -> &[f64] {
        &self.upper
    }
    fn evaluate(&self, x: &[f64], r: &mut [f64]) -> Result<()> {
        r.copy_from_slice(&[
            x[0] - 2.0,
            x[1] + 1.0,
            3.0 * (x[0] * x[1] - 0.25),
            x[0].exp() - x[2],
            (x[1] * x[2]).sin(),
        ]);
        Ok(())
    }
}

#[test]
fn the_forward_difference_jacobian_agrees_with_central_differences_and_the_analytic_one() {
    let toy = Toy::new();
    for x in [[0.3, 0.6, 0.45], [0.9, 0.2, 0.7]] {
        let mut r = vec![0.0; 5];
        toy.evaluate(&x, &mut r).unwrap();
        let (mut forward, mut central) = (vec![0.0; 15], vec![0.0; 15]);
        forward_difference_jacobian(&toy, &x, &r, 1e-7, &mut forward).unwrap();
        central_difference_jacobian(&toy, &x, 1e-5, &mut central).unwrap();
        let exact = Toy::analytic(&x);
        for k in 0..15 {
            assert!(
                (forward[k] - central[k]).abs() < 1e-6,
                "entry {k}: forward {} central {}",
                forward[k],
                central[k]
            );
            assert!(
                (central[k] - exact[k]).abs() < 1e-9,
                "entry {k}: central {} exact {}",
                central[k],
                exact[k]
            );
        }
    }
    // on the upper bound the forward difference steps backwards, and still agrees
    let x = [1.0, 1.0, 1.0];
    let mut r = vec![0.0; 5];
    toy.evaluate(&x, &mut r).unwrap();
    let mut forward = vec![0.0; 15];
    forward_difference_jacobian(&toy, &x, &r, 1e-7, &mut forward).unwrap();
    let exact = Toy::analytic(&x);
    for k in 0..15 {
        assert!(
            (forward[k] - exact[k]).abs() < 1e-6,
            "entry {k}: {} vs {}",
            forward[k],
            exact[k]
        );
    }
    // a box narrower than the step is an error, not a panic
    let narrow = Toy {
        lower: vec![0.5; 3],
        upper: vec![0.5; 3],
    };
    assert!(forward_difference_jacobian(&narrow, &[0.5; 3], &r, 1e-7, &mut forward).is_err());
}

#[test]
fn every_step_stays_in_the_box_and_the_solution_is_a_kkt_point_of_it() {
    let toy = Toy::new();
    let settings = LevenbergMarquardt {
        difference_step: 1e-7,
        cost_tolerance: 1e-14,
        ..Default::default()
    };
    let mut inside = true;
    let report = minimise(&toy, &[0.5, 0.5, 0.5], &settings, |it| {
        inside &= it.x.iter().all(|v| (0.0..=1.0).contains(v));
        true
    })
    .unwrap();
    assert!(inside, "an iterate left [0, 1]^3");
    assert!(report.termination.converged(), "{}", report.termination);
    for w in report.cost_history.windows(2) {
        assert!(w[1] < w[0]);
    }
    // KKT on the box with the analytic gradient 2 J' r: zero where free, pointing out where held
    let x = &report.x;
    let jac = Toy::analytic(x);
    let mut r = vec![0.0; 5];
    toy.evaluate(x, &mut r).unwrap();
    let mut on_bound = 0;
    for j in 0..3 {
        let g: f64 = 2.0 * (0..5).map(|i| jac[j * 5 + i] * r[i]).sum::<f64>();
        if x[j] <= 0.0 {
            assert!(g >= -1e-6, "x{j} = 0 with gradient {g}");
            on_bound += 1;
        } else if x[j] >= 1.0 {
            assert!(g <= 1e-6, "x{j} = 1 with gradient {g}");
            on_bound += 1;
        } else {
            assert!(g.abs() < 1e-5, "x{j} = {} free with gradient {g}: {report:?}", x[j]);
        }
    }
    assert!(on_bound >= 1, "the unconstrained optimum lies outside the box: {x:?}");
    // a start outside the box is projected onto it: every iterate the observer sees is inside
    // (an observer returning false only stops the solver, which still returns Ok, so the
    // iterates are recorded and checked, not the result)
    let mut iterates: Vec<Vec<f64>> = Vec::new();
    let report = minimise(&toy, &[5.0, -3.0, 0.5], &settings, |it| {
        iterates.push(it.x.to_vec());
        true
    })
    .unwrap();
    assert!(iterates.len() >= 2, "the observer saw {} iterates", iterates.len());
    assert_eq!(iterates[0], [1.0, 0.0, 0.5], "the start projected onto the box");
    for (k, x) in iterates.iter().chain([&report.x]).enumerate() {
        assert!(
            x.iter().all(|v| (0.0..=1.0).contains(v)),
            "iterate {k} {x:?} left [0, 1]^3"
        );
    }
    // bounds that cross are an error
    let crossed = Toy {
        lower: vec![1.0; 3],
        upper: vec![0.0; 3],
    };
    assert!(minimise(&crossed, &[0.5; 3], &settings, |_| true).is_err());
}

#[test]
fn nodal_inputs_are_zero_outside_and_linear_between_the_nodes() {
    let nodal = NodalInputs::uniform(vec!["a".into(), "b".into()], 0.2, 0.3, 0.05).unwrap();
    assert_eq!(nodal.parameters(), 6);
    let inputs = nodal.inputs(&[0.2, 0.4, 0.6, 0.8, 1.0, 0.0], 0.0, 1.0);
    let mut u = [0.0; 2];
    for (t, expect) in [
        (0.1, [0.0, 0.0]),
        (0.175, [0.1, 0.2]),
        (0.225, [0.4, 0.6]),
        (0.325, [0.5, 0.0]),
        (0.5, [0.0, 0.0]),
    ] {
        inputs.at(t, &mut u);
        assert!(
            (u[0] - expect[0]).abs() < 1e-12 && (u[1] - expect[1]).abs() < 1e-12,
            "u({t}) = {u:?}"
        );
    }
    assert!(NodalInputs::new(vec!["a".into()], vec![0.2]).is_err());
    assert!(NodalInputs::new(vec!["a".into()], vec![0.3, 0.2]).is_err());
    // a target for a DOF the model does not have is an error
    let model = Model::happee1994_arm();
    assert!(DynamicOptimisation::paper("elbow", 1.0).problem(&model).is_err());
}
