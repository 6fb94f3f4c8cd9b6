//! The model: skeleton, muscles and criterion, loaded from a RON file and validated once.
//!
//! A [`Model`] is immutable and `Send + Sync`: share it by reference between solves and
//! threads; every solve carries its own state (MuJoCo's mjModel / mjData split).

mod checked;
mod compile;
mod constraints;
mod dynamics;
mod locate;
mod opensim_muscles;
mod opensim_spec;
mod registry;
pub mod spec;

use std::path::{Path, PathBuf};

use crate::criterion::{Criterion, MuscleTerms};
use crate::geometry::MusclePath;
use crate::muscle::MuscleDynamics;
use crate::skeleton::Skeleton;
use crate::{Error, Location, Result};

pub use checked::{Finite, Fraction, NonNegative, Positive};
pub use registry::MuscleRegistry;
pub use spec::ModelSpec;

/// True for a file named `*.osim` (any case).
fn is_osim(path: &Path) -> bool {
    path.extension().is_some_and(|e| e.eq_ignore_ascii_case("osim"))
}

/// The paper's two-muscle arm (Happee 1994, Table 2), embedded in the crate.
pub const HAPPEE1994_ARM: &str = include_str!("../../models/happee1994_arm.ron");

/// One muscle of a model: its name, path and dynamics.
#[derive(Debug)]
pub struct Muscle {
    /// Name, unique in the model.
    pub name: String,
    /// The musculotendon path.
    pub path: Box<dyn MusclePath>,
    /// The dynamics.
    pub dynamics: Box<dyn MuscleDynamics>,
    /// Physiological cross-sectional area (m^2), if given.
    pub pcsa: Option<f64>,
    /// Volume (m^3), if given.
    pub volume: Option<f64>,
}

/// A validated musculoskeletal model.
#[derive(Debug)]
pub struct Model {
    /// Name of the model.
    pub name: String,
    /// Description from the file.
    pub description: String,
    /// Where it was read from (or a label for an embedded model).
    pub source: PathBuf,
    /// The skeleton.
    pub skeleton: Box<dyn Skeleton>,
    /// The muscles.
    pub muscles: Vec<Muscle>,
    /// The load-sharing criterion.
    pub criterion: Box<dyn Criterion>,
    /// The criterion as written (to rebuild it, e.g. with other weights).
    pub criterion_spec: crate::criterion::CriterionSpec,
    /// Constraint elements of the load sharing (contacts, ligaments, joint-reaction cones).
    pub constraints: Vec<Box<dyn crate::constraint::ConstraintElement>>,
}

impl Model {
    /// Reads and validates a model file: RON, or an OpenSim model (`.osim`, read by
    /// [`crate::osim`], an error if it holds parts the importer does not support).
    pub fn from_file(path: impl AsRef<Path>) -> Result<Self> {
        Self::from_file_with(path, &MuscleRegistry::new())
    }

    /// Reads and validates a model file (RON or `.osim`) whose `Custom` muscles name kinds of
    /// `registry`.
    pub fn from_file_with(path: impl AsRef<Path>, registry: &MuscleRegistry) -> Result<Self> {
        let path = path.as_ref();
        if is_osim(path) {
            return Self::from_osim(path, &crate::osim::ImportOptions::default());
        }
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        Self::from_ron_with(&text, path, registry)
    }

    /// Reads an OpenSim model (`.osim`) and validates it (docs/opensim.md).
    pub fn from_osim(path: impl AsRef<Path>, options: &crate::osim::ImportOptions) -> Result<Self> {
        let path = path.as_ref();
        let import = crate::osim::import_file(path, options)?;
        Self::from_spec(import.spec, path)
    }

    /// Parses and validates RON text; `source` names it in messages.
    pub fn from_ron(text: &str, source: impl AsRef<Path>) -> Result<Self> {
        Self::from_ron_with(text, source, &MuscleRegistry::new())
    }

    /// Parses and validates RON text whose `Custom` muscles name kinds of `registry`.
    pub fn from_ron_with(text: &str, source: impl AsRef<Path>, registry: &MuscleRegistry) -> Result<Self> {
        let source = source.as_ref();
        compile::compile(parse_spec(text, source)?, text, source, registry)
    }

    /// A bundled model by name or a model file (as [`Self::load`]), every Winters-Stark muscle
    /// and every Schutte1993 muscle with the paper's stages (`activation: Happee1994(..)`) with
    /// the discrete analogue `discrete` whatever the file says (the command line's
    /// `--discrete`). A model with no such muscle is an error:
    /// the choice would change nothing.
    pub fn load_with_discrete(name_or_path: &str, discrete: crate::muscle::DiscreteAnalogue) -> Result<Self> {
        Self::load_with_discrete_and(name_or_path, discrete, &crate::osim::ImportOptions::default())
    }

