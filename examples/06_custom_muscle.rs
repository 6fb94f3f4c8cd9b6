//! # Tutorial 6: a muscle model of your own, outside the crate
//!
//! The inverse method does not need the paper's muscle: it needs, per muscle, a discrete
//! analogue that says which forces the muscle can reach in the next sample (the dynamic
//! bounds) and how to get back from a chosen force to the states and the input (the inverse).
//! A model says so by implementing `myoinverse::muscle::MuscleModel`:
//!
//! - its **states**, with names (they name the CSV columns) and **lags**: choosing the force F_i
//!   fixes a state with lag L at sample i - L. The paper's chain u -> E -> A -> (CE, SE) -> F
//!   has E at lag 2, A at lag 1, l_ce at lag 0 and the input three samples back. The model
//!   below, a Hill muscle with a **rigid tendon** and **first-order activation**, has one state,
//!   the activation a at lag 0, and its input one sample back: its force follows a at once.
//! - its **work memory** (an associated type; here nothing, `()`), made once per solve;
//! - the **continuous model** (for forward simulation) and the **discrete analogue** with its
//!   bounds and inverse (for the inverse method).
//!
//! Every `MuscleModel` is a `MuscleDynamics`, the object-safe form a `Model` holds, so muscles
//! of several kinds mix in one model. The parts are the crate's own building blocks:
//! `FirstOrderActivation`, `GaussianForceLength`, `TangentForceVelocity` (used backwards: the
//! force at a fibre velocity), `ExponentialParallelElastic` and `Pennation`.
//!
//! The rigid tendon makes the inverse analytic: `F = cos(alpha) (a_r Fmax f_l(l_f) f_v(v_f) +
//! F_pe(l_f))`, with the fibre length and velocity from the musculotendon's alone, so
//! `a_r = (F / cos(alpha) - F_pe) / (Fmax f_l f_v)` and the input from the activation step's
//! inverse. No search, no simulation: the cheapest muscle dynamics there is, and a good one when
//! tendons are short (the deltoid, the brachialis).
//!
//! Steps: (1) define the model; (2) put it into the planar arm in code, each muscle's optimal
//! fibre length and tendon slack length set from its path; (3) solve the reach with it and with
//! the bundled Winters-Stark muscles and compare forces and inputs; (4) load the same kind from
//! RON through a `MuscleRegistry` (the test at the bottom does exactly that).
//!
//! Run: `cargo run --release --example 06_custom_muscle`.

use myoinverse::compare::round_trip;
use myoinverse::inverse::{solve, InverseOptions};
use myoinverse::model::MuscleRegistry;
use myoinverse::muscle::{
    ActiveForceLength, ExponentialParallelElastic, FirstOrderActivation, ForceBounds, ForceVelocity,
    GaussianForceLength, Interval, InverseStep, MuscleCounters, MuscleModel, Musculotendon, ParallelElastic, Pennation,
    StateInfo, StateLayout, TangentForceVelocity,
};
use myoinverse::{Error, Model, Motion, Result};
use serde::Deserialize;

/// One state, the activation, at lag 0; the input one sample behind the force.
const LAYOUT: StateLayout = StateLayout::new(
    &[StateInfo {
        name: "activation",
        lag: 0,
        unit: "-",
    }],
    1,
    // u_k held over [t_k, t_k+1] drives the activation exactly: it estimates the input at the
    // interval's middle
    0.5,
);

/// A Hill muscle with first-order activation and a rigid tendon.
#[derive(Debug, Clone)]
pub struct RigidTendonHill {
    /// Maximal isometric force Fmax (N).
    pub fmax: f64,
    /// Tendon slack length (m): the tendon's length, always (it is rigid).
    pub tendon_slack_length: f64,
    /// Activation dynamics.
    pub activation: FirstOrderActivation,
    /// Active force-length relation of the fibres.
    pub force_length: GaussianForceLength,
    /// Force-velocity relation of the fibres (velocities in m/s).
    pub force_velocity: TangentForceVelocity,
    /// Passive fibre force.
    pub passive: ExponentialParallelElastic,
    /// Pennation at constant thickness.
    pub pennation: Pennation,
}

