//! OpenSim's Thelen 2003 and Schutte 1993 muscles (`Thelen2003Muscle`,
//! `Thelen2003Muscle_Deprecated`, `Schutte1993Muscle_Deprecated`) on the muscle seam, with
//! OpenSim's curves, in two forms (docs/muscles.md):
//!
//! - the dynamic form of the paper's method: [`ActivationStages`] — OpenSim's own one activation
//!   state (an [`ActivationStage`], at lag 1) or the paper's excitation and active state
//!   ([`ActivationDynamics`], lags 2 and 1) — and a [`FibreTendon`] (fibre length at lag 0)
//!   simulated over each interval by the crate's [`crate::muscle::ContractionStep`], with
//!   dynamic bounds and the stage-by-stage inverse ([`OpenSimMuscle`]);
//! - OpenSim's static optimisation: F = a F_opt(l_m, dl_m/dt), F_opt the force at full
//!   activation as `calcInextensibleTendonActiveFiberForce` computes it
//!   ([`FibreTendon::static_optimal_force`]).
//!
//! Each curve is its own small part, written from OpenSim 4.6's source and checked against
//! OpenSim's numbers (tests/opensim_muscles.rs).

mod activation;
mod active_force_length;
mod deprecated_fibre;
mod deprecated_force_velocity;
mod fixed_width_pennation;
mod passive_force_length;
mod stages;
mod tendon_force_strain;
mod thelen_fibre;
mod thelen_force_velocity;
mod two_stage;

pub use activation::{ActivationStage, SchutteActivation, ThelenActivation};
pub use active_force_length::ThelenActiveForceLength;
pub use deprecated_fibre::{DeprecatedCurves, DeprecatedFibre, SchutteCurves, ThelenDeprecatedCurves};
pub use deprecated_force_velocity::{generic_force_velocity, SchutteForceVelocity, ThelenDeprecatedForceVelocity};
pub use fixed_width_pennation::{deprecated_pennation_angle, FixedWidthPennation};
pub use passive_force_length::{ThelenDeprecatedPassiveForceLength, ThelenPassiveForceLength};
pub use stages::{ActivationStages, PathActivation, SwitchingActivation, MAX_ACTIVATION_STATES};
pub use tendon_force_strain::{ThelenDeprecatedTendon, ThelenTendon};
pub use thelen_fibre::ThelenFibre;
pub use thelen_force_velocity::ThelenForceVelocity;
pub use two_stage::{FibreTendon, OpenSimMuscle, OpenSimMuscleWork};

use crate::muscle::{ActivationDynamics, FirstOrderActivation};

/// OpenSim's `Thelen2003Muscle`.
pub type Thelen2003Muscle = OpenSimMuscle<ThelenActivation, ThelenFibre>;
/// OpenSim's `Thelen2003Muscle_Deprecated`.
pub type Thelen2003DeprecatedMuscle = OpenSimMuscle<FirstOrderActivation, DeprecatedFibre<ThelenDeprecatedCurves>>;
/// OpenSim's `Schutte1993Muscle_Deprecated`.
pub type Schutte1993Muscle = OpenSimMuscle<SchutteActivation, DeprecatedFibre<SchutteCurves>>;
/// `Schutte1993Muscle_Deprecated`'s fibre and tendon behind the paper's excitation and
/// active-state stages (Happee 1994) instead of Schutte's one activation state.
pub type Happee1994Schutte1993Muscle = OpenSimMuscle<ActivationDynamics, DeprecatedFibre<SchutteCurves>>;

/// The root of an increasing `f` in `[lower.0, upper.0]` given `f` at both ends (of opposite
/// signs): bracketed secant steps ([`crate::muscle::increasing_root`]) to 1e-14 of the
/// bracket's upper end, with bisection to the last bit should the secant fail. The static and
/// stationary states of OpenSim's muscles (equilibrium fibre lengths, activations) are found
/// with it in a handful of evaluations where bisection took 60-200.
pub(crate) fn root_in_bracket(f: impl Fn(f64) -> f64, lower: (f64, f64), upper: (f64, f64)) -> f64 {
    let tol = 1e-14 * upper.0.abs().max(lower.0.abs()).max(1e-300);
    if let Ok((x, (), _)) = crate::muscle::increasing_root(|x| Ok((f(x), ())), 0.0, lower, upper, tol, 100) {
        return x;
    }
    let (mut lo, mut hi) = (lower.0, upper.0);
    loop {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            return mid;
        }
        if f(mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
}
