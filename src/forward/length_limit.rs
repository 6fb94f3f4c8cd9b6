//! A tie's length limit over time, for the forward model: an unknown tension with no law (the
//! conoid's of the inverse) as the multiplier of the tension-only, rheonomic constraint
//! `length(q) <= L(t)`, with L(t) the tie's length in the motion the inverse solved.

use crate::{Error, Model, Motion, Result};

/// The largest length (m) over time of a tie whose tension is an unknown of the inverse
/// (`element.action`, e.g. `conoid.tension`): in a forward simulation the tension is the
/// multiplier lambda >= 0 of `length(q) <= L(t)`, held in the same complementarity problem as
/// the contacts (taut, with gap L - length = 0 at the Baumgarte rate, or slack with lambda = 0).
/// L(t) is quintic between the breakpoints, matching L, L' and L'' at each (so L'' is
/// continuous), and continued by its Taylor polynomial of degree 2 outside them.
#[derive(Debug, Clone, PartialEq)]
pub struct LengthLimit {
    /// `element.action`, e.g. `conoid.tension`.
    pub name: String,
    /// Breakpoint times (s), strictly increasing.
    pub time: Vec<f64>,
    /// L at each breakpoint (m).
    pub length: Vec<f64>,
    /// L' at each breakpoint (m/s).
    pub rate: Vec<f64>,
    /// L'' at each breakpoint (m/s^2).
    pub acceleration: Vec<f64>,
}

impl LengthLimit {
    /// The limit `name` through the breakpoints; an error when the series differ in length,
    /// are empty, hold a number that is not finite, or the times do not increase strictly.
    pub fn new(
        name: impl Into<String>,
        time: &[f64],
        length: &[f64],
        rate: &[f64],
        acceleration: &[f64],
    ) -> Result<Self> {
        let name = name.into();
        let n = time.len();
        if n == 0 || length.len() != n || rate.len() != n || acceleration.len() != n {
            return Err(Error::invalid(format!(
                "length limit `{name}`: {n} times for {}, {} and {} lengths, rates and accelerations (expected \
                 the same number, at least one)",
                length.len(),
                rate.len(),
                acceleration.len()
            )));
        }
        let all = [time, length, rate, acceleration];
        if all.iter().any(|s| s.iter().any(|v| !v.is_finite())) || time.windows(2).any(|w| w[1] <= w[0]) {
            return Err(Error::invalid(format!(
                "length limit `{name}`: expected finite numbers and strictly increasing times"
            )));
        }
        Ok(Self {
            name,
            time: time.to_vec(),
            length: length.to_vec(),
            rate: rate.to_vec(),
            acceleration: acceleration.to_vec(),
        })
    }

    /// The limit of the tie `name` (`element.action`) at its length in `motion`: at each
    /// sample L = length(q), L' = -C q' (C: the action's generalised-force column) and L'' the
    /// second derivative of length(q + s q' + s^2/2 q'') at s = 0 by central differences at
    /// two steps extrapolated to zero (the larger step moves no coordinate by more than about
    /// 1e-4 rad or m). An error when the model has
    /// no such action or the action has no length (only a ligament's tension has).
    pub fn from_motion(model: &Model, name: &str, motion: &Motion) -> Result<Self> {
        let (element, action) = model
            .constraints
            .iter()
            .find_map(|e| {
                let a = e
                    .actions()
                    .iter()
                    .position(|d| format!("{}.{}", e.name(), d.name) == name)?;
                Some((e, a))
            })
            .ok_or_else(|| Error::invalid(format!("length limit `{name}`: no such action in the model")))?;
        let m = model.dof_names().len();
        if motion.dofs() != m || motion.samples() == 0 {
            return Err(Error::invalid(format!(
                "length limit `{name}`: the motion has {} DOFs and {} samples, the model {m} DOFs",
                motion.dofs(),
                motion.samples()
            )));
        }
        let decl = &element.actions()[action];
        let mut data = model.skeleton.new_data();
        let mut actions = vec![crate::constraint::ActionSample::default(); element.actions().len()];
        let length_at = |q: &[f64], data: &mut crate::skeleton::SkeletonData| {
            model.skeleton.kinematics(q, data);
            element.length(data, action)
        };
        let s = motion.samples();
        let (mut length, mut rate, mut acceleration) = (vec![0.0; s], vec![0.0; s], vec![0.0; s]);
        let mut shifted = vec![0.0; m];
        for j in 0..s {
            let (q, qd, qdd) = (motion.q(j), motion.qd(j), motion.qdd(j));
            length[j] = length_at(q, &mut data).ok_or_else(|| {
                Error::invalid(format!(
                    "length limit `{name}`: the action has no length (a length limit takes a ligament's tension)"
                ))
            })?;
            element.fill_actions(&data, &mut actions);
            rate[j] = -decl
                .spanned_dofs()
                .zip(decl.generalised_forces(&actions[action], &data))
                .map(|(k, c)| c * qd[k])
                .sum::<f64>();
            let (v, a) = (
                qd.iter().fold(0.0f64, |x, y| x.max(y.abs())),
                qdd.iter().fold(0.0f64, |x, y| x.max(y.abs())),
            );
            if v == 0.0 && a == 0.0 {
                continue;
            }
            let delta = 1e-4;
            let h = (if v > 0.0 { delta / v } else { f64::INFINITY }).min(if a > 0.0 {
                (2.0 * delta / a).sqrt()
            } else {
                f64::INFINITY
            });
            let mut along = |step: f64| {
                for k in 0..m {
                    shifted[k] = q[k] + step * qd[k] + 0.5 * step * step * qdd[k];
                }
                length_at(&shifted, &mut data).unwrap_or(f64::NAN)
            };
            // the central second difference at h and h/2, extrapolated (Richardson): O(h^4)
            let mut second = |h: f64| (along(h) - 2.0 * length[j] + along(-h)) / (h * h);
            let (coarse, fine) = (second(h), second(0.5 * h));
            acceleration[j] = (4.0 * fine - coarse) / 3.0;
        }
        Self::new(name, &motion.time, &length, &rate, &acceleration)
    }

