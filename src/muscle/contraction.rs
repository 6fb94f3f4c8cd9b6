//! The CE/SE stage of the discrete analogue: contraction over one sample interval with the
//! active state held constant, and its inverse (the active-state search), for any contractile
//! element with a series elastic tendon.

use super::root::increasing_root;
use super::{ForceVelocity, MuscleCounters, SeriesElastic};
use crate::integrate::{
    relax_core, ExponentialRosenbrock, KuttaMerson, Linearised, Sdirk, Tolerances, Verner, NODE_COUNTS,
};
use crate::{Error, Result};

/// A contractile element in series with an elastic element: what the CE/SE simulation needs.
pub trait ContractileElement {
    /// dl_ce/dt (m/s) with the active state `active_state` (-) held, at musculotendon length
    /// `length` (m) and contractile length `contractile_length` (m).
    fn contractile_velocity(&self, active_state: f64, length: f64, contractile_length: f64) -> f64;
    /// Musculotendon force (N) at musculotendon length `length` and contractile length
    /// `contractile_length` (m): the series elastic element's force.
    fn force_at(&self, length: f64, contractile_length: f64) -> f64;

    /// [`ContractileElement::contractile_velocity`] (m/s) on one side of zero velocity: the
    /// force-velocity relation of a lengthening CE (`lengthening` true) or of a shortening one,
    /// continued across zero velocity, where the relation switches formula there (Schutte's,
    /// OpenSim's fibres of DAS3): what [`ContractionMethod::Verner`] keeps over a step, whose
    /// ends it puts where the velocity changes sign. By default the velocity itself.
    fn contractile_velocity_on_side(
        &self,
        active_state: f64,
        length: f64,
        contractile_length: f64,
        lengthening: bool,
    ) -> f64 {
        let _ = lengthening;
        self.contractile_velocity(active_state, length, contractile_length)
    }

    /// Whether [`ContractileElement::contractile_velocity_on_side`] continues two formulas
    /// across zero velocity (false, the default: one function, whose zero
    /// [`ContractionMethod::Verner`] then does not locate: a cut without the sides leaves the
    /// last stages of the step to it on the other formula, which is worse than none).
    fn velocity_has_sides(&self) -> bool {
        false
    }

    /// The force (N) the forces' floor of [`ContractionMethod::Verner`]'s tolerance is a
    /// fraction of (F_max), where the element gives it; None (the default): that method's
    /// fixed [`VERNER_LENGTH_TOLERANCE`].
    fn force_scale(&self) -> Option<f64> {
        None
    }

    /// dl_ce/dt (m/s) as [`ContractileElement::contractile_velocity`], with its partial
    /// derivatives by `contractile_length` and by `length` (both 1/s): what the exponential
    /// integrator linearises. By default central differences (steps of 1e-7 m); an element
    /// with analytic curves gives them exactly.
    fn contractile_velocity_linearised(&self, active_state: f64, length: f64, contractile_length: f64) -> [f64; 3] {
        linearised_by_differences(self, active_state, length, contractile_length)
    }

    /// The CE velocity as a function of the series elastic stretch alone at active state
    /// `active_state` (-), where it is one (a force-velocity relation driven by the SE force,
    /// no force-length relation, no parallel element): what
    /// [`ContractionMethod::StretchQuadrature`] needs. By default None (that method then
    /// integrates as [`ContractionMethod::KuttaMerson`]).
    fn stretch_equation(&self, active_state: f64) -> Option<StretchEquation<'_>> {
        let _ = active_state;
        None
    }

    /// dl_ce/dt (m/s) as [`ContractileElement::contractile_velocity`] (the same bits), with its
    /// derivatives by `contractile_length` (1/s) and by `active_state` (m/s), where the element
    /// gives them analytically: what [`ContractionStep::simulate_sensitive`] carries through
    /// the steps. None (the default): no sensitivity, the search takes the secant.
    fn contractile_velocity_sensitivities(
        &self,
        active_state: f64,
        length: f64,
        contractile_length: f64,
    ) -> Option<[f64; 3]> {
        let _ = (active_state, length, contractile_length);
        None
    }

    /// [`ContractileElement::force_at`] (the same bits) and its derivative by
    /// `contractile_length` (N/m), where the element gives it analytically (else None).
    fn force_and_slope_at(&self, length: f64, contractile_length: f64) -> Option<(f64, f64)> {
        let _ = (length, contractile_length);
        None
    }
}

/// A simulation on the interval's grid with its sensitivity to the held active state
/// ([`ContractionStep::simulate_sensitive`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sensitive {
    /// l_ce at the end (m): the bits of [`ContractionStep::simulate`].
    pub contractile_length: f64,
    /// F at the end (N): the bits of [`ContractionStep::simulate`].
    pub force: f64,
    /// dl_ce/dA at the end (m).
    pub length_slope: f64,
    /// dF/dA at the end (N).
    pub force_slope: f64,
}

/// dl_ce/dt = v(F_se(l_m - l_ce) / F_iso): a CE whose velocity depends on the SE stretch
/// s = l_m - l_ce (m) alone. With l_m linear in time over an interval at rate r (m/s), the
/// stretch obeys the autonomous ds/dt = r - v(F_se(s) / F_iso), which relaxes monotonically to
/// the stretch where the CE moves with the musculotendon, F_se(s*) = F_iso f_v^-1(r).
#[derive(Debug, Clone, Copy)]
pub struct StretchEquation<'a> {
    /// The CE force-velocity relation.
    pub force_velocity: &'a dyn ForceVelocity,
    /// The series elastic element.
    pub series_elastic: &'a dyn SeriesElastic,
    /// The CE's isometric force at the active state, A_r Fmax (N).
    pub isometric_force: f64,
    /// d isometric_force / d A (N): (1 - A_min) Fmax for the Winters-Stark muscle.
    pub isometric_force_slope: f64,
}

/// Where a [`StretchEquation`] is at rest, with the curves' values there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StretchEquilibrium {
    /// The SE stretch s* (m).
    pub stretch: f64,
    /// The SE force there (N).
    pub force: f64,
    /// The CE's relative force there, F_se / F_iso (-).
    pub relative: f64,
    /// The CE velocity there (m/s): the musculotendon's.
    pub velocity: f64,
    /// The time constant of the relaxation to it, 1 / (dv/ds) (s).
    pub time_constant: f64,
}

impl StretchEquation<'_> {
    /// dl_ce/dt (m/s) at SE stretch `stretch` (m).
    pub fn velocity(&self, stretch: f64) -> f64 {
        self.force_velocity
            .velocity(self.series_elastic.force(stretch) / self.isometric_force)
    }

    /// The equilibrium where dl_ce/dt = `velocity` (m/s): the CE moves with the musculotendon.
    pub fn equilibrium(&self, velocity: f64) -> StretchEquilibrium {
        let relative = self.force_velocity.relative_force(velocity);
        let (velocity, velocity_slope) = self.force_velocity.velocity_and_slope(relative);
        self.equilibrium_of(relative, velocity, velocity_slope)
    }

    /// [`StretchEquation::equilibrium`] at the interval's rate, from its [`IntervalShared`]:
    /// the same bits.
    pub fn at(&self, shared: &IntervalShared) -> StretchEquilibrium {
        self.equilibrium_of(shared.relative, shared.velocity.0, shared.velocity.1)
    }

    /// [`StretchEquation::equilibrium`] from the force-velocity relation's part of it, which
    /// does not depend on the active state: the relative force f_v^-1(r) and (v, dv/dF_r)
    /// there. The same bits.
    fn equilibrium_of(&self, relative: f64, velocity: f64, velocity_slope: f64) -> StretchEquilibrium {
        let stretch = self.series_elastic.stretch(relative * self.isometric_force);
        // each curve once for its value and slope
        let (force, stiffness) = self.series_elastic.force_and_stiffness(stretch);
        StretchEquilibrium {
            stretch,
            force,
            relative,
            velocity,
            time_constant: self.isometric_force / (velocity_slope * stiffness),
        }
    }

    /// v(s* + change) - v(s*) (m/s) at the equilibrium `at`, through the curves' differences
    /// (no cancellation for a small change).
    pub fn velocity_difference(&self, at: &StretchEquilibrium, change: f64) -> f64 {
        let force = self.series_elastic.force_difference(at.stretch, at.force, change);
        self.force_velocity
            .velocity_difference(at.relative, at.velocity, force / self.isometric_force)
    }

    /// Whether both curves are one analytic formula over the stretches between `a` and `b` (m)
    /// (no change of formula strictly between or at either end); false where a curve does not
    /// say where it changes.
    pub fn analytic_between(&self, a: f64, b: f64) -> bool {
        let (Some(stretches), Some(forces)) = (self.series_elastic.pieces(), self.force_velocity.pieces()) else {
            return false;
        };
        let apart = |x: f64, y: f64, at: f64| (x - at) * (y - at) > 0.0 || at.is_infinite();
        let (fa, fb) = (
            self.series_elastic.force(a) / self.isometric_force,
            self.series_elastic.force(b) / self.isometric_force,
        );
        stretches.iter().all(|&at| apart(a, b, at)) && forces.iter().all(|&at| apart(fa, fb, at))
    }
}

