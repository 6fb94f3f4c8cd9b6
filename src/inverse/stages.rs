//! The stages of one sample of the inverse, in the paper's order: the muscles' dynamic bounds,
//! the load-sharing programme, the inverse muscle model, the bookkeeping. Each is a function over
//! the solve's workspace ([`InverseData`]) and is timed.
//!
//! Faults: a muscle whose bounds fail (an error, or a non-finite number) is held at its previous
//! force and states for the sample (its bounds are that force, its input is undetermined); a
//! muscle whose inversion fails has its force moved to the nearest bound and takes that bound's
//! states (an inversion on a bound does not iterate); if even that fails, it is held like a
//! failed bound. Either way the sample is marked [`SampleStatus::Fault`], the residual shows any
//! torque the moved force no longer delivers, and the solve goes on from consistent states.

use std::time::Instant;

use super::constraints::ConstraintStage;
use super::data::PendingFault;
use super::muscle_slices::{MuscleSlices, MuscleSlot};
use super::recorder::Recorder;
use super::{FaultStage, GeometryPass, InverseData, Inversion, SampleStatus, SolutionSink};
use crate::load_sharing::{Sharing, SharingStatus};
use crate::muscle::ForceBounds;
use crate::{Model, Result};

/// Stage 1: each muscle's dynamic bounds at sample j (at the first sample, those of a stationary
/// isometric muscle at u = 0 and u = 1; in static mode, its static force over its activation
/// range, [`crate::muscle::MuscleModel::static_force`]). Over the muscles on rayon's threads
/// when the solve runs them in parallel ([`InverseOptions::parallel_muscles`]).
///
/// [`InverseOptions::parallel_muscles`]: super::InverseOptions::parallel_muscles
pub(crate) fn bounds(
    model: &Model,
    geometry: &GeometryPass,
    j: usize,
    dt: f64,
    static_mode: bool,
    data: &mut InverseData,
) {
    let start = Instant::now();
    // the first sample, and every sample in static mode, are stationary
    let stationary = j == 0 || static_mode;
    // static mode's muscle work per sample is too short to pay for the fork
    let parallel = data.parallel && !static_mode;
    MuscleSlices::of(data).for_each(parallel, &|slot: MuscleSlot| {
        let muscle = &model.muscles[slot.i];
        if static_mode {
            // the muscle's static force over its activation range, at the sample's length and
            // velocity (OpenSim's a F_opt(l_m, dl_m/dt) for OpenSim's muscles)
            let mt = geometry.musculotendon(j, slot.i);
            let activation = muscle.dynamics.static_activation_range();
            let lower = muscle.dynamics.static_force(activation[0], mt, slot.next);
            let upper = muscle.dynamics.static_force(activation[1], mt, slot.next);
            *slot.bounds = ForceBounds {
                lower,
                upper,
                activation,
                ..Default::default()
            };
            (*slot.lower, *slot.upper) = (lower, upper);
        } else if stationary {
            let l = geometry.length(j, slot.i);
            *slot.lower = muscle.dynamics.stationary_force(0.0, l, slot.next);
            *slot.upper = muscle.dynamics.stationary_force(1.0, l, slot.next);
        } else {
            slot_bounds(model, geometry, j, dt, slot);
        }
    });
    data.collect_faults();
    data.times.bounds += start.elapsed();
}

/// Muscle i's dynamic bounds at sample j > 0 (not in static mode), into `data.bounds`,
/// `lower` and `upper`; a muscle whose bounds fail is held (the module's faults).
pub(crate) fn dynamic_bounds_of(
    model: &Model,
    geometry: &GeometryPass,
    j: usize,
    dt: f64,
    i: usize,
    data: &mut InverseData,
) {
    slot_bounds(model, geometry, j, dt, MuscleSlices::one(data, i));
    data.collect_fault_of(i);
}

/// [`dynamic_bounds_of`] on one muscle's part of the workspace.
fn slot_bounds(model: &Model, geometry: &GeometryPass, j: usize, dt: f64, slot: MuscleSlot) {
    let muscle = &model.muscles[slot.i];
    let interval = geometry.interval(slot.history, j, slot.i, dt);
    let found = muscle.dynamics.dynamic_bounds(&interval, slot.work).and_then(|b| {
        if b.lower.is_finite() && b.upper.is_finite() && b.lower <= b.upper {
            Ok(b)
        } else {
            Err(crate::Error::invalid(format!(
                "the bounds are not an interval of finite forces: [{}, {}] N",
                b.lower, b.upper
            )))
        }
    });
    match found {
        Ok(b) => {
            *slot.bounds = b;
            *slot.held = false;
        }
        Err(e) => {
            // held at the previous force: its bounds are that force
            let previous = *slot.force;
            *slot.bounds = ForceBounds {
                lower: previous,
                upper: previous,
                ..Default::default()
            };
            *slot.held = true;
            *slot.fault = Some(PendingFault {
                muscle: slot.i,
                stage: FaultStage::Bounds,
                message: e.to_string(),
            });
        }
    }
    *slot.lower = slot.bounds.lower;
    *slot.upper = slot.bounds.upper;
}

