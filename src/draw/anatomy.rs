//! What a drawing needs beyond the [`Model`]: the kinematic tree itself (parents, joints,
//! centres of mass) and the wrap obstacles with the muscles' references to them.
//!
//! A `Model` keeps its skeleton and paths behind traits, which answer poses and polylines but
//! not the tree's structure; so the drawing reads the model file's spec once more and builds
//! the tree and the obstacles from it (the same builders the model uses, checked to agree).

use std::path::Path;

use crate::geometry::wrap::WrapObstacle;
use crate::model::spec::{ModelSpec, PathSpec, SkeletonSpec};
use crate::model::HAPPEE1994_ARM;
use crate::skeleton::KinematicTree;
use crate::{Error, Model, Result};

/// A model with what its drawing needs.
#[derive(Debug)]
pub struct DrawModel {
    /// The validated model (skeleton, muscle paths).
    pub model: Model,
    /// The kinematic tree, when the skeleton is one (`None` for a `SingleJoint`).
    pub tree: Option<KinematicTree>,
    /// The model's wrap obstacles.
    pub obstacles: Vec<WrapObstacle>,
    /// Per muscle, per wrap of its path (the index of `PolylineKind::WrapEntry`), the index
    /// of the obstacle in `obstacles`.
    pub wraps: Vec<Vec<usize>>,
}

impl DrawModel {
    /// A bundled model by name (`happee1994_arm`), or a model file (RON or `.osim`).
    pub fn load(name_or_path: &str) -> Result<Self> {
        Self::load_with(name_or_path, &crate::osim::ImportOptions::default())
    }

    /// [`DrawModel::load`], with the options for an `.osim` file.
    pub fn load_with(name_or_path: &str, options: &crate::osim::ImportOptions) -> Result<Self> {
        match name_or_path {
            "happee1994_arm" | "bundled" => Self::from_ron(HAPPEE1994_ARM, "<bundled happee1994_arm.ron>"),
            path if path.to_ascii_lowercase().ends_with(".osim") => {
                let import = crate::osim::import_file(path, options)?;
                let model = Model::from_spec(import.spec.clone(), path)?;
                Self::from_parts(model, import.spec, Path::new(path))
            }
            path => {
                let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
                Self::from_ron(&text, path)
            }
        }
    }

    /// Parses and validates RON model text; `source` names it in messages and locates a URDF
    /// file relative to it.
    pub fn from_ron(text: &str, source: impl AsRef<Path>) -> Result<Self> {
        let source = source.as_ref();
        let model = Model::from_ron(text, source)?;
        let options =
            ron::Options::default().with_default_extension(ron::extensions::Extensions::UNWRAP_VARIANT_NEWTYPES);
        // the model parsed, so its spec does
        let spec: ModelSpec = options
            .from_str(text)
            .map_err(|e| Error::invalid(format!("{}: {e}", source.display())))?;
        Self::from_parts(model, spec, source)
    }

    /// The drawing of `model`, whose spec is `spec`.
    fn from_parts(model: Model, spec: ModelSpec, source: &Path) -> Result<Self> {
        let tree = match &spec.skeleton {
            SkeletonSpec::SingleJoint { .. } => None,
            SkeletonSpec::Tree(t) => Some(t.build()?),
            SkeletonSpec::Urdf { file, .. } => {
                let base = source.parent().unwrap_or(Path::new("."));
                Some(KinematicTree::from_urdf_file(base.join(file))?)
            }
        };
        if let Some(t) = &tree {
            use crate::skeleton::Skeleton;
            if t.body_names() != model.skeleton.body_names() || t.dof_names() != model.dof_names() {
                return Err(Error::invalid(format!(
                    "{}: the drawing's tree does not match the model's skeleton",
                    source.display()
                )));
            }
        }
        let mut obstacles = Vec::with_capacity(spec.obstacles.len());
        if let Some(t) = &tree {
            for o in &spec.obstacles {
                obstacles.push(o.build(t)?);
            }
        }
        let wraps = spec
            .muscles
            .iter()
            .map(|m| match &m.path {
                PathSpec::Wrapped { wraps, .. } | PathSpec::GeometryPath { wraps, .. } => wraps
                    .iter()
                    .map(|w| {
                        obstacles
                            .iter()
                            .position(|o| o.name == w.obstacle)
                            .unwrap_or(usize::MAX)
                    })
                    .collect(),
                _ => Vec::new(),
            })
            .collect();
        Ok(Self {
            model,
            tree,
            obstacles,
            wraps,
        })
    }

    /// The unit of DOF `k`'s coordinate: `m` for a prismatic joint, else `rad`.
    pub fn dof_unit(&self, k: usize) -> &'static str {
        let prismatic = self.tree.as_ref().is_some_and(|t| {
            let joint = t.joint_of_body(t.dof_body(k));
            joint.is_some_and(|j| matches!(j.kind, crate::skeleton::JointKind::Prismatic { .. }))
        });
        if prismatic {
            "m"
        } else {
            "rad"
        }
    }

    /// The obstacle of wrap `wrap` of muscle `muscle`, if known.
    pub fn wrap_obstacle(&self, muscle: usize, wrap: usize) -> Option<&WrapObstacle> {
        let index = *self.wraps.get(muscle)?.get(wrap)?;
        self.obstacles.get(index)
    }
}