/// The parameters, as a model file gives them (`Custom(kind: "rigid_tendon_hill", parameters:
/// (...))`); lengths in m, times in s.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Parameters {
    pub fmax: f64,
    pub optimal_fibre_length: f64,
    pub tendon_slack_length: f64,
    #[serde(default)]
    pub pennation_angle: f64,
    #[serde(default = "default_activation_time")]
    pub activation_time: f64,
    #[serde(default = "default_deactivation_time")]
    pub deactivation_time: f64,
}

fn default_activation_time() -> f64 {
    0.010
}
fn default_deactivation_time() -> f64 {
    0.040
}

impl RigidTendonHill {
    /// The muscle from its parameters, checked.
    pub fn new(p: Parameters) -> Result<Self> {
        let positive = [
            ("fmax", p.fmax),
            ("optimal_fibre_length", p.optimal_fibre_length),
            ("tendon_slack_length", p.tendon_slack_length),
            ("activation_time", p.activation_time),
            ("deactivation_time", p.deactivation_time),
        ];
        if let Some((name, value)) = positive.iter().find(|(_, v)| !(*v > 0.0 && v.is_finite())) {
            return Err(Error::invalid(format!(
                "{name} must be a finite number > 0, got {value}"
            )));
        }
        if !(0.0..1.2).contains(&p.pennation_angle) {
            return Err(Error::invalid("pennation_angle must be in [0, 1.2) rad"));
        }
        let l_opt = p.optimal_fibre_length;
        Ok(Self {
            fmax: p.fmax,
            tendon_slack_length: p.tendon_slack_length,
            activation: FirstOrderActivation {
                activation_time: p.activation_time,
                deactivation_time: p.deactivation_time,
                minimal_activation: 0.01,
            },
            force_length: GaussianForceLength {
                optimal_length: l_opt,
                width: 0.67,
                floor: 0.01,
            },
            // the paper's curve shape with a maximal shortening velocity of 10 l_opt/s
            force_velocity: TangentForceVelocity::happee1994(10.0 * l_opt),
            passive: ExponentialParallelElastic {
                fmax: p.fmax,
                slack_length: l_opt,
                stretch_at_fmax: 0.6 * l_opt,
                shape: 4.0,
            },
            pennation: Pennation {
                optimal_length: l_opt,
                angle_at_optimal: p.pennation_angle,
            },
        })
    }

    /// Fibre length (m), cos(alpha) and fibre velocity (m/s) of the musculotendon `mt`.
    fn fibre(&self, mt: Musculotendon) -> (f64, f64, f64) {
        let along = (mt.length - self.tendon_slack_length).max(1e-4);
        let length = self.pennation.fibre_length(along);
        let cosine = along / length;
        (length, cosine, mt.velocity * cosine)
    }

    /// The force is `gain * a_r + bias` at fixed fibre kinematics: (gain, bias) in N.
    fn gain_and_bias(&self, mt: Musculotendon) -> (f64, f64) {
        let (length, cosine, velocity) = self.fibre(mt);
        // (above 1e-3: faster than the fibres can shorten, the force would turn negative)
        let fv = self.force_velocity.relative_force(velocity).max(1e-3);
        (
            cosine * self.fmax * self.force_length.factor(length) * fv,
            cosine * self.passive.force(length),
        )
    }

    /// The musculotendon at the end of an interval, moving at its mean velocity.
    fn end_of(interval: &Interval) -> Musculotendon {
        Musculotendon {
            length: interval.lengths[1],
            velocity: interval.velocity(),
        }
    }
}

impl MuscleModel for RigidTendonHill {
    type Work = ();