/// Stage 2: the per-sample programme: what the criterion may know of each muscle, then the load
/// sharing over the bounds. `data.forces` holds the previous sample's forces on entry and the
/// chosen forces on return.
pub(crate) fn programme(
    model: &Model,
    geometry: &GeometryPass,
    j: usize,
    dt: f64,
    static_mode: bool,
    data: &mut InverseData,
    elements: Option<&mut ConstraintStage>,
) -> Result<Sharing> {
    let start = Instant::now();
    // the first sample, and every sample in static mode, are stationary
    let stationary = j == 0 || static_mode;
    data.terms.clear();
    for i in 0..model.muscles.len() {
        let mut terms = model.criterion_terms(i, data.lower[i], data.upper[i]);
        data.terms.push(if static_mode {
            // the activations at the bounds: with them `normalise: activation` is a = F / F_opt
            terms.active_state = data.bounds[i].activation;
            terms
        } else if stationary {
            terms
        } else {
            let lengths = [geometry.length(j - 1, i), geometry.length(j, i)];
            terms.with_dynamics(&data.bounds[i], data.forces[i], lengths, dt)
        });
    }
    geometry.fill_arms(j, &mut data.arms);
    let outcome = match elements {
        None => data.sharing.solve(
            &data.arms,
            geometry.torque(j),
            &data.terms,
            model.criterion.as_ref(),
            &mut data.forces,
            &mut data.reserves,
        ),
        Some(e) => e.fill(geometry.skeleton(), geometry.polylines()).and_then(|()| {
            data.sharing.solve_constrained(
                &data.arms,
                geometry.torque(j),
                &data.terms,
                model.criterion.as_ref(),
                &e.sample,
                &mut data.forces,
                &mut e.unknowns,
                &mut data.reserves,
            )
        }),
    };
    data.times.programme += start.elapsed();
    outcome
}

/// Stage 3: the inverse muscle model: from each chosen force the next states and the input.
/// At the first sample, the stationary state that holds the chosen force. Over the muscles on
/// rayon's threads when the solve runs them in parallel, as stage 1.
pub(crate) fn inverse_muscle(
    model: &Model,
    geometry: &GeometryPass,
    j: usize,
    dt: f64,
    static_mode: bool,
    inversion: Inversion,
    data: &mut InverseData,
) {
    let start = Instant::now();
    // the first sample, and every sample in static mode, are stationary
    let stationary = j == 0 || static_mode;
    // static mode's muscle work per sample is too short to pay for the fork
    let parallel = data.parallel && !static_mode;
    MuscleSlices::of(data).for_each(parallel, &|slot: MuscleSlot| {
        let muscle = &model.muscles[slot.i];
        *slot.input = f64::NAN;
        *slot.iterations = 0;
        if static_mode {
            // the activation of the chosen force and the state the static mode assumes; the
            // activation is the sample's input
            let mt = geometry.musculotendon(j, slot.i);
            let [lo, hi] = muscle.dynamics.static_activation_range();
            let a = muscle.dynamics.static_activation(*slot.force, mt).clamp(lo, hi);
            muscle.dynamics.static_force(a, mt, slot.next);
            *slot.input = a;
        } else if stationary {
            // the first sample: the stationary state that holds the chosen force
            let l = geometry.length(j, slot.i);
            let a = muscle.dynamics.stationary_activation(*slot.force, l).clamp(0.0, 1.0);
            muscle.dynamics.stationary_state(a, l, slot.next);
        } else {
            slot_invert(model, geometry, j, dt, inversion, slot);
        }
    });
    data.collect_faults();
    std::mem::swap(&mut data.history, &mut data.next);
    data.times.inverse_muscle += start.elapsed();
}

/// Muscle i's inverse at sample j > 0 (not in static mode) after its dynamic bounds: the
/// next states and the input (`data.inputs` and `iterations` set before), with the module's
/// recovery where it fails.
pub(crate) fn invert_of(
    model: &Model,
    geometry: &GeometryPass,
    j: usize,
    dt: f64,
    inversion: Inversion,
    data: &mut InverseData,
    i: usize,
) {
    slot_invert(model, geometry, j, dt, inversion, MuscleSlices::one(data, i));
    data.collect_fault_of(i);
}

