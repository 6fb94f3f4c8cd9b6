//! Schutte's fibre and tendon behind the paper's excitation and active-state stages
//! (`Schutte1993(..., activation: Happee1994(...))`, the muscle of the bundled shoulder): its
//! states and lags, the discrete step against its stage-by-stage inverse and its bounds, a step
//! response of the discrete analogue against the continuous model integrated finely, and a
//! dynamic solve with the states in the solution's table.

use myoinverse::integrate::{KuttaMerson, Tolerances};
use myoinverse::inverse::{solve, InverseOptions};
use myoinverse::muscle::{ContractionMethod, Interval, MuscleDynamics, Musculotendon};
use myoinverse::{Model, Motion};

const DAS3_PASSIVE: &str = "Some(SimmSpline(x: [-5, 0.998, 0.999, 1, 1.1, 1.2, 1.3, 1.4, 1.5, 1.6, 1.601, 1.602, 5], \
                            y: [0, 0, 0, 0, 0.035, 0.12, 0.26, 0.55, 1.17, 2, 2, 2, 2]))";

/// A DAS3 element's row of muscles_osim_dasproject.csv.
#[derive(Clone, Copy)]
struct Element {
    name: &'static str,
    /// Fmax (N), l_opt (m), l_s (m), pennation at optimum (rad).
    fmax: f64,
    lopt: f64,
    slack: f64,
    pennation: f64,
    /// Schutte's activation1, activation2 (per time_scale).
    a1: f64,
    a2: f64,
    /// DAS3's tact and tdeact (s).
    tact: f64,
    tdeact: f64,
}

const fn element(name: &'static str, numbers: [f64; 8]) -> Element {
    let [fmax, lopt, slack, pennation, a1, a2, tact, tdeact] = numbers;
    Element {
        name,
        fmax,
        lopt,
        slack,
        pennation,
        a1,
        a2,
        tact,
        tdeact,
    }
}

/// Four DAS3 elements: a pennated deltoid, two cuff muscles, a long pectoralis.
const ELEMENTS: [Element; 4] = [
    element(
        "delt_scap_4",
        [117.0, 0.0666, 0.045, 0.0872664626, 25.90274, 11.97605, 0.0264, 0.0835],
    ),
    element(
        "infra_3",
        [194.0, 0.0677, 0.084, 0.0, 133.35339, 30.58104, 0.0061, 0.0327],
    ),
    element(
        "supra_2",
        [113.0, 0.0591, 0.025, 0.0, 98.40426, 26.59574, 0.008, 0.0376],
    ),
    element(
        "pect_maj_t_1",
        [125.0, 0.1884, 0.036, 0.0, 63.46917, 21.2766, 0.0118, 0.047],
    ),
];

/// The single intervals of the contract tests: DT (s) ...
const DTS: [f64; 4] = [0.001, 0.005, 0.01, 0.02];
/// ... and (E, A, l_m rate per 10 ms (m)) at their start: rest, rises, falls, stretch and
/// shortening.
const INTERVALS: [(f64, f64, f64); 5] = [
    (0.3, 0.3, 0.0),
    (0.6, 0.2, -0.002),
    (0.1, 0.7, 0.002),
    (1.0, 0.9, 0.001),
    (0.02, 0.05, -0.001),
];

/// The RON dynamics of element `k` with the paper's stages (T_ne 40 ms) and discrete analogue.
fn staged(k: usize) -> String {
    staged_with(k, "paper")
}

/// The RON dynamics of element `k` with the paper's stages and the discrete analogue `discrete`.
fn staged_with(k: usize, discrete: &str) -> String {
    let Element {
        fmax,
        lopt,
        slack,
        pennation,
        a1,
        a2,
        tact,
        tdeact,
        ..
    } = ELEMENTS[k];
    format!(
        "Schutte1993(max_isometric_force: {fmax}, optimal_fiber_length: {lopt}, tendon_slack_length: {slack}, \
         pennation_angle_at_optimal: {pennation}, activation1: {a1}, activation2: {a2}, \
         passive_force_length_curve: {DAS3_PASSIVE}, \
         activation: Happee1994(excitation_time: 0.04, activation_time: {tact}, deactivation_time: {tdeact}, \
         discrete: {discrete}))"
    )
}

