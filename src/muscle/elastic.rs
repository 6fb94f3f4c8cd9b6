//! Passive elastic elements: the series elastic element (SE) and the parallel elastic element (PE).

use std::fmt;

/// Force-length relation of the series elastic element (tendon and aponeurosis).
pub trait SeriesElastic: Send + Sync + fmt::Debug {
    /// Force (N) at SE length `stretch` beyond its slack length (m).
    fn force(&self, stretch: f64) -> f64;
    /// dF/d stretch (N/m).
    fn stiffness(&self, stretch: f64) -> f64;
    /// Stretch (m) at force `force` (N): the inverse of [`SeriesElastic::force`].
    fn stretch(&self, force: f64) -> f64;
    /// Force (N) and stiffness (N/m) at `stretch` (m) together; by default
    /// [`SeriesElastic::force`] and [`SeriesElastic::stiffness`].
    fn force_and_stiffness(&self, stretch: f64) -> (f64, f64) {
        (self.force(stretch), self.stiffness(stretch))
    }
    /// force(stretch + change) - force(stretch) (N), given `force` = force(stretch); by
    /// default by subtraction, a curve may give it without the cancellation.
    fn force_difference(&self, stretch: f64, force: f64, change: f64) -> f64 {
        self.force(stretch + change) - force
    }
    /// The two stretches (m) at which the curve may change its formula: between and beyond
    /// them it is analytic (infinite for fewer changes). None, the default: not known (the
    /// quadrature of the CE/SE relaxation is then not used).
    fn pieces(&self) -> Option<[f64; 2]> {
        None
    }
    /// [`SeriesElastic::force_difference`] at every change of `changes` (m) into `out` (N): the
    /// quadrature's points in one call. By default one by one; a curve may vectorise them.
    fn force_differences(&self, stretch: f64, force: f64, changes: &[f64], out: &mut [f64]) {
        for (difference, &change) in out.iter_mut().zip(changes) {
            *difference = self.force_difference(stretch, force, change);
        }
    }
    /// d(F / k_se) / d stretch (-) at `stretch` (m), given `force` = force(stretch): how the
    /// CE/SE relaxation's end moves with the active state (the search's Newton steps). By
    /// default by central differences of force / stiffness (steps of 1e-8 m).
    fn force_per_stiffness_slope(&self, stretch: f64, force: f64) -> f64 {
        let _ = force;
        let h = 1e-8;
        let ratio = |s: f64| {
            let (f, k) = self.force_and_stiffness(s);
            f / k
        };
        (ratio(stretch + h) - ratio(stretch - h)) / (2.0 * h)
    }
    /// [`SeriesElastic::force_per_stiffness_slope`] at `stretch` + each of `changes` (m), with
    /// the forces there `force` + each of `force_changes` (N), less its value at `stretch`, into
    /// `out` (-): the quadrature's points in one call. By default one by one.
    fn force_per_stiffness_slope_differences(
        &self,
        stretch: f64,
        force: f64,
        changes: &[f64],
        force_changes: &[f64],
        out: &mut [f64],
    ) {
        let at = self.force_per_stiffness_slope(stretch, force);
        for ((difference, &change), &force_change) in out.iter_mut().zip(changes).zip(force_changes) {
            *difference = self.force_per_stiffness_slope(stretch + change, force + force_change) - at;
        }
    }
}

/// Force-length relation of the parallel elastic element, a function of the CE length.
pub trait ParallelElastic: Send + Sync + fmt::Debug {
    /// Passive force (N) at CE length `contractile_length` (m).
    fn force(&self, contractile_length: f64) -> f64;
}

/// Winters and Stark's exponential SE: F = Fmax (exp(sh l / l_max) - 1) / (exp(sh) - 1).
///
/// Zero force at zero stretch, Fmax at a stretch of `stretch_at_fmax`. For negative stretch
/// (a slack tendon) the curve continues along its tangent at zero, so force and stiffness stay
/// continuous for the solvers; the force there is negative and small.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExponentialSeriesElastic {
    fmax: f64,
    stretch_at_fmax: f64,
    shape: f64,
    /// Fmax / (exp(sh) - 1) (N), derived once: every curve function needs it.
    scale: f64,
    /// sh / SE_max (1/m).
    rate: f64,
}

