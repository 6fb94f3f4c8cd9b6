//! Checks on the data every smoother shares, and the filling of short gaps.

use crate::{Error, Result};

/// Errors unless there are at least `least` samples, all finite, with `time` strictly
/// increasing; `method` and `why` name the method and its reason in the message.
pub fn require_samples(time: &[f64], position: &[f64], least: usize, method: &str, why: &str) -> Result<()> {
    if time.len() != position.len() {
        return Err(Error::invalid(format!(
            "{method}: {} times but {} positions",
            time.len(),
            position.len()
        )));
    }
    if time.len() < least {
        return Err(Error::invalid(format!(
            "{method} needs at least {least} samples ({why}); the signal has {}",
            time.len()
        )));
    }
    if let Some(j) = position.iter().position(|q| !q.is_finite()) {
        return Err(Error::invalid(format!(
            "{method}: sample {j} (t = {} s) is missing or not finite; fill short gaps first \
             (`--fill-gaps MAX_S`, or smoothing::fill_gaps)",
            time[j]
        )));
    }
    if let Some(j) = (1..time.len()).find(|&j| !(time[j] > time[j - 1])) {
        return Err(Error::invalid(format!(
            "{method}: time is not strictly increasing at sample {j} ({} s after {} s)",
            time[j],
            time[j - 1]
        )));
    }
    Ok(())
}

/// The sample interval (s) of uniformly sampled `time`, or an error naming the first interval
/// that differs from the mean by more than 1 % (`method` needs uniform samples).
pub fn require_uniform(time: &[f64], method: &str) -> Result<f64> {
    let n = time.len();
    let h = (time[n - 1] - time[0]) / (n - 1) as f64;
    if let Some(j) = (1..n).find(|&j| ((time[j] - time[j - 1]) - h).abs() > 0.01 * h) {
        return Err(Error::invalid(format!(
            "{method} needs uniform sampling, but the interval before sample {j} (t = {} s) is {} s \
             where the mean is {h} s; resample the data, or use the spline or triphasic method, which \
             accept any sampling",
            time[j],
            time[j] - time[j - 1]
        )));
    }
    Ok(h)
}

/// Fills runs of missing values (NaN) in `values` at `time` (s) by cubic interpolation
/// through the two samples on either side (linear where only one is there). A run longer
/// than `max_gap` s (from the last sample before to the first after) or at either end is an
/// error naming its first sample. Returns the number of values filled.
pub fn fill_gaps(time: &[f64], values: &mut [f64], max_gap: f64) -> Result<usize> {
    if !(max_gap.is_finite() && max_gap > 0.0) {
        return Err(Error::invalid(format!(
            "the longest gap to fill must be > 0 s, got {max_gap}"
        )));
    }
    let n = values.len();
    let mut filled = 0;
    let mut j = 0;
    while j < n {
        if values[j].is_finite() {
            j += 1;
            continue;
        }
        let start = j;
        while j < n && !values[j].is_finite() {
            j += 1;
        }
        if start == 0 || j == n {
            return Err(Error::invalid(format!(
                "a gap of {} missing sample(s) at the {} (from t = {} s) cannot be interpolated: trim it",
                j - start,
                if start == 0 { "start" } else { "end" },
                time[start]
            )));
        }
        let (b, a) = (start - 1, j);
        let span = time[a] - time[b];
        if span > max_gap {
            return Err(Error::invalid(format!(
                "a gap of {} missing sample(s) from t = {} s spans {span:.4} s, longer than the {max_gap} s \
                 allowed by --fill-gaps",
                j - start,
                time[start]
            )));
        }
        let mut nodes = Vec::with_capacity(4);
        if b >= 1 && values[b - 1].is_finite() {
            nodes.push(b - 1);
        }
        nodes.extend([b, a]);
        if a + 1 < n && values[a + 1].is_finite() {
            nodes.push(a + 1);
        }
        for k in start..a {
            values[k] = lagrange(&nodes, time, values, time[k]);
            filled += 1;
        }
    }
    Ok(filled)
}

/// The polynomial through (time[i], values[i]) for i in `nodes`, at `t`.
fn lagrange(nodes: &[usize], time: &[f64], values: &[f64], t: f64) -> f64 {
    let mut sum = 0.0;
    for &i in nodes {
        let mut w = 1.0;
        for &k in nodes {
            if k != i {
                w *= (t - time[k]) / (time[i] - time[k]);
            }
        }
        sum += w * values[i];
    }
    sum
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_cubic_is_filled_exactly_and_long_gaps_are_refused() {
        let time: Vec<f64> = (0..10).map(|j| j as f64 * 0.01).collect();
        let cubic = |t: f64| 1.0 + 2.0 * t - 30.0 * t * t + 500.0 * t * t * t;
        let mut v: Vec<f64> = time.iter().map(|&t| cubic(t)).collect();
        v[4] = f64::NAN;
        v[5] = f64::NAN;
        assert_eq!(fill_gaps(&time, &mut v, 0.05).unwrap(), 2);
        for k in [4, 5] {
            assert!((v[k] - cubic(time[k])).abs() < 1e-12);
        }
        v[4] = f64::NAN;
        v[5] = f64::NAN;
        assert!(fill_gaps(&time, &mut v, 0.02)
            .unwrap_err()
            .to_string()
            .contains("longer than"));
        v[0] = f64::NAN;
        assert!(fill_gaps(&time, &mut v, 1.0).unwrap_err().to_string().contains("start"));
        assert!(fill_gaps(&time, &mut v, f64::NAN)
            .unwrap_err()
            .to_string()
            .contains("> 0 s"));
    }
}
