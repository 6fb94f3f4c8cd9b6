//! The CE/SE stage without its bounds, for the inverse's `BoundsPolicy::Needed`: the stretch
//! quadrature at one end of the active-state range alone (one exact bound), and the
//! active-state search for a force whose bounds were not computed, which reports a force beyond
//! an end of the range with that end's exact bound (the same quadrature as the bound).
//!
//! Where it applies: the stretch quadrature ([`ContractionMethod::StretchQuadrature`]) with a
//! stretch equation analytic from the start to both ends' equilibria, the test
//! [`ContractionStep::bounds`] makes before its quadratures ([`ContractionStep::quadrature_start`]
//! makes it alone). Elsewhere the bounds integrate on a grid the whole interval's simulations
//! share, and the caller computes them.
//!
//! The point count: [`ContractionStep::bounds`] takes the fewest count from its first guess on at
//! which both ends' error estimates meet [`QUADRATURE_STRETCH_TOLERANCE`] and runs the search
//! on it; here every quadrature starts from the count its own relative force suggests (not below
//! the interval's floor, raised where one fails) and checks its own estimate. The two agree to
//! that tolerance (1e-13 m of stretch), not bit for bit: on the 138-muscle slow flexion 99.8 % of
//! these quadratures pass at 8 points where Every's pairs take 12 or 16.

use super::{
    fewest_points, hermite_root, ContractileElement, ContractionStep, ContractionWork, IntervalShared, Relaxation,
    ACTIVE_STATE_TOLERANCE, MAX_SEARCH_ITERATIONS, NEWTON_ACCEPTANCE, NODE_COUNTS, QUADRATURE_STRETCH_TOLERANCE,
    SLOPE_ERROR,
};
use crate::muscle::MuscleCounters;
use crate::{Error, Result};

/// One end of the active-state range, computed: the exact bound there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RangeEnd {
    /// The active state at the end (-).
    pub active_state: f64,
    /// l_ce,i there (m).
    pub contractile_length: f64,
    /// The force there, the bound (N).
    pub force: f64,
    /// dF/dA there (N; NaN from [`ContractionStep::range_end`], which does not need it).
    pub slope: f64,
}

/// What [`ContractionStep::search_unbounded`] found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum UnboundedSearch {
    /// The active state whose quadrature ends at the force (A, l_ce,i, quadratures used).
    Found(f64, f64, usize),
    /// The force lies at or beyond the bound of this end of the range (0: lower, 1: upper),
    /// now computed.
    End(usize, RangeEnd),
}

/// The quadrature's slopes of the last [`ContractionStep::bounds`] (dF/dA at the lower and the
/// upper bound, N; NaN where it integrated on a grid).
pub fn bound_slopes(work: &ContractionWork) -> [f64; 2] {
    if work.nodes > 0 {
        work.slopes
    } else {
        [f64::NAN; 2]
    }
}

impl ContractionStep {
    /// The first point count (an index into [`NODE_COUNTS`]) [`ContractionStep::bounds`] would
    /// try over the active-state range [`a_lo`, `a_hi`], or `None` where its quadrature does not
    /// apply (no stretch equation, or a change of a curve's formula between the start and an
    /// end's equilibrium). No quadrature is run, and less than the bounds' two equilibria: the
    /// equilibrium's relative force f_v^-1(r) does not depend on A (the interval's
    /// [`IntervalShared`], kept in `shared` for its quadratures), and the SE is tested on forces,
    /// not stretches: F_se rises, so the start and an equilibrium lie on one side of a change of
    /// formula at stretch s_c where their forces lie on one side of F_se(s_c) (the equilibrium's
    /// force taken as F_iso f_v^-1(r), which the bounds recompute from the stretch: the same to
    /// rounding, which could tell only for a relative force on a threshold of the first count
    /// or an equilibrium on a change of formula).
    pub fn quadrature_start<C: ContractileElement + ?Sized>(
        &self,
        muscle: &C,
        a_lo: f64,
        a_hi: f64,
        shared: &mut Option<IntervalShared>,
    ) -> Option<usize> {
        let (lower_equation, upper_equation) = (muscle.stretch_equation(a_lo)?, muscle.stretch_equation(a_hi)?);
        let (se, fv) = (lower_equation.series_elastic, lower_equation.force_velocity);
        let (Some(stretches), Some(forces)) = (se.pieces(), fv.pieces()) else {
            return None;
        };
        let IntervalShared {
            relative,
            start: (start_force, _),
            ..
        } = self.shared(&lower_equation, shared);
        let apart = |x: f64, y: f64, at: f64| (x - at) * (y - at) > 0.0 || at.is_infinite();
        let changes = stretches.map(|at| if at.is_finite() { se.force(at) } else { at });
        let mut span: f64 = 0.0;
        for equation in [&lower_equation, &upper_equation] {
            let force = relative * equation.isometric_force;
            let start_relative = start_force / equation.isometric_force;
            if !(changes.iter().all(|&at| apart(start_force, force, at))
                && forces.iter().all(|&at| apart(start_relative, relative, at)))
            {
                return None;
            }
            span = span.max((start_force - force).abs() / equation.isometric_force);
        }
        Some(fewest_points(span))
    }