/// What every quadrature of one interval shares whatever its active state, kept in
/// [`ContractionWork`] for the interval last asked (by the bits of its [`ContractionStep`] and
/// the curves'): the force-velocity relation's part of the equilibrium, f_v^-1(r) and (v, dv/dF_r)
/// there (the equilibrium's relative force does not depend on A), and the SE force and
/// stiffness at the start stretch. Each was a scalar `atan`, `tan` or `expm1` in every
/// quadrature; kept, they are the same bits (tested).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IntervalShared {
    /// start_length, both lengths, DT and the two curves' addresses.
    key: [u64; 6],
    /// f_v^-1(r) (-).
    pub relative: f64,
    /// v and dv/dF_r there (m/s).
    pub velocity: (f64, f64),
    /// F_se and k_se at the start stretch l_m - l_ce (N, N/m).
    pub start: (f64, f64),
}

impl ContractionStep {
    /// The interval's [`IntervalShared`] for `equation`, from `kept` where it is this
    /// interval's (else computed and kept).
    pub fn shared(&self, equation: &StretchEquation<'_>, kept: &mut Option<IntervalShared>) -> IntervalShared {
        let key = [
            self.start_length.to_bits(),
            self.lengths[0].to_bits(),
            self.lengths[1].to_bits(),
            self.dt.to_bits(),
            equation.force_velocity as *const dyn ForceVelocity as *const () as usize as u64,
            equation.series_elastic as *const dyn SeriesElastic as *const () as usize as u64,
        ];
        // element by element (an array's == is a call to memcmp)
        if let Some(shared) = kept.filter(|k| k.key.iter().zip(&key).all(|(a, b)| a == b)) {
            return shared;
        }
        let relative = equation.force_velocity.relative_force(self.rate());
        let shared = IntervalShared {
            key,
            relative,
            velocity: equation.force_velocity.velocity_and_slope(relative),
            start: equation
                .series_elastic
                .force_and_stiffness(self.lengths[0] - self.start_length),
        };
        *kept = Some(shared);
        shared
    }
}

/// The Verner pair `muscle` integrates with: `explicit`, which locates the zero velocity, where
/// its velocity has two sides; else the same pair without the location, kept in `plain`.
fn verner_for<'a, C: ContractileElement + ?Sized>(
    muscle: &C,
    explicit: &'a Verner,
    plain: &'a mut Option<Verner>,
) -> &'a Verner {
    if muscle.velocity_has_sides() {
        explicit
    } else {
        plain.insert(Verner::new(explicit.tolerances(), f64::INFINITY))
    }
}

/// [`ContractileElement::contractile_velocity_linearised`] by central differences (steps of
/// 1e-7 m): the default, for elements without analytic derivatives.
pub fn linearised_by_differences<C: ContractileElement + ?Sized>(
    element: &C,
    active_state: f64,
    length: f64,
    contractile_length: f64,
) -> [f64; 3] {
    let h = 1e-7;
    let v = |l: f64, lce: f64| element.contractile_velocity(active_state, l, lce);
    [
        v(length, contractile_length),
        (v(length, contractile_length + h) - v(length, contractile_length - h)) / (2.0 * h),
        (v(length + h, contractile_length) - v(length - h, contractile_length)) / (2.0 * h),
    ]
}

/// How the CE/SE simulations integrate dl_ce/dt over an interval.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ContractionMethod {
    /// The paper's adaptive Kutta-Merson method at tolerances 1e-9 (m and relative): what the
    /// stretch quadrature falls back to, and every element's method where it does not apply
    /// (OpenSim's muscles, force-length relations, parallel elements). Its forces are off by up
    /// to 2e-5 relative on the paper's movement (against [`ContractionMethod::Reference`],
    /// tests/fast_integration.rs).
    KuttaMerson,
    /// The exponential Rosenbrock method of order four ([`ExponentialRosenbrock`]) on the
    /// analytic linearisation, to [`FAST_LENGTH_TOLERANCE`]: no stability limit, and forces
    /// within 1e-8 relative (plus the search's resolution) of the reference.
    ExponentialRosenbrock,
    /// Kutta-Merson at tolerances 1e-12: the reference the other methods are tested against.
    Reference,
    /// For an element with a [`StretchEquation`] (the Winters-Stark muscle without force-length
    /// relation or parallel element): the stretch's autonomous equation solved through the time
    /// it takes ([`crate::integrate::relax`]: a Chebyshev quadrature of 8, 12, 16, 24 or 48
    /// evaluations, chosen at the bounds from its error estimate against
    /// [`QUADRATURE_STRETCH_TOLERANCE`]), and the active-state search by Newton's method on
    /// the quadrature's own dF/dA (one simulation per search on the bundled motions). Elsewhere
    /// (other elements such as OpenSim's, an interval whose stretches cross a change of formula
    /// of a curve, a quadrature that does not converge) it integrates and searches as
    /// [`ContractionMethod::KuttaMerson`], bit for bit. The default: forces within 1e-8
    /// relative of the reference where it applies, with 28-33 curve evaluations and 2.5 CE/SE
    /// simulations per muscle and sample against Kutta-Merson's 224-405 and 3.3-3.8.
    #[default]
    StretchQuadrature,
    /// Hairer and Wanner's SDIRK4 ([`Sdirk`]: L-stable, stiffly accurate, order four, each
    /// stage one scalar equation solved by secant steps) to `IMPLICIT_LENGTH_TOLERANCE`
    /// per step, adaptive at the bounds and replayed on their grid by the search, for every
    /// element. Not a default: on OpenSim's fibres it takes more evaluations than Kutta-Merson
    /// and misses fine steps by as much (docs/performance.md, "An implicit integrator for
    /// OpenSim's fibres, tried"): those fibres are not stiff enough for an implicit stage's
    /// cost, and the kink of their force-velocity relation at zero velocity defeats both
    /// methods' error estimates.
    Sdirk,
    /// Verner's explicit 6(5) pair ([`Verner`]) to [`VERNER_LENGTH_TOLERANCE`] per step, with
    /// the zero of the CE velocity located and made a step's end (each step on one side's
    /// force-velocity formula, [`ContractileElement::contractile_velocity_on_side`]), adaptive
    /// at the bounds and replayed on their grid by the search (which locates its own zero), for
    /// every element; the search takes the secant. Opt-in: for OpenSim's fibres, which have a
    /// kink at zero velocity. On DAS3's first 0.05 s forces within 1.4e-10 relative of
    /// [`ContractionMethod::Reference`] (Kutta-Merson: 5.6e-6) and all 192 single-interval
    /// bounds of tests/opensim_stages.rs within 1e-8 |F| + 1e-9 Fmax of fine steps, with 910-1,145
    /// evaluations per muscle and sample against Kutta-Merson's 350-470 (the whole command 2.1-2.4
    /// times the default's, 0.7 times the reference's: docs/performance.md, "Verner's 6(5)
    /// pair with the kink located").
    Verner,
}