    fn new_work(&self) {}

    fn layout(&self) -> &StateLayout {
        &LAYOUT
    }

    fn max_isometric_force(&self) -> f64 {
        self.fmax
    }

    fn derivatives(&self, input: f64, _mt: Musculotendon, state: &[f64], rates: &mut [f64]) {
        rates[0] = self.activation.rate(input, state[0]);
    }

    fn force(&self, mt: Musculotendon, state: &[f64]) -> f64 {
        let (gain, bias) = self.gain_and_bias(mt);
        gain * self.activation.rescaled(state[0]) + bias
    }

    fn stationary_state(&self, activation: f64, _length: f64, state: &mut [f64]) {
        state[0] = activation;
    }

    fn stationary_activation(&self, force: f64, length: f64) -> f64 {
        let (gain, bias) = self.gain_and_bias(Musculotendon::still(length));
        self.activation.unscaled((force - bias) / gain)
    }

    fn dynamic_bounds(
        &self,
        interval: &Interval,
        _work: &mut (),
        counters: &mut MuscleCounters,
    ) -> Result<ForceBounds> {
        let previous = interval.history[0];
        let (a_lo, a_hi) = (
            self.activation.next(previous, 0.0, interval.dt),
            self.activation.next(previous, 1.0, interval.dt),
        );
        let (gain, bias) = self.gain_and_bias(Self::end_of(interval));
        counters.simulations += 2;
        let fibre = self.fibre(Self::end_of(interval)).0;
        let start = self.fibre(Musculotendon::still(interval.lengths[0])).0;
        Ok(ForceBounds {
            lower: gain * self.activation.rescaled(a_lo) + bias,
            upper: gain * self.activation.rescaled(a_hi) + bias,
            activation: [a_lo, a_hi],
            contractile_length: [fibre, fibre],
            previous_contractile_length: start,
        })
    }

    fn invert(
        &self,
        interval: &Interval,
        _bounds: &ForceBounds,
        force: f64,
        _work: &mut (),
        _counters: &mut MuscleCounters,
        next: &mut [f64],
    ) -> Result<InverseStep> {
        // the two stages backwards, analytically: activation from the force, input from the step
        let (gain, bias) = self.gain_and_bias(Self::end_of(interval));
        let activation = self.activation.unscaled((force - bias) / gain);
        next[0] = activation;
        Ok(InverseStep {
            input: self.activation.input_for(interval.history[0], activation, interval.dt),
            iterations: 0,
        })
    }

    fn discrete_step(
        &self,
        interval: &Interval,
        input: f64,
        _work: &mut (),
        _counters: &mut MuscleCounters,
        next: &mut [f64],
    ) -> Result<f64> {
        next[0] = self.activation.next(interval.history[0], input, interval.dt);
        let (gain, bias) = self.gain_and_bias(Self::end_of(interval));
        Ok(gain * self.activation.rescaled(next[0]) + bias)
    }
}

/// The planar arm with each muscle's dynamics replaced by a rigid-tendon Hill muscle of the same
/// Fmax: optimal fibre length half the musculotendon length at the reach's middle pose, the
/// rest tendon.
fn rigid_tendon_planar_arm(middle: &[f64]) -> Result<Model> {
    let mut model = Model::from_file("models/planar_arm/planar_arm.ron")?;
    let mut data = model.skeleton.new_data();
    model.skeleton.kinematics(middle, &mut data);
    let mut arms = vec![0.0; middle.len()];
    for muscle in &mut model.muscles {
        let length = muscle.path.evaluate(middle, &data, &mut arms);
        muscle.dynamics = Box::new(RigidTendonHill::new(Parameters {
            fmax: muscle.dynamics.max_isometric_force(),
            optimal_fibre_length: 0.5 * length,
            tendon_slack_length: 0.5 * length,
            pennation_angle: 0.1,
            activation_time: default_activation_time(),
            deactivation_time: default_deactivation_time(),
        })?);
    }
    model.name = "planar_arm (rigid-tendon Hill muscles)".into();
    Ok(model)
}

