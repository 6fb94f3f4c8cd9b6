//! [`super::BoundsPolicy::Needed`]: one dynamic sample with the bounds only where the answer needs
//! them, and the same answer as [`super::BoundsPolicy::Every`].
//!
//! The load-sharing programme is convex. Solved over estimated bounds, its answer is optimal
//! over the true bounds as soon as (1) every force lies within its muscle's true bounds and (2)
//! every bound the answer sits on is the true one: the KKT conditions over the estimates then
//! hold over the true bounds (the multipliers of the bounds the answer does not sit on are zero
//! in both), and the optimum of a strictly convex criterion is unique. (2) is checked by
//! computing each bound the answer sits on; (1) by the inversion itself: F rises with the
//! active state, so a force whose active state lies in the exact range [A(u = 0), A(u = 1)]
//! (closed form) is within its bounds, and the search that meets an end of the range computes
//! that end's bound. A force beyond a computed bound, or on a bound just computed, shares the
//! sample again with it; muscles that cannot invert without their bounds, and the bounds the
//! criterion reads, are computed before the first round.

use std::time::Instant;

use super::constraints::ConstraintStage;
use super::stages::{dynamic_bounds_of, invert_of, programme};
use super::{GeometryPass, InverseData, Inversion};
use crate::load_sharing::{Sharing, SharingStatus};
use crate::{Model, Result};

/// Rounds of the load sharing over partly estimated bounds before the sample computes every
/// bound (and shares once more).
pub const MAX_ROUNDS: usize = 4;

/// What the policy keeps per muscle across samples.
#[derive(Debug, Clone, Default)]
pub(crate) struct NeededData {
    /// The muscle's bounds were estimated at this sample (else computed by its model's
    /// `dynamic_bounds`).
    lazy: Vec<bool>,
    /// Which of an estimated muscle's bounds are computed.
    known: Vec<[bool; 2]>,
    /// The bound the muscle's force sat on at the previous sample: computed before the first
    /// round (it most likely sits on it again).
    on_side: Vec<Option<usize>>,
    /// The forces before the programme (the previous sample's), for every round.
    previous: Vec<f64>,
    /// Samples that computed every bound after all.
    pub fallbacks: u64,
    /// Rounds of the load sharing over all samples of the policy.
    pub rounds: u64,
    /// Samples shared under the policy.
    pub samples: u64,
}

impl NeededData {
    pub(crate) fn new(muscles: usize) -> Self {
        Self {
            lazy: vec![false; muscles],
            known: vec![[true; 2]; muscles],
            on_side: vec![None; muscles],
            previous: vec![0.0; muscles],
            ..Default::default()
        }
    }
}