/// How OpenSim's muscles search the active state whose simulation ends at the chosen force.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ActivationSearch {
    /// The bracketed secant on F(A) between the bounds, to 1e-13 in A (4.8-4.9 CE/SE
    /// simulations per search on DAS3's bundled motions). The default until the Newton search
    /// was shown to find the same active states.
    Secant,
    /// Newton's method on dF/dA from the sensitivity dl_ce/dA carried through the same
    /// Kutta-Merson steps ([`ContractionStep::simulate_sensitive`]), kept in the bracket of
    /// the bounds and started from the active state extrapolated from the last three
    /// inversions (2.6 simulations per search on DAS3), where the fibre gives analytic
    /// derivatives (Schutte's deprecated fibre); elsewhere as the secant. The default: it finds
    /// the secant's active states (on single intervals to 1.6e-12, the secant 1.8e-12; over
    /// DAS3's anteflexion with the reference integrator the forces agree to 8.5e-11,
    /// tests/opensim_stages.rs). With the default integrator the two differ by up to ~1e-6
    /// relative: F(A) on the interval's grid is noisy there (steps beyond Kutta-Merson's
    /// stability limit on the stiff tendons: h df/dl_ce down to -9), each search ends at
    /// another point of that noise, and the solve carries the difference on; each is then as
    /// far from the reference as the other (99th percentile 2.3e-5; docs/performance.md, "DAS3:
    /// the active-state search and the cost of an evaluation").
    #[default]
    Newton,
}

/// Local error estimate per step (m of l_ce) allowed to [`ContractionMethod::Sdirk`]: what the
/// forces would need. A tendon's stiffness over its force, f_T' / (l_s f_T), is at most about
/// 1 / (l_s strain), 1e3 1/m for a 0.1 m tendon at 1 % strain, so 1e-11 m is 1e-8 of the force
/// there, and less at larger strains. (Measured on DAS3, docs/performance.md: the estimate
/// does not deliver that where the velocity changes sign.)
pub const IMPLICIT_LENGTH_TOLERANCE: f64 = 1e-11;

/// The largest local error estimate per step (m of l_ce) allowed to
/// [`ContractionMethod::Verner`], and its tolerance where the element gives no tendon slope:
/// as [`IMPLICIT_LENGTH_TOLERANCE`], 1e-8 of the force at a tendon stiffness over force of 1e3
/// 1/m (the estimate is the fifth-order solution's; the step keeps the sixth's).
pub const VERNER_LENGTH_TOLERANCE: f64 = 1e-11;

/// The fraction of the forces' allowance, 1e-8 |F| + 1e-9 F_max at the interval's start, over
/// the tendon's stiffness dF/dl_ce there, that [`ContractionMethod::Verner`] allows a step (m
/// of l_ce), within [1e-14 m, [`VERNER_LENGTH_TOLERANCE`]]. Measured on single DAS3 intervals
/// (tests/opensim_stages.rs): a fixed 1e-11 m missed the allowance by 1.4 times at DT = 1 ms
/// (seven steps of a stiff tendon), 1e-12 m met it; and on the anteflexion a tolerance above
/// 1e-11 m at a slack start (no stiffness yet) put an upper bound 2.6e-5 off the reference.
pub const VERNER_ALLOWANCE_FRACTION: f64 = 0.3;

/// The CE velocity (m/s) within which of zero [`ContractionMethod::Verner`] takes a step's
/// end as at the force-velocity relation's switch: the crossing is located to it. A step then
/// overshoots the switch by about this over dv/dt (1-100 m/s^2), 1e-11 s, which costs
/// l_ce the jump of dv/dt times that squared, below 1e-18 m.
pub const KINK_VELOCITY: f64 = 1e-9;

/// Which integrator the simulations of the current interval use (chosen at its bounds).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Integrator {
    /// Kutta-Merson at the work's tolerances.
    KuttaMerson,
    /// The exponential Rosenbrock method.
    Exponential,
    /// SDIRK4.
    Sdirk,
    /// Verner's 6(5) pair with the zero velocity located.
    Verner,
}

/// Local error estimate per step (m of l_ce) allowed to the exponential method: what the
/// forces need. The force error is the series elastic stiffness times the length error,
/// k_se = k (F + F_max / (e^sh - 1)) with k = sh / SE_max (149 1/m for the paper's muscle):
/// 1e-10 m is 2e-8 of the force at rest (12.5 N) and less above it. Measured on the bundled
/// motions against the reference: forces within 1e-8 relative plus the search's resolution
/// (tests/fast_integration.rs); 1e-9 m gave 1.2e-7 relative, 1e-12 m no better than 1e-10.
pub const FAST_LENGTH_TOLERANCE: f64 = 1e-10;

/// Largest error estimate (m of SE stretch, hence of l_ce) of the quadrature's end at the
/// bounds of an interval; above it at 48 points the interval is integrated as
/// [`ContractionMethod::KuttaMerson`]. The forces need 1e-8 |F| / k_se: 6e-12 m at
/// the paper's muscle at rest, more above it. (1e-14 gave the same forces on the bundled
/// motions with 10 % more evaluations: more intervals needed a second quadrature.)
pub const QUADRATURE_STRETCH_TOLERANCE: f64 = 1e-13;

/// The first point count the quadrature tries at the bounds (an index into [`NODE_COUNTS`]) by
/// the relative force the relaxation crosses, |F_se(s_0) - F_se(s*)| / (A_r Fmax) at the
/// larger of the two bounds': below 0.3, 8 points; below 0.8, 12; else 16 (and more where the
/// error estimate asks). Measured on the 138-muscle slow flexion (1,000 samples, every bound's
/// fewest passing count): below 0.3 every bound passes at 8, between 0.3 and 0.8 all but 8 %
/// at 12 (those at 8), between 0.8 and 1 95 % need 16, above 1 all. A count too small costs
/// its evaluations; the estimate is checked whatever the first count.
const FEWEST_POINTS: [(f64, usize); 2] = [(0.3, 0), (0.8, 1)];

/// The first point count (an index into [`NODE_COUNTS`]) of [`FEWEST_POINTS`] for a relaxation
/// that crosses the relative force `span` (16 points for NaN).
fn fewest_points(span: f64) -> usize {
    FEWEST_POINTS
        .iter()
        .position(|&(below, _)| span < below)
        .map_or(NODE_COUNTS.len() - 3, |k| FEWEST_POINTS[k].1)
}

/// Offsets from the equilibrium stretch (m) below which the quadrature relaxes along the
/// linearisation (an error of the order of the offset squared times k_se / F, 1e-22 m).
const LINEAR_STRETCH_OFFSET: f64 = 1e-12;

/// Work memory of the CE/SE simulations of one muscle: the integrators and the grid of the
/// current interval.
#[derive(Debug, Clone)]
pub struct ContractionWork {
    /// Which integrator the simulations use.
    pub method: ContractionMethod,
    /// The Kutta-Merson CE/SE integrator ([`ContractionMethod::KuttaMerson`] and
    /// [`ContractionMethod::Reference`]).
    pub integrator: KuttaMerson,
    /// The fast CE/SE integrator ([`ContractionMethod::ExponentialRosenbrock`]).
    pub fast: ExponentialRosenbrock,
    /// The implicit CE/SE integrator ([`ContractionMethod::Sdirk`]).
    pub implicit: Sdirk,
    /// The explicit high-order CE/SE integrator ([`ContractionMethod::Verner`]).
    pub explicit: Verner,
    /// The integrator of the current interval's simulations.
    integrating: Integrator,
    /// The integration grid of the current interval (s from its start; the last is DT).
    pub grid: Vec<f64>,
    grid_other: Vec<f64>,
    /// [`ContractionMethod::StretchQuadrature`]: the Chebyshev points of the current interval
    /// (0: integrated on `grid` instead).
    pub nodes: usize,
    /// [`ContractionMethod::StretchQuadrature`]: dF/dA (N) at the lower and the upper bound's
    /// active states of the current interval, for the search's first guess.
    slopes: [f64; 2],
    /// [`ContractionMethod::StretchQuadrature`]: what the interval's quadratures share.
    pub shared: Option<IntervalShared>,
}

impl ContractionWork {
    /// Work memory with the default integrator (Kutta-Merson at 1e-9).
    pub fn new() -> Self {
        Self {
            method: ContractionMethod::default(),
            fast: ExponentialRosenbrock::new(Tolerances {
                abs_tol: FAST_LENGTH_TOLERANCE,
                rel_tol: 0.0,
                min_step: 1e-12,
                max_steps: 200_000,
            }),
            integrator: KuttaMerson::new(
                1,
                Tolerances {
                    abs_tol: 1e-9,
                    rel_tol: 1e-9,
                    min_step: 1e-12,
                    max_steps: 200_000,
                },
            ),
            implicit: Sdirk::new(Tolerances {
                abs_tol: IMPLICIT_LENGTH_TOLERANCE,
                rel_tol: 0.0,
                min_step: 1e-12,
                max_steps: 10_000,
            }),
            explicit: Verner::new(
                Tolerances {
                    abs_tol: VERNER_LENGTH_TOLERANCE,
                    rel_tol: 0.0,
                    min_step: 1e-12,
                    max_steps: 10_000,
                },
                KINK_VELOCITY,
            ),
            integrating: Integrator::KuttaMerson,
            grid: Vec::with_capacity(64),
            grid_other: Vec::with_capacity(64),
            nodes: 0,
            slopes: [f64::NAN; 2],
            shared: None,
        }
    }
}