fn reach(model: &Model, dt: f64) -> Result<Motion> {
    Motion::minimum_jerk(model.dof_names(), &[0.2, 0.5], &[0.9, 1.4], 0.2, 0.5, dt, 0.9)
}

fn main() -> Result<()> {
    let winters_stark = Model::from_file("models/planar_arm/planar_arm.ron")?;
    let rigid = rigid_tendon_planar_arm(&[0.55, 0.95])?;
    let motion = reach(&rigid, 0.01)?;
    println!("the reach: {} samples at DT = 10 ms\n", motion.samples());
    let mut solutions = Vec::new();
    for model in [&winters_stark, &rigid] {
        let start = std::time::Instant::now();
        let s = solve(model, &motion, &InverseOptions::default())?;
        let time = start.elapsed();
        let trip = round_trip(model, &s, &motion)?.max_position_error;
        println!(
            "{}\n{s}\nsolve {:.2} ms, round trip {trip:.4} rad\n",
            model.name,
            time.as_secs_f64() * 1e3
        );
        solutions.push(s);
    }
    // the same torques, shared alike (the criterion sees Fmax, not the muscle model): the forces
    // agree where neither muscle kind sits on a bound; the inputs differ by the dynamics
    let (a, b) = (&solutions[0], &solutions[1]);
    let n = winters_stark.muscles.len();
    println!(
        "{:<18} {:>12} {:>12} {:>12} {:>12}",
        "muscle", "peak F WS", "peak F RT", "peak u WS", "peak u RT"
    );
    for (i, name) in winters_stark.muscle_names().iter().enumerate() {
        let peak = |v: &[f64]| {
            (0..a.samples())
                .map(|j| v[j * n + i])
                .filter(|x| x.is_finite())
                .fold(0.0, f64::max)
        };
        println!(
            "{name:<18} {:>10.1} N {:>10.1} N {:>12.3} {:>12.3}",
            peak(&a.force),
            peak(&b.force),
            peak(&a.input),
            peak(&b.input)
        );
    }
    // each kind writes its own states (CSV columns `<muscle>.<state>`); the rigid tendon's
    // input is one sample behind its force, the paper's muscle's three
    println!(
        "\nstates written: Winters-Stark {:?}, rigid tendon {:?}",
        a.states.names, b.states.names
    );
    Ok(())
}

/// What a program does to let its users name the kind in a model file.
pub fn registry() -> MuscleRegistry {
    let mut registry = MuscleRegistry::new();
    registry.register("rigid_tendon_hill", RigidTendonHill::new);
    registry
}

#[cfg(test)]
mod tests {
    use super::*;
    use myoinverse::forward::{simulate, Inputs, SimulationOptions};

