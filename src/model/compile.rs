//! From a parsed [`ModelSpec`] to a validated [`Model`]: names resolved, derived constants
//! computed, cross-field checks done once, with errors that point into the file.

use std::path::Path;

use super::dynamics::compile_dynamics;
use super::locate::{locate, location_at};
use super::spec::*;
use super::MuscleRegistry;
use super::{Model, Muscle};
use crate::criterion::CriterionSpec;
use crate::geometry::{ConstantMomentArms, MusclePath};
use crate::skeleton::{KinematicTree, SingleJoint, Skeleton};
use crate::{Error, Result};
use nalgebra::Vector3;

pub(crate) fn compile(spec: ModelSpec, text: &str, source: &Path, registry: &MuscleRegistry) -> Result<Model> {
    let at = |anchor: &str, needle: &str, message: String| Error::ModelSyntax {
        location: locate(text, source, anchor, needle),
        message,
    };
    // a tree is kept concrete until the paths are built on it
    let mut tree: Option<KinematicTree> = None;
    let mut single: Option<SingleJoint> = None;
    match &spec.skeleton {
        SkeletonSpec::SingleJoint { dof, inertia, damping } => {
            if dof.trim().is_empty() {
                return Err(at("SingleJoint", "dof", "the DOF needs a name".into()));
            }
            single = Some(SingleJoint::new(dof.clone(), inertia.0, damping.0));
        }
        SkeletonSpec::Tree(t) => {
            tree = Some(t.build().map_err(|e| at("Tree", "Tree", format!("skeleton: {e}")))?);
        }
        SkeletonSpec::Urdf { file, gravity } => {
            let base = source.parent().unwrap_or(Path::new("."));
            let urdf = base.join(file);
            let mut t = KinematicTree::from_urdf_file(&urdf).map_err(|e| at("Urdf", file, format!("skeleton: {e}")))?;
            if let Some(g) = gravity {
                if !g.iter().all(|v| v.is_finite()) {
                    return Err(at("Urdf", "gravity", "gravity must be finite (m/s^2)".into()));
                }
                t = t.with_gravity(Vector3::new(g[0], g[1], g[2]));
            }
            tree = Some(t);
        }
    }
    let dofs: Vec<String> = match (&tree, &single) {
        (Some(t), _) => t.dof_names().to_vec(),
        (_, Some(j)) => j.dof_names().to_vec(),
        _ => unreachable!("one skeleton is always built"),
    };
    if dofs.is_empty() {
        return Err(at(
            "skeleton",
            "skeleton",
            "the skeleton has no degree of freedom".into(),
        ));
    }
    let mut obstacles = Vec::with_capacity(spec.obstacles.len());
    for (i, o) in spec.obstacles.iter().enumerate() {
        let t = tree.as_ref().ok_or_else(|| {
            at(
                "obstacles",
                "obstacles",
                "wrapping obstacles need a kinematic tree skeleton (Tree or Urdf)".into(),
            )
        })?;
        if spec.obstacles[..i].iter().any(|p| p.name == o.name) {
            return Err(at(
                "obstacles",
                &format!("\"{}\"", o.name),
                format!("the obstacle name `{}` is used twice", o.name),
            ));
        }
        obstacles.push(
            o.build(t)
                .map_err(|e| at("obstacles", &format!("\"{}\"", o.name), e.to_string()))?,
        );
    }
    if spec.muscles.is_empty() {
        return Err(at("muscles", "muscles", "a model needs at least one muscle".into()));
    }
    let mut muscles = Vec::with_capacity(spec.muscles.len());
    for (i, m) in spec.muscles.iter().enumerate() {
        let anchor = format!("\"{}\"", m.name);
        if m.name.trim().is_empty() || m.name.contains(',') || m.name.contains('.') {
            return Err(at(
                "muscles",
                "name",
                format!("muscle {i}: a name must be non-empty without `,` or `.` (it names CSV columns)"),
            ));
        }
        if spec.muscles[..i].iter().any(|o| o.name == m.name) {
            let second = text.match_indices(&anchor).nth(1).map_or(0, |(p, _)| p);
            return Err(Error::ModelSyntax {
                location: location_at(text, source, second),
                message: format!("the muscle name `{}` is used twice", m.name),
            });
        }
        let path: Box<dyn MusclePath> = match &m.path {
            PathSpec::ConstantMomentArms {
                length_at_zero,
                moment_arms,
            } => {
                let mut arms = Vec::new();
                for (dof, r) in moment_arms {
                    let k = dofs.iter().position(|d| d == dof).ok_or_else(|| {
                        at(
                            &anchor,
                            &format!("\"{dof}\""),
                            format!(
                                "muscle `{}` has a moment arm about `{dof}`, which is not a DOF of the skeleton \
                                 (DOFs: {})",
                                m.name,
                                dofs.join(", ")
                            ),
                        )
                    })?;
                    arms.push((k, r.0));
                }
                if arms.iter().all(|a| a.1 == 0.0) {
                    return Err(at(&anchor, "moment_arms", format!("muscle `{}` spans no DOF", m.name)));
                }
                Box::new(ConstantMomentArms::new(length_at_zero.0, &arms))
            }
            PathSpec::ViaPoints { .. } | PathSpec::Wrapped { .. } | PathSpec::GeometryPath { .. } => {
                let t = tree.as_ref().ok_or_else(|| {
                    at(
                        &anchor,
                        "path",
                        format!(
                            "muscle `{}`: a path through points in bodies needs a Tree or Urdf skeleton",
                            m.name
                        ),
                    )
                })?;
                let geometric = m.path.geometric().expect("a path through points (matched above)");
                geometric
                    .build(t, &obstacles)
                    .map_err(|e| at(&anchor, "path", format!("muscle `{}`: {e}", m.name)))?
            }
        };
        let dynamics = compile_dynamics(&m.dynamics, &m.name, registry, &|needle: &str, message: String| {
            at(&anchor, needle, message)
        })?;
        muscles.push(Muscle {
            name: m.name.clone(),
            path,
            dynamics,
            pcsa: m.pcsa.map(|v| v.0),
            volume: m.volume.map(|v| v.0),
        });
    }
    check_criterion(&spec.criterion, &muscles).map_err(|e| at("criterion", "criterion", e.to_string()))?;
    let names: Vec<String> = muscles.iter().map(|m| m.name.clone()).collect();
    let criterion = spec
        .criterion
        .build(&names, &dofs)
        .map_err(|e| at("criterion", "criterion", e.to_string()))?;
    let constraints = super::constraints::compile(&spec.constraints, tree.as_ref(), text, source)?;
    let skeleton: Box<dyn Skeleton> = match (tree, single) {
        (Some(t), _) => Box::new(t),
        (_, Some(j)) => Box::new(j),
        _ => unreachable!("one skeleton is always built"),
    };
    Ok(Model {
        name: spec.name,
        description: spec.description,
        source: source.to_path_buf(),
        skeleton,
        muscles,
        criterion,
        criterion_spec: spec.criterion,
        constraints,
    })
}

/// Checks what a criterion needs from the muscles (a PCSA for stress, ...).
pub(crate) fn check_criterion(spec: &CriterionSpec, muscles: &[Muscle]) -> Result<()> {
    for (field, part) in spec.needs() {
        let missing = muscles.iter().find(|m| match field {
            "pcsa" => m.pcsa.is_none(),
            _ => m.volume.is_none(),
        });
        if let Some(m) = missing {
            let unit = if field == "pcsa" { "m^2" } else { "m^3" };
            return Err(Error::invalid(format!(
                "criterion {part} needs a `{field}` ({unit}) for every muscle; `{}` has none",
                m.name
            )));
        }
    }
    Ok(())
}