impl ContractionWork {
    /// Work memory that integrates with `method`.
    pub fn with_method(method: ContractionMethod) -> Self {
        let mut work = Self::new();
        work.method = method;
        if method == ContractionMethod::Reference {
            work.integrator = KuttaMerson::new(
                1,
                Tolerances {
                    abs_tol: 1e-12,
                    rel_tol: 1e-12,
                    min_step: 1e-14,
                    max_steps: 2_000_000,
                },
            );
        }
        work
    }
}

impl Default for ContractionWork {
    fn default() -> Self {
        Self::new()
    }
}

/// One CE/SE simulation over [t_{i-1}, t_i]: A held, l_m linear in time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContractionStep {
    /// l_ce at t_{i-1} (m).
    pub start_length: f64,
    /// l_m at t_{i-1} and t_i (m).
    pub lengths: [f64; 2],
    /// DT (s).
    pub dt: f64,
}

/// Largest error on the active state accepted by the search (the paper's 1e-10).
pub const ACTIVE_STATE_TOLERANCE: f64 = 1e-10;
/// Most CE/SE simulations one search may use before it reports failure.
const MAX_SEARCH_ITERATIONS: usize = 60;

impl ContractionStep {
    /// The bounds' simulations, and the integration grid of this interval in `work.grid`.
    ///
    /// With [`ContractionMethod::StretchQuadrature`] where it applies, the bounds come from the
    /// quadrature instead and `work.nodes` records its point count for the search; otherwise:
    ///
    /// The adaptive method of `work.method` simulates the upper bound's active state `a_hi` (the
    /// fastest change of force) and records its steps: that grid, replayed, gives the same bits.
    /// The lower bound's `a_lo` is replayed on it, and its error estimate checked; where the grid
    /// is too coarse for `a_lo` (its error estimate too large, or the replay unstable: a low
    /// active state makes the CE/SE equation stiff, and an explicit step on a grid made for a
    /// high one can diverge), `a_lo` is simulated adaptively as well and both are replayed on
    /// the union of the two grids. Every later simulation of the interval (the search) runs on the same grid, so the
    /// force at the end is a smooth function of the active state (the secant search converges
    /// cleanly) and the bounds are exactly the forces of u = 0 and u = 1.
    /// The replay is accepted where its error estimate stays within ten times the tolerance
    /// (the integrator's own tolerance: 1e-9, [`FAST_LENGTH_TOLERANCE`] or the reference's 1e-12). Returns ((l_ce, F) at `a_lo`, (l_ce, F) at `a_hi`): 2 CE/SE
    /// simulations, or 5.
    pub fn bounds<C: ContractileElement + ?Sized>(
        &self,
        muscle: &C,
        a_lo: f64,
        a_hi: f64,
        work: &mut ContractionWork,
        counters: &mut MuscleCounters,
    ) -> Result<((f64, f64), (f64, f64))> {
        work.nodes = 0;
        if work.method == ContractionMethod::StretchQuadrature {
            if let Some(found) = self.quadrature_bounds(muscle, a_lo, a_hi, work, counters) {
                return Ok(found);
            }
        }
        work.integrating = match work.method {
            ContractionMethod::KuttaMerson | ContractionMethod::Reference => Integrator::KuttaMerson,
            ContractionMethod::ExponentialRosenbrock => Integrator::Exponential,
            ContractionMethod::Sdirk => Integrator::Sdirk,
            ContractionMethod::Verner => Integrator::Verner,
            ContractionMethod::StretchQuadrature => Integrator::KuttaMerson,
        };
        // an implicit replay has no stability limit: its estimate is held to the tolerance
        let replay_allowance = if work.integrating == Integrator::Sdirk {
            1.0
        } else {
            10.0
        };
        if work.integrating == Integrator::Verner {
            let tol = self.verner_tolerance(muscle);
            work.explicit = Verner::new(
                Tolerances {
                    abs_tol: tol,
                    ..work.explicit.tolerances()
                },
                KINK_VELOCITY,
            );
        }
        work.grid.clear();
        let (upper, replayed) = if work.integrating == Integrator::KuttaMerson {
            self.adaptive_with_replay(muscle, a_hi, a_lo, work, counters)?
        } else {
            let upper = self.adaptive(muscle, a_hi, work, counters, false)?;
            (upper, self.replay(muscle, a_lo, work, counters))
        };
        if let Ok((lower, worst)) = replayed {
            if worst <= replay_allowance {
                return Ok((lower, upper));
            }
        }
        work.grid_other.clear();
        self.adaptive(muscle, a_lo, work, counters, true)?;
        let ContractionWork { grid, grid_other, .. } = work;
        grid.extend_from_slice(grid_other);
        grid.sort_by(f64::total_cmp);
        grid.dedup_by(|a, b| (*a - *b).abs() <= 1e-9 * self.dt);
        Ok((
            self.simulate(muscle, a_lo, work, counters)?,
            self.simulate(muscle, a_hi, work, counters)?,
        ))
    }

    /// [`ContractionMethod::Verner`]'s tolerance (m of l_ce per step) for this interval:
    /// [`VERNER_ALLOWANCE_FRACTION`] of the allowance over the tendon's stiffness at the start
    /// (the same for every active state: the start does not depend on it).
    fn verner_tolerance<C: ContractileElement + ?Sized>(&self, muscle: &C) -> f64 {
        let (Some((force, slope)), Some(scale)) = (
            muscle.force_and_slope_at(self.lengths[0], self.start_length),
            muscle.force_scale(),
        ) else {
            return VERNER_LENGTH_TOLERANCE;
        };
        let tol = VERNER_ALLOWANCE_FRACTION * (1e-8 * force.abs() + 1e-9 * scale) / slope.abs();
        if tol.is_finite() {
            tol.clamp(1e-14, VERNER_LENGTH_TOLERANCE)
        } else {
            VERNER_LENGTH_TOLERANCE
        }
    }

    /// The musculotendon's rate of lengthening over the interval (m/s).
    fn rate(&self) -> f64 {
        (self.lengths[1] - self.lengths[0]) / self.dt
    }

    /// The bounds by the quadrature with the fewest points whose error estimates meet
    /// [`QUADRATURE_STRETCH_TOLERANCE`] at both; None where it does not apply (no stretch
    /// equation, a change of a curve's formula between the start and an equilibrium, no
    /// convergence at 48 points). The stretches from the start to the equilibrium of any active
    /// state between `a_lo` and `a_hi` lie within those of the two (the equilibrium's relative
    /// force does not depend on A, the start's falls with it), so the check at the two holds
    /// for the search between them.
    fn quadrature_bounds<C: ContractileElement + ?Sized>(
        &self,
        muscle: &C,
        a_lo: f64,
        a_hi: f64,
        work: &mut ContractionWork,
        counters: &mut MuscleCounters,
    ) -> Option<((f64, f64), (f64, f64))> {
        let start = self.lengths[0] - self.start_length;
        let (lower_equation, upper_equation) = (muscle.stretch_equation(a_lo)?, muscle.stretch_equation(a_hi)?);
        let shared = self.shared(&lower_equation, &mut work.shared);
        let (lower_at, upper_at) = (lower_equation.at(&shared), upper_equation.at(&shared));
        let start_force = shared.start.0;
        let mut span: f64 = 0.0;
        for (equation, at) in [(&lower_equation, &lower_at), (&upper_equation, &upper_at)] {
            if !equation.analytic_between(start, at.stretch) {
                return None;
            }
            span = span.max((start_force - at.force).abs() / equation.isometric_force);
        }
        // the first count tried, from the relative force the relaxation crosses
        let first = fewest_points(span);
        for &nodes in &NODE_COUNTS[first..] {
            // the upper bound first: it has the larger offset from its equilibrium (the faster
            // change of force) more often, and a failure there spares the lower's evaluations
            let upper = self
                .relaxation_at(muscle, &upper_equation, &upper_at, shared.start, nodes, true, counters)
                .ok()?;
            if upper.error > QUADRATURE_STRETCH_TOLERANCE {
                continue;
            }
            let lower = self
                .relaxation_at(muscle, &lower_equation, &lower_at, shared.start, nodes, true, counters)
                .ok()?;
            if lower.error <= QUADRATURE_STRETCH_TOLERANCE {
                work.nodes = nodes;
                work.slopes = [lower.slope, upper.slope];
                return Some((lower.end, upper.end));
            }
        }
        None
    }

