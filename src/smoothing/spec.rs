//! A smoothing method by name with its options, as the command line gives it.

use super::{FourierSeries, Lowpass, Period, QuinticSpline, Selection, Smoother, Triphasic};
use crate::{Error, Result};

/// A method name (`spline`, `triphasic`, `lowpass`, `fourier`) and the options that belong
/// to it; [`SmoothingSpec::build`] checks that every option given fits the method.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SmoothingSpec {
    /// Method name.
    pub method: String,
    /// lowpass: cutoff (Hz).
    pub cutoff: Option<f64>,
    /// lowpass: order of one pass (default 3).
    pub order: Option<usize>,
    /// spline: known noise variance (rad^2 or m^2) instead of GCV.
    pub variance: Option<f64>,
    /// spline: effective degrees of freedom instead of GCV.
    pub degrees_of_freedom: Option<f64>,
    /// spline: a given lambda (s^5).
    pub lambda: Option<f64>,
    /// fourier: number of harmonics.
    pub harmonics: Option<usize>,
    /// fourier: period (s); default the record.
    pub period: Option<f64>,
    /// fourier: cosine series of the mirrored record.
    pub mirrored: bool,
    /// triphasic: smallest T1 (s).
    pub min_t1: Option<f64>,
}

/// The method names, for messages.
pub const METHODS: &str = "spline (quintic, GCV; the default), triphasic (the paper's movement model), \
                           lowpass (Butterworth, needs --cutoff), fourier (needs --harmonics)";

impl SmoothingSpec {
    /// The smoother, or an error naming what does not fit.
    pub fn build(&self) -> Result<Box<dyn Smoother>> {
        let given = |name: &str, present: bool, allowed: &[&str]| -> Result<()> {
            if present && !allowed.contains(&self.method.as_str()) {
                return Err(Error::invalid(format!(
                    "--{name} does not apply to the `{}` method (it is an option of: {})",
                    self.method,
                    allowed.join(", ")
                )));
            }
            Ok(())
        };
        given("cutoff", self.cutoff.is_some(), &["lowpass"])?;
        given("order", self.order.is_some(), &["lowpass"])?;
        given("variance", self.variance.is_some(), &["spline"])?;
        given("edf", self.degrees_of_freedom.is_some(), &["spline"])?;
        given("lambda", self.lambda.is_some(), &["spline"])?;
        given("harmonics", self.harmonics.is_some(), &["fourier"])?;
        given("period", self.period.is_some(), &["fourier"])?;
        given("mirrored", self.mirrored, &["fourier"])?;
        given("min-t1", self.min_t1.is_some(), &["triphasic"])?;
        Ok(match self.method.as_str() {
            "spline" => {
                let chosen = [
                    self.variance.is_some(),
                    self.degrees_of_freedom.is_some(),
                    self.lambda.is_some(),
                ];
                if chosen.iter().filter(|c| **c).count() > 1 {
                    return Err(Error::invalid("give at most one of --variance, --edf and --lambda"));
                }
                let selection = if let Some(v) = self.variance {
                    Selection::Variance(v)
                } else if let Some(d) = self.degrees_of_freedom {
                    Selection::DegreesOfFreedom(d)
                } else if let Some(l) = self.lambda {
                    Selection::Lambda(l)
                } else {
                    Selection::Gcv
                };
                Box::new(QuinticSpline { selection })
            }
            "triphasic" => {
                let min_t1 = self.min_t1.unwrap_or(0.0);
                if !(min_t1.is_finite() && min_t1 >= 0.0) {
                    return Err(Error::invalid(format!("--min-t1 must be >= 0 s, got {min_t1}")));
                }
                Box::new(Triphasic {
                    min_t1,
                    ..Triphasic::default()
                })
            }
            "lowpass" => {
                let cutoff = self
                    .cutoff
                    .ok_or_else(|| Error::invalid("the lowpass method needs --cutoff HZ (e.g. --cutoff 6)"))?;
                Box::new(Lowpass {
                    cutoff,
                    order: self.order.unwrap_or(3),
                })
            }
            "fourier" => {
                let harmonics = self
                    .harmonics
                    .ok_or_else(|| Error::invalid("the fourier method needs --harmonics K (e.g. --harmonics 8)"))?;
                if self.mirrored && self.period.is_some() {
                    return Err(Error::invalid("give --period or --mirrored, not both"));
                }
                let period = match (self.period, self.mirrored) {
                    (Some(p), _) => Period::Given(p),
                    (None, true) => Period::Mirrored,
                    (None, false) => Period::Record,
                };
                Box::new(FourierSeries { harmonics, period })
            }
            other => {
                return Err(Error::invalid(format!(
                    "unknown smoothing method `{other}`; the methods: {METHODS}"
                )))
            }
        })
    }
}