/// The musculotendon length (m) of element `k` with the fibre at its optimum and the tendon
/// stretched a little.
fn length(k: usize) -> f64 {
    let e = ELEMENTS[k];
    1.01 * e.slack + e.lopt * e.pennation.cos()
}

/// A one-DOF model of the four staged elements, element k with moment arm `arms[k]` (m).
fn model(arms: [f64; 4]) -> Model {
    model_with(arms, "paper")
}

/// [`model`] with the discrete analogue `discrete`.
fn model_with(arms: [f64; 4], discrete: &str) -> Model {
    let muscles: Vec<String> = (0..4)
        .map(|k| {
            format!(
                "(name: \"{}\", path: ConstantMomentArms(length_at_zero: {}, moment_arms: {{\"q\": {}}}), dynamics: {})",
                ELEMENTS[k].name,
                length(k),
                arms[k],
                staged_with(k, discrete)
            )
        })
        .collect();
    let text = format!(
        "(name: \"staged\", skeleton: SingleJoint(dof: \"q\", inertia: 0.05), muscles: [{}], \
         criterion: power(p: 2.0, normalise: activation))",
        muscles.join(", ")
    );
    Model::from_ron(&text, "<staged test>").unwrap()
}

fn dynamics(model: &Model, k: usize) -> &dyn MuscleDynamics {
    &*model.muscles[k].dynamics
}

/// A staged element's history (E, A, l_ce): stationary at active state `a` and musculotendon
/// length `l0` (m), then the excitation set to `e`.
fn staged_history(d: &dyn MuscleDynamics, e: f64, a: f64, l0: f64) -> [f64; 3] {
    let mut history = [0.0; 3];
    d.stationary_state(a, l0, &mut history);
    history[0] = e;
    history
}

#[test]
fn the_states_are_excitation_active_state_and_fibre_length_with_the_papers_lags() {
    let model = model([0.02; 4]);
    for k in 0..4 {
        let layout = dynamics(&model, k).layout();
        let states: Vec<_> = layout.states.iter().map(|s| (s.name, s.lag, s.unit)).collect();
        assert_eq!(
            states,
            [
                ("excitation", 2, "-"),
                ("active_state", 1, "-"),
                ("fiber_length", 0, "m")
            ]
        );
        assert_eq!((layout.input_lag, layout.input_time), (3, 1.5));
    }
    // the same element without the field keeps Schutte's one activation state
    let own = staged(0).replace(
        ", activation: Happee1994(excitation_time: 0.04, activation_time: 0.0264, deactivation_time: 0.0835, \
         discrete: paper)",
        "",
    );
    let text = format!(
        "(name: \"own\", skeleton: SingleJoint(dof: \"q\", inertia: 0.05), muscles: [(name: \"m\", \
         path: ConstantMomentArms(length_at_zero: 0.1, moment_arms: {{\"q\": 0.02}}), dynamics: {own})])"
    );
    let own = Model::from_ron(&text, "<own>").unwrap();
    let names: Vec<_> = own.muscles[0].dynamics.layout().states.iter().map(|s| s.name).collect();
    assert_eq!(names, ["activation", "fiber_length"]);
}

/// The bounds are the discrete steps of u = 0 and u = 1 bit for bit, every step lies between
/// them, and the stage-by-stage inverse (fibre stage by search, then the active state and the
/// excitation in closed form) gives back each step's states and input to 1e-10, over rises,
/// falls, rest, stretch and shortening and DT from 1 to 20 ms (E and the input to 1e-10 times
/// 1 + 0.1 s / DT: their closed-form inverses divide the active state's error by c_a and c_ne),
/// with the paper's discrete analogue, the switching one and the path one, each with the default
/// integrator, with the implicit SDIRK4 and with Verner's 6(5) pair with the zero velocity
/// located (whose search replays locate their own crossings on the bounds' grid).
#[test]
fn the_inverse_meets_the_discrete_step_and_the_bounds_are_u_0_and_1() {
    for discrete in ["paper", "switching", "path"] {
        inverse_meets_discrete_step(discrete);
    }
}