    /// (l_ce, F) at the end of the interval with A = `a` held, by the quadrature on `nodes`
    /// points, with its error estimate (m) and, if `sensitive`, dF/dA (N; else NaN).
    ///
    /// dF/dA: with the isometric force phi = A_r Fmax, the stretch's rate
    /// G(s) = v(F_se(s) / phi) - r has dG/dphi = -(rho / phi) dG/ds, rho = F_se / k_se, so
    /// differentiating span = integral from s_T to s_0 of ds / G at a fixed span and
    /// integrating by parts,
    /// ds_T/dphi = (rho(s_T) - G(s_T) rho(s_0) / G(s_0) + G(s_T) integral from s_T to s_0 of
    /// rho' / G ds) / phi, and the integral is the quadrature's weighted one on the same
    /// points ([`relax_weighted`]); dF/dA = k_se(s_T) ds_T/dphi dphi/dA.
    #[allow(clippy::too_many_arguments)]
    fn relaxation<C: ContractileElement + ?Sized>(
        &self,
        muscle: &C,
        a: f64,
        nodes: usize,
        sensitive: bool,
        shared: &mut Option<IntervalShared>,
        counters: &mut MuscleCounters,
    ) -> Result<Relaxation> {
        let equation = muscle
            .stretch_equation(a)
            .ok_or_else(|| Error::invalid("the contractile element has no stretch equation"))?;
        let shared = self.shared(&equation, shared);
        let at = equation.at(&shared);
        self.relaxation_at(muscle, &equation, &at, shared.start, nodes, sensitive, counters)
            .map_err(|e| Error::invalid(format!("CE/SE relaxation with A = {a:.6}: {e}")))
    }

    /// [`ContractionStep::relaxation`] of the stretch equation `equation` with its equilibrium
    /// `at`, and the SE force and stiffness at the start (`start_state`, [`IntervalShared`]).
    #[allow(clippy::too_many_arguments)]
    fn relaxation_at<C: ContractileElement + ?Sized>(
        &self,
        muscle: &C,
        equation: &StretchEquation<'_>,
        at: &StretchEquilibrium,
        start_state: (f64, f64),
        nodes: usize,
        sensitive: bool,
        counters: &mut MuscleCounters,
    ) -> Result<Relaxation> {
        let start = self.lengths[0] - self.start_length;
        let se = equation.series_elastic;
        let w_star = if sensitive {
            Some(se.force_per_stiffness_slope(at.stretch, at.force))
        } else {
            None
        };
        let inverse = 1.0 / equation.isometric_force;
        // ds/dt = r - v(s* + delta) = -(v(s* + delta) - v(s*)), every point in one call of each
        // curve
        let (relaxed, weighted) = relax_core(
            |deltas, rates, weights| {
                let n = deltas.len();
                let mut forces = [0.0; 48];
                se.force_differences(at.stretch, at.force, deltas, &mut forces[..n]);
                // the relative forces in `weights` until the weights are known
                for (r, &f) in weights.iter_mut().zip(&forces[..n]) {
                    *r = f * inverse;
                }
                equation
                    .force_velocity
                    .velocity_differences(at.relative, at.velocity, weights, rates);
                for g in rates.iter_mut() {
                    *g = -*g;
                }
                if w_star.is_some() {
                    se.force_per_stiffness_slope_differences(at.stretch, at.force, deltas, &forces[..n], weights);
                }
            },
            w_star,
            at.stretch,
            at.time_constant,
            start,
            self.dt,
            nodes,
            LINEAR_STRETCH_OFFSET,
        )?;
        counters.simulations += 1;
        counters.integration_steps += relaxed.evaluations as u64;
        let end = self.lengths[1] - relaxed.end;
        let force = muscle.force_at(self.lengths[1], end);
        let (slope, stiffness) = match weighted {
            Some(weighted) => {
                let (end_force, stiffness) = se.force_and_stiffness(relaxed.end);
                let (start_force, start_stiffness) = start_state;
                let ratio = weighted.start_factor / weighted.end_factor;
                let end_offset = relaxed.end - at.stretch;
                let by_phi = (end_force / stiffness - weighted.end_fraction * ratio * start_force / start_stiffness
                    + end_offset / weighted.end_factor * weighted.integral)
                    / equation.isometric_force;
                (stiffness * by_phi * equation.isometric_force_slope, stiffness)
            }
            None => (f64::NAN, f64::NAN),
        };
        Ok(Relaxation {
            end: (end, force),
            error: relaxed.error,
            slope,
            stiffness,
        })
    }

    /// An adaptive simulation that records its steps into `work.grid` (or `work.grid_other`).
    fn adaptive<C: ContractileElement + ?Sized>(
        &self,
        muscle: &C,
        a: f64,
        work: &mut ContractionWork,
        counters: &mut MuscleCounters,
        other: bool,
    ) -> Result<(f64, f64)> {
        let [l0, l1] = self.lengths;
        let dt = self.dt;
        let ContractionWork {
            integrating,
            integrator,
            fast,
            implicit,
            explicit,
            grid,
            grid_other,
            ..
        } = work;
        let points = if other { grid_other } else { grid };
        let failed = |e: Error| Error::invalid(format!("CE/SE simulation with A = {a:.6}: {e}"));
        let end = match integrating {
            Integrator::KuttaMerson => {
                let mut y = [self.start_length];
                let steps = integrator
                    .integrate_recording(
                        |t, y, d| d[0] = muscle.contractile_velocity(a, l0 + (l1 - l0) * (t / dt), y[0]),
                        0.0,
                        dt,
                        &mut y,
                        dt / 8.0,
                        points,
                    )
                    .map_err(failed)?;
                counters.integration_steps += (steps.accepted + steps.rejected) as u64;
                y[0]
            }
            Integrator::Exponential => {
                let (linearised, value) = self.equation(muscle, a);
                let (y, steps) = fast
                    .integrate_recording(linearised, value, 0.0, dt, self.start_length, points)
                    .map_err(failed)?;
                counters.integration_steps += (steps.accepted + steps.rejected) as u64;
                y
            }
            Integrator::Sdirk => {
                let end = implicit
                    .integrate_recording(
                        |t, y| muscle.contractile_velocity(a, l0 + (l1 - l0) * (t / dt), y),
                        0.0,
                        dt,
                        self.start_length,
                        points,
                    )
                    .map_err(failed)?;
                counters.integration_steps += end.evaluations as u64;
                end.y
            }
            // the first try a sixteenth of the interval (a quarter was refused 10 times in 48
            // steps on the anteflexion; 1,171 evaluations per muscle and sample, now 1,145)
            Integrator::Verner => {
                let mut plain = None;
                let explicit = verner_for(muscle, explicit, &mut plain);
                let end = explicit
                    .integrate_recording(
                        |t, y, rising| muscle.contractile_velocity_on_side(a, l0 + (l1 - l0) * (t / dt), y, rising),
                        0.0,
                        dt,
                        self.start_length,
                        dt / 16.0,
                        points,
                    )
                    .map_err(failed)?;
                counters.integration_steps += end.evaluations as u64;
                end.y
            }
        };
        counters.simulations += 1;
        Ok((end, muscle.force_at(l1, end)))
    }

