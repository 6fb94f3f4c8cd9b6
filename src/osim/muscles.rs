//! The muscles of an `.osim` file's `ForceSet`: path and dynamics.

use roxmltree::Node;

use super::document::name_of;
use super::paths::{read_path, Obstacles};
use super::skeleton::BodyFrames;
use super::Context;
use crate::criterion::CriterionSpec;
use crate::model::spec::{DynamicsSpec, MuscleSpec};
use crate::Result;

/// The muscle classes read.
pub(crate) const MUSCLE_CLASSES: [&str; 3] = [
    "Thelen2003Muscle",
    "Thelen2003Muscle_Deprecated",
    "Schutte1993Muscle_Deprecated",
];

/// Where a muscle came from (as the importer records it: two names and a line).
type Origin = (String, String, usize);

/// Reads the muscles, with where each came from.
pub(crate) fn read(
    cx: &mut Context,
    model: Node,
    frames: &BodyFrames,
    obstacles: &Obstacles,
) -> Result<(Vec<MuscleSpec>, Vec<Origin>)> {
    let doc = cx.doc;
    let mut muscles = Vec::new();
    let mut origins = Vec::new();
    let Some(set) = doc.child(model, "ForceSet") else {
        return Ok((muscles, origins));
    };
    for force in doc.objects(set) {
        if force.has_tag_name("groups") {
            continue;
        }
        let class = force.tag_name().name();
        let name = name_of(force).to_string();
        if !MUSCLE_CLASSES.contains(&class) {
            cx.unsupported(
                force,
                "a force or actuator class: skipping it leaves it out of the load sharing",
            );
            continue;
        }
        if doc.flag_or(force, "isDisabled", false)? || !doc.flag_or(force, "appliesForce", true)? {
            cx.notes
                .push(format!("muscle '{name}' is disabled in the file: left out"));
            continue;
        }
        let path = read_path(cx, force, frames, obstacles)?;
        let dynamics = dynamics_spec(cx, force)?;
        origins.push((name.clone(), class.to_string(), doc.line(force)));
        muscles.push(MuscleSpec {
            name,
            path,
            dynamics,
            pcsa: None,
            volume: None,
        });
    }
    Ok((muscles, origins))
}

/// OpenSim's static-optimisation criterion: the sum of squared activations.
pub(crate) fn opensim_criterion() -> CriterionSpec {
    CriterionSpec::opensim_static_optimisation(2.0)
}

/// The least minimum activation of OpenSim 4's Thelen2003Muscle (-).
const THELEN_MINIMUM_ACTIVATION: f64 = 0.01;

/// The scalar properties each class reads (OpenSim's names, which are the spec's fields).
fn scalar_properties(class: &str) -> &'static [&'static str] {
    const COMMON: [&str; 5] = [
        "max_isometric_force",
        "optimal_fiber_length",
        "tendon_slack_length",
        "pennation_angle_at_optimal",
        "max_contraction_velocity",
    ];
    match class {
        "Thelen2003Muscle" => &[
            COMMON[0],
            COMMON[1],
            COMMON[2],
            COMMON[3],
            COMMON[4],
            "activation_time_constant",
            "deactivation_time_constant",
            "FmaxTendonStrain",
            "FmaxMuscleStrain",
            "KshapeActive",
            "KshapePassive",
            "Af",
            "Flen",
            "fv_linear_extrap_threshold",
            "maximum_pennation_angle",
            "minimum_activation",
            "min_control",
            "max_control",
        ],
        "Thelen2003Muscle_Deprecated" => &[
            COMMON[0],
            COMMON[1],
            COMMON[2],
            COMMON[3],
            COMMON[4],
            "activation_time_constant",
            "deactivation_time_constant",
            "Vmax",
            "Vmax0",
            "FmaxTendonStrain",
            "FmaxMuscleStrain",
            "KshapeActive",
            "KshapePassive",
            "damping",
            "Af",
            "Flen",
            "min_control",
            "max_control",
        ],
        _ => &[
            COMMON[0],
            COMMON[1],
            COMMON[2],
            COMMON[3],
            COMMON[4],
            "time_scale",
            "activation1",
            "activation2",
            "damping",
            "min_control",
            "max_control",
        ],
    }
}

