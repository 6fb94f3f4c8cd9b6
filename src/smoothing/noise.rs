//! Reproducible measurement noise for synthetic studies of the smoothers (a known truth plus
//! noise): the tutorials and the tests make their noisy angles with it.

/// `count` samples of Gaussian noise of standard deviation `sd` (the data's unit, e.g. rad) from
/// the seed `seed`: splitmix64 uniforms through Box-Muller. The same seed gives the same noise
/// on every machine.
pub fn gaussian_noise(seed: u64, count: usize, sd: f64) -> Vec<f64> {
    let mut state = seed;
    let mut uniform = move || {
        state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        ((z >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    };
    (0..count)
        .map(|_| {
            let (u, v) = (uniform(), uniform());
            sd * (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reproducible_with_the_asked_spread() {
        let a = gaussian_noise(7, 20_000, 0.002);
        assert_eq!(a, gaussian_noise(7, 20_000, 0.002));
        let mean = a.iter().sum::<f64>() / a.len() as f64;
        let sd = (a.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / a.len() as f64).sqrt();
        assert!(mean.abs() < 1e-4 && (sd - 0.002).abs() < 1e-4, "{mean} {sd}");
    }
}