    /// Kutta-Merson's [`ContractionStep::adaptive`] simulation at `a` (recording `work.grid`)
    /// and [`ContractionStep::replay`] at `b` on that grid, in one pass with their steps
    /// interleaved ([`KuttaMerson::integrate_recording_with_replay`]: the same bits and counts
    /// as the two calls one after the other).
    #[allow(clippy::type_complexity)]
    fn adaptive_with_replay<C: ContractileElement + ?Sized>(
        &self,
        muscle: &C,
        a: f64,
        b: f64,
        work: &mut ContractionWork,
        counters: &mut MuscleCounters,
    ) -> Result<((f64, f64), Result<((f64, f64), f64)>)> {
        let [l0, l1] = self.lengths;
        let dt = self.dt;
        let velocity = |a: f64| move |t: f64, y: f64| muscle.contractile_velocity(a, l0 + (l1 - l0) * (t / dt), y);
        let (end, steps, replayed) = work
            .integrator
            .integrate_recording_with_replay(
                velocity(a),
                velocity(b),
                0.0,
                dt,
                self.start_length,
                self.start_length,
                dt / 8.0,
                &mut work.grid,
            )
            .map_err(|e| Error::invalid(format!("CE/SE simulation with A = {a:.6}: {e}")))?;
        counters.integration_steps += (steps.accepted + steps.rejected) as u64;
        counters.simulations += 1;
        let replayed = match replayed {
            Ok((end, worst)) => {
                counters.integration_steps += work.grid.len() as u64;
                counters.simulations += 1;
                Ok(((end, muscle.force_at(l1, end)), worst))
            }
            Err(()) => Err(Error::invalid(format!(
                "CE/SE simulation with A = {b:.6}: the integration on a fixed grid gave a non-finite state"
            ))),
        };
        Ok(((end, muscle.force_at(l1, end)), replayed))
    }

    /// dl_ce/dt at (t, l_ce) with A held at `a`: linearised, and alone.
    fn equation<'a, C: ContractileElement + ?Sized>(
        &self,
        muscle: &'a C,
        a: f64,
    ) -> (impl Fn(f64, f64) -> Linearised + 'a, impl Fn(f64, f64) -> f64 + 'a) {
        let [l0, l1] = self.lengths;
        let dt = self.dt;
        let rate = (l1 - l0) / dt;
        (
            move |t: f64, y: f64| {
                let [v, by_contractile, by_length] =
                    muscle.contractile_velocity_linearised(a, l0 + (l1 - l0) * (t / dt), y);
                [v, by_contractile, by_length * rate]
            },
            move |t: f64, y: f64| muscle.contractile_velocity(a, l0 + (l1 - l0) * (t / dt), y),
        )
    }

    /// l_ce,i and F_i (N) reached with active state `active_state` held over the interval, on
    /// the grid of the last [`ContractionStep::bounds`] of `work`.
    pub fn simulate<C: ContractileElement + ?Sized>(
        &self,
        muscle: &C,
        active_state: f64,
        work: &mut ContractionWork,
        counters: &mut MuscleCounters,
    ) -> Result<(f64, f64)> {
        if work.nodes > 0 {
            return self
                .relaxation(muscle, active_state, work.nodes, false, &mut work.shared, counters)
                .map(|r| r.end);
        }
        self.replay(muscle, active_state, work, counters).map(|(end, _)| end)
    }

    /// [`ContractionStep::simulate`] on a Kutta-Merson grid with the end's sensitivity to the
    /// active state: the variational equation d/dt (dl_ce/dA) = f_l dl_ce/dA + f_A carried
    /// through the same steps, each stage's derivative at that stage's state, which is the
    /// exact derivative of the discrete steps (F(A) on the grid is smooth where f is, and
    /// l_ce and F are the bits of [`ContractionStep::simulate`]). None where it does not apply:
    /// the interval is not integrated by Kutta-Merson on a grid, or the element gives no
    /// analytic derivatives.
    pub fn simulate_sensitive<C: ContractileElement + ?Sized>(
        &self,
        muscle: &C,
        active_state: f64,
        work: &ContractionWork,
        counters: &mut MuscleCounters,
    ) -> Result<Option<Sensitive>> {
        if work.nodes > 0 || work.integrating != Integrator::KuttaMerson || work.grid.is_empty() {
            return Ok(None);
        }
        let [l0, l1] = self.lengths;
        let dt = self.dt;
        let a = active_state;
        let f = |t: f64, y: f64| muscle.contractile_velocity_sensitivities(a, l0 + (l1 - l0) * (t / dt), y);
        let (mut t, mut y, mut s) = (0.0, self.start_length, 0.0);
        // KuttaMerson::step's stages, operation for operation on l_ce
        for &p in &work.grid {
            let h = p - t;
            let Some([k1, j1, g1]) = f(t, y) else {
                return Ok(None);
            };
            let q1 = j1 * s + g1;
            let (y2, s2) = (y + h * k1 / 3.0, s + h * q1 / 3.0);
            let Some([k2, j2, g2]) = f(t + h / 3.0, y2) else {
                return Ok(None);
            };
            let q2 = j2 * s2 + g2;
            let (y3, s3) = (y + h * (k1 + k2) / 6.0, s + h * (q1 + q2) / 6.0);
            let Some([k3, j3, g3]) = f(t + h / 3.0, y3) else {
                return Ok(None);
            };
            let q3 = j3 * s3 + g3;
            let (y4, s4) = (y + h * (k1 + 3.0 * k3) / 8.0, s + h * (q1 + 3.0 * q3) / 8.0);
            let Some([k4, j4, g4]) = f(t + h / 2.0, y4) else {
                return Ok(None);
            };
            let q4 = j4 * s4 + g4;
            let (y5, s5) = (
                y + h * (k1 - 3.0 * k3 + 4.0 * k4) / 2.0,
                s + h * (q1 - 3.0 * q3 + 4.0 * q4) / 2.0,
            );
            let Some([k5, j5, g5]) = f(t + h, y5) else {
                return Ok(None);
            };
            let q5 = j5 * s5 + g5;
            y += h * (k1 + 4.0 * k4 + k5) / 6.0;
            s += h * (q1 + 4.0 * q4 + q5) / 6.0;
            t = p;
        }
        counters.integration_steps += work.grid.len() as u64;
        counters.simulations += 1;
        if !y.is_finite() {
            return Err(Error::invalid(format!(
                "CE/SE simulation with A = {a:.6}: the integration on a fixed grid gave a non-finite state by t = {t:.6} s"
            )));
        }
        let Some((force, by_length)) = muscle.force_and_slope_at(l1, y) else {
            return Ok(None);
        };
        Ok(Some(Sensitive {
            contractile_length: y,
            force,
            length_slope: s,
            force_slope: by_length * s,
        }))
    }

    /// A simulation on `work.grid`, with the largest error estimate over the tolerance.
    fn replay<C: ContractileElement + ?Sized>(
        &self,
        muscle: &C,
        active_state: f64,
        work: &mut ContractionWork,
        counters: &mut MuscleCounters,
    ) -> Result<((f64, f64), f64)> {
        let [l0, l1] = self.lengths;
        let dt = self.dt;
        let ContractionWork {
            integrating,
            integrator,
            fast,
            implicit,
            explicit,
            grid,
            ..
        } = work;
        let failed = |e: Error| Error::invalid(format!("CE/SE simulation with A = {active_state:.6}: {e}"));
        let mut steps = grid.len() as u64;
        let (end, worst) = match integrating {
            Integrator::KuttaMerson => integrator
                .integrate_scalar_on_grid(
                    |t, y| muscle.contractile_velocity(active_state, l0 + (l1 - l0) * (t / dt), y),
                    0.0,
                    grid,
                    self.start_length,
                )
                .map_err(failed)?,
            Integrator::Exponential => {
                let (linearised, value) = self.equation(muscle, active_state);
                fast.integrate_on_grid(linearised, value, 0.0, grid, self.start_length)
                    .map_err(failed)?
            }
            Integrator::Sdirk => {
                let end = implicit
                    .integrate_on_grid(
                        |t, y| muscle.contractile_velocity(active_state, l0 + (l1 - l0) * (t / dt), y),
                        0.0,
                        grid,
                        self.start_length,
                    )
                    .map_err(failed)?;
                steps = end.evaluations as u64;
                (end.y, end.worst)
            }
            Integrator::Verner => {
                let mut plain = None;
                let explicit = verner_for(muscle, explicit, &mut plain);
                let end = explicit
                    .integrate_on_grid(
                        |t, y, rising| {
                            muscle.contractile_velocity_on_side(active_state, l0 + (l1 - l0) * (t / dt), y, rising)
                        },
                        0.0,
                        grid,
                        self.start_length,
                    )
                    .map_err(failed)?;
                steps = end.evaluations as u64;
                (end.y, end.worst)
            }
        };
        counters.integration_steps += steps;
        counters.simulations += 1;
        Ok(((end, muscle.force_at(l1, end)), worst))
    }

    /// The active state whose simulation ends at `force` (N), given the bracket
    /// `(a_lo, f_lo)`, `(a_hi, f_hi)` with f_lo < force < f_hi (the dynamic bounds).
    /// Returns (A, l_ce,i, CE/SE simulations used).
    pub fn search_active_state<C: ContractileElement + ?Sized>(
        &self,
        muscle: &C,
        force: f64,
        lower: (f64, f64),
        upper: (f64, f64),
        work: &mut ContractionWork,
        counters: &mut MuscleCounters,
    ) -> Result<(f64, f64, usize)> {
        let found = if work.nodes > 0 && work.slopes.iter().all(|s| s.is_finite() && *s > 0.0) {
            self.newton_search(muscle, force, lower, upper, work, counters)
        } else {
            increasing_root(
                |a| self.simulate(muscle, a, work, counters).map(|(lce, f)| (f, lce)),
                force,
                lower,
                upper,
                ACTIVE_STATE_TOLERANCE,
                MAX_SEARCH_ITERATIONS,
            )
        }
        .map_err(|e| Error::invalid(format!("the active-state search for F = {force:.6} N failed: {e}")))?;
        counters.count_search(found.2);
        Ok(found)
    }
}