impl ExponentialSeriesElastic {
    /// The curve with force `fmax` (N) at the stretch `stretch_at_fmax` SE_max (m) and shape
    /// SE_sh `shape` (-).
    pub fn new(fmax: f64, stretch_at_fmax: f64, shape: f64) -> Self {
        Self {
            fmax,
            stretch_at_fmax,
            shape,
            scale: fmax / shape.exp_m1(),
            rate: shape / stretch_at_fmax,
        }
    }

    /// Force at `stretch_at_fmax` (N).
    pub fn fmax(&self) -> f64 {
        self.fmax
    }

    /// SE stretch at Fmax, SE_max (m).
    pub fn stretch_at_fmax(&self) -> f64 {
        self.stretch_at_fmax
    }

    /// Shape SE_sh (-).
    pub fn shape(&self) -> f64 {
        self.shape
    }
}

impl SeriesElastic for ExponentialSeriesElastic {
    fn force(&self, stretch: f64) -> f64 {
        let k = self.rate;
        if stretch >= 0.0 {
            self.scale * (k * stretch).exp_m1()
        } else {
            self.scale * k * stretch
        }
    }

    fn stiffness(&self, stretch: f64) -> f64 {
        let k = self.rate;
        self.scale * k * (k * stretch.max(0.0)).exp()
    }

    fn force_and_stiffness(&self, stretch: f64) -> (f64, f64) {
        // one exponential for both: k scale e^{k l} = k (F + scale)
        let (k, scale) = (self.rate, self.scale);
        if stretch >= 0.0 {
            let force = scale * (k * stretch).exp_m1();
            (force, k * (force + scale))
        } else {
            (scale * k * stretch, scale * k)
        }
    }

    /// On the exponential, (F + scale) expm1(k change): one exponential, no cancellation.
    fn force_difference(&self, stretch: f64, force: f64, change: f64) -> f64 {
        let k = self.rate;
        if stretch >= 0.0 && stretch + change >= 0.0 {
            (force + self.scale) * (k * change).exp_m1()
        } else if stretch < 0.0 && stretch + change < 0.0 {
            self.scale * k * change
        } else {
            self.force(stretch + change) - force
        }
    }

    /// The exponential from zero stretch, its tangent below.
    fn pieces(&self) -> Option<[f64; 2]> {
        Some([0.0, f64::INFINITY])
    }

    /// On the exponential, all at once through a polynomial expm1 (`expm1_lanes`) that the
    /// compiler vectorises (libm's is a call per point); elsewhere one by one.
    fn force_differences(&self, stretch: f64, force: f64, changes: &[f64], out: &mut [f64]) {
        let k = self.rate;
        if stretch >= 0.0 && changes.iter().all(|&c| stretch + c >= 0.0 && (k * c).abs() <= 700.0) {
            let factor = force + self.scale;
            for (difference, &change) in out.iter_mut().zip(changes) {
                *difference = factor * expm1_lanes(k * change);
            }
        } else {
            for (difference, &change) in out.iter_mut().zip(changes) {
                *difference = self.force_difference(stretch, force, change);
            }
        }
    }

    /// On the exponential, scale / (F + dF + scale) - scale / (F + scale)
    /// = -scale dF / ((F + dF + scale) (F + scale)): no cancellation, one scale for all.
    fn force_per_stiffness_slope_differences(
        &self,
        stretch: f64,
        force: f64,
        changes: &[f64],
        force_changes: &[f64],
        out: &mut [f64],
    ) {
        if stretch >= 0.0 && changes.iter().all(|&c| stretch + c >= 0.0) {
            let scale = self.scale;
            let at = force + scale;
            for (difference, &force_change) in out.iter_mut().zip(force_changes) {
                *difference = -scale * force_change / ((at + force_change) * at);
            }
        } else {
            let at = self.force_per_stiffness_slope(stretch, force);
            for ((difference, &change), &force_change) in out.iter_mut().zip(changes).zip(force_changes) {
                *difference = self.force_per_stiffness_slope(stretch + change, force + force_change) - at;
            }
        }
    }