/// Stages 1-3 of dynamic sample j > 0 under [`super::BoundsPolicy::Needed`] (three-stage
/// inversion): estimated bounds, rounds of load sharing and inversion, the next states in
/// `data.history` on return (as after [`super::stages::inverse_muscle`]).
pub(crate) fn sample(
    model: &Model,
    geometry: &GeometryPass,
    j: usize,
    dt: f64,
    data: &mut InverseData,
    mut elements: Option<&mut ConstraintStage>,
) -> Result<Sharing> {
    let start = Instant::now();
    let reads = model.criterion.reads_bounds();
    data.needed.samples += 1;
    for (i, muscle) in model.muscles.iter().enumerate() {
        data.inputs[i] = f64::NAN;
        data.iterations[i] = 0;
        let InverseData {
            history,
            offsets,
            works,
            bounds,
            needed,
            held,
            ..
        } = &mut *data;
        let interval = geometry.interval(&history[offsets[i]..offsets[i + 1]], j, i, dt);
        needed.lazy[i] = false;
        if let Some(estimate) = muscle.dynamics.estimate_bounds(&interval, &mut works[i]) {
            bounds[i] = estimate;
            needed.known[i] = [false; 2];
            needed.lazy[i] = true;
            held[i] = false;
            for side in 0..2 {
                if reads[side] || needed.on_side[i] == Some(side) {
                    if muscle
                        .dynamics
                        .exact_bound(&interval, side, &mut bounds[i], &mut works[i])
                        .is_err()
                    {
                        needed.lazy[i] = false;
                        break;
                    }
                    needed.known[i][side] = true;
                }
            }
        }
        if data.needed.lazy[i] {
            data.lower[i] = data.bounds[i].lower;
            data.upper[i] = data.bounds[i].upper;
        } else {
            dynamic_bounds_of(model, geometry, j, dt, i, data);
        }
    }
    data.needed.previous.copy_from_slice(&data.forces);
    data.times.bounds += start.elapsed();
    for _ in 0..MAX_ROUNDS {
        data.forces.copy_from_slice(&data.needed.previous);
        data.needed.rounds += 1;
        let sharing = programme(model, geometry, j, dt, false, data, elements.as_deref_mut())?;
        if !matches!(sharing.status, SharingStatus::Solved) {
            break;
        }
        // (2): the estimated bounds the answer sits on, computed
        let start = Instant::now();
        let mut again = false;
        for (i, muscle) in model.muscles.iter().enumerate() {
            if !data.needed.lazy[i] {
                continue;
            }
            let Some(side) = data.bounds[i].side_of(data.forces[i]) else {
                continue;
            };
            if data.needed.known[i][side] {
                continue;
            }
            again = true;
            let InverseData {
                history,
                offsets,
                works,
                bounds,
                needed,
                ..
            } = &mut *data;
            let interval = geometry.interval(&history[offsets[i]..offsets[i + 1]], j, i, dt);
            if muscle
                .dynamics
                .exact_bound(&interval, side, &mut bounds[i], &mut works[i])
                .is_ok()
            {
                needed.known[i][side] = true;
                data.lower[i] = data.bounds[i].lower;
                data.upper[i] = data.bounds[i].upper;
            } else {
                exact(model, geometry, j, dt, i, data);
            }
        }
        data.times.bounds += start.elapsed();
        if again {
            continue;
        }
        // (1): every estimated muscle inverted within its active-state range
        let start = Instant::now();
        for (i, muscle) in model.muscles.iter().enumerate() {
            if !data.needed.lazy[i] {
                continue;
            }
            let InverseData {
                history,
                offsets,
                next,
                works,
                bounds,
                needed,
                forces,
                inputs,
                iterations,
                ..
            } = &mut *data;
            let range = offsets[i]..offsets[i + 1];
            let interval = geometry.interval(&history[range.clone()], j, i, dt);
            let next = &mut next[range];
            let found = muscle.dynamics.invert_unbounded(
                &interval,
                &mut bounds[i],
                &mut needed.known[i],
                forces[i],
                &mut works[i],
                next,
            );
            match found {
                Ok(Some(step)) if step.input.is_finite() && next.iter().all(|v| v.is_finite()) => {
                    inputs[i] = step.input;
                    iterations[i] = step.iterations;
                }
                Ok(None) => again = true,
                // a failure: the bounds, and the inversion of the Every policy with its recovery
                _ => {
                    again = true;
                    exact(model, geometry, j, dt, i, data);
                }
            }
            data.lower[i] = data.bounds[i].lower;
            data.upper[i] = data.bounds[i].upper;
        }
        data.times.inverse_muscle += start.elapsed();
        if again {
            continue;
        }
        finish(model, geometry, j, dt, data);
        return Ok(sharing);
    }
    // not settled, or the muscles cannot deliver the torque: every bound, as the Every policy
    let start = Instant::now();
    data.needed.fallbacks += 1;
    data.forces.copy_from_slice(&data.needed.previous);
    for i in 0..model.muscles.len() {
        if data.needed.lazy[i] {
            exact(model, geometry, j, dt, i, data);
        }
    }
    data.times.bounds += start.elapsed();
    data.needed.rounds += 1;
    let sharing = programme(model, geometry, j, dt, false, data, elements)?;
    finish(model, geometry, j, dt, data);
    Ok(sharing)
}

/// Muscle i's bounds by its model's `dynamic_bounds` after all (the Every policy's, faults
/// included: `data.forces` must hold the previous sample's).
fn exact(model: &Model, geometry: &GeometryPass, j: usize, dt: f64, i: usize, data: &mut InverseData) {
    let chosen = data.forces[i];
    data.forces[i] = data.needed.previous[i];
    dynamic_bounds_of(model, geometry, j, dt, i, data);
    data.forces[i] = chosen;
    data.needed.lazy[i] = false;
    data.needed.known[i] = [true; 2];
}

/// The muscles with computed bounds inverted as by the Every policy, the bounds not computed
/// NaN for the solution, each force's bound for the next sample, the next states in place.
fn finish(model: &Model, geometry: &GeometryPass, j: usize, dt: f64, data: &mut InverseData) {
    let start = Instant::now();
    for i in 0..model.muscles.len() {
        if !data.needed.lazy[i] {
            data.inputs[i] = f64::NAN;
            data.iterations[i] = 0;
            invert_of(model, geometry, j, dt, Inversion::ThreeStage, data, i);
        }
        let known = data.needed.known[i];
        data.needed.on_side[i] = data.bounds[i].side_of(data.forces[i]).filter(|&side| known[side]);
        if !known[0] {
            data.lower[i] = f64::NAN;
        }
        if !known[1] {
            data.upper[i] = f64::NAN;
        }
    }
    std::mem::swap(&mut data.history, &mut data.next);
    data.times.inverse_muscle += start.elapsed();
}