    /// The quadrature at `a`, with dF/dA if `sensitive` (else NaN), on the first count whose
    /// error estimate meets the tolerance, from the count `FEWEST_POINTS` gives the relative
    /// force this relaxation crosses, |F_se(s_0) / (A_r Fmax) - f_v^-1(r)| (one count per
    /// quadrature: the bounds' pair takes the larger of its two ends', and the lower end's,
    /// at the smaller A_r, is most often the larger), and not below `count` (an index into
    /// [`NODE_COUNTS`], raised for the interval where a count fails).
    fn checked<C: ContractileElement + ?Sized>(
        &self,
        muscle: &C,
        a: f64,
        sensitive: bool,
        count: &mut usize,
        shared: &mut Option<IntervalShared>,
        counters: &mut MuscleCounters,
    ) -> Result<Relaxation> {
        let mut k = *count;
        if let Some(equation) = muscle.stretch_equation(a) {
            let IntervalShared {
                relative,
                start: (start_force, _),
                ..
            } = self.shared(&equation, shared);
            k = k.max(fewest_points((start_force / equation.isometric_force - relative).abs()));
        }
        loop {
            let r = self.relaxation(muscle, a, NODE_COUNTS[k], sensitive, shared, counters)?;
            if r.error <= QUADRATURE_STRETCH_TOLERANCE {
                return Ok(r);
            }
            if k + 1 >= NODE_COUNTS.len() {
                return Err(Error::invalid(format!(
                    "CE/SE quadrature with A = {a:.6}: no convergence at {} points",
                    NODE_COUNTS[k]
                )));
            }
            k += 1;
            *count = (*count).max(k);
        }
    }

    /// The exact bound at the end `a` of the active-state range: one quadrature (more where
    /// the count must rise), without its slope (NaN: the search starts from its extrapolated
    /// active state, not from the Hermite interpolant the bounds' slopes give). `shared`: the
    /// interval's [`IntervalShared`] as kept.
    pub fn range_end<C: ContractileElement + ?Sized>(
        &self,
        muscle: &C,
        a: f64,
        count: &mut usize,
        shared: &mut Option<IntervalShared>,
        counters: &mut MuscleCounters,
    ) -> Result<RangeEnd> {
        let r = self.checked(muscle, a, false, count, shared, counters)?;
        Ok(RangeEnd {
            active_state: a,
            contractile_length: r.end.0,
            force: r.end.1,
            slope: r.slope,
        })
    }

