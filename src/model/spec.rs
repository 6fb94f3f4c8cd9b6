//! The RON model format, as serde types: what a model file may say.
//!
//! Every struct rejects unknown fields, so a misspelled field is an error at its own line and
//! column. Field meanings, units and defaults are documented in docs/model-format.md.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::checked::{Finite, Fraction, NonNegative, Positive};
use crate::criterion::CriterionSpec;
use crate::geometry::{ObstacleSpec, PathWrapSpec, PointSpec};
use crate::skeleton::TreeSpec;

pub use super::opensim_spec::{
    ActivationSpec, Happee1994ActivationSpec, SchutteSpec, ThelenDeprecatedSpec, ThelenSpec,
};

/// A whole model file.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ModelSpec {
    /// Name of the model.
    pub name: String,
    /// One line on what the model is and where its numbers come from.
    #[serde(default)]
    pub description: String,
    /// The skeleton.
    pub skeleton: SkeletonSpec,
    /// Wrapping obstacles fixed in the skeleton's bodies, named by the muscle paths.
    #[serde(default)]
    pub obstacles: Vec<ObstacleSpec>,
    /// The muscles.
    pub muscles: Vec<MuscleSpec>,
    /// The load-sharing criterion (default: `power(p: 2.0)`, the paper's sum of squared forces).
    #[serde(default)]
    pub criterion: CriterionSpec,
    /// Constraint elements of the load sharing (docs/constraints.md); default none.
    #[serde(default)]
    pub constraints: Vec<crate::constraint::ConstraintSpec>,
}

/// The skeleton of a model.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub enum SkeletonSpec {
    /// One rotational DOF with `J theta'' = -B theta' + T` (the paper's arm).
    SingleJoint {
        /// Name of the DOF.
        dof: String,
        /// Inertia J about the joint (kg m^2).
        inertia: Positive,
        /// Viscous damping B (N m s/rad).
        #[serde(default = "zero")]
        damping: NonNegative,
    },
    /// A kinematic tree written in the model file.
    Tree(TreeSpec),
    /// A kinematic tree read from a URDF file (links are the bodies, joints the DOFs).
    Urdf {
        /// The URDF file, relative to the model file.
        file: String,
        /// Gravity in the world frame (m/s^2); default (0, 0, -9.80665), URDF's z up.
        #[serde(default)]
        gravity: Option<[f64; 3]>,
    },
}

/// One muscle: its path and its dynamics.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct MuscleSpec {
    /// Name, unique in the model (columns of the data files are named after it).
    pub name: String,
    /// The musculotendon path.
    pub path: PathSpec,
    /// The muscle's dynamics.
    pub dynamics: DynamicsSpec,
    /// Physiological cross-sectional area (m^2), for stress-based criteria and weights.
    #[serde(default)]
    pub pcsa: Option<Positive>,
    /// Muscle volume (m^3), for volume-based weights.
    #[serde(default)]
    pub volume: Option<Positive>,
}

/// The path of a muscle.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub enum PathSpec {
    /// Constant moment arms: `l_m = length_at_zero - sum_k r_k q_k`.
    ConstantMomentArms {
        /// Musculotendon length at q = 0 (m).
        length_at_zero: Positive,
        /// Moment arm r_k (m) per DOF name; positive when the muscle shortens as q_k grows.
        moment_arms: BTreeMap<String, Finite>,
    },
    /// Straight segments through points fixed in bodies (origin, via points, insertion).
    ViaPoints {
        /// The points, origin first.
        points: Vec<PointSpec>,
    },
    /// Via points with wrapping obstacles over ranges of segments.
    Wrapped {
        /// The points, origin first.
        points: Vec<PointSpec>,
        /// The obstacles (by name, from the model's `obstacles`), in order of priority.
        wraps: Vec<PathWrapSpec>,
    },
    /// OpenSim's GeometryPath: via points with PathWraps applied in order by OpenSim's own
    /// wrap algorithms (for models imported from OpenSim; docs/skeleton-and-paths.md).
    GeometryPath {
        /// The points, origin first.
        points: Vec<PointSpec>,
        /// The PathWraps (obstacles by name, from the model's `obstacles`), in OpenSim's order.
        wraps: Vec<PathWrapSpec>,
    },
}

impl PathSpec {
    /// The path as the geometry's own spec, to build on a tree; `None` for constant moment
    /// arms (no points in bodies).
    pub fn geometric(&self) -> Option<crate::geometry::PathSpec> {
        use crate::geometry::PathSpec as Geometric;
        match self {
            PathSpec::ConstantMomentArms { .. } => None,
            PathSpec::ViaPoints { points } => Some(Geometric::ViaPoints { points: points.clone() }),
            PathSpec::Wrapped { points, wraps } => Some(Geometric::Wrapped {
                points: points.clone(),
                wraps: wraps.clone(),
            }),
            PathSpec::GeometryPath { points, wraps } => Some(Geometric::GeometryPath {
                points: points.clone(),
                wraps: wraps.clone(),
            }),
        }
    }
}