fn inverse_meets_discrete_step(discrete: &str) {
    let model = model_with([0.02; 4], discrete);
    let (mut inside, mut worst) = (0, 0.0f64);
    // the default (Kutta-Merson for these fibres), the implicit SDIRK4 and Verner's pair
    let methods = [
        ContractionMethod::StretchQuadrature,
        ContractionMethod::Sdirk,
        ContractionMethod::Verner,
    ];
    for (k, method) in (0..4).flat_map(|k| methods.map(|m| (k, m))) {
        let d = dynamics(&model, k);
        let mut work = d.new_work_with(method);
        let l0 = length(k);
        for dt in DTS {
            for &(e, a, dl) in &INTERVALS {
                let history = staged_history(d, e, a, l0);
                let interval = Interval {
                    history: &history,
                    lengths: [l0, l0 + dl * dt / 0.01],
                    dt,
                };
                let label = format!(
                    "{discrete}: {} {method:?} dt {dt} e {e} a {a} dl {dl}",
                    ELEMENTS[k].name
                );
                let (mut next, mut back) = ([0.0; 3], [0.0; 3]);
                let bounds = d.dynamic_bounds(&interval, &mut work).unwrap();
                for (u, bound) in [(0.0, bounds.lower), (1.0, bounds.upper)] {
                    let f = d.discrete_step(&interval, u, &mut work, &mut next).unwrap();
                    assert_eq!(f.to_bits(), bound.to_bits(), "{label} u {u}");
                }
                for u in [0.05, 0.3, 0.55, 0.8, 0.97] {
                    let force = d.discrete_step(&interval, u, &mut work, &mut next).unwrap();
                    assert!(force >= bounds.lower && force <= bounds.upper, "{label} u {u}");
                    let bounds = d.dynamic_bounds(&interval, &mut work).unwrap();
                    if bounds.side_of(force).is_some() {
                        continue; // a slack tendon: the bound's states, no search
                    }
                    let step = d.invert(&interval, &bounds, force, &mut work, &mut back).unwrap();
                    // A and l_ce to the search's 1e-10; E = A_k + (A_k+1 - A_k) / c_a and
                    // u = E_k + (E_k+1 - E_k) / c_ne carry that times about T / DT
                    let fibre_stage = (back[1] - next[1]).abs().max((back[2] - next[2]).abs());
                    let activation_stages = (back[0] - next[0]).abs().max((step.input - u).abs());
                    assert!(
                        fibre_stage < 1e-10 && activation_stages < 1e-10 * (1.0 + 0.1 / dt),
                        "{label} u {u}: {back:?} vs {next:?}, input {}",
                        step.input
                    );
                    worst = worst.max(fibre_stage.max(activation_stages * dt / (dt + 0.1)));
                    inside += 1;
                }
            }
        }
    }
    println!("{discrete}: {inside} inversions, largest miss {worst:.1e} (E and u scaled by DT / (DT + 0.1 s))");
    assert!(inside >= 900, "only {inside} forces strictly inside their bounds");
}