    /// The active state in [`range[0]`, `range[1]`] whose quadrature ends at `force` (N), when
    /// the bounds are known only where `ends` says (the others `None`): Newton's method as in
    /// the search between computed bounds, from the root of the cubic Hermite interpolant
    /// through both ends where both are computed, else from `start` where it lies in the range
    /// (an extrapolation of the muscle's earlier active states), else from the Hermite root
    /// through `guess`, (F, dF/dA) at both ends (the computed ends, else estimates such as the
    /// previous sample's bounds; NaN where there is none). A Newton step beyond an end not yet
    /// computed computes it (the exact bound): a force at or beyond it returns
    /// `UnboundedSearch::End`, since F(A) rises with A. The acceptance is that of the search
    /// between bounds, with the curvature of F(A) the larger of the guess's and the one the
    /// iterations' slopes show; `known_curvature` (1/A; NaN where unknown) is that of the
    /// muscle's previous search, taken twice for the first step (F(A) bends slowly from one
    /// interval to the next), and is updated with what this search's slopes show.
    #[allow(clippy::too_many_arguments)]
    pub fn search_unbounded<C: ContractileElement + ?Sized>(
        &self,
        muscle: &C,
        force: f64,
        range: [f64; 2],
        ends: [Option<RangeEnd>; 2],
        guess: [(f64, f64); 2],
        start: f64,
        known_curvature: &mut f64,
        count: &mut usize,
        shared: &mut Option<IntervalShared>,
        counters: &mut MuscleCounters,
    ) -> Result<UnboundedSearch> {
        // the bracket: (A, F) where F is known
        let mut lo = (range[0], ends[0].map(|e| e.force));
        let mut hi = (range[1], ends[1].map(|e| e.force));
        let width = range[1] - range[0];
        let (g_lo, g_hi) = (
            ends[0].map_or(guess[0], |e| (e.force, e.slope)),
            ends[1].map_or(guess[1], |e| (e.force, e.slope)),
        );
        let mut curvature = {
            let (s_lo, s_hi) = (g_lo.1, g_hi.1);
            let k = (s_hi - s_lo).abs() / (width * s_lo.min(s_hi));
            if known_curvature.is_finite() {
                2.0 * *known_curvature
            } else if k.is_finite() && s_lo > 0.0 && s_hi > 0.0 {
                k
            } else {
                f64::INFINITY
            }
        };
        let both = ends[0].is_some() && ends[1].is_some();
        let mut a = if !both && start >= range[0] && start <= range[1] {
            start
        } else if g_lo.0 < force && force < g_hi.0 && g_lo.1 > 0.0 && g_hi.1 > 0.0 {
            hermite_root((range[0], g_lo.0), (range[1], g_hi.0), [g_lo.1, g_hi.1], force)
        } else if force <= g_lo.0 {
            range[0]
        } else if force >= g_hi.0 {
            range[1]
        } else {
            0.5 * (range[0] + range[1])
        };
        let mut last: Option<(f64, f64)> = None;
        let mut searched = 0;
        for evaluation in 1..=MAX_SEARCH_ITERATIONS {
            let r = self.checked(muscle, a, true, count, shared, counters)?;
            let (lce, f) = r.end;
            for (side, end) in [(0, range[0]), (1, range[1])] {
                if a == end && ends[side].is_none() {
                    let found = RangeEnd {
                        active_state: a,
                        contractile_length: lce,
                        force: f,
                        slope: r.slope,
                    };
                    let beyond = if side == 0 { force <= f } else { force >= f };
                    if beyond {
                        return Ok(UnboundedSearch::End(side, found));
                    }
                }
            }
            searched = evaluation;
            let residual = f - force;
            if residual < 0.0 {
                lo = (a, Some(f));
            } else {
                hi = (a, Some(f));
            }
            if residual == 0.0 {
                counters.count_search(searched);
                return Ok(UnboundedSearch::Found(a, lce, searched));
            }
            if let Some((a_last, s_last)) = last {
                let seen = (r.slope - s_last).abs() / ((a - a_last).abs() * r.slope.min(s_last));
                if seen.is_finite() && r.slope > 0.0 && s_last > 0.0 {
                    curvature = if curvature.is_finite() {
                        curvature.max(seen)
                    } else {
                        seen
                    };
                    *known_curvature = seen;
                }
            }
            last = Some((a, r.slope));
            let step = -residual / r.slope;
            let stepped = a + step;
            if step.is_finite() && stepped >= lo.0 && stepped <= hi.0 {
                let error = step.abs() * (SLOPE_ERROR + 2.0 * curvature * step.abs());
                if error <= NEWTON_ACCEPTANCE {
                    counters.count_search(searched);
                    return Ok(UnboundedSearch::Found(stepped, lce + residual / r.stiffness, searched));
                }
                a = stepped;
            } else if let (Some(f_lo), Some(f_hi)) = (lo.1, hi.1) {
                a = lo.0 + (force - f_lo) * (hi.0 - lo.0) / (f_hi - f_lo);
            } else if lo.1.is_none() {
                a = lo.0;
            } else {
                a = hi.0;
            }
        }
        Err(Error::invalid(format!(
            "the active-state search for F = {force:.6} N failed: no root to {ACTIVE_STATE_TOLERANCE:.0e} in \
             {MAX_SEARCH_ITERATIONS} evaluations ({searched} inside the range)"
        )))
    }
}
