//! The RON form of a custom joint's axes and functions (`kind: Custom(...)` in a [`TreeSpec`]),
//! built into a [`SpatialTransform`] with errors that name the joint.
//!
//! [`TreeSpec`]: super::TreeSpec

use nalgebra::{Unit, Vector3};
use serde::{Deserialize, Serialize};

use super::custom_joint::{SpatialTransform, TransformAxis, MAX_AXES};
use super::function::Function;
use super::joint::JointKind;
use crate::{Error, Result};

/// One rotation or translation of a custom joint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisSpec {
    /// Axis in the joint frame (any non-zero vector; normalised).
    pub axis: [f64; 3],
    /// Name of the coordinate it follows, a plain string (`coordinate: "knee_angle"`); none for
    /// an axis held at a constant angle or offset.
    #[serde(default, skip_serializing_if = "Option::is_none", with = "plain_name")]
    pub coordinate: Option<String>,
    /// Angle (rad) or displacement (m) as a function of the coordinate; default the identity.
    #[serde(default)]
    pub function: FunctionSpec,
}

/// A function of a coordinate, as written in RON.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub enum FunctionSpec {
    /// f(x) = x.
    #[default]
    Identity,
    /// f(x) = value: `Constant(0.1)`.
    Constant(f64),
    /// f(x) = slope x + intercept: `Linear(slope: -1.0, intercept: 0.0)`.
    Linear {
        /// df/dx.
        slope: f64,
        /// f(0); default 0.
        #[serde(default)]
        intercept: f64,
    },
    /// Natural cubic spline through the knots: `NaturalCubicSpline(x: [..], y: [..])`.
    NaturalCubicSpline {
        /// Knots, strictly increasing, at least 2.
        x: Vec<f64>,
        /// Values at the knots.
        y: Vec<f64>,
    },
    /// OpenSim's SimmSpline through the knots: `SimmSpline(x: [..], y: [..])`.
    SimmSpline {
        /// Knots, strictly increasing, at least 2.
        x: Vec<f64>,
        /// Values at the knots.
        y: Vec<f64>,
    },
}

impl FunctionSpec {
    /// The function; errors for bad spline knots.
    pub fn build(&self) -> Result<Function> {
        let f = match self {
            FunctionSpec::Identity => Function::identity(),
            FunctionSpec::Constant(v) => Function::Constant(*v),
            FunctionSpec::Linear { slope, intercept } => Function::Linear {
                slope: *slope,
                intercept: *intercept,
            },
            FunctionSpec::NaturalCubicSpline { x, y } => Function::natural_cubic_spline(x, y)?,
            FunctionSpec::SimmSpline { x, y } => Function::simm_spline(x, y)?,
        };
        f.validate()?;
        Ok(f)
    }
}

/// The kind of the custom joint `joint` with these coordinates and axes.
pub(crate) fn build_custom(
    joint: &str,
    coordinates: &[String],
    rotations: &[AxisSpec],
    translations: &[AxisSpec],
) -> Result<JointKind> {
    let at = |m: String| Error::invalid(format!("joint '{joint}': {m}"));
    let build_axes = |what: &str, specs: &[AxisSpec]| -> Result<Vec<TransformAxis>> {
        if specs.len() > MAX_AXES {
            return Err(at(format!(
                "{} {what}s: a custom joint has at most {MAX_AXES}",
                specs.len()
            )));
        }
        let mut axes = Vec::with_capacity(specs.len());
        for (i, s) in specs.iter().enumerate() {
            let place = format!("{what} {}", i + 1);
            let axis = Unit::try_new(Vector3::from(s.axis), 1e-12)
                .filter(|_| s.axis.iter().all(|x| x.is_finite()))
                .ok_or_else(|| at(format!("{place}: the axis is the zero vector (or not finite)")))?;
            let function = s.function.build().map_err(|e| at(format!("{place}: {e}")))?;
            let coordinate = match &s.coordinate {
                Some(name) => Some(coordinates.iter().position(|c| c == name).ok_or_else(|| {
                    at(format!(
                        "{place} follows coordinate '{name}', which is not one of the joint's \
                         coordinates ({})",
                        coordinates.join(", ")
                    ))
                })?),
                None if !function.is_constant() => {
                    return Err(at(format!(
                        "{place} has no coordinate, so its function must be Constant(value)"
                    )))
                }
                None => None,
            };
            axes.push(TransformAxis::new(axis, coordinate, function));
        }
        Ok(axes)
    };
    let rotations = build_axes("rotation", rotations)?;
    let translations = build_axes("translation", translations)?;
    SpatialTransform::new(coordinates.to_vec(), rotations, translations)
        .map(JointKind::Custom)
        .map_err(|e| at(e.to_string()))
}

/// A coordinate name as a plain RON string rather than `Some("...")`.
mod plain_name {
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(name: &Option<String>, s: S) -> Result<S::Ok, S::Error> {
        match name {
            Some(n) => s.serialize_str(n),
            None => s.serialize_none(),
        }
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<String>, D::Error> {
        String::deserialize(d).map(Some)
    }
}