/// The continuous model (E, A, l_ce; `myoinverse simulate`'s right-hand side) after a step of
/// the input from 0.05 to 1 and back to 0, integrated with Kutta-Merson at 1e-11, against the
/// discrete analogue at DT = 1 and 2 ms: the discrete input u_k acts in continuous time over
/// [t_k + DT, t_k + 2 DT] (input time t_k + 1.5 DT), and the analogue holds each stage's input
/// over an interval, so the forces differ by a term that vanishes with DT (about as DT^2 here).
#[test]
fn a_step_response_follows_the_continuous_model_and_converges_with_dt() {
    let model = model([0.02; 4]);
    for k in 0..4 {
        let d = dynamics(&model, k);
        let l0 = length(k);
        let fmax = d.max_isometric_force();
        let input = |t: f64| {
            if t < 0.0 {
                0.05
            } else if t < 0.15 {
                1.0
            } else {
                0.0
            }
        };
        let mut misses = Vec::new();
        for dt in [0.002f64, 0.001] {
            let samples = (0.3 / dt).round() as usize;
            // the discrete analogue: u_k = input(t_k + 1.5 DT), t_k = k DT
            let mut history = [0.0; 3];
            d.stationary_state(0.05, l0, &mut history);
            let mut work = d.new_work();
            let mut next = [0.0; 3];
            let mut discrete = vec![d.force(Musculotendon::still(l0), &history)];
            for i in 1..=samples {
                let interval = Interval {
                    history: &history,
                    lengths: [l0, l0],
                    dt,
                };
                let u = input((i as f64 - 3.0 + 1.5) * dt);
                discrete.push(d.discrete_step(&interval, u, &mut work, &mut next).unwrap());
                history = next;
            }
            // the continuous model from rest, each piece of the input integrated on its own
            let mut km = KuttaMerson::new(
                3,
                Tolerances {
                    abs_tol: 1e-11,
                    rel_tol: 1e-11,
                    min_step: 1e-14,
                    max_steps: 10_000_000,
                },
            );
            let mut y = [0.0; 3];
            d.stationary_state(0.05, l0, &mut y);
            let (mut t, mut miss) = (0.0f64, 0.0f64);
            for (i, &f) in discrete.iter().enumerate().skip(1) {
                let end = i as f64 * dt;
                for (from, to) in [(t, end.min(0.15)), (t.max(0.15), end)] {
                    if to > from {
                        let u = input(0.5 * (from + to));
                        km.integrate(
                            |_, y, r| d.derivatives(u, Musculotendon::still(l0), y, r),
                            from,
                            to,
                            &mut y,
                            dt / 10.0,
                        )
                        .unwrap();
                    }
                }
                t = end;
                miss = miss.max((f - d.force(Musculotendon::still(l0), &y)).abs() / fmax);
            }
            misses.push(miss);
        }
        println!(
            "{}: largest force miss {:.2e}, {:.2e} of Fmax at DT = 2, 1 ms",
            ELEMENTS[k].name, misses[0], misses[1]
        );
        assert!(misses[1] < 3e-3, "{}: {misses:?}", ELEMENTS[k].name);
        assert!(
            misses[1] < 0.5 * misses[0],
            "{}: does not converge: {misses:?}",
            ELEMENTS[k].name
        );
    }
}

/// A dynamic solve of a sinusoid with the four staged elements: every sample feasible without a
/// fault, the states in the solution's table by name, the inputs at t_k + 1.5 DT.
#[test]
fn a_dynamic_solve_writes_the_excitation_and_active_state() {
    let model = model([0.03, -0.025, 0.02, -0.03]);
    let motion = Motion::sinusoid(model.dof_names(), &[0.2], &[0.5], 0.5, 0.005, 1.5).unwrap();
    let solution = solve(&model, &motion, &InverseOptions::default()).unwrap();
    let d = &solution.diagnostics;
    assert!(d.infeasible.is_empty() && d.faults.is_empty(), "{solution}");
    assert!(d.max_residual < 1e-6, "{solution}");
    let table = solution.to_table();
    for name in ["excitation", "active_state", "fiber_length", "input"] {
        for e in ELEMENTS {
            let column = format!("{}.{name}", e.name);
            assert!(table.names.contains(&column), "no column {column}");
        }
    }
    let times = table.column("input_time").unwrap();
    let t = table.column("time").unwrap();
    assert!(
        (times[10] - (t[10] + 1.5 * 0.005)).abs() < 1e-12,
        "{} {}",
        times[10],
        t[10]
    );
}