/// [`invert_of`] on one muscle's part of the workspace.
fn slot_invert(model: &Model, geometry: &GeometryPass, j: usize, dt: f64, inversion: Inversion, slot: MuscleSlot) {
    let muscle = &model.muscles[slot.i];
    if *slot.held {
        slot.next.copy_from_slice(slot.history);
        return;
    }
    let MuscleSlot {
        i,
        work,
        history,
        next,
        bounds,
        lower,
        upper,
        force,
        input,
        iterations,
        fault,
        ..
    } = slot;
    let interval = geometry.interval(history, j, i, dt);
    let mut invert = |force: f64| {
        let step = match inversion {
            Inversion::ThreeStage => muscle.dynamics.invert(&interval, bounds, force, work, next),
            Inversion::OneStage => muscle.dynamics.invert_one_stage(&interval, bounds, force, work, next),
        }?;
        if step.input.is_finite() && next.iter().all(|v| v.is_finite()) {
            Ok(step)
        } else {
            Err(crate::Error::invalid(format!(
                "the inversion of F = {force:.6} N gave a non-finite state or input"
            )))
        }
    };
    match invert(*force) {
        Ok(step) => {
            *input = step.input;
            *iterations = step.iterations;
        }
        Err(e) => {
            // the nearest bound: its states are known without a search
            let nearest = if *force - *lower <= *upper - *force {
                *lower
            } else {
                *upper
            };
            let message = format!("{e}; force moved to its nearest bound, {nearest:.6} N");
            *force = nearest;
            match invert(nearest) {
                Ok(step) => *input = step.input,
                // held at its states: the inversion on a bound failed as well
                Err(_) => next.copy_from_slice(interval.history),
            }
            *fault = Some(PendingFault {
                muscle: i,
                stage: FaultStage::Inversion,
                message,
            });
        }
    }
}

/// Stage 4: the sample into the solution: forces, bounds, residual, status, states at their
/// lags, inputs, faults; then the row this sample finished to `sink`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn bookkeeping(
    model: &Model,
    geometry: &GeometryPass,
    j: usize,
    time: f64,
    sharing: &Sharing,
    data: &mut InverseData,
    elements: Option<&mut ConstraintStage>,
    recorder: &mut Recorder,
    sink: &mut dyn SolutionSink,
) -> Result<()> {
    let start = Instant::now();
    let status = if data.faults.is_empty() {
        match &sharing.status {
            SharingStatus::Solved => SampleStatus::Ok,
            SharingStatus::Infeasible { dofs } => SampleStatus::Infeasible { dofs: dofs.clone() },
            SharingStatus::Inaccurate(why) => SampleStatus::Inaccurate(why.clone()),
        }
    } else {
        let mut muscles: Vec<usize> = data.faults.iter().map(|f| f.muscle).collect();
        muscles.dedup();
        SampleStatus::Fault { muscles }
    };
    if let SharingStatus::Infeasible { dofs } = &sharing.status {
        if !matches!(status, SampleStatus::Infeasible { .. }) {
            recorder.note_infeasible(j, time, dofs);
        }
    }
    let others = elements.map(|e| {
        e.delivered();
        recorder.record_constraints(j, &e.unknowns);
        if !e.sample.cones.is_empty() {
            e.variables.clear();
            e.variables.extend_from_slice(&data.forces);
            e.variables.extend_from_slice(&e.unknowns);
            recorder.record_cones(j, &e.sample.cones, &e.variables);
        }
        &e.torque[..]
    });
    recorder.record_sharing(
        j,
        time,
        status,
        geometry.torque(j),
        &data.forces,
        &data.lower,
        &data.upper,
        &data.arms,
        others,
        sharing.iterations,
    );
    recorder.diagnostics.fast_path_solves += u64::from(sharing.fast);
    for (i, muscle) in model.muscles.iter().enumerate() {
        let layout = muscle.dynamics.layout();
        recorder.record_states(
            j,
            i,
            layout,
            &data.history[data.states_of(i)],
            data.inputs[i],
            data.iterations[i],
        );
    }
    for fault in data.faults.drain(..) {
        recorder.record_fault(j, time, &model.muscles[fault.muscle].name, fault.stage, fault.message);
    }
    let sent = recorder.sample_done(j, time, sink);
    data.times.bookkeeping += start.elapsed();
    sent
}