    /// [`Model::load_with_discrete`], with the options for an `.osim` file.
    pub fn load_with_discrete_and(
        name_or_path: &str,
        discrete: crate::muscle::DiscreteAnalogue,
        options: &crate::osim::ImportOptions,
    ) -> Result<Self> {
        let (text, source) = match name_or_path {
            "happee1994_arm" | "bundled" => (
                HAPPEE1994_ARM.to_string(),
                PathBuf::from("<bundled happee1994_arm.ron>"),
            ),
            path => (
                std::fs::read_to_string(path).map_err(|e| Error::io(Path::new(path), e))?,
                PathBuf::from(path),
            ),
        };
        let mut spec = if is_osim(&source) {
            crate::osim::import_str(&text, &source, options)?.spec
        } else {
            parse_spec(&text, &source)?
        };
        let mut set = 0;
        for muscle in &mut spec.muscles {
            match &mut muscle.dynamics {
                spec::DynamicsSpec::WintersStark(ws) => ws.discrete = discrete,
                spec::DynamicsSpec::Schutte1993(spec::SchutteSpec {
                    activation: spec::ActivationSpec::Happee1994(h),
                    ..
                }) => h.discrete = discrete,
                _ => continue,
            }
            set += 1;
        }
        if set == 0 {
            return Err(Error::invalid(format!(
                "{}: no muscle has the paper's excitation and active-state stages (a Winters-Stark \
                 muscle, or an OpenSim one with `activation: Happee1994(..)`), so there is no discrete \
                 analogue `{}` to choose",
                source.display(),
                discrete.name()
            )));
        }
        // the RON text locates compile errors; an import's spec has no RON text
        let located = if is_osim(&source) { "" } else { text.as_str() };
        compile::compile(spec, located, &source, &MuscleRegistry::new())
    }

    /// Validates a model built in code (or generated): `source` names it in messages and is
    /// where relative files (a URDF) are found from. Errors carry no line and column (line 0).
    pub fn from_spec(spec: ModelSpec, source: impl AsRef<Path>) -> Result<Self> {
        compile::compile(spec, "", source.as_ref(), &MuscleRegistry::new())
    }

    /// The bundled two-muscle arm of the paper.
    pub fn happee1994_arm() -> Self {
        Self::from_ron(HAPPEE1994_ARM, "<bundled happee1994_arm.ron>").expect("the bundled model is valid")
    }

    /// A bundled model by name (`happee1994_arm`), or a model file (RON or `.osim`).
    pub fn load(name_or_path: &str) -> Result<Self> {
        Self::load_with(name_or_path, &crate::osim::ImportOptions::default())
    }

    /// [`Model::load`], with the options for an `.osim` file.
    pub fn load_with(name_or_path: &str, options: &crate::osim::ImportOptions) -> Result<Self> {
        match name_or_path {
            "happee1994_arm" | "bundled" => Ok(Self::happee1994_arm()),
            path if is_osim(Path::new(path)) => Self::from_osim(path, options),
            path => Self::from_file(path),
        }
    }

    /// Names of the DOFs.
    pub fn dof_names(&self) -> &[String] {
        self.skeleton.dof_names()
    }

    /// True when DOF `k` is an angle (rad), false for a translation (m); see
    /// [`Skeleton::dof_is_angle`]. Readers of files in degrees convert only the angles.
    pub fn dof_is_angle(&self, k: usize) -> bool {
        self.skeleton.dof_is_angle(k)
    }

    /// Per DOF, in the model's order, whether it is an angle ([`Model::dof_is_angle`]).
    pub fn angular_dofs(&self) -> Vec<bool> {
        (0..self.dof_names().len()).map(|k| self.dof_is_angle(k)).collect()
    }

    /// Names of the muscles.
    pub fn muscle_names(&self) -> Vec<String> {
        self.muscles.iter().map(|m| m.name.clone()).collect()
    }

    /// Index of the muscle `name`.
    pub fn muscle_index(&self, name: &str) -> Option<usize> {
        self.muscles.iter().position(|m| m.name == name)
    }

    /// Replaces the criterion (e.g. from the command line's `--criterion`).
    pub fn with_criterion(mut self, spec: crate::criterion::CriterionSpec) -> Result<Self> {
        compile::check_criterion(&spec, &self.muscles)?;
        self.criterion = spec.build(&self.muscle_names(), self.dof_names())?;
        self.criterion_spec = spec;
        Ok(self)
    }

    /// What the criterion may know of muscle i with bounds `lower`, `upper` (N).
    pub fn criterion_terms(&self, i: usize, lower: f64, upper: f64) -> MuscleTerms {
        let m = &self.muscles[i];
        MuscleTerms::stationary(m.dynamics.max_isometric_force(), m.pcsa, m.volume, lower, upper)
    }
}

