//! Per-sample faults: a muscle whose bounds or inversion fail at one sample never aborts the
//! solve. The sample is marked, the muscle recovered as documented (held at its previous force
//! and states, or moved to its nearest bound), the summary counts it, and the samples after it
//! solve cleanly from consistent states.

mod common;

use myoinverse::inverse::{solve, FaultStage, InverseOptions, SampleStatus};
use std::sync::Arc;

use myoinverse::muscle::{
    ActivationDynamics, ExponentialSeriesElastic, ForceBounds, Interval, InverseStep, MuscleCounters, MuscleModel,
    Musculotendon, StateLayout, TangentForceVelocity, WintersStarkMuscle, WintersStarkWork,
};
use myoinverse::{Error, Model, Result};

/// The paper's muscle, failing on purpose: its bounds at the `bounds_call`-th interval, its
/// inversion at the `invert_call`-th force strictly inside the bounds.
#[derive(Debug)]
struct Failing {
    inner: WintersStarkMuscle,
    bounds_call: usize,
    invert_call: usize,
}

#[derive(Default)]
struct Work {
    inner: WintersStarkWork,
    bounds_calls: usize,
    invert_calls: usize,
}

impl MuscleModel for Failing {
    type Work = Work;
    fn new_work(&self) -> Work {
        Work::default()
    }
    fn layout(&self) -> &StateLayout {
        MuscleModel::layout(&self.inner)
    }
    fn max_isometric_force(&self) -> f64 {
        self.inner.fmax
    }
    fn derivatives(&self, input: f64, mt: Musculotendon, state: &[f64], rates: &mut [f64]) {
        MuscleModel::derivatives(&self.inner, input, mt, state, rates)
    }
    fn force(&self, mt: Musculotendon, state: &[f64]) -> f64 {
        MuscleModel::force(&self.inner, mt, state)
    }
    fn stationary_state(&self, activation: f64, length: f64, state: &mut [f64]) {
        MuscleModel::stationary_state(&self.inner, activation, length, state)
    }
    fn stationary_activation(&self, force: f64, length: f64) -> f64 {
        MuscleModel::stationary_activation(&self.inner, force, length)
    }
    fn dynamic_bounds(
        &self,
        interval: &Interval,
        work: &mut Work,
        counters: &mut MuscleCounters,
    ) -> Result<ForceBounds> {
        work.bounds_calls += 1;
        if work.bounds_calls == self.bounds_call {
            return Err(Error::invalid("the CE/SE simulation failed (on purpose)"));
        }
        MuscleModel::dynamic_bounds(&self.inner, interval, &mut work.inner, counters)
    }
    fn invert(
        &self,
        interval: &Interval,
        bounds: &ForceBounds,
        force: f64,
        work: &mut Work,
        counters: &mut MuscleCounters,
        next: &mut [f64],
    ) -> Result<InverseStep> {
        let inside = force > bounds.lower + 1e-6 && force < bounds.upper - 1e-6;
        if inside {
            work.invert_calls += 1;
            if work.invert_calls == self.invert_call {
                return Err(Error::invalid("the active-state search failed (on purpose)"));
            }
        }
        MuscleModel::invert(&self.inner, interval, bounds, force, &mut work.inner, counters, next)
    }
    fn discrete_step(
        &self,
        interval: &Interval,
        input: f64,
        work: &mut Work,
        counters: &mut MuscleCounters,
        next: &mut [f64],
    ) -> Result<f64> {
        MuscleModel::discrete_step(&self.inner, interval, input, &mut work.inner, counters, next)
    }
}

/// The planar arm's biceps (models/planar_arm/planar_arm.ron), built in code.
fn biceps() -> WintersStarkMuscle {
    WintersStarkMuscle {
        fmax: 600.0,
        activation: ActivationDynamics {
            excitation_time: 0.040,
            activation_time: 0.010,
            deactivation_time: 0.050,
            minimal_active_state: 0.005,
        },
        discrete: Default::default(),
        force_velocity: Arc::new(TangentForceVelocity::happee1994(1.2)),
        force_length: None,
        series_elastic: Arc::new(ExponentialSeriesElastic::new(600.0, 0.012, 3.0)),
        parallel_elastic: None,
    }
}

/// The planar arm with its biceps made to fail: bounds at the 20th interval, the inversion at
/// its 30th search.
fn failing_planar_arm() -> (Model, usize) {
    let mut model = Model::from_file(common::synergists::PLANAR_ARM).unwrap();
    let i = model.muscle_index("biceps").unwrap();
    model.muscles[i].dynamics = Box::new(Failing {
        inner: biceps(),
        bounds_call: 20,
        invert_call: 30,
    });
    (model, i)
}

