//! Reading OpenSim models (`.osim`, file versions 30000 and 40000) into this crate's model
//! format.
//!
//! [`import_file`] reads an `.osim` file into a [`ModelSpec`] (the same serde data a RON model
//! file holds), which [`crate::Model::from_spec`] compiles; [`Import::to_ron`] writes it as a
//! commented RON file (`myoinverse import MODEL.osim -o MODEL.ron`). What is read
//! (docs/opensim.md):
//!
//! - bodies (mass, mass centre, inertia), the ground, gravity;
//! - `CustomJoint` (its `SpatialTransform`: `LinearFunction`, `Constant`, `SimmSpline`,
//!   `NaturalCubicSpline`), `PinJoint`, `WeldJoint`, with their parent and child frames;
//!   coordinates (default, range; a locked coordinate becomes a constant);
//! - muscles (`Thelen2003Muscle`, `Thelen2003Muscle_Deprecated`,
//!   `Schutte1993Muscle_Deprecated`) with a `GeometryPath` of `PathPoint`s and `PathWrap`s over
//!   `WrapCylinder`, `WrapSphere` and `WrapEllipsoid` objects.
//!
//! Anything else that changes the mechanics (another joint, muscle or path-point class, a
//! `WrapTorus`, a constraint) is listed by name, line and kind in one error; with
//! [`ImportOptions::skip_unsupported`] the import goes on without it, with a warning each.
//! Parts that do not change the mechanics (probes, controllers, markers, display geometry)
//! are left out with a note.
//!
//! A child body whose joint frame is offset from its own frame is re-expressed in the joint's
//! child frame (its mass centre, inertia, path points and wrap objects moved with it), since a
//! joint of the tree here moves the child body's own frame; the note names such bodies.

mod document;
mod frames;
mod functions;
mod muscles;
mod paths;
mod ron_out;
mod skeleton;

use std::fmt;
use std::path::{Path, PathBuf};

use roxmltree::Node;

use crate::model::ModelSpec;
use crate::{Error, Result};
use document::OsimDocument;

/// How to read an `.osim` file.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct ImportOptions {
    /// Go on, with a warning each, past parts this importer does not support (the default is
    /// an error that lists them all).
    pub skip_unsupported: bool,
}

/// An `.osim` file read into the model format, with what was left out.
#[derive(Debug, Clone)]
pub struct Import {
    /// The model, as a RON model file would give it.
    pub spec: ModelSpec,
    /// The `.osim` file.
    pub source: PathBuf,
    /// OpenSim's file version (30000, 40000, ...).
    pub version: u32,
    /// Unsupported parts skipped (only with [`ImportOptions::skip_unsupported`]).
    pub warnings: Vec<String>,
    /// What was left out or converted on purpose (probes, locked coordinates, re-expressed
    /// bodies, ...).
    pub notes: Vec<String>,
    /// Where each muscle came from: (muscle name, OpenSim class, line in the file).
    pub origins: Vec<(String, String, usize)>,
    /// The default pose: each coordinate's `default_value` (rad or m), by name.
    pub default_pose: Vec<(String, f64)>,
}

impl Import {
    /// The default pose in the order of `dofs` (a model's DOF names); 0 for a DOF the file
    /// gives no default.
    pub fn default_pose_of(&self, dofs: &[String]) -> Vec<f64> {
        dofs.iter()
            .map(|d| self.default_pose.iter().find(|(n, _)| n == d).map_or(0.0, |(_, v)| *v))
            .collect()
    }
}

/// A part of an `.osim` file the importer does not support.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Unsupported {
    /// The OpenSim class (`ConditionalPathPoint`, `WrapTorus`, ...).
    pub class: String,
    /// Its name attribute, or where it is.
    pub name: String,
    /// Line in the file.
    pub line: usize,
    /// What it is part of, and what skipping it does.
    pub context: String,
}

impl fmt::Display for Unsupported {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "line {}: {} '{}' ({})",
            self.line, self.class, self.name, self.context
        )
    }
}

/// Reads an `.osim` file.
pub fn import_file(path: impl AsRef<Path>, options: &ImportOptions) -> Result<Import> {
    let path = path.as_ref();
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    import_str(&text, path, options)
}