    /// (L (m), L' (m/s), L'' (m/s^2)) at time `t` (s).
    pub fn at(&self, t: f64) -> (f64, f64, f64) {
        let last = self.time.len() - 1;
        let taylor = |j: usize| {
            let d = t - self.time[j];
            let (l, r, a) = (self.length[j], self.rate[j], self.acceleration[j]);
            (l + d * r + 0.5 * d * d * a, r + d * a, a)
        };
        if t <= self.time[0] {
            return taylor(0);
        }
        if t >= self.time[last] {
            return taylor(last);
        }
        let j = self.time.partition_point(|&x| x <= t) - 1;
        let h = self.time[j + 1] - self.time[j];
        let x = (t - self.time[j]) / h;
        let ends = [
            self.length[j],
            h * self.rate[j],
            h * h * self.acceleration[j],
            self.length[j + 1],
            h * self.rate[j + 1],
            h * h * self.acceleration[j + 1],
        ];
        crate::hermite::quintic_hermite(x, h, &ends)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_quintic_is_reproduced_and_bad_series_are_errors() {
        // p(t) = 1 + t - 2 t^2 + 0.5 t^3 + t^4 - 0.3 t^5 through three uneven breakpoints
        let p = |t: f64| 1.0 + t - 2.0 * t * t + 0.5 * t.powi(3) + t.powi(4) - 0.3 * t.powi(5);
        let dp = |t: f64| 1.0 - 4.0 * t + 1.5 * t * t + 4.0 * t.powi(3) - 1.5 * t.powi(4);
        let ddp = |t: f64| -4.0 + 3.0 * t + 12.0 * t * t - 6.0 * t.powi(3);
        let time = [0.0, 0.3, 1.0];
        let series = |f: &dyn Fn(f64) -> f64| time.iter().map(|&t| f(t)).collect::<Vec<_>>();
        let limit = LengthLimit::new("tie.tension", &time, &series(&p), &series(&dp), &series(&ddp)).unwrap();
        for t in [0.0, 0.1, 0.29, 0.3, 0.5, 0.77, 1.0] {
            let (l, r, a) = limit.at(t);
            assert!((l - p(t)).abs() < 1e-13, "{t}: {l} vs {}", p(t));
            assert!((r - dp(t)).abs() < 1e-12, "{t}: {r} vs {}", dp(t));
            assert!((a - ddp(t)).abs() < 1e-11, "{t}: {a} vs {}", ddp(t));
        }
        // outside: the Taylor polynomial of degree 2 at the end
        let (l, r, a) = limit.at(1.5);
        assert!((l - (p(1.0) + 0.5 * dp(1.0) + 0.125 * ddp(1.0))).abs() < 1e-12);
        assert!((r - (dp(1.0) + 0.5 * ddp(1.0))).abs() < 1e-12 && a == ddp(1.0));
        assert!(LengthLimit::new("t", &[0.0], &[1.0], &[0.0], &[]).is_err());
        assert!(LengthLimit::new("t", &[0.0, 0.0], &[1.0; 2], &[0.0; 2], &[0.0; 2]).is_err());
        assert!(LengthLimit::new("t", &[0.0], &[f64::NAN], &[0.0], &[0.0]).is_err());
        assert!(LengthLimit::new("t", &[], &[], &[], &[]).is_err());
    }
}