/// One quadrature's end: (l_ce, F), the error estimate (m), dF/dA (N) and k_se at the end
/// (N/m) where asked (else NaN).
#[derive(Debug, Clone, Copy)]
struct Relaxation {
    end: (f64, f64),
    error: f64,
    slope: f64,
    stiffness: f64,
}

/// The Newton search accepts its step when the step's own error, from the slope's (taken to
/// be [`SLOPE_ERROR`] relative) and from the curvature of F(A), is below this (a tenth of
/// [`ACTIVE_STATE_TOLERANCE`]).
const NEWTON_ACCEPTANCE: f64 = 0.1 * ACTIVE_STATE_TOLERANCE;
/// The relative error allowed for in a quadrature's dF/dA (the quadrature's own is near 1e-12).
const SLOPE_ERROR: f64 = 1e-6;

impl ContractionStep {
    /// The active state whose quadrature ends at `force`, by Newton's method from the cubic
    /// Hermite interpolant of F(A) through the bounds' forces and slopes (`work.slopes`): each
    /// simulation gives F and dF/dA, and the search ends at the first step small enough that
    /// its error, |step| (SLOPE_ERROR + 2 K |step|) with K the curvature of F over its slope
    /// (from the bounds' slopes), is below [`NEWTON_ACCEPTANCE`]: the stepped active state is
    /// returned, with l_ce moved by the step's force (F is exactly `force` to first order). A
    /// step that leaves the bracket is replaced by false position in it.
    fn newton_search<C: ContractileElement + ?Sized>(
        &self,
        muscle: &C,
        force: f64,
        lower: (f64, f64),
        upper: (f64, f64),
        work: &mut ContractionWork,
        counters: &mut MuscleCounters,
    ) -> Result<(f64, f64, usize)> {
        let ((mut a_lo, mut f_lo), (mut a_hi, mut f_hi)) = (lower, upper);
        let [s_lo, s_hi] = work.slopes;
        let width = a_hi - a_lo;
        let curvature = (s_hi - s_lo).abs() / (width * s_lo.min(s_hi));
        let mut a = hermite_root(lower, upper, work.slopes, force);
        for evaluation in 1..=MAX_SEARCH_ITERATIONS {
            let r = self.relaxation(muscle, a, work.nodes, true, &mut work.shared, counters)?;
            let (lce, f) = r.end;
            let residual = f - force;
            if residual < 0.0 {
                (a_lo, f_lo) = (a, f);
            } else {
                (a_hi, f_hi) = (a, f);
            }
            let step = -residual / r.slope;
            let stepped = a + step;
            if residual == 0.0 {
                return Ok((a, lce, evaluation));
            }
            if step.is_finite() && stepped >= a_lo && stepped <= a_hi {
                let error = step.abs() * (SLOPE_ERROR + 2.0 * curvature * step.abs());
                if error <= NEWTON_ACCEPTANCE {
                    // F_se(l_m - l_ce) = force: l_ce moves by -residual / k_se
                    return Ok((stepped, lce + residual / r.stiffness, evaluation));
                }
                a = stepped;
            } else {
                a = a_lo + (force - f_lo) * (a_hi - a_lo) / (f_hi - f_lo);
            }
        }
        Err(Error::invalid(format!(
            "no root to {NEWTON_ACCEPTANCE:.0e} in {MAX_SEARCH_ITERATIONS} evaluations"
        )))
    }
}

