//! The model file's `constraints: [...]`: each element built on the skeleton, with errors that
//! point into the file (the element's name, then the field at fault).

use std::path::Path;

use super::locate::location_at;
use crate::constraint::{ConstraintElement, ConstraintSpec};
use crate::skeleton::KinematicTree;
use crate::{Error, Result};

/// Builds the elements on `tree` (None: the skeleton is not a kinematic tree).
pub(crate) fn compile(
    specs: &[ConstraintSpec],
    tree: Option<&KinematicTree>,
    text: &str,
    source: &Path,
) -> Result<Vec<Box<dyn ConstraintElement>>> {
    // offsets from the `constraints` field, so that a name also used by a muscle is not found
    let start = text.find("constraints").unwrap_or(0);
    let at = |name: &str, needle: &str, message: String| {
        let anchor = text[start..].find(&format!("\"{name}\"")).map_or(start, |p| start + p);
        let offset = text[anchor..].find(needle).map_or(anchor, |p| anchor + p);
        Error::ModelSyntax {
            location: location_at(text, source, offset),
            message,
        }
    };
    let mut built = Vec::with_capacity(specs.len());
    for (i, spec) in specs.iter().enumerate() {
        let name = spec.name();
        if name.trim().is_empty() || name.contains(',') || name.contains('.') {
            return Err(at(
                name,
                "name",
                format!("constraint {i}: a name must be non-empty without `,` or `.` (it names CSV columns)"),
            ));
        }
        if specs[..i].iter().any(|s| s.name() == name) {
            let second = text[start..]
                .match_indices(&format!("\"{name}\""))
                .nth(1)
                .map_or(start, |(p, _)| start + p);
            return Err(Error::ModelSyntax {
                location: location_at(text, source, second),
                message: format!("the constraint name `{name}` is used twice"),
            });
        }
        let tree = tree.ok_or_else(|| {
            at(
                name,
                name,
                format!("constraint `{name}` needs a kinematic tree skeleton (Tree or Urdf)"),
            )
        })?;
        built.push(
            spec.build_located(tree)
                .map_err(|e| at(name, &e.needle, e.error.to_string()))?,
        );
    }
    Ok(built)
}