    /// k_se = k (F + scale) on the exponential, so F / k_se has the slope scale / (F + scale);
    /// 1 on the tangent below zero stretch.
    fn force_per_stiffness_slope(&self, stretch: f64, force: f64) -> f64 {
        if stretch >= 0.0 {
            let scale = self.scale;
            scale / (force + scale)
        } else {
            1.0
        }
    }

    fn stretch(&self, force: f64) -> f64 {
        let k = self.rate;
        let x = force / self.scale;
        if x >= 0.0 {
            x.ln_1p() / k
        } else {
            x / k
        }
    }
}

/// e^x - 1 for |x| <= 700 without a branch or a call, so that a loop over points vectorises:
/// x = n ln 2 + r with |r| <= ln 2 / 2 (Cody and Waite's two-part ln 2), expm1(r) by its Taylor
/// series to r^13 (truncation below 1.2e-17 relative), then 2^n expm1(r) + (2^n - 1), exact
/// for n = 0 (small x keep every digit). Within 2 ulp of libm's over the stretches the
/// quadrature meets (tests below).
#[inline(always)]
#[allow(clippy::excessive_precision)] // the published digits, rounded by the compiler
pub(crate) fn expm1_lanes(x: f64) -> f64 {
    const LN2_HI: f64 = 6.931_471_803_691_238_164_9e-1;
    const LN2_LO: f64 = 1.908_214_929_270_587_700_02e-10;
    // 1.5 2^52: adding it rounds to an integer, held in the low bits
    const ROUND: f64 = 6_755_399_441_055_744.0;
    let t = x * std::f64::consts::LOG2_E + ROUND;
    let n = t - ROUND;
    let r = (x - n * LN2_HI) - n * LN2_LO;
    // sum_{j=0}^{12} r^j / (j + 1)!, by Horner from 1 / 13!
    const INVERSE_FACTORIALS: [f64; 13] = [
        1.0 / 6_227_020_800.0,
        1.0 / 479_001_600.0,
        1.0 / 39_916_800.0,
        1.0 / 3_628_800.0,
        1.0 / 362_880.0,
        1.0 / 40_320.0,
        1.0 / 5_040.0,
        1.0 / 720.0,
        1.0 / 120.0,
        1.0 / 24.0,
        1.0 / 6.0,
        0.5,
        1.0,
    ];
    let mut series = INVERSE_FACTORIALS[0];
    for &c in &INVERSE_FACTORIALS[1..] {
        series = series * r + c;
    }
    let small = r * series;
    let exponent = (t.to_bits() as i64).wrapping_sub(ROUND.to_bits() as i64);
    let power = f64::from_bits(((exponent + 1023) as u64) << 52);
    power * small + (power - 1.0)
}

/// An exponential PE that is slack below `slack_length` and gives `fmax` at
/// `slack_length + stretch_at_fmax` (not used by the paper's arm, where F_pe = 0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExponentialParallelElastic {
    /// Force at `slack_length + stretch_at_fmax` (N).
    pub fmax: f64,
    /// CE length at which the PE starts to carry force (m).
    pub slack_length: f64,
    /// Stretch beyond slack at which the PE carries `fmax` (m).
    pub stretch_at_fmax: f64,
    /// Shape (-).
    pub shape: f64,
}

