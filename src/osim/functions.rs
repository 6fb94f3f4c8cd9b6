//! OpenSim's functions (`LinearFunction`, `Constant`, `SimmSpline`, `NaturalCubicSpline`) as
//! the model format's [`FunctionSpec`].

use roxmltree::Node;

use super::Context;
use crate::skeleton::FunctionSpec;
use crate::Result;

/// The function an element holds, or `None` for a class this importer does not read (the
/// caller records it as unsupported).
pub(crate) fn function_spec(cx: &Context, f: Node) -> Result<Option<FunctionSpec>> {
    let doc = cx.doc;
    Ok(Some(match f.tag_name().name() {
        "LinearFunction" => {
            let c = doc.require(f, "coefficients")?;
            let [slope, intercept] = doc.fixed_of::<2>(c)?;
            if slope == 1.0 && intercept == 0.0 {
                FunctionSpec::Identity
            } else {
                FunctionSpec::Linear { slope, intercept }
            }
        }
        "Constant" => FunctionSpec::Constant(doc.number_or(f, "value", 0.0)?),
        "SimmSpline" | "NaturalCubicSpline" => {
            let (x, y) = knots(cx, f)?;
            if f.has_tag_name("SimmSpline") {
                FunctionSpec::SimmSpline { x, y }
            } else {
                FunctionSpec::NaturalCubicSpline { x, y }
            }
        }
        _ => return Ok(None),
    }))
}

/// The `<x>` and `<y>` knots of a spline, of one length.
pub(crate) fn knots(cx: &Context, f: Node) -> Result<(Vec<f64>, Vec<f64>)> {
    let doc = cx.doc;
    let x = doc.numbers_of(doc.require(f, "x")?)?;
    let y_node = doc.require(f, "y")?;
    let y = doc.numbers_of(y_node)?;
    if x.len() != y.len() {
        return Err(doc.error(y_node, format!("spline: {} x values but {} y values", x.len(), y.len())));
    }
    Ok((x, y))
}
