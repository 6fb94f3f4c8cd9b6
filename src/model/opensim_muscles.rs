//! From the specs of OpenSim's muscles to the muscles, with OpenSim's own checks of the
//! properties (and the few more that keep the equations regular), located in the file.

use super::spec::{ActivationSpec, SchutteSpec, ThelenDeprecatedSpec, ThelenSpec};
use crate::muscle::opensim::{
    DeprecatedFibre, FixedWidthPennation, OpenSimMuscle, PathActivation, Schutte1993Muscle, SchutteActivation,
    SchutteCurves, SchutteForceVelocity, SwitchingActivation, Thelen2003DeprecatedMuscle, Thelen2003Muscle,
    ThelenActivation, ThelenActiveForceLength, ThelenDeprecatedCurves, ThelenDeprecatedForceVelocity,
    ThelenDeprecatedPassiveForceLength, ThelenDeprecatedTendon, ThelenFibre, ThelenForceVelocity,
    ThelenPassiveForceLength, ThelenTendon,
};
use crate::muscle::{ActivationDynamics, DiscreteAnalogue, FirstOrderActivation, MuscleDynamics};
use crate::{Error, Result};

use std::f64::consts::FRAC_PI_2;

type At<'a> = &'a dyn Fn(&str, String) -> Error;

fn check(ok: bool, at: At, field: &str, name: &str, message: String) -> Result<()> {
    if ok {
        Ok(())
    } else {
        Err(at(field, format!("muscle `{name}`: {message}")))
    }
}

fn pennation(angle: f64, at: At, name: &str) -> Result<()> {
    check(
        angle < FRAC_PI_2,
        at,
        "pennation_angle_at_optimal",
        name,
        format!("pennation_angle_at_optimal must be in [0, pi/2) rad, got {angle}"),
    )
}

fn controls(min: f64, max: f64, at: At, name: &str) -> Result<[f64; 2]> {
    check(
        min < max && max <= 1.0,
        at,
        "max_control",
        name,
        format!("the controls must satisfy min_control < max_control <= 1, got {min} and {max}"),
    )?;
    Ok([min, max])
}

/// A `Thelen2003Muscle`, with OpenSim's checks: F_len > 1, the extrapolation threshold above
/// 1 / F_len (and below 1, where the lengthening curve has its pole), a_min >= 0.01 (OpenSim
/// 4.6 refuses less), min_control >= a_min, pennation angles in range.
pub(crate) fn thelen(t: &ThelenSpec, name: &str, at: At) -> Result<Thelen2003Muscle> {
    pennation(t.pennation_angle_at_optimal.0, at, name)?;
    let max_angle = t.maximum_pennation_angle.0;
    check(
        max_angle <= FRAC_PI_2,
        at,
        "maximum_pennation_angle",
        name,
        format!("maximum_pennation_angle must be in [0, pi/2] rad, got {max_angle}"),
    )?;
    let flen = t.flen.0;
    check(
        flen > 1.0,
        at,
        "Flen",
        name,
        format!("Flen must be greater than 1, got {flen}"),
    )?;
    let threshold = t.fv_linear_extrap_threshold.0;
    check(
        threshold > 1.0 / flen && threshold < 1.0,
        at,
        "fv_linear_extrap_threshold",
        name,
        format!(
            "fv_linear_extrap_threshold must lie between 1 / Flen = {:.4} and 1 (the force-velocity curve's \
             pole), got {threshold}",
            1.0 / flen
        ),
    )?;
    let a_min = t.minimum_activation.0;
    check(
        (0.01..1.0).contains(&a_min),
        at,
        "minimum_activation",
        name,
        format!(
            "minimum_activation must be at least 0.01 (as OpenSim 4.6 requires: the fibre velocity divides by \
             the activation) and below 1, got {a_min}"
        ),
    )?;
    let min_control = t.min_control.map_or(a_min, |c| c.0);
    check(
        min_control >= a_min,
        at,
        "min_control",
        name,
        format!("min_control ({min_control}) cannot be less than minimum_activation ({a_min}), as in OpenSim"),
    )?;
    let controls = controls(min_control, t.max_control.0, at, name)?;
    let lopt = t.optimal_fiber_length.0;
    Ok(OpenSimMuscle {
        activation: ThelenActivation {
            activation_time_constant: t.activation_time_constant.0,
            deactivation_time_constant: t.deactivation_time_constant.0,
            minimum_activation: a_min,
        },
        fibre: ThelenFibre {
            max_isometric_force: t.max_isometric_force.0,
            optimal_fiber_length: lopt,
            tendon_slack_length: t.tendon_slack_length.0,
            max_contraction_velocity: t.max_contraction_velocity.0,
            pennation: FixedWidthPennation {
                optimal_fiber_length: lopt,
                pennation_angle_at_optimal: t.pennation_angle_at_optimal.0,
                maximum_pennation_angle: max_angle,
            },
            active: ThelenActiveForceLength {
                kshape_active: t.kshape_active.0,
            },
            passive: ThelenPassiveForceLength {
                fmax_muscle_strain: t.fmax_muscle_strain.0,
                kshape_passive: t.kshape_passive.0,
            },
            tendon: ThelenTendon {
                fmax_tendon_strain: t.fmax_tendon_strain.0,
            },
            force_velocity: ThelenForceVelocity {
                af: t.af.0,
                flen,
                threshold,
            },
            minimum_activation: a_min,
            controls,
        },
    })
}

