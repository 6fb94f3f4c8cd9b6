//! What a smoother chose, and how far its curve lies from the data.

use std::fmt;

use super::spline::Selection;

/// One block of the triphasic input: height (rad/s^2 or m/s^2), start and width (s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Block {
    /// Height: the filter's input, in units of acceleration.
    pub height: f64,
    /// Start time (s).
    pub start: f64,
    /// Width (s).
    pub width: f64,
}

/// The choices of one method.
#[derive(Debug, Clone, PartialEq)]
pub enum MethodReport {
    /// The triphasic movement model.
    Triphasic {
        /// The filter's time constant T1 (s).
        t1: f64,
        /// Agonist, antagonist, agonist.
        blocks: [Block; 3],
        /// Initial position (rad or m).
        initial: f64,
        /// Levenberg-Marquardt iterations of the best start.
        iterations: usize,
    },
    /// The quintic smoothing spline.
    Spline {
        /// How lambda was chosen.
        selection: Selection,
        /// The penalty weight lambda (s^5) of integral q'''^2 dt.
        lambda: f64,
        /// Effective degrees of freedom, trace of the hat matrix.
        degrees_of_freedom: f64,
        /// The GCV score n RSS / (n - trace A)^2 (rad^2 or m^2).
        gcv: f64,
        /// Woltring's equivalent cutoff (Hz): the spline acts as a double Butterworth filter
        /// of order 6 with gain 1/2 there.
        cutoff: f64,
    },
    /// The zero-lag Butterworth low-pass, then the spline.
    Lowpass {
        /// Cutoff (Hz).
        cutoff: f64,
        /// Order of one pass (the forward-backward filter has twice this order).
        order: usize,
        /// Samples added at each end by odd reflection.
        padding: usize,
        /// Effective degrees of freedom of the spline through the filtered data.
        spline_degrees_of_freedom: f64,
    },
    /// The Fourier series.
    Fourier {
        /// Number of harmonics.
        harmonics: usize,
        /// Period of the fundamental (s).
        period: f64,
        /// True for the cosine series of the mirrored record.
        mirrored: bool,
    },
}

/// A method's report: what it chose, and its RMS residual against the data.
#[derive(Debug, Clone, PartialEq)]
pub struct SmoothingReport {
    /// The method's choices.
    pub method: MethodReport,
    /// RMS of smooth minus measured positions (rad or m).
    pub rms_residual: f64,
}

impl fmt::Display for SmoothingReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.method {
            MethodReport::Triphasic {
                t1,
                blocks,
                initial,
                iterations,
            } => {
                write!(f, "triphasic: T1 = {:.4} s, q0 = {initial:.4}; blocks", t1)?;
                for b in blocks {
                    write!(f, " [{:+.1} from {:.4} s for {:.4} s]", b.height, b.start, b.width)?;
                }
                write!(f, "; {iterations} iterations")?;
            }
            MethodReport::Spline {
                selection,
                lambda,
                degrees_of_freedom,
                gcv,
                cutoff,
            } => {
                let how = match selection {
                    Selection::Gcv => "GCV".to_string(),
                    Selection::Variance(v) => format!("noise variance {v:.3e}"),
                    Selection::DegreesOfFreedom(d) => format!("{d} degrees of freedom"),
                    Selection::Lambda(_) => "given lambda".to_string(),
                };
                write!(
                    f,
                    "quintic spline ({how}): lambda = {lambda:.3e} s^5, {degrees_of_freedom:.1} effective degrees \
                     of freedom, GCV {gcv:.3e}, equivalent cutoff {cutoff:.1} Hz"
                )?;
            }
            MethodReport::Lowpass {
                cutoff,
                order,
                padding,
                spline_degrees_of_freedom,
            } => write!(
                f,
                "Butterworth low-pass {cutoff} Hz, order {order} forward and backward, {padding} samples of \
                 padding at each end, then an interpolating quintic spline ({spline_degrees_of_freedom:.0} \
                 degrees of freedom over the padded record)"
            )?,
            MethodReport::Fourier {
                harmonics,
                period,
                mirrored,
            } => write!(
                f,
                "Fourier series: {harmonics} harmonics of period {period:.4} s{}",
                if *mirrored {
                    " (cosine series of the mirrored record)"
                } else {
                    ""
                }
            )?,
        }
        write!(f, "; RMS residual {:.2e}", self.rms_residual)
    }
}