impl ParallelElastic for ExponentialParallelElastic {
    fn force(&self, contractile_length: f64) -> f64 {
        let stretch = contractile_length - self.slack_length;
        if stretch <= 0.0 {
            0.0
        } else {
            // C1 at the slack length: the exponential minus its tangent at zero
            let k = self.shape / self.stretch_at_fmax;
            let norm = self.shape.exp_m1() - self.shape;
            self.fmax * ((k * stretch).exp_m1() - k * stretch) / norm
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper_se() -> ExponentialSeriesElastic {
        ExponentialSeriesElastic::new(2500.0, 0.0201, 3.0)
    }

    #[test]
    fn fmax_at_se_max_and_the_rest_stretch_of_the_reference_movement() {
        let se = paper_se();
        assert!((se.force(0.0201) - 2500.0).abs() < 1e-9);
        assert_eq!(se.force(0.0), 0.0);
        // reference_movement.csv: 12.5 N at rest with lse = 0.000610670606019 m
        assert!((se.stretch(12.5) - 0.000610670606019).abs() < 1e-14);
    }

    #[test]
    fn inverse_and_stiffness_are_consistent() {
        let se = paper_se();
        for i in -50..300 {
            let l = i as f64 * 1e-4;
            assert!((se.stretch(se.force(l)) - l).abs() < 1e-14, "l {l}");
            let h = 1e-8;
            let numeric = (se.force(l + h) - se.force(l - h)) / (2.0 * h);
            assert!((numeric - se.stiffness(l)).abs() < 1e-4 * numeric, "l {l}");
            for change in [-0.01, -1e-9, 1e-13, 0.003] {
                let by_subtraction = se.force(l + change) - se.force(l);
                let difference = se.force_difference(l, se.force(l), change);
                assert!(
                    (difference - by_subtraction).abs() <= 1e-11 + 1e-12 * by_subtraction.abs(),
                    "l {l} change {change}: {difference} vs {by_subtraction}"
                );
            }
            if l.abs() > 1e-6 {
                // the closed form against the trait's differences
                let f = se.force(l);
                let closed = se.force_per_stiffness_slope(l, f);
                let ratio = |s: f64| se.force(s) / se.stiffness(s);
                let numeric = (ratio(l + h) - ratio(l - h)) / (2.0 * h);
                assert!((closed - numeric).abs() < 1e-6, "l {l}: {closed} vs {numeric}");
            }
        }
    }

    #[test]
    fn the_vectorised_expm1_is_within_two_ulp_of_libm() {
        let mut worst: f64 = 0.0;
        for i in -200_000..=200_000 {
            let x = i as f64 * 3e-5 + 1e-9 * (i % 7) as f64;
            for x in [x, x * 1e-7, x * 100.0] {
                let exact = x.exp_m1();
                let fast = expm1_lanes(x);
                worst = worst.max((fast - exact).abs() / exact.abs().max(f64::MIN_POSITIVE));
            }
        }
        assert!(worst <= 2.0 * f64::EPSILON, "{worst:e}");
        assert_eq!(expm1_lanes(0.0), 0.0);
        let se = paper_se();
        let (changes, mut out) = ([-0.002, -1e-9, 0.0, 1e-12, 0.004, 0.03], [0.0; 6]);
        se.force_differences(0.01, se.force(0.01), &changes, &mut out);
        for (&c, &d) in changes.iter().zip(&out) {
            let one = se.force_difference(0.01, se.force(0.01), c);
            assert!((d - one).abs() <= 4.0 * f64::EPSILON * one.abs(), "{c}: {d} vs {one}");
        }
        let mut slopes = [0.0; 6];
        se.force_per_stiffness_slope_differences(0.01, se.force(0.01), &changes, &out, &mut slopes);
        for ((&c, &d), &w) in changes.iter().zip(&out).zip(&slopes) {
            let one = se.force_per_stiffness_slope(0.01 + c, se.force(0.01) + d)
                - se.force_per_stiffness_slope(0.01, se.force(0.01));
            assert!((w - one).abs() <= 1e-15, "{c}: {w} vs {one}");
        }
    }

    #[test]
    fn parallel_elastic_is_slack_then_reaches_fmax() {
        let pe = ExponentialParallelElastic {
            fmax: 100.0,
            slack_length: 0.1,
            stretch_at_fmax: 0.05,
            shape: 4.0,
        };
        assert_eq!(pe.force(0.09), 0.0);
        assert!((pe.force(0.15) - 100.0).abs() < 1e-9);
    }
}
