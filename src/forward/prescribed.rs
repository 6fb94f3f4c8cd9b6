//! A constraint element's unknown magnitude given over time, for the forward model: a force with
//! no constitutive law (the conoid's tension of the inverse) applied as found.

use crate::{Error, Result};

/// The magnitude (N) of one unknown action of a constraint element over time, named
/// `element.action` as in [`crate::inverse::Solution::constraint_names`]; linear between the
/// given times and held at the first and last values outside them. In a forward simulation the
/// action's force pair then acts with this magnitude, as a known force.
#[derive(Debug, Clone, PartialEq)]
pub struct PrescribedForce {
    /// `element.action`, e.g. `conoid.tension`.
    pub name: String,
    /// Breakpoint times (s), strictly increasing.
    pub time: Vec<f64>,
    /// Magnitude at each breakpoint (N).
    pub value: Vec<f64>,
}

impl PrescribedForce {
    /// The magnitude `name` through the points `(time, value)`; rows with a value that is not
    /// finite (a sample the inverse could not solve) are left out. An error when no row is left,
    /// the lengths differ or the times are not finite and strictly increasing.
    pub fn new(name: impl Into<String>, time: &[f64], value: &[f64]) -> Result<Self> {
        let name = name.into();
        if time.len() != value.len() {
            return Err(Error::invalid(format!(
                "prescribed force `{name}`: {} times for {} values",
                time.len(),
                value.len()
            )));
        }
        let (time, value): (Vec<f64>, Vec<f64>) = time
            .iter()
            .zip(value)
            .filter(|(_, v)| v.is_finite())
            .map(|(&t, &v)| (t, v))
            .unzip();
        if time.is_empty() {
            return Err(Error::invalid(format!(
                "prescribed force `{name}`: no finite value to prescribe"
            )));
        }
        if time.iter().any(|t| !t.is_finite()) || time.windows(2).any(|w| w[1] <= w[0]) {
            return Err(Error::invalid(format!(
                "prescribed force `{name}`: the times must be finite and strictly increasing"
            )));
        }
        Ok(Self { name, time, value })
    }

    /// The magnitude (N) at time `t` (s).
    pub fn at(&self, t: f64) -> f64 {
        let last = self.time.len() - 1;
        if t <= self.time[0] || last == 0 {
            return self.value[0];
        }
        if t >= self.time[last] {
            return self.value[last];
        }
        let j = self.time.partition_point(|&x| x <= t) - 1;
        let w = (t - self.time[j]) / (self.time[j + 1] - self.time[j]);
        (1.0 - w) * self.value[j] + w * self.value[j + 1]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_between_points_held_outside_and_bad_series_are_errors() {
        let p = PrescribedForce::new("c.t", &[0.0, 1.0, 2.0, 3.0], &[1.0, 3.0, f64::NAN, 0.0]).unwrap();
        assert_eq!(p.time, vec![0.0, 1.0, 3.0]);
        assert_eq!(p.at(-1.0), 1.0);
        assert_eq!(p.at(0.5), 2.0);
        assert_eq!(p.at(2.0), 1.5);
        assert_eq!(p.at(9.0), 0.0);
        assert!(PrescribedForce::new("c.t", &[0.0], &[1.0, 2.0]).is_err());
        assert!(PrescribedForce::new("c.t", &[0.0, 0.0], &[1.0, 2.0]).is_err());
        assert!(PrescribedForce::new("c.t", &[0.0], &[f64::NAN]).is_err());
    }
}
