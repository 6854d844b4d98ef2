//! Small statistics: means, percentiles, and 95 % intervals for rates.

/// Mean of `xs` (NaN when empty).
pub fn mean(xs: &[f64]) -> f64 {
    xs.iter().sum::<f64>() / xs.len() as f64
}

/// The `q`-quantile (0..=1) of `xs` by linear interpolation (NaN when empty).
pub fn quantile(xs: &[f64], q: f64) -> f64 {
    if xs.is_empty() {
        return f64::NAN;
    }
    let mut v = xs.to_vec();
    v.sort_by(f64::total_cmp);
    let pos = q.clamp(0.0, 1.0) * (v.len() - 1) as f64;
    let (lo, hi) = (pos.floor() as usize, pos.ceil() as usize);
    v[lo] + (v[hi] - v[lo]) * (pos - lo as f64)
}

/// Two-sided 95 % Student-t quantile for `df` degrees of freedom.
fn t95(df: usize) -> f64 {
    const TABLE: [f64; 10] = [12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228];
    match df {
        0 => f64::NAN,
        1..=10 => TABLE[df - 1],
        11..=20 => 2.086 + (2.201 - 2.086) * (20 - df) as f64 / 9.0,
        21..=30 => 2.042 + (2.080 - 2.042) * (30 - df) as f64 / 9.0,
        _ => 1.96,
    }
}

/// 95 % interval of the mean of `xs` (one value per noise seed), clamped to [0, 1]: Student t
/// over the repeats. `None` with fewer than two values.
pub fn t_interval(xs: &[f64]) -> Option<[f64; 2]> {
    if xs.len() < 2 {
        return None;
    }
    let m = mean(xs);
    let var = xs.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (xs.len() - 1) as f64;
    let half = t95(xs.len() - 1) * (var / xs.len() as f64).sqrt();
    Some([(m - half).max(0.0), (m + half).min(1.0)])
}

/// Wilson score 95 % interval of a binomial rate with `hits` of `n`.
pub fn wilson_interval(hits: usize, n: usize) -> [f64; 2] {
    if n == 0 {
        return [0.0, 1.0];
    }
    let (z, n) = (1.96f64, n as f64);
    let p = hits as f64 / n;
    let centre = (p + z * z / (2.0 * n)) / (1.0 + z * z / n);
    let half = z / (1.0 + z * z / n) * (p * (1.0 - p) / n + z * z / (4.0 * n * n)).sqrt();
    [(centre - half).max(0.0), (centre + half).min(1.0)]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_and_intervals_by_hand() {
        assert_eq!(quantile(&[3.0, 1.0, 2.0, 4.0], 0.5), 2.5);
        assert_eq!(quantile(&[1.0, 2.0, 3.0, 4.0, 5.0], 0.95), 4.8);
        // mean 0.5, sd 0.1, n 4: half width 3.182 * 0.05.
        let ci = t_interval(&[0.4, 0.5, 0.6, 0.5]).unwrap();
        let sd = (0.02f64 / 3.0).sqrt();
        assert!((ci[1] - (0.5 + 3.182 * sd / 2.0)).abs() < 1e-12);
        assert!(t_interval(&[0.3]).is_none());
        // Wilson for 0 of 100 has a positive upper bound (3.7 %).
        let w = wilson_interval(0, 100);
        assert!(w[0] == 0.0 && (w[1] - 0.0370).abs() < 1e-3, "{w:?}");
    }
}