/// `discrete: switching` and `discrete: path` reach the stages: where E falls through A inside
/// the interval the step differs from the paper analogue's (which holds E_{k+1}, above A, with
/// T_act for the whole interval, where the switching one takes E falling through A and T_deact
/// beyond it, and the path one drives the fibre with A along its path for the input held
/// instead of A held).
#[test]
fn the_switching_and_path_analogues_reach_the_stages() {
    let paper = model([0.02; 4]);
    for discrete in ["switching", "path"] {
        let other = model_with([0.02; 4], discrete);
        for k in 0..4 {
            let l0 = length(k);
            let step = |model: &Model| {
                let d = dynamics(model, k);
                let mut work = d.new_work();
                let mut history = [0.0; 3];
                d.stationary_state(0.5, l0, &mut history);
                // input 0: E_{k+1} = 0.7 (1 - c_ne) = 0.55 > A, falling through A within the interval
                history[0] = 0.7;
                let interval = Interval {
                    history: &history,
                    lengths: [l0, l0],
                    dt: 0.01,
                };
                let mut next = [0.0; 3];
                let f = d.discrete_step(&interval, 0.0, &mut work, &mut next).unwrap();
                (f, next)
            };
            let ((f_paper, paper_next), (f_other, other_next)) = (step(&paper), step(&other));
            let label = format!("{discrete}, {}", ELEMENTS[k].name);
            assert!(paper_next[1] > 0.5, "{label}: A {}", paper_next[1]);
            assert!(
                (f_other - f_paper).abs() > 1e-9 * f_paper,
                "{label}: F {f_paper} vs {f_other}"
            );
            if discrete == "switching" {
                // the paper's A rises towards the held E with T_act; the switching one follows
                // the falling line, above the held E before the crossing and below it after
                assert!((other_next[1] - paper_next[1]).abs() > 1e-5, "{label}");
            } else {
                // the path analogue keeps the paper's stages: the same E and A, another fibre
                assert_eq!(other_next[..2], paper_next[..2], "{label}");
                assert!((other_next[2] - paper_next[2]).abs() > 0.0, "{label}");
            }
        }
    }
}