#[test]
fn a_failing_muscle_marks_its_samples_and_the_solve_goes_on() {
    let (model, biceps) = failing_planar_arm();
    let motion = common::synergists::fast_reach(&model);
    let s = solve(&model, &motion, &InverseOptions::default()).unwrap();
    let faults = &s.diagnostics.faults;
    assert_eq!(faults.len(), 2, "{faults:?}");
    // the bounds of the 20th interval: sample 20, held at its previous force
    let bounds = faults.iter().find(|f| f.stage == FaultStage::Bounds).unwrap();
    assert_eq!((bounds.sample, bounds.muscle.as_str()), (20, "biceps"));
    assert!(bounds.message.contains("on purpose"), "{}", bounds.message);
    let n = model.muscles.len();
    assert_eq!(
        s.force[20 * n + biceps],
        s.force[19 * n + biceps],
        "held at its previous force"
    );
    assert_eq!(s.force_lb[20 * n + biceps], s.force_ub[20 * n + biceps]);
    assert!(
        s.input[(20 - 3) * n + biceps].is_nan(),
        "no input is determined for a held sample"
    );
    // the inversion: its force moved to its nearest bound
    let inversion = faults.iter().find(|f| f.stage == FaultStage::Inversion).unwrap();
    let j = inversion.sample;
    let f = s.force[j * n + biceps];
    assert!(
        f == s.force_lb[j * n + biceps] || f == s.force_ub[j * n + biceps],
        "{f}"
    );
    assert!(inversion.message.contains("nearest bound"), "{}", inversion.message);
    // statuses, the column text and the summary
    for fault in faults {
        assert_eq!(s.status[fault.sample], SampleStatus::Fault { muscles: vec![biceps] });
        assert_eq!(s.status_text(fault.sample), "fault(biceps)");
    }
    let summary = s.to_string();
    assert!(summary.contains("FAULTS             2 muscle-sample(s)"), "{summary}");
    // every other sample solves cleanly, the states stay finite, the torque is met
    let clean = (0..s.samples()).filter(|&k| s.status[k] == SampleStatus::Ok).count();
    assert_eq!(clean, s.samples() - 2);
    assert!(s.diagnostics.max_residual < 1e-9, "{}", s.diagnostics.max_residual);
    for name in ["excitation", "active_state", "lce"] {
        let values = s.state(name).unwrap();
        let determined = values.iter().filter(|v| v.is_finite()).count();
        assert!(determined >= (s.samples() - 3) * n - 2, "{name}: {determined}");
    }
    let table = s.to_table();
    let status = table.text_column("status").unwrap();
    assert_eq!(status.iter().filter(|t| t.starts_with("fault(")).count(), 2);
}

#[test]
fn the_same_muscle_without_its_faults_gives_the_clean_solution_elsewhere() {
    // the faults change the solution only from their samples on: before them it is identical
    // (which also shows the biceps built in code is the model file's)
    let (model, _) = failing_planar_arm();
    let plain = Model::from_file(common::synergists::PLANAR_ARM).unwrap();
    let motion = common::synergists::fast_reach(&model);
    let a = solve(&model, &motion, &InverseOptions::default()).unwrap();
    let b = solve(&plain, &motion, &InverseOptions::default()).unwrap();
    let first = a.diagnostics.faults.iter().map(|f| f.sample).min().unwrap();
    let n = model.muscles.len();
    assert_eq!(a.force[..first * n], b.force[..first * n]);
}

/// Faults are collected in muscle order whichever thread found them: two failing muscles among
/// 24 synergists (far apart, so a parallel solve has them in different tasks), solved on two
/// threads with the muscles in parallel, give the sequential solve's faults, statuses and forces.
#[test]
fn faults_of_muscles_solved_in_parallel_come_in_the_sequential_order() {
    let mut model = common::synergists::planar_arm_copies(4, 0.0, 3);
    let first = model.muscle_index("biceps_0").unwrap();
    let last = model.muscles.len() - 1;
    for (i, (bounds_call, invert_call)) in [(first, (20, 30)), (last, (20, 25))] {
        let mut inner = biceps();
        inner.fmax = 150.0;
        model.muscles[i].dynamics = Box::new(Failing {
            inner,
            bounds_call,
            invert_call,
        });
    }
    let motion = common::synergists::fast_reach(&model);
    let sequential = solve(&model, &motion, &InverseOptions::default()).unwrap();
    let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
    let parallel = pool
        .install(|| {
            solve(
                &model,
                &motion,
                &InverseOptions {
                    parallel_muscles: true,
                    ..Default::default()
                },
            )
        })
        .unwrap();
    let faults = &sequential.diagnostics.faults;
    assert!(faults.len() >= 3, "{faults:?}");
    // the bounds of both failing muscles at sample 20, in muscle order
    let at_20: Vec<_> = faults
        .iter()
        .filter(|f| f.sample == 20)
        .map(|f| f.muscle.as_str())
        .collect();
    assert_eq!(at_20.first(), Some(&model.muscles[first].name.as_str()), "{faults:?}");
    assert_eq!(at_20.last(), Some(&model.muscles[last].name.as_str()), "{faults:?}");
    assert_eq!(&parallel.diagnostics.faults, faults);
    assert_eq!(parallel.status, sequential.status);
    let bits = |s: &myoinverse::inverse::Solution| s.force.iter().map(|f| f.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&parallel), bits(&sequential));
}
