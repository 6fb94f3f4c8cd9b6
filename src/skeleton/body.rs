//! A rigid body of a kinematic tree: a bone (or a segment) with its inertial properties.

use nalgebra::{Matrix3, Vector3};

use super::spatial::SpatialInertia;
use crate::{Error, Result};

/// A rigid body: name, mass (kg), centre of mass (m, body frame) and inertia tensor about the
/// centre of mass (kg m^2, body frame axes).
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    /// Name (a URDF link name); muscle paths attach to bodies by this name.
    pub name: String,
    /// Mass (kg), >= 0.
    pub mass: f64,
    /// Centre of mass in the body frame (m).
    pub com: Vector3<f64>,
    /// Inertia tensor about the centre of mass, in body frame axes (kg m^2), symmetric.
    pub inertia: Matrix3<f64>,
    /// Accept an inertia whose principal moments break the triangle inequality, as given (an
    /// imported model that its own tool accepts; default false).
    pub inertia_as_given: bool,
}

impl Body {
    /// A body with mass (kg), centre of mass (m) and inertia about the centre of mass (kg m^2).
    pub fn new(name: impl Into<String>, mass: f64, com: Vector3<f64>, inertia: Matrix3<f64>) -> Self {
        Self {
            name: name.into(),
            mass,
            com,
            inertia,
            inertia_as_given: false,
        }
    }

    /// A body without mass or inertia (a frame, e.g. the ground or an intermediate joint frame).
    pub fn massless(name: impl Into<String>) -> Self {
        Self::new(name, 0.0, Vector3::zeros(), Matrix3::zeros())
    }

    /// True when the body has neither mass nor inertia.
    pub fn is_massless(&self) -> bool {
        self.mass == 0.0 && self.inertia.iter().all(|&x| x == 0.0)
    }

    /// The body's spatial inertia in its own frame.
    pub fn spatial_inertia(&self) -> SpatialInertia {
        SpatialInertia {
            mass: self.mass,
            com: self.com,
            inertia_com: self.inertia,
        }
    }

    /// Checks that mass and inertia are physical: finite, mass >= 0, inertia symmetric with
    /// non-negative principal moments that satisfy the triangle inequality.
    pub fn validate(&self) -> Result<()> {
        let name = &self.name;
        if !(self.mass.is_finite() && self.mass >= 0.0) {
            return Err(Error::invalid(format!(
                "body '{name}': mass {} kg must be finite and >= 0",
                self.mass
            )));
        }
        if !self.com.iter().chain(self.inertia.iter()).all(|x| x.is_finite()) {
            return Err(Error::invalid(format!(
                "body '{name}': centre of mass and inertia must be finite"
            )));
        }
        let asym = (self.inertia - self.inertia.transpose()).abs().max();
        let scale = self.inertia.abs().max().max(1e-300);
        if asym > 1e-9 * scale {
            return Err(Error::invalid(format!(
                "body '{name}': the inertia tensor is not symmetric"
            )));
        }
        let eig = self.inertia.symmetric_eigenvalues();
        let tol = 1e-9 * scale;
        let (a, b, c) = (eig[0], eig[1], eig[2]);
        let triangle = a + b < c - tol || b + c < a - tol || a + c < b - tol;
        if a < -tol || b < -tol || c < -tol || (triangle && !self.inertia_as_given) {
            return Err(Error::invalid(format!(
                "body '{name}': inertia principal moments ({a:.3e}, {b:.3e}, {c:.3e}) kg m^2 are \
                 not physical (must be >= 0 and satisfy the triangle inequality)"
            )));
        }
        if self.mass == 0.0 && scale > 1e-300 && eig.max() > 0.0 {
            return Err(Error::invalid(format!(
                "body '{name}': zero mass with non-zero inertia"
            )));
        }
        Ok(())
    }
}
