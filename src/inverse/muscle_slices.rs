//! Each muscle's part of the solve's workspace, as disjoint borrows: what lets a sample's
//! muscle stages (the dynamic bounds, the inverse muscle model) run over the muscles on several
//! threads. Within a sample the muscles are independent until the load sharing and again after
//! it; each muscle reads only its own history and writes only its own states, bounds, input and
//! work, so the answer is the same bits whatever the number of threads (docs/performance.md,
//! "Muscles in parallel within a sample").
//!
//! The split is a recursion over halves (`rayon::join`), so it allocates nothing per sample.

use crate::muscle::{ForceBounds, MuscleWork};

use super::data::PendingFault;
use super::InverseData;

/// Fewest muscles a parallel task takes: below this the fork costs more than the work saves.
const GRAIN: usize = 4;

/// One muscle's part of the workspace at a sample.
pub(crate) struct MuscleSlot<'a> {
    /// The muscle's index in the model.
    pub i: usize,
    pub work: &'a mut MuscleWork,
    /// Its history before the sample (its layout's order).
    pub history: &'a [f64],
    /// Its history after the sample.
    pub next: &'a mut [f64],
    pub bounds: &'a mut ForceBounds,
    /// The lower and upper bound given to the load sharing (N).
    pub lower: &'a mut f64,
    pub upper: &'a mut f64,
    /// Held at its previous force and states (its bounds failed).
    pub held: &'a mut bool,
    /// Its chosen force (N); before the programme, the previous sample's.
    pub force: &'a mut f64,
    pub input: &'a mut f64,
    pub iterations: &'a mut usize,
    /// Its fault at this stage, if any (collected in muscle order after the stage).
    pub fault: &'a mut Option<PendingFault>,
}

/// Consecutive muscles' parts of the workspace, from muscle `first` on.
pub(crate) struct MuscleSlices<'a> {
    first: usize,
    /// State offsets of muscles `first..` (one more entry than muscles), absolute.
    offsets: &'a [usize],
    works: &'a mut [MuscleWork],
    history: &'a [f64],
    next: &'a mut [f64],
    bounds: &'a mut [ForceBounds],
    lower: &'a mut [f64],
    upper: &'a mut [f64],
    held: &'a mut [bool],
    forces: &'a mut [f64],
    inputs: &'a mut [f64],
    iterations: &'a mut [usize],
    faults: &'a mut [Option<PendingFault>],
}

impl<'a> MuscleSlices<'a> {
    /// Every muscle's part of `data`.
    pub fn of(data: &'a mut InverseData) -> Self {
        Self {
            first: 0,
            offsets: &data.offsets,
            works: &mut data.works,
            history: &data.history,
            next: &mut data.next,
            bounds: &mut data.bounds,
            lower: &mut data.lower,
            upper: &mut data.upper,
            held: &mut data.held,
            forces: &mut data.forces,
            inputs: &mut data.inputs,
            iterations: &mut data.iterations,
            faults: &mut data.muscle_faults,
        }
    }

    /// Muscle `i`'s part alone.
    pub fn one(data: &'a mut InverseData, i: usize) -> MuscleSlot<'a> {
        let range = data.states_of(i);
        MuscleSlot {
            i,
            work: &mut data.works[i],
            history: &data.history[range.clone()],
            next: &mut data.next[range],
            bounds: &mut data.bounds[i],
            lower: &mut data.lower[i],
            upper: &mut data.upper[i],
            held: &mut data.held[i],
            force: &mut data.forces[i],
            input: &mut data.inputs[i],
            iterations: &mut data.iterations[i],
            fault: &mut data.muscle_faults[i],
        }
    }

    fn len(&self) -> usize {
        self.works.len()
    }

    /// The first `k` muscles and the rest.
    fn split_at(self, k: usize) -> (Self, Self) {
        let states = self.offsets[k] - self.offsets[0];
        let (works_a, works_b) = self.works.split_at_mut(k);
        let (history_a, history_b) = self.history.split_at(states);
        let (next_a, next_b) = self.next.split_at_mut(states);
        let (bounds_a, bounds_b) = self.bounds.split_at_mut(k);
        let (lower_a, lower_b) = self.lower.split_at_mut(k);
        let (upper_a, upper_b) = self.upper.split_at_mut(k);
        let (held_a, held_b) = self.held.split_at_mut(k);
        let (forces_a, forces_b) = self.forces.split_at_mut(k);
        let (inputs_a, inputs_b) = self.inputs.split_at_mut(k);
        let (iterations_a, iterations_b) = self.iterations.split_at_mut(k);
        let (faults_a, faults_b) = self.faults.split_at_mut(k);
        (
            Self {
                first: self.first,
                offsets: &self.offsets[..=k],
                works: works_a,
                history: history_a,
                next: next_a,
                bounds: bounds_a,
                lower: lower_a,
                upper: upper_a,
                held: held_a,
                forces: forces_a,
                inputs: inputs_a,
                iterations: iterations_a,
                faults: faults_a,
            },
            Self {
                first: self.first + k,
                offsets: &self.offsets[k..],
                works: works_b,
                history: history_b,
                next: next_b,
                bounds: bounds_b,
                lower: lower_b,
                upper: upper_b,
                held: held_b,
                forces: forces_b,
                inputs: inputs_b,
                iterations: iterations_b,
                faults: faults_b,
            },
        )
    }

    /// `f` on each muscle's slot in turn.
    fn each(self, f: &impl Fn(MuscleSlot)) {
        let mut start = 0;
        let mut next: &mut [f64] = self.next;
        let slots = self
            .works
            .iter_mut()
            .zip(self.bounds.iter_mut())
            .zip(self.lower.iter_mut().zip(self.upper.iter_mut()))
            .zip(self.held.iter_mut().zip(self.forces.iter_mut()))
            .zip(self.inputs.iter_mut().zip(self.iterations.iter_mut()))
            .zip(self.faults.iter_mut())
            .enumerate();
        for (k, (((((work, bounds), (lower, upper)), (held, force)), (input, iterations)), fault)) in slots {
            let len = self.offsets[k + 1] - self.offsets[k];
            let (own, rest) = std::mem::take(&mut next).split_at_mut(len);
            next = rest;
            f(MuscleSlot {
                i: self.first + k,
                work,
                history: &self.history[start..start + len],
                next: own,
                bounds,
                lower,
                upper,
                held,
                force,
                input,
                iterations,
                fault,
            });
            start += len;
        }
    }

    /// `f` on every muscle's slot: on the current rayon pool's threads when `parallel` (halves
    /// down to [`GRAIN`] muscles), else in order on this thread. The same bits either way.
    pub fn for_each(self, parallel: bool, f: &(impl Fn(MuscleSlot) + Sync)) {
        if !parallel || self.len() < 2 * GRAIN {
            self.each(f);
            return;
        }
        let half = self.len() / 2;
        let (a, b) = self.split_at(half);
        rayon::join(|| a.for_each(true, f), || b.for_each(true, f));
    }
}