/// The a in [a_lo, a_hi] where the cubic Hermite interpolant through (a_lo, F_lo) and
/// (a_hi, F_hi) with slopes `slopes` takes `force`: Newton's method on the cubic from the
/// linear interpolant's root, kept in the bracket (the linear root where the cubic is not
/// increasing).
fn hermite_root(lower: (f64, f64), upper: (f64, f64), slopes: [f64; 2], force: f64) -> f64 {
    let ((a_lo, f_lo), (a_hi, f_hi)) = (lower, upper);
    let h = a_hi - a_lo;
    let (m0, m1) = (slopes[0] * h, slopes[1] * h);
    let linear = ((force - f_lo) / (f_hi - f_lo)).clamp(0.0, 1.0);
    let mut t = linear;
    for _ in 0..8 {
        let (t2, t3) = (t * t, t * t * t);
        let value = (2.0 * t3 - 3.0 * t2 + 1.0) * f_lo
            + (t3 - 2.0 * t2 + t) * m0
            + (-2.0 * t3 + 3.0 * t2) * f_hi
            + (t3 - t2) * m1
            - force;
        let slope = (6.0 * t2 - 6.0 * t) * (f_lo - f_hi) + (3.0 * t2 - 4.0 * t + 1.0) * m0 + (3.0 * t2 - 2.0 * t) * m1;
        if !(slope > 0.0) {
            t = linear;
            break;
        }
        let next = t - value / slope;
        if !(0.0..=1.0).contains(&next) {
            t = linear;
            break;
        }
        let done = (next - t).abs() <= 1e-15;
        t = next;
        if done {
            break;
        }
    }
    a_lo + t * h
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::muscle::winters_stark::tests::paper_muscle;
    use crate::muscle::{Interval, MuscleModel};

    /// The fast methods keep the contracts of the default: the bounds are bit-equal to the
    /// discrete step at u = 0 and 1, the inverse recovers the input of a discrete step, and the
    /// bounds agree with the reference, over rest, rises, falls, stretch and shortening, low
    /// active states and long intervals.
    fn check_contracts(method: ContractionMethod, against: Against, relative: f64, allowance: f64) -> (usize, usize) {
        let m = paper_muscle();
        let work_of = |method| m.new_work_with(method);
        let (mut fast, mut reference) = (work_of(method), work_of(ContractionMethod::Reference));
        let mut c = MuscleCounters::default();
        let (mut next, mut inv) = ([0.0; 3], [0.0; 3]);
        let (mut checked, mut by_quadrature, mut worst) = (0, 0, 0.0_f64);
        for &dt in &[0.002, 0.01, 0.02] {
            for &(e, a) in &[(0.0, 0.0), (0.6, 0.2), (0.2, 0.7), (1.0, 1.0), (0.01, 0.001)] {
                for &dl in &[-0.004, 0.0, 0.003] {
                    let mut h = [0.0; 3];
                    m.stationary_state(a, 0.3, &mut h);
                    h[0] = e;
                    let interval = Interval {
                        history: &h,
                        lengths: [0.3, 0.3 + dl * dt / 0.01],
                        dt,
                    };
                    let b = m.dynamic_bounds(&interval, &mut fast, &mut c).unwrap();
                    by_quadrature += usize::from(fast.contraction.nodes > 0);
                    let r = m.dynamic_bounds(&interval, &mut reference, &mut c).unwrap();
                    let r = match against {
                        Against::Reference => [r.lower, r.upper],
                        Against::FineSteps => r.activation.map(|a| fine_steps_at(&m, &interval, a, 20_000)),
                    };
                    for (x, y) in [(b.lower, r[0]), (b.upper, r[1])] {
                        worst = worst.max((x - y).abs() / y.abs());
                        assert!(
                            (x - y).abs() <= relative * y.abs() + allowance * m.fmax,
                            "{method:?} dt {dt} e {e} a {a} dl {dl}: {x} vs reference {y}"
                        );
                    }
                    for (u, bound) in [(0.0, b.lower), (1.0, b.upper)] {
                        let f = m.discrete_step(&interval, u, &mut fast, &mut c, &mut next).unwrap();
                        assert_eq!(f.to_bits(), bound.to_bits(), "dt {dt} e {e} a {a} dl {dl} u {u}");
                    }
                    for u in [0.2, 0.55, 0.9] {
                        let f = m.discrete_step(&interval, u, &mut fast, &mut c, &mut next).unwrap();
                        let b = m.dynamic_bounds(&interval, &mut fast, &mut c).unwrap();
                        if f <= b.lower + 1e-6 || f >= b.upper - 1e-6 {
                            continue; // too close to a bound to resolve the input
                        }
                        m.invert(&interval, &b, f, &mut fast, &mut c, &mut inv).unwrap();
                        assert!(
                            (inv[1] - next[1]).abs() < 1e-10,
                            "{method:?} dt {dt} e {e} a {a} dl {dl} u {u}: A {} vs {}",
                            inv[1],
                            next[1]
                        );
                        checked += 1;
                    }
                }
            }
        }
        eprintln!("{method:?}: {by_quadrature} of 45 intervals by the quadrature, worst bound {worst:.2e} relative");
        (checked, by_quadrature)
    }

    /// What the bounds are compared with.
    enum Against {
        /// [`ContractionMethod::Reference`].
        Reference,
        /// [`fine_steps_at`] with 20,000 steps.
        FineSteps,
    }

    /// The force at the end of `interval` with A = `a` held, by the classical Runge-Kutta
    /// method on `steps` equal steps (h |J| < 0.01 at 20,000 steps of the longest interval
    /// here): independent of the error estimates of the adaptive methods (the reference mode
    /// replays the lower bound on the upper's grid, and Merson's estimate is exact only for
    /// linear equations).
    fn fine_steps_at(m: &crate::muscle::WintersStarkMuscle, interval: &Interval, a: f64, steps: usize) -> f64 {
        let [l0, l1] = interval.lengths;
        let dt = interval.dt;
        let f = |t: f64, y: f64| m.contractile_velocity(a, l0 + (l1 - l0) * (t / dt), y);
        let y = crate::integrate::rk4_fixed(f, interval.history[2], dt / steps as f64, steps);
        m.force_at(l1, y)
    }

    /// The quadrature's dF/dA against central differences of its F(A) (the point count held, so
    /// F is smooth in A): rest, rises and falls, stretch and shortening, short and long
    /// intervals, and the linear regime at rest.
    #[test]
    fn the_intervals_kept_values_are_the_recomputed_ones_bit_for_bit() {
        let m = paper_muscle();
        let mut c = MuscleCounters::default();
        let bits = |r: &Relaxation| [r.end.0, r.end.1, r.error, r.slope, r.stiffness].map(f64::to_bits);
        let mut checked = 0;
        for &dt in &[0.002, 0.01] {
            for &a_start in &[0.0, 0.3, 1.0] {
                for &dl in &[-0.004, 0.0, 0.003] {
                    let mut h = [0.0; 3];
                    m.stationary_state(a_start, 0.3, &mut h);
                    let step = ContractionStep {
                        start_length: h[2],
                        lengths: [0.3, 0.3 + dl * dt / 0.01],
                        dt,
                    };
                    // one kept value for the interval's quadratures, as the bounds and the search use it
                    let mut kept = None;
                    for &a in &[0.0, 0.45, 0.9, 0.2] {
                        let equation = m.stretch_equation(a).unwrap();
                        let shared = step.shared(&equation, &mut kept);
                        assert_eq!(equation.at(&shared), equation.equilibrium(step.rate()));
                        let start = step.lengths[0] - step.start_length;
                        let fresh = m.series_elastic.force_and_stiffness(start);
                        assert_eq!(shared.start.0.to_bits(), fresh.0.to_bits());
                        assert_eq!(shared.start.1.to_bits(), fresh.1.to_bits());
                        assert_eq!(shared.start.0.to_bits(), m.series_elastic.force(start).to_bits());
                        if !equation.analytic_between(start, equation.equilibrium(step.rate()).stretch) {
                            continue;
                        }
                        for sensitive in [false, true] {
                            let once = step.relaxation(&m, a, 16, sensitive, &mut kept, &mut c).unwrap();
                            let fresh = step.relaxation(&m, a, 16, sensitive, &mut None, &mut c).unwrap();
                            assert_eq!(bits(&once), bits(&fresh), "dt {dt} from {a_start} at {a} dl {dl}");
                            checked += 1;
                        }
                    }
                    // another interval does not take this one's values
                    let other = ContractionStep {
                        lengths: [0.3, 0.301],
                        ..step
                    };
                    let equation = m.stretch_equation(0.5).unwrap();
                    assert_eq!(
                        other.shared(&equation, &mut kept).relative,
                        m.force_velocity.relative_force(other.rate())
                    );
                }
            }
        }
        assert!(checked >= 40, "{checked}");
    }

    #[test]
    fn the_quadrature_slope_is_the_derivative_of_its_force() {
        let m = paper_muscle();
        let mut c = MuscleCounters::default();
        let mut checked = 0;
        for &dt in &[0.002, 0.01, 0.02] {
            for &(a_start, a) in &[(0.0, 0.0), (0.2, 0.6), (0.7, 0.2), (1.0, 1.0), (0.001, 0.01)] {
                for &dl in &[-0.004, 0.0, 0.003] {
                    let mut h = [0.0; 3];
                    m.stationary_state(a_start, 0.3, &mut h);
                    let step = ContractionStep {
                        start_length: h[2],
                        lengths: [0.3, 0.3 + dl * dt / 0.01],
                        dt,
                    };
                    let equation = m.stretch_equation(a).unwrap();
                    let start = step.lengths[0] - step.start_length;
                    if !equation.analytic_between(start, equation.equilibrium(step.rate()).stretch) {
                        continue; // the quadrature is not used across a change of formula
                    }
                    for nodes in [16, 24] {
                        let r = step.relaxation(&m, a, nodes, true, &mut None, &mut c).unwrap();
                        let d = 1e-5;
                        let mut f = |x: f64| step.relaxation(&m, x, nodes, false, &mut None, &mut c).unwrap().end.1;
                        let numeric = (f(a + d) - f(a - d)) / (2.0 * d);
                        assert!(
                            (r.slope - numeric).abs() <= 1e-6 * numeric.abs() + 1e-6,
                            "dt {dt} from {a_start} at {a} dl {dl}, {nodes} points: {} vs {numeric}",
                            r.slope
                        );
                        let k = m.series_elastic.stiffness(step.lengths[1] - r.end.0);
                        assert!((r.stiffness - k).abs() <= 1e-9 * k, "{} vs {k}", r.stiffness);
                        checked += 1;
                    }
                }
            }
        }
        assert!(checked >= 70, "{checked}");
    }

    /// The exponential method against the reference: 1e-8 relative plus 1e-10 Fmax (0.25 uN):
    /// the worst is 9e-8 N at 7.4 N (the lower bound from rest, shortening, DT = 2 ms), 1.3e-8
    /// relative, which is the reference's own error there (it replays the lower bound on the
    /// upper bound's grid; against the fine steps it is 1.2e-8 off, the quadrature 5e-12).
    #[test]
    fn the_exponential_method_keeps_the_contracts_and_meets_the_reference() {
        let (checked, _) = check_contracts(
            ContractionMethod::ExponentialRosenbrock,
            Against::Reference,
            1e-8,
            1e-10,
        );
        assert!(checked > 60, "{checked}");
    }

    /// The quadrature against 20,000 classical Runge-Kutta steps (which agree with 40,000 to
    /// 5e-11 relative at worst): 1e-10 relative, on the quadrature in nearly every interval
    /// (measured: 3e-11 at worst, the fine steps' own resolution; all 45 intervals by the quadrature).
    #[test]
    fn the_stretch_quadrature_keeps_the_contracts_and_meets_fine_steps() {
        let (checked, by_quadrature) =
            check_contracts(ContractionMethod::StretchQuadrature, Against::FineSteps, 1e-10, 0.0);
        assert!(checked > 60, "{checked}");
        assert_eq!(by_quadrature, 45, "intervals by the quadrature");
    }
}

/// Bounds only where needed (`BoundsPolicy::Needed` of the inverse): single quadratures at the
/// ends of the active-state range and an active-state search without the bounds.
pub(crate) mod needed;