/// The dynamics of a muscle.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub enum DynamicsSpec {
    /// The Winters-Stark muscle of Happee (1994): excitation, active state, CE + SE (+ PE).
    WintersStark(WintersStarkSpec),
    /// OpenSim's `Thelen2003Muscle`, its properties by OpenSim's names (docs/muscles.md).
    Thelen2003(ThelenSpec),
    /// OpenSim's `Thelen2003Muscle_Deprecated`, with that class's own defaults.
    Thelen2003Deprecated(ThelenDeprecatedSpec),
    /// OpenSim's `Schutte1993Muscle_Deprecated` (the muscle of DAS3).
    Schutte1993(SchutteSpec),
    /// A muscle kind registered by the program that loads the model
    /// ([`crate::model::MuscleRegistry`]), with its own parameters.
    Custom {
        /// The registered name of the kind.
        kind: String,
        /// The kind's parameters, as RON (a struct, usually); given to the kind's builder.
        #[serde(default = "no_parameters")]
        parameters: ron::Value,
    },
}

/// Parameters of the Winters-Stark muscle (defaults: Happee 1994, Table 2).
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct WintersStarkSpec {
    /// Maximal isometric force Fmax (N).
    pub fmax: Positive,
    /// Minimal (resting) active state A_min (-), default 0.005.
    #[serde(default = "default_minimal_active_state")]
    pub minimal_active_state: Fraction,
    /// Neural-excitation time constant T_ne (s), default 0.040.
    #[serde(default = "default_excitation_time")]
    pub excitation_time: Positive,
    /// Active-state rise time constant T_act (s), default 0.010.
    #[serde(default = "default_activation_time")]
    pub activation_time: Positive,
    /// Active-state decay time constant T_deact (s), default 0.050.
    #[serde(default = "default_deactivation_time")]
    pub deactivation_time: Positive,
    /// CE force-velocity relation.
    pub force_velocity: ForceVelocitySpec,
    /// CE active force-length relation, default none (f_l = 1, as in the paper).
    #[serde(default)]
    pub force_length: Option<ForceLengthSpec>,
    /// Series elastic element.
    pub series_elastic: SeriesElasticSpec,
    /// Parallel elastic element, default none (F_pe = 0).
    #[serde(default)]
    pub parallel_elastic: Option<ParallelElasticSpec>,
    /// The discrete analogue the inverse inverts: `paper` (default, Table 1), `switching`
    /// (through the E = A switch) or `path` (the CE/SE stage along A's path).
    #[serde(default)]
    pub discrete: crate::muscle::DiscreteAnalogue,
}

/// A CE force-velocity relation.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub enum ForceVelocitySpec {
    /// `v = P4 (tan(F_r / P2 - P1) - P3)`, the paper's smooth curve.
    Tangent {
        /// Maximal shortening velocity MV_max (m/s).
        max_shortening_velocity: Positive,
        /// Shape P1 (rad), default 0.54.
        #[serde(default = "default_p1")]
        p1: Positive,
        /// Shape P2 (-), default 1.38.
        #[serde(default = "default_p2")]
        p2: Positive,
    },
}

/// An active force-length relation of the CE.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub enum ForceLengthSpec {
    /// `f_l = max(exp(-((l_ce / l_opt - 1) / width)^2), floor)`.
    Gaussian {
        /// Optimal CE length l_opt (m).
        optimal_length: Positive,
        /// Width relative to l_opt (-), default 0.67 (Thelen 2003's gamma = 0.45).
        #[serde(default = "default_fl_width")]
        width: Positive,
        /// Smallest factor (-), default 0.01, in (0, 1).
        #[serde(default = "default_fl_floor")]
        floor: Fraction,
    },
}

/// A series elastic element.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub enum SeriesElasticSpec {
    /// `F = Fmax (exp(sh l / l_max) - 1) / (exp(sh) - 1)`.
    Exponential {
        /// Stretch at Fmax, SE_max (m).
        stretch_at_fmax: Positive,
        /// Shape SE_sh (-), default 3.
        #[serde(default = "default_se_shape")]
        shape: Positive,
    },
}

/// A parallel elastic element.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub enum ParallelElasticSpec {
    /// Slack below `slack_length`, Fmax of the muscle at `slack_length + stretch_at_fmax`.
    Exponential {
        /// CE length where the PE starts to carry force (m).
        slack_length: Positive,
        /// Stretch beyond slack at which it carries Fmax (m).
        stretch_at_fmax: Positive,
        /// Shape (-), default 4.
        #[serde(default = "default_pe_shape")]
        shape: Positive,
    },
}

fn no_parameters() -> ron::Value {
    ron::Value::Unit
}
fn zero() -> NonNegative {
    NonNegative(0.0)
}
fn default_minimal_active_state() -> Fraction {
    Fraction(0.005)
}
fn default_excitation_time() -> Positive {
    Positive(0.040)
}
fn default_activation_time() -> Positive {
    Positive(0.010)
}
fn default_deactivation_time() -> Positive {
    Positive(0.050)
}
fn default_p1() -> Positive {
    Positive(0.54)
}
fn default_p2() -> Positive {
    Positive(1.38)
}
fn default_se_shape() -> Positive {
    Positive(3.0)
}
fn default_fl_width() -> Positive {
    Positive(0.67)
}
fn default_fl_floor() -> Fraction {
    Fraction(0.01)
}
fn default_pe_shape() -> Positive {
    Positive(4.0)
}
