//! A tension-only ligament between two points of two bodies: its tension is an unknown
//! lambda >= 0, or a known passive force from its length.

use super::{unit_or_zero, ActionDecl, ActionKind, ActionSample, ConstraintElement};
use crate::geometry::PathPoint;
use crate::skeleton::{KinematicTree, SkeletonData};
use crate::{Error, Result};

/// How a ligament's tension is found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Tension {
    /// An unknown tension lambda >= 0 (N) with the cost `weight lambda^2` (criterion units /
    /// N^2): the ligament takes load only where that helps, and only in tension.
    Unknown {
        /// Weight of the squared tension (criterion units / N^2), >= 0.
        weight: f64,
    },
    /// A known passive tension `stiffness (l - slack_length)` where the length l exceeds the
    /// slack length, else zero; a generalised force moved to the right-hand side.
    Passive {
        /// Length (m) below which the ligament is slack, > 0.
        slack_length: f64,
        /// Stiffness (N/m), >= 0.
        stiffness: f64,
    },
}

/// A straight ligament from a point of one body to a point of another: a tension pulls each
/// point towards the other (like a one-segment muscle path).
#[derive(Debug, Clone)]
pub struct Ligament {
    name: String,
    actions: [ActionDecl; 1],
    from: PathPoint,
    to: PathPoint,
    tension: Tension,
}

impl Ligament {
    /// The ligament `name` between `from` and `to` (in different bodies).
    pub fn new(
        tree: &KinematicTree,
        name: impl Into<String>,
        from: PathPoint,
        to: PathPoint,
        tension: Tension,
    ) -> Result<Self> {
        let name = name.into();
        let kind = match tension {
            Tension::Unknown { weight } => {
                if !(weight.is_finite() && weight >= 0.0) {
                    return Err(Error::invalid(format!(
                        "ligament `{name}`: the weight must be finite and >= 0, got {weight}"
                    )));
                }
                ActionKind::Unknown {
                    lower: true,
                    upper: false,
                }
            }
            Tension::Passive {
                slack_length,
                stiffness,
            } => {
                if !(slack_length.is_finite() && slack_length > 0.0 && stiffness.is_finite() && stiffness >= 0.0) {
                    return Err(Error::invalid(format!(
                        "ligament `{name}`: the slack length must be > 0 (m) and the stiffness >= 0 (N/m), \
                         got {slack_length} and {stiffness}"
                    )));
                }
                ActionKind::Known
            }
        };
        let decl = ActionDecl::new(tree, "tension", [from.body, to.body], kind)?;
        Ok(Self {
            name,
            actions: [decl],
            from,
            to,
            tension,
        })
    }

    /// The length (m) at the pose held in `data`.
    pub fn length(&self, data: &SkeletonData) -> f64 {
        (self.to.world(data) - self.from.world(data)).norm()
    }
}

impl ConstraintElement for Ligament {
    fn name(&self) -> &str {
        &self.name
    }

    fn actions(&self) -> &[ActionDecl] {
        &self.actions
    }

    fn fill_actions(&self, data: &SkeletonData, out: &mut [ActionSample]) {
        let (a, b) = (self.from.world(data), self.to.world(data));
        let length = (b - a).norm();
        let (hessian, value) = match self.tension {
            Tension::Unknown { weight } => (2.0 * weight, 0.0),
            Tension::Passive {
                slack_length,
                stiffness,
            } => (0.0, stiffness * (length - slack_length).max(0.0)),
        };
        out[0] = ActionSample {
            points: [a, b],
            direction: unit_or_zero(b - a),
            lower: 0.0,
            upper: f64::INFINITY,
            hessian,
            gradient: 0.0,
            value,
        };
    }

    fn length(&self, data: &SkeletonData, action: usize) -> Option<f64> {
        // the tension pulls `from` along d = (to - from) / l: C_k = -d . (dp_to/dq_k -
        // dp_from/dq_k) = -dl/dq_k
        (action == 0).then(|| Ligament::length(self, data))
    }
}
