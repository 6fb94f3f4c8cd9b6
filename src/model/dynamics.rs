//! From a muscle's dynamics spec to its model: the bundled Winters-Stark muscle with its
//! load-time checks, or a kind the program registered.

use std::sync::Arc;

use super::spec::*;
use super::MuscleRegistry;
use crate::muscle::{
    ActivationDynamics, ActiveForceLength, ExponentialParallelElastic, ExponentialSeriesElastic, GaussianForceLength,
    MuscleDynamics, ParallelElastic, TangentForceVelocity, WintersStarkMuscle,
};
use crate::{Error, Result};

/// Largest argument of the force-velocity tangent before its linear continuation (rad).
const TANGENT_LIMIT: f64 = 1.3;

/// The muscle `name`'s dynamics; `at(needle, message)` makes an error located at the first
/// `needle` inside the muscle's entry.
pub(crate) fn compile_dynamics(
    spec: &DynamicsSpec,
    name: &str,
    registry: &MuscleRegistry,
    at: &dyn Fn(&str, String) -> Error,
) -> Result<Box<dyn MuscleDynamics>> {
    match spec {
        DynamicsSpec::WintersStark(ws) => Ok(Box::new(winters_stark(ws, name, at)?)),
        DynamicsSpec::Thelen2003(t) => Ok(Box::new(super::opensim_muscles::thelen(t, name, at)?)),
        DynamicsSpec::Thelen2003Deprecated(t) => Ok(Box::new(super::opensim_muscles::thelen_deprecated(t, name, at)?)),
        DynamicsSpec::Schutte1993(s) => super::opensim_muscles::schutte(s, name, at),
        DynamicsSpec::Custom { kind, parameters } => registry
            .build(kind, parameters.clone())
            .map_err(|e| at("Custom", format!("muscle `{name}` of kind `{kind}`: {e}"))),
    }
}

/// The Winters-Stark muscle, with the checks that keep its equations regular: A_min > 0 (the CE
/// velocity divides by A_r Fmax), a force-velocity tangent without a pole between zero force and
/// the isometric point, a force-length floor above zero.
fn winters_stark(ws: &WintersStarkSpec, name: &str, at: &dyn Fn(&str, String) -> Error) -> Result<WintersStarkMuscle> {
    let fmax = ws.fmax.0;
    if ws.minimal_active_state.0 <= 0.0 {
        return Err(at(
            "minimal_active_state",
            format!(
                "muscle `{name}`: minimal_active_state must be > 0 (a fully passive CE has no force-velocity \
                 relation: the CE velocity would divide by zero); the paper uses 0.005"
            ),
        ));
    }
    let force_velocity = match ws.force_velocity {
        ForceVelocitySpec::Tangent {
            max_shortening_velocity,
            p1,
            p2,
        } => {
            let (p1, p2) = (p1.0, p2.0);
            if p1 >= std::f64::consts::FRAC_PI_2 {
                return Err(at(
                    "p1",
                    format!(
                        "muscle `{name}`: force-velocity p1 = {p1} rad puts the tangent's pole at or above zero \
                         force (tan(-p1) must be finite): expected p1 < pi/2 (the paper: 0.54)"
                    ),
                ));
            }
            if 1.0 / p2 - p1 >= TANGENT_LIMIT {
                return Err(at(
                    "p2",
                    format!(
                        "muscle `{name}`: force-velocity p1 = {p1}, p2 = {p2} put the isometric point \
                         (argument 1/p2 - p1 = {:.3} rad) at or beyond the tangent's usable range ({TANGENT_LIMIT} \
                         rad, before its pole at pi/2): expected 1/p2 - p1 < {TANGENT_LIMIT} (the paper: 1.38, 0.54)",
                        1.0 / p2 - p1
                    ),
                ));
            }
            Arc::new(TangentForceVelocity::new(p1, p2, max_shortening_velocity.0))
        }
    };
    let force_length = match &ws.force_length {
        None => None,
        Some(ForceLengthSpec::Gaussian {
            optimal_length,
            width,
            floor,
        }) => {
            if floor.0 <= 0.0 {
                return Err(at(
                    "floor",
                    format!("muscle `{name}`: the force-length floor must be > 0 (the CE velocity divides by f_l)"),
                ));
            }
            Some(Arc::new(GaussianForceLength {
                optimal_length: optimal_length.0,
                width: width.0,
                floor: floor.0,
            }) as Arc<dyn ActiveForceLength>)
        }
    };
    let series_elastic = match ws.series_elastic {
        SeriesElasticSpec::Exponential { stretch_at_fmax, shape } => {
            Arc::new(ExponentialSeriesElastic::new(fmax, stretch_at_fmax.0, shape.0))
        }
    };
    let parallel_elastic = ws.parallel_elastic.as_ref().map(|pe| match *pe {
        ParallelElasticSpec::Exponential {
            slack_length,
            stretch_at_fmax,
            shape,
        } => Arc::new(ExponentialParallelElastic {
            fmax,
            slack_length: slack_length.0,
            stretch_at_fmax: stretch_at_fmax.0,
            shape: shape.0,
        }) as Arc<dyn ParallelElastic>,
    });
    Ok(WintersStarkMuscle {
        fmax,
        activation: ActivationDynamics {
            excitation_time: ws.excitation_time.0,
            activation_time: ws.activation_time.0,
            deactivation_time: ws.deactivation_time.0,
            minimal_active_state: ws.minimal_active_state.0,
        },
        discrete: ws.discrete,
        force_velocity,
        force_length,
        series_elastic,
        parallel_elastic,
    })
}