    /// The one-DOF arm of the paper with its two muscles of the custom kind, in RON.
    const RON: &str = r#"(
        name: "arm_with_custom_muscles",
        skeleton: SingleJoint(dof: "shoulder", inertia: 0.25),
        muscles: [
            (name: "anteflexor",
             path: ConstantMomentArms(length_at_zero: 0.3, moment_arms: {"shoulder": 0.04}),
             dynamics: Custom(kind: "rigid_tendon_hill",
                 parameters: (fmax: 2500.0, optimal_fibre_length: 0.12, tendon_slack_length: 0.18))),
            (name: "retroflexor",
             path: ConstantMomentArms(length_at_zero: 0.3, moment_arms: {"shoulder": -0.04}),
             dynamics: Custom(kind: "rigid_tendon_hill",
                 parameters: (fmax: 2500.0, optimal_fibre_length: 0.12, tendon_slack_length: 0.18,
                              pennation_angle: 0.2))),
        ],
    )"#;

    #[test]
    fn the_custom_kind_loads_from_ron_and_its_inverse_reproduces_a_simulated_movement() {
        let model = Model::from_ron_with(RON, "custom.ron", &registry()).unwrap();
        assert_eq!(model.muscles[0].dynamics.layout().states[0].name, "activation");
        // a movement made by the model itself, then solved: the inputs come back
        let table = myoinverse::io::Table::parse(
            "time,anteflexor,retroflexor\n0,0,0\n0.05,0,0\n0.06,0.6,0\n0.15,0.6,0\n0.16,0,0.3\n0.3,0,0.3\n0.31,0.05,0.05\n0.6,0.05,0.05\n",
            "inputs.csv".as_ref(),
        )
        .unwrap();
        let inputs = Inputs::from_table(&table, &model.muscle_names()).unwrap();
        let mut trips = Vec::new();
        for dt in [0.004, 0.001] {
            let sim = simulate(&model, &inputs, &SimulationOptions::new(1, dt, 0.6)).unwrap();
            let s = solve(&model, &sim.motion, &InverseOptions::default()).unwrap();
            assert!(
                s.diagnostics.infeasible.is_empty() && s.diagnostics.faults.is_empty(),
                "{s}"
            );
            assert!(s.diagnostics.max_residual < 1e-9, "{}", s.diagnostics.max_residual);
            assert!(s.state("activation").is_some() && s.state("active_state").is_none());
            trips.push(round_trip(&model, &s, &sim.motion).unwrap().max_position_error);
        }
        // the discrete analogue (mean velocity over the interval) converges to the continuous one
        assert!(
            trips[1] < 0.01 && trips[1] < trips[0] / 2.0,
            "round trips {trips:?} rad"
        );
    }

    #[test]
    fn an_unknown_kind_and_a_misspelt_parameter_are_located_errors() {
        let err = Model::from_ron(RON, "custom.ron").unwrap_err().to_string();
        assert!(
            err.contains("custom.ron:") && err.contains("no custom kinds are registered"),
            "{err}"
        );
        let misspelt = RON.replacen("tendon_slack_length", "tendon_slack", 1);
        let err = Model::from_ron_with(&misspelt, "custom.ron", &registry())
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("rigid_tendon_hill") && err.contains("tendon_slack"),
            "{err}"
        );
        let bad = RON.replacen("fmax: 2500.0", "fmax: -1.0", 1);
        let err = Model::from_ron_with(&bad, "custom.ron", &registry())
            .unwrap_err()
            .to_string();
        assert!(err.contains("fmax must be a finite number > 0"), "{err}");
    }

    #[test]
    fn the_discrete_step_and_the_inverse_invert_each_other() {
        let m = RigidTendonHill::new(Parameters {
            fmax: 400.0,
            optimal_fibre_length: 0.1,
            tendon_slack_length: 0.15,
            pennation_angle: 0.15,
            activation_time: 0.01,
            deactivation_time: 0.04,
        })
        .unwrap();
        let history = [0.3];
        let interval = Interval {
            history: &history,
            lengths: [0.25, 0.248],
            dt: 0.005,
        };
        let (mut next, mut back) = ([0.0], [0.0]);
        for u in [0.0, 0.2, 0.7, 1.0] {
            let f = m
                .discrete_step(&interval, u, &mut (), &mut MuscleCounters::default(), &mut next)
                .unwrap();
            let b = m
                .dynamic_bounds(&interval, &mut (), &mut MuscleCounters::default())
                .unwrap();
            assert!(f >= b.lower - 1e-9 && f <= b.upper + 1e-9);
            let step = m
                .invert(&interval, &b, f, &mut (), &mut MuscleCounters::default(), &mut back)
                .unwrap();
            assert!(
                (step.input - u).abs() < 1e-10 && (back[0] - next[0]).abs() < 1e-12,
                "u {u}: {step:?}"
            );
        }
    }
}