/// Reads `.osim` text; `source` names it in messages.
pub fn import_str(text: &str, source: impl AsRef<Path>, options: &ImportOptions) -> Result<Import> {
    let source = source.as_ref();
    let doc = OsimDocument::parse(text, source)?;
    let root = doc.doc.root_element();
    if !root.has_tag_name("OpenSimDocument") {
        return Err(doc.error(
            root,
            format!(
                "expected an OpenSim model (<OpenSimDocument>), found <{}>",
                root.tag_name().name()
            ),
        ));
    }
    let version = root
        .attribute("Version")
        .and_then(|v| v.trim().parse::<u32>().ok())
        .ok_or_else(|| doc.error(root, "<OpenSimDocument>: expected a Version attribute (e.g. 40000)"))?;
    if version < 20000 {
        return Err(doc.error(
            root,
            format!("OpenSim file version {version}: versions before 20000 (OpenSim 2) are not read"),
        ));
    }
    let model = doc
        .child(root, "Model")
        .ok_or_else(|| doc.error(root, "expected a <Model> element in <OpenSimDocument>"))?;
    let mut cx = Context {
        doc: &doc,
        unsupported: Vec::new(),
        notes: Vec::new(),
    };
    let skeleton = skeleton::read(&mut cx, model)?;
    let obstacles = paths::read_wrap_objects(&mut cx, model, &skeleton.frames)?;
    let (muscles, origins) = muscles::read(&mut cx, model, &skeleton.frames, &obstacles)?;
    cx.note_non_mechanical(model);
    if !cx.unsupported.is_empty() && !options.skip_unsupported {
        let list: Vec<String> = cx.unsupported.iter().map(|u| format!("  {u}")).collect();
        return Err(Error::ModelSyntax {
            location: doc.location(model),
            message: format!(
                "{} part{} of this OpenSim model {} not supported:\n{}\n(use --skip-unsupported, \
                 ImportOptions::skip_unsupported, to import the rest with a warning each)",
                cx.unsupported.len(),
                if cx.unsupported.len() == 1 { "" } else { "s" },
                if cx.unsupported.len() == 1 { "is" } else { "are" },
                list.join("\n")
            ),
        });
    }
    let name = model.attribute("name").unwrap_or("opensim_model").to_string();
    let credits = doc.text(model, "credits").unwrap_or("").to_string();
    let description = if credits.is_empty() {
        format!("imported from {} (OpenSim file version {version})", file_name(source))
    } else {
        format!(
            "imported from {} (OpenSim file version {version}); credits: {credits}",
            file_name(source)
        )
    };
    let default_pose = skeleton.defaults;
    let spec = ModelSpec {
        name,
        description,
        skeleton: crate::model::spec::SkeletonSpec::Tree(skeleton.tree),
        obstacles: obstacles.specs,
        muscles,
        criterion: muscles::opensim_criterion(),
        constraints: Vec::new(),
    };
    Ok(Import {
        spec,
        source: source.to_path_buf(),
        version,
        warnings: cx.unsupported.iter().map(|u| format!("skipped {u}")).collect(),
        notes: cx.notes,
        origins,
        default_pose,
    })
}

fn file_name(path: &Path) -> String {
    path.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| path.display().to_string())
}

/// What the readers share: the document, the unsupported parts met, the notes.
pub(crate) struct Context<'d, 'input> {
    pub(crate) doc: &'d OsimDocument<'input>,
    pub(crate) unsupported: Vec<Unsupported>,
    pub(crate) notes: Vec<String>,
}

impl Context<'_, '_> {
    /// Records an unsupported part.
    pub(crate) fn unsupported(&mut self, node: Node, context: impl Into<String>) {
        self.unsupported.push(Unsupported {
            class: node.tag_name().name().to_string(),
            name: node.attribute("name").unwrap_or("(unnamed)").to_string(),
            line: self.doc.line(node),
            context: context.into(),
        });
    }

    /// Notes the model's parts that do not change the mechanics, left out, and lists the
    /// mechanical sets this importer does not read.
    fn note_non_mechanical(&mut self, model: Node) {
        for (set, what) in [
            ("ProbeSet", "probes"),
            ("ControllerSet", "controllers"),
            ("MarkerSet", "markers"),
            ("ContactGeometrySet", "contact geometry"),
            ("ComponentSet", "components"),
        ] {
            if let Some(s) = self.doc.child(model, set) {
                let items = self.doc.objects(s);
                if !items.is_empty() {
                    let names: Vec<String> = items
                        .iter()
                        .map(|n| format!("{} '{}'", n.tag_name().name(), document::name_of(*n)))
                        .collect();
                    self.notes.push(format!(
                        "left out {what} (no effect on the mechanics): {}",
                        names.join(", ")
                    ));
                }
            }
        }
        if let Some(s) = self.doc.child(model, "ConstraintSet") {
            for c in self.doc.objects(s) {
                if c.has_tag_name("groups") {
                    continue;
                }
                self.unsupported(
                    c,
                    "a kinematic constraint: skipping it leaves the coordinates it couples free",
                );
            }
        }
    }
}

#[cfg(test)]
mod tests;
