//! Colours, line kinds, axis ranges and tick labels shared by the panels.

use plotters::style::RGBColor;

/// Colours of the degrees of freedom: dark, so that they stand apart from the muscles.
const DOF_COLOURS: [RGBColor; 6] = [
    RGBColor(0, 0, 0),
    RGBColor(120, 40, 40),
    RGBColor(30, 80, 40),
    RGBColor(40, 50, 120),
    RGBColor(100, 100, 100),
    RGBColor(110, 60, 0),
];

/// The colour of infeasible samples.
pub(crate) const INFEASIBLE: RGBColor = RGBColor(220, 0, 0);

/// The colour of samples with another status than `ok` or `infeasible` (such as `inaccurate`).
pub(crate) const FLAGGED: RGBColor = RGBColor(230, 120, 0);

/// The grey of legend keys that stand for every muscle (reference, bounds).
pub(crate) const KEY_GREY: RGBColor = RGBColor(90, 90, 90);

/// The colour of degree of freedom number `index`.
pub(crate) fn dof_colour(index: usize) -> RGBColor {
    DOF_COLOURS[index % DOF_COLOURS.len()]
}

/// How a curve is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Stroke {
    /// A solid line (this project's result).
    Solid,
    /// A dashed line (reference data).
    Dashed,
    /// A wide, pale line that a thin line can be read on top of.
    Wide,
}

/// The smallest and largest finite value of `values`, if any.
pub(crate) fn finite_extent(values: impl IntoIterator<Item = f64>) -> Option<(f64, f64)> {
    values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold(None, |acc, v| match acc {
            None => Some((v, v)),
            Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
        })
}

/// A y range around `extent` with a margin; it starts at zero when the data are (nearly)
/// non-negative and starts close to zero, and it is never empty.
pub(crate) fn padded_range(extent: Option<(f64, f64)>) -> (f64, f64) {
    let Some((mut lo, mut hi)) = extent else {
        return (0.0, 1.0);
    };
    if lo >= 0.0 && lo <= 0.25 * hi {
        lo = 0.0;
    }
    let span = hi - lo;
    if span <= f64::EPSILON * hi.abs().max(lo.abs()).max(1e-300) {
        let pad = (hi.abs() * 0.1).max(1e-3);
        return (lo - pad, hi + pad);
    }
    let pad = 0.06 * span;
    if lo != 0.0 {
        lo -= pad;
    }
    hi += pad;
    (lo, hi)
}

/// The time range of the figure: the extent of `times`, never empty.
pub(crate) fn time_range(extent: Option<(f64, f64)>) -> (f64, f64) {
    match extent {
        Some((lo, hi)) if hi > lo => (lo, hi),
        Some((lo, _)) => (lo - 0.5, lo + 0.5),
        None => (0.0, 1.0),
    }
}

/// The exponent `k` of the tick step plotters picks on the axis `lo..hi` with at most `ticks`
/// ticks: the finest step m 10^k (m = 1, 2 or 5) that gives no more than `ticks` multiples in
/// the range.
fn tick_exponent(lo: f64, hi: f64, ticks: usize) -> i32 {
    let span = (hi - lo).abs();
    if !(span > 0.0 && span.is_finite()) {
        return -2;
    }
    let count = |step: f64| ((hi / step).floor() - (lo / step).ceil() + 1.0) as usize;
    let mut k = span.log10().floor() as i32 + 1;
    let mut best = k;
    for _ in 0..40 {
        for (m, exponent) in [(5.0, k - 1), (2.0, k - 1), (1.0, k - 1)] {
            if count(m * 10f64.powi(exponent)) > ticks.max(1) {
                return best;
            }
            best = exponent;
        }
        k -= 1;
    }
    best
}

/// A tick label for `value` on the axis `lo..hi` with at most `ticks` ticks: as many decimals
/// as the tick step needs, and no `-0`.
pub(crate) fn tick_label(value: f64, (lo, hi): (f64, f64), ticks: usize) -> String {
    let decimals = (-tick_exponent(lo, hi, ticks)).clamp(0, 8) as usize;
    let magnitude = value.abs();
    if magnitude >= 1e6 || (magnitude > 0.0 && decimals > 5) {
        return format!("{value:.1e}");
    }
    let text = format!("{value:.decimals$}");
    if text.trim_start_matches('-').chars().all(|c| c == '0' || c == '.') {
        text.trim_start_matches('-').to_string()
    } else {
        text
    }
}

/// `text` cut to at most `chars` characters, with an ellipsis when cut.
pub(crate) fn shorten(text: &str, chars: usize) -> String {
    if text.chars().count() <= chars {
        return text.to_string();
    }
    let kept: String = text.chars().take(chars.saturating_sub(1)).collect();
    format!("{kept}…")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_are_never_empty_and_start_at_zero_for_forces() {
        assert_eq!(padded_range(None), (0.0, 1.0));
        let (lo, hi) = padded_range(Some((12.5, 1172.8)));
        assert_eq!(lo, 0.0);
        assert!(hi > 1172.8);
        let (lo, hi) = padded_range(Some((3.0, 3.0)));
        assert!(lo < 3.0 && hi > 3.0);
        let (lo, hi) = padded_range(Some((-27.0, 31.0)));
        assert!(lo < -27.0 && hi > 31.0);
        assert_eq!(time_range(Some((0.2, 0.2))), (-0.3, 0.7));
    }

    #[test]
    fn tick_labels_have_the_decimals_of_the_step() {
        assert_eq!(tick_label(0.1, (0.0, 0.7), 10), "0.1");
        assert_eq!(tick_label(-0.0, (0.0, 0.7), 10), "0.0");
        assert_eq!(tick_label(0.05, (0.0, 0.35), 10), "0.05");
        assert_eq!(tick_label(500.0, (0.0, 1250.0), 6), "500");
        assert_eq!(tick_label(0.2, (0.0, 1.0), 6), "0.2");
        assert_eq!(tick_label(0.5, (0.0, 1.0), 5), "0.5");
        assert_eq!(shorten("anteflexor", 6), "antef…");
    }
}