impl ModelSpec {
    /// The spec of a model file's text (RON), not yet compiled: to change it (filter muscles,
    /// add constraints) before [`Model::from_spec`]. Syntax errors are located in `source`.
    pub fn from_ron(text: &str, source: &Path) -> Result<ModelSpec> {
        parse_spec(text, source)
    }
}

/// The spec of a model file's text, with ron's errors located in `source`.
fn parse_spec(text: &str, source: &Path) -> Result<ModelSpec> {
    let options = ron::Options::default().with_default_extension(ron::extensions::Extensions::UNWRAP_VARIANT_NEWTYPES);
    options.from_str(text).map_err(|e| Error::ModelSyntax {
        location: Location::new(source, e.span.start.line, e.span.start.col),
        message: syntax_message(&e.code),
    })
}

/// ron's message, phrased for a biomechanist where it is terse.
fn syntax_message(code: &ron::Error) -> String {
    match code {
        ron::Error::NoSuchStructField { expected, found, outer } => format!(
            "unknown field `{found}`{}; expected one of: {}",
            outer.as_ref().map(|o| format!(" in `{o}`")).unwrap_or_default(),
            expected.join(", ")
        ),
        ron::Error::MissingStructField { field, outer } => format!(
            "missing field `{field}`{}",
            outer.as_ref().map(|o| format!(" in `{o}`")).unwrap_or_default()
        ),
        other => other.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bundled_arm_has_the_papers_parameters() {
        let m = Model::happee1994_arm();
        assert_eq!(m.dof_names(), ["shoulder"]);
        assert_eq!(m.muscle_names(), ["anteflexor", "retroflexor"]);
        let data = m.skeleton.new_data();
        let mut r = [0.0];
        m.muscles[0].path.evaluate(&[0.0], &data, &mut r);
        assert_eq!(r[0], 0.04);
        m.muscles[1].path.evaluate(&[0.0], &data, &mut r);
        assert_eq!(r[0], -0.04);
        assert_eq!(m.muscles[0].dynamics.max_isometric_force(), 2500.0);
    }

    /// `discrete: switching` (or `path`) in the file and `load_with_discrete` give the same model,
    /// which solves differently from the paper's analogue; an unknown name is a located error.
    #[test]
    fn the_discrete_analogue_is_read_from_the_file_or_set_on_loading() {
        use crate::inverse::{solve, InverseOptions};
        use crate::muscle::DiscreteAnalogue;
        let paper = Model::happee1994_arm();
        for analogue in [DiscreteAnalogue::Switching, DiscreteAnalogue::Path] {
            let text = HAPPEE1994_ARM.replace(
                "fmax: 2500.0,",
                &format!("fmax: 2500.0, discrete: {},", analogue.name()),
            );
            let from_file = Model::from_ron(&text, "analogue.ron").unwrap();
            let set = Model::load_with_discrete("happee1994_arm", analogue).unwrap();
            let sim = crate::forward::simulate(
                &paper,
                &crate::forward::Inputs {
                    muscle_names: paper.muscle_names(),
                    time: vec![0.0, 0.05, 0.06, 0.1, 0.11, 0.3],
                    values: vec![0.0, 0.0, 0.0, 0.0, 0.6, 0.0, 0.0, 0.5, 0.0, 0.0, 0.0, 0.0],
                },
                &crate::forward::SimulationOptions::new(1, 0.002, 0.3),
            )
            .unwrap();
            let [a, b, c] =
                [&from_file, &set, &paper].map(|m| solve(m, &sim.motion, &InverseOptions::default()).unwrap());
            let same = |x: &[f64], y: &[f64]| x.iter().zip(y).all(|(p, q)| p == q || (p.is_nan() && q.is_nan()));
            assert!(same(&a.input, &b.input));
            assert!(
                !same(&a.input, &c.input),
                "the {} analogue gave the paper's inputs",
                analogue.name()
            );
        }
        let wrong = HAPPEE1994_ARM.replace("fmax: 2500.0,", "fmax: 2500.0, discrete: held,");
        let err = Model::from_ron(&wrong, "wrong.ron").unwrap_err().to_string();
        assert!(err.contains("wrong.ron:") && err.contains("held"), "{err}");
        // OpenSim's arm26 (Thelen muscles, one activation state each): nothing to choose
        let err = Model::load_with_discrete("tests/data/opensim/arm26.osim", DiscreteAnalogue::Switching)
            .unwrap_err()
            .to_string();
        assert!(err.contains("arm26.osim") && err.contains("`switching`"), "{err}");
    }
}