/// The fibre length after `interval` with the activation `a` held, by the classical
/// Runge-Kutta method on `steps` equal steps of the fibre's equation
/// (`MuscleDynamics::derivatives` with the activation state held): independent of the
/// adaptive methods and their grids. h |df/dl_ce| is below 0.2 at 20,000 steps of 20 ms here.
/// Returns l_ce (m) and whether the fibre velocity changed sign on the way (the kink of
/// Schutte's force-velocity relation, where shortening turns into lengthening).
fn fine_fibre_length(d: &dyn MuscleDynamics, interval: &Interval, a: f64, steps: usize) -> (f64, bool) {
    let [l0, l1] = interval.lengths;
    let dt = interval.dt;
    let velocity = (l1 - l0) / dt;
    let mut state = [0.0, a, interval.history[2]];
    let mut rates = [0.0; 3];
    let mut f = |t: f64, lce: f64| {
        state[2] = lce;
        let mt = Musculotendon {
            length: l0 + velocity * t,
            velocity,
        };
        d.derivatives(0.0, mt, &state, &mut rates);
        rates[2]
    };
    let h = dt / steps as f64;
    let mut y = interval.history[2];
    let (mut first, mut crossed) = (0.0f64, false);
    for i in 0..steps {
        let t = i as f64 * h;
        let k1 = f(t, y);
        if i == 0 {
            first = k1;
        }
        crossed |= k1 * first < 0.0;
        let k2 = f(t + 0.5 * h, y + 0.5 * h * k1);
        let k3 = f(t + 0.5 * h, y + 0.5 * h * k2);
        let k4 = f(t + h, y + h * k3);
        y += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
    (y, crossed)
}

/// The bounds of single intervals (four DAS3 elements, DT 1-20 ms, rises and falls of the
/// activation, stretch and shortening) by the reference (Kutta-Merson at 1e-12), the default
/// (Kutta-Merson at 1e-9) and the implicit SDIRK4 against 20,000 classical Runge-Kutta steps:
/// the reference, which the fast-integration tests judge the other methods by, within twice
/// 1e-8 relative plus 1e-9 Fmax of the fine steps (measured 1.7 at worst), and SDIRK4 within
/// the allowance on the 136 bounds whose fibre velocity keeps its sign (measured 0.52). The
/// largest misses are printed (measured: Kutta-Merson 965 of the allowance, 524 where the
/// velocity keeps its sign; SDIRK4 394 where it changes sign within the interval, at the kink
/// of Schutte's force-velocity relation, which its error estimate does not see:
/// docs/performance.md); and Verner's 6(5) pair with the zero velocity located and each step on
/// one side's formula within the allowance on all 192 (measured 0.23; at a fixed 1e-11 m a step
/// 1.43, at DT = 1 ms).
#[test]
fn the_reference_bounds_meet_fine_steps() {
    let model = model([0.02; 4]);
    let methods = [
        ContractionMethod::Reference,
        ContractionMethod::KuttaMerson,
        ContractionMethod::Sdirk,
        ContractionMethod::Verner,
    ];
    // over all intervals, and over those whose fibre velocity keeps its sign
    let (mut worst, mut smooth) = ([0.0f64; 4], [0.0f64; 4]);
    let (mut checked, mut crossings) = (0, 0);
    for k in 0..4 {
        let d = dynamics(&model, k);
        let fmax = d.max_isometric_force();
        let mut works: Vec<_> = methods.iter().map(|&m| d.new_work_with(m)).collect();
        let l0 = length(k);
        for dt in DTS {
            // and a stretch from rest
            for &(e, a, dl) in INTERVALS.iter().chain(&[(0.0, 0.0, 0.003)]) {
                let history = staged_history(d, e, a, l0);
                let interval = Interval {
                    history: &history,
                    lengths: [l0, l0 + dl * dt / 0.01],
                    dt,
                };
                let first = d.dynamic_bounds(&interval, &mut works[0]).unwrap();
                let fine: Vec<(f64, bool)> = (0..2)
                    .map(|side| {
                        let (lce, crossed) = fine_fibre_length(d, &interval, first.activation[side], 20_000);
                        let mt = Musculotendon {
                            length: interval.lengths[1],
                            velocity: 0.0,
                        };
                        (d.force(mt, &[0.0, first.activation[side], lce]), crossed)
                    })
                    .collect();
                for (m, work) in works.iter_mut().enumerate() {
                    let b = d.dynamic_bounds(&interval, work).unwrap();
                    for (side, x) in [b.lower, b.upper].into_iter().enumerate() {
                        let (y, crossed) = fine[side];
                        let miss = (x - y).abs() / (1e-8 * y.abs() + 1e-9 * fmax);
                        worst[m] = worst[m].max(miss);
                        if !crossed {
                            smooth[m] = smooth[m].max(miss);
                        }
                        crossings += usize::from(crossed && m == 0);
                        if m == 0 {
                            assert!(
                                miss <= 2.0,
                                "{} dt {dt} e {e} a {a} dl {dl} side {side}: {x} vs fine {y}",
                                ELEMENTS[k].name
                            );
                            checked += 1;
                        }
                    }
                }
            }
        }
    }
    assert_eq!(checked, 192);
    assert!(
        crossings < 80,
        "{crossings} bounds cross zero velocity: too few smooth cases"
    );
    println!(
        "{checked} bounds; largest miss over 1e-8 |F| + 1e-9 Fmax: reference {:.2e}, Kutta-Merson {:.2e}, SDIRK4 {:.2e}, \
         Verner {:.2e}; without the {crossings} whose fibre velocity changes sign: {:.2e}, {:.2e}, {:.2e}, {:.2e}",
        worst[0], worst[1], worst[2], worst[3], smooth[0], smooth[1], smooth[2], smooth[3]
    );
    assert!(
        smooth[2] <= 1.0,
        "SDIRK4 where the velocity keeps its sign: {} of the allowance",
        smooth[2]
    );
    assert!(
        worst[3] <= 1.0,
        "Verner's pair with the zero velocity located: {} of the allowance",
        worst[3]
    );
}

/// The OpenSim muscles' active-state search by Newton's method on the sensitivity carried
/// through the Kutta-Merson steps, against the bracketed secant it replaced: over the four
/// elements, every DT and start of the contract tests and 19 inputs each, both recover the
/// active state of a discrete step (whose force they are given) and its fibre length; the
/// Newton search to 1e-11 (measured: 1.6e-12, the secant 1.8e-12, the resolution of F(A))
/// and with fewer simulations in all (measured: 3,129 against 5,434).
#[test]
fn the_newton_search_meets_the_discrete_step_with_fewer_simulations_than_the_secant() {
    use myoinverse::muscle::{opensim::OpenSimMuscleWork, ActivationSearch};
    let model = model([0.02; 4]);
    let (mut inside, mut worst_newton, mut worst_secant) = (0, 0.0f64, 0.0f64);
    let (mut newton_simulations, mut secant_simulations) = (0, 0);
    for k in 0..4 {
        let d = dynamics(&model, k);
        let mut newton = d.new_work();
        let mut secant = d.new_work();
        newton.parts::<OpenSimMuscleWork>().unwrap().0.search = ActivationSearch::Newton;
        secant.parts::<OpenSimMuscleWork>().unwrap().0.search = ActivationSearch::Secant;
        let l0 = length(k);
        for dt in DTS {
            for &(e, a, dl) in &INTERVALS {
                let history = staged_history(d, e, a, l0);
                let interval = Interval {
                    history: &history,
                    lengths: [l0, l0 + dl * dt / 0.01],
                    dt,
                };
                let label = format!("{} dt {dt} e {e} a {a} dl {dl}", ELEMENTS[k].name);
                let mut next = [0.0; 3];
                for j in 1..20 {
                    let u = j as f64 / 20.0;
                    let force = d.discrete_step(&interval, u, &mut newton, &mut next).unwrap();
                    let mut misses = [0.0; 2];
                    for (w, work) in [&mut newton, &mut secant].into_iter().enumerate() {
                        let bounds = d.dynamic_bounds(&interval, work).unwrap();
                        if bounds.side_of(force).is_some() {
                            continue;
                        }
                        let before = work.counters.search_iterations;
                        let mut back = [0.0; 3];
                        d.invert(&interval, &bounds, force, work, &mut back).unwrap();
                        let used = work.counters.search_iterations - before;
                        if w == 0 {
                            newton_simulations += used;
                        } else {
                            secant_simulations += used;
                        }
                        // the fibre length to the force's resolution: A's miss times dl_ce/dA
                        misses[w] = (back[1] - next[1]).abs().max((back[2] - next[2]).abs());
                        assert!(misses[w] < 1e-10, "{label} u {u} search {w}: {back:?} vs {next:?}");
                    }
                    assert!(misses[0] < 1e-11, "{label} u {u}: Newton missed by {:.1e}", misses[0]);
                    worst_newton = worst_newton.max(misses[0]);
                    worst_secant = worst_secant.max(misses[1]);
                    inside += 1;
                }
            }
        }
    }
    println!(
        "{inside} inversions: Newton {newton_simulations} simulations, worst miss {worst_newton:.1e}; \
         secant {secant_simulations}, worst {worst_secant:.1e}"
    );
    assert!(inside >= 1000, "{inside}");
    assert!(
        (newton_simulations as f64) < 0.75 * secant_simulations as f64,
        "Newton {newton_simulations} against the secant's {secant_simulations}"
    );
}

/// The relative differences |a - b| / max(|b|, 1 N) of two solutions' forces, sorted.
fn sorted_misses(a: &[f64], b: &[f64]) -> Vec<f64> {
    let mut m: Vec<f64> = a.iter().zip(b).map(|(x, y)| (x - y).abs() / y.abs().max(1.0)).collect();
    m.sort_by(f64::total_cmp);
    m
}

/// The Newton search on DAS3's bundled anteflexion (the first 0.2 s, 21 samples, 138 Schutte
/// elements, the paper's discrete analogue): the same statuses, about half the secant's CE/SE
/// simulations per search, and forces that match the secant's to 1e-8 at nine in ten
/// muscle-samples. Not everywhere to
/// 1e-8: F(A) on an interval's Kutta-Merson grid is noisy at up to 1e-6 relative where the
/// steps pass the method's stability limit on a stiff tendon (brachialis_7 here), each search
/// ends at another point of that noise, and the next samples' bounds carry it on (the secant
/// against itself at 1e-14 instead of 1e-13 differs as much: docs/performance.md, "DAS3: the
/// active-state search"). The bound asserted is that measured (2.2e-5) with a margin.
#[test]
fn on_das3_the_newton_search_halves_the_simulations_and_keeps_the_forces_to_the_noise() {
    use myoinverse::muscle::ActivationSearch;
    use myoinverse::shoulder;
    // the paper's discrete analogue: along the bundled path analogue there is no sensitivity
    // (both searches take the secant there)
    let model = Model::load_with_discrete(
        "models/das3/das3_shoulder.ron",
        myoinverse::muscle::DiscreteAnalogue::Paper,
    )
    .unwrap();
    let motion = shoulder::anteflexion(&model).unwrap();
    let motion = motion.window(Some(0.0), Some(0.2)).unwrap();
    let run = |activation_search| {
        solve(
            &model,
            &motion,
            &InverseOptions {
                activation_search,
                ..Default::default()
            },
        )
        .unwrap()
    };
    let (secant, newton) = (run(ActivationSearch::Secant), run(ActivationSearch::Newton));
    assert_eq!(secant.status, newton.status);
    let per_search =
        |s: &myoinverse::inverse::Solution| s.diagnostics.search_iterations as f64 / s.diagnostics.searches as f64;
    let (a, b) = (per_search(&secant), per_search(&newton));
    println!("simulations per search: secant {a:.2}, Newton {b:.2}");
    assert!(b < 0.65 * a, "Newton {b:.2} against the secant's {a:.2} per search");
    let misses = sorted_misses(&newton.force, &secant.force);
    let (p90, worst) = (misses[misses.len() * 9 / 10], misses[misses.len() - 1]);
    println!("forces against the secant's (relative, floor 1 N): 90 % within {p90:.1e}, worst {worst:.1e}");
    assert!(p90 <= 1e-8 && worst <= 2e-4, "90 % {p90:.1e}, worst {worst:.1e}");
}

/// Why the Newton search is the default: on DAS3's bundled anteflexion (the path analogue, the
/// whole second), with the reference integrator (Kutta-Merson at 1e-12) the two searches give
/// the same forces to 1e-9 (measured 8.9e-11), so they find the same active states; with the
/// default integrator they differ by up to ~1e-6 (integration noise the solve carries on), and
/// each is as far from the reference as the other (99th percentile 2.30e-5 both).
#[test]
fn on_das3_both_searches_find_the_reference_answer_and_newton_is_as_close_to_it() {
    use myoinverse::muscle::ActivationSearch;
    use myoinverse::shoulder;
    let model = Model::load("models/das3/das3_shoulder.ron").unwrap();
    let motion = shoulder::anteflexion(&model).unwrap();
    let run = |activation_search, contraction| {
        solve(
            &model,
            &motion,
            &InverseOptions {
                activation_search,
                contraction,
                ..Default::default()
            },
        )
        .unwrap()
    };
    let misses =
        |x: &myoinverse::inverse::Solution, y: &myoinverse::inverse::Solution| sorted_misses(&x.force, &y.force);
    let reference = Some(ContractionMethod::Reference);
    let (ref_secant, ref_newton) = (
        run(ActivationSearch::Secant, reference),
        run(ActivationSearch::Newton, reference),
    );
    assert_eq!(ref_secant.status, ref_newton.status);
    let worst = *misses(&ref_newton, &ref_secant).last().unwrap();
    println!("with the reference integrator, Newton against the secant: worst {worst:.1e}");
    assert!(
        worst <= 1e-9,
        "the searches differ by {worst:.1e} at the reference's accuracy"
    );
    let p99 = |m: Vec<f64>| m[m.len() * 99 / 100];
    let (secant, newton) = (
        p99(misses(&run(ActivationSearch::Secant, None), &ref_secant)),
        p99(misses(&run(ActivationSearch::Newton, None), &ref_secant)),
    );
    println!("against the reference (99th percentile): secant {secant:.2e}, Newton {newton:.2e}");
    assert!(
        newton <= 1.1 * secant && secant > 0.0,
        "Newton {newton:.2e} against the secant's {secant:.2e}"
    );
}