/// The curve properties each class reads.
fn curve_properties(class: &str) -> &'static [&'static str] {
    match class {
        "Schutte1993Muscle_Deprecated" => &[
            "tendon_force_length_curve",
            "active_force_length_curve",
            "passive_force_length_curve",
        ],
        _ => &[],
    }
}

/// Properties of every muscle that are not parameters of its dynamics.
const NOT_DYNAMICS: [&str; 7] = [
    "GeometryPath",
    "isDisabled",
    "appliesForce",
    "optimal_force",
    "Appearance",
    "ignore_tendon_compliance",
    "ignore_activation_dynamics",
];

/// The dynamics of one muscle element: its class's properties, by OpenSim's names, into the
/// spec of the class (a property the file omits takes the class's default).
fn dynamics_spec(cx: &mut Context, m: Node) -> Result<DynamicsSpec> {
    let doc = cx.doc;
    let class = m.tag_name().name();
    let name = name_of(m);
    let scalars = scalar_properties(class);
    let curves = curve_properties(class);
    let mut fields = Vec::new();
    let mut ignored = Vec::new();
    for p in m.children().filter(|c| c.is_element()) {
        // OpenSim 4: <SimmSpline name="active_force_length_curve">; OpenSim 3:
        // <active_force_length_curve><SimmSpline>
        let (property, function) = match p.attribute("name") {
            Some(n) if curves.contains(&n) => (n, Some(p)),
            _ => {
                let tag = p.tag_name().name();
                if curves.contains(&tag) {
                    (tag, p.children().find(|c| c.is_element()))
                } else {
                    (tag, None)
                }
            }
        };
        if curves.contains(&property) {
            let Some(f) = function else { continue };
            match super::functions::function_spec(cx, f)? {
                Some(spec) => {
                    let text = ron::to_string(&spec).map_err(|e| doc.error(f, e.to_string()))?;
                    fields.push(format!("{property}: {text}"));
                }
                None => cx.unsupported(
                    f,
                    format!("the {property} of muscle '{name}': skipping it keeps the class's default curve"),
                ),
            }
        } else if scalars.contains(&property) {
            let mut value = doc.fixed_of::<1>(p)?[0];
            if !value.is_finite() {
                return Err(doc.error(
                    p,
                    format!("muscle '{name}': <{property}> must be finite, found {value}"),
                ));
            }
            // OpenSim 4 refuses a Thelen2003Muscle whose minimum activation is below 0.01 (its
            // fibre velocity divides by the activation), and a min_control below it; files of
            // OpenSim 3 give 0 and 1e-5
            let raised = matches!(property, "minimum_activation" | "min_control");
            if class == "Thelen2003Muscle" && raised && value < THELEN_MINIMUM_ACTIVATION {
                cx.notes.push(format!(
                    "muscle '{name}': {property} {value} raised to {THELEN_MINIMUM_ACTIVATION}, the least \
                     OpenSim 4 accepts (OpenSim 4.6 refuses the file as it is)"
                ));
                value = THELEN_MINIMUM_ACTIVATION;
            }
            fields.push(format!("{property}: {value:?}"));
        } else if !NOT_DYNAMICS.contains(&property) {
            ignored.push(property.to_string());
        }
    }
    if !ignored.is_empty() {
        cx.notes.push(format!(
            "muscle '{name}' ({class}): properties not read (not of this class, or no effect here): {}",
            ignored.join(", ")
        ));
    }
    let text = format!("({})", fields.join(", "));
    let options = ron::Options::default().with_default_extension(
        ron::extensions::Extensions::UNWRAP_VARIANT_NEWTYPES | ron::extensions::Extensions::IMPLICIT_SOME,
    );
    let invalid = |e: ron::error::SpannedError| doc.error(m, format!("muscle '{name}' ({class}): {}", e.code));
    Ok(match class {
        "Thelen2003Muscle" => DynamicsSpec::Thelen2003(options.from_str(&text).map_err(invalid)?),
        "Thelen2003Muscle_Deprecated" => DynamicsSpec::Thelen2003Deprecated(options.from_str(&text).map_err(invalid)?),
        _ => DynamicsSpec::Schutte1993(options.from_str(&text).map_err(invalid)?),
    })
}