/// A `Thelen2003Muscle_Deprecated`: F_len > 1, pennation in range.
pub(crate) fn thelen_deprecated(t: &ThelenDeprecatedSpec, name: &str, at: At) -> Result<Thelen2003DeprecatedMuscle> {
    pennation(t.pennation_angle_at_optimal.0, at, name)?;
    let flen = t.flen.0;
    check(
        flen > 1.0,
        at,
        "Flen",
        name,
        format!("Flen must be greater than 1, got {flen}"),
    )?;
    let controls = controls(t.min_control.0, t.max_control.0, at, name)?;
    Ok(OpenSimMuscle {
        activation: FirstOrderActivation {
            activation_time: t.activation_time_constant.0,
            deactivation_time: t.deactivation_time_constant.0,
            minimal_activation: 0.0,
        },
        fibre: DeprecatedFibre {
            max_isometric_force: t.max_isometric_force.0,
            optimal_fiber_length: t.optimal_fiber_length.0,
            tendon_slack_length: t.tendon_slack_length.0,
            pennation_angle_at_optimal: t.pennation_angle_at_optimal.0,
            max_contraction_velocity: t.max_contraction_velocity.0,
            curves: ThelenDeprecatedCurves {
                tendon: ThelenDeprecatedTendon {
                    fmax_tendon_strain: t.fmax_tendon_strain.0,
                },
                active: ThelenActiveForceLength {
                    kshape_active: t.kshape_active.0,
                },
                passive: ThelenDeprecatedPassiveForceLength {
                    fmax_muscle_strain: t.fmax_muscle_strain.0,
                    kshape_passive: t.kshape_passive.0,
                },
                force_velocity: ThelenDeprecatedForceVelocity {
                    af: t.af.0,
                    flen,
                    damping: t.damping.0,
                },
                vmax: t.vmax.0,
                vmax0: t.vmax0.0,
            },
            controls,
        },
    })
}

/// A `Schutte1993Muscle_Deprecated`: pennation in range, curves that build; with Schutte's
/// activation or the paper's excitation and active state in front of its fibre
/// (`activation`).
pub(crate) fn schutte(s: &SchutteSpec, name: &str, at: At) -> Result<Box<dyn MuscleDynamics>> {
    let muscle = schutte_own(s, name, at)?;
    Ok(match s.activation {
        ActivationSpec::OpenSim => Box::new(muscle),
        ActivationSpec::Happee1994(h) => {
            let dynamics = ActivationDynamics {
                excitation_time: h.excitation_time.0,
                activation_time: h.activation_time.0,
                deactivation_time: h.deactivation_time.0,
                minimal_active_state: 0.0,
            };
            match h.discrete {
                DiscreteAnalogue::Paper => Box::new(OpenSimMuscle {
                    activation: dynamics,
                    fibre: muscle.fibre,
                }),
                DiscreteAnalogue::Switching => Box::new(OpenSimMuscle {
                    activation: SwitchingActivation(dynamics),
                    fibre: muscle.fibre,
                }),
                DiscreteAnalogue::Path => Box::new(OpenSimMuscle {
                    activation: PathActivation(dynamics),
                    fibre: muscle.fibre,
                }),
            }
        }
    })
}

/// A `Schutte1993Muscle_Deprecated` as OpenSim has it.
fn schutte_own(s: &SchutteSpec, name: &str, at: At) -> Result<Schutte1993Muscle> {
    pennation(s.pennation_angle_at_optimal.0, at, name)?;
    let curve = |field: &str, spec: &crate::skeleton::FunctionSpec| {
        spec.build()
            .map_err(|e| at(field, format!("muscle `{name}`: {field}: {e}")))
    };
    let tendon = curve("tendon_force_length_curve", &s.tendon_force_length_curve)?;
    let active = curve("active_force_length_curve", &s.active_force_length_curve)?;
    let passive = match &s.passive_force_length_curve {
        Some(p) => Some(curve("passive_force_length_curve", p)?),
        None => None,
    };
    let controls = controls(s.min_control.0, s.max_control.0, at, name)?;
    Ok(OpenSimMuscle {
        activation: SchutteActivation {
            activation1: s.activation1.0,
            activation2: s.activation2.0,
            time_scale: s.time_scale.0,
        },
        fibre: DeprecatedFibre {
            max_isometric_force: s.max_isometric_force.0,
            optimal_fiber_length: s.optimal_fiber_length.0,
            tendon_slack_length: s.tendon_slack_length.0,
            pennation_angle_at_optimal: s.pennation_angle_at_optimal.0,
            max_contraction_velocity: s.max_contraction_velocity.0,
            curves: SchutteCurves {
                tendon,
                active,
                passive,
                force_velocity: SchutteForceVelocity { damping: s.damping.0 },
                time_scale: s.time_scale.0,
            },
            controls,
        },
    })
}
