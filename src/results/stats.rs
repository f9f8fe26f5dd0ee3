//! Summary statistics: mean, sample standard deviation, Student-t 95%
//! confidence interval of the mean, and the Wilson interval of a rate.

use serde::{Deserialize, Serialize};

/// Mean, sample standard deviation and 95% confidence interval of a metric.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Arithmetic mean.
    pub mean: f64,
    /// Sample standard deviation (n - 1 in the denominator; 0 for one value).
    pub std: f64,
    /// Two-sided 95% Student-t confidence interval of the mean; for a single
    /// value, where no interval can be estimated, `[value, value]` (check `n`).
    pub ci95: [f64; 2],
    /// Median.
    pub median: f64,
    /// Number of values summarised.
    pub n: usize,
}

/// Two-sided 97.5% quantiles of Student's t for 1..=30 degrees of freedom.
const T975: [f64; 30] = [
    12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160,
    2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056,
    2.052, 2.048, 2.045, 2.042,
];

/// The 97.5% quantile of Student's t with `df` degrees of freedom (table up to
/// 30, Cornish-Fisher expansion beyond, accurate to 1e-3).
pub fn t_quantile_975(df: usize) -> f64 {
    if df == 0 {
        return f64::INFINITY;
    }
    if df <= 30 {
        return T975[df - 1];
    }
    let z = 1.959_963_984_540_054_f64;
    let d = df as f64;
    z + (z.powi(3) + z) / (4.0 * d)
        + (5.0 * z.powi(5) + 16.0 * z.powi(3) + 3.0 * z) / (96.0 * d * d)
}

/// Summarises finite values; `None` when there are none.
pub fn summarize(values: &[f64]) -> Option<Summary> {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    let n = v.len();
    if n == 0 {
        return None;
    }
    let mean = v.iter().sum::<f64>() / n as f64;
    let std = if n > 1 {
        (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt()
    } else {
        0.0
    };
    let half = if n > 1 {
        t_quantile_975(n - 1) * std / (n as f64).sqrt()
    } else {
        0.0
    };
    v.sort_by(f64::total_cmp);
    let median = if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    };
    Some(Summary {
        mean,
        std,
        ci95: [mean - half, mean + half],
        median,
        n,
    })
}

/// Wilson score 95% interval of a proportion `successes / n`.
pub fn wilson95(successes: usize, n: usize) -> [f64; 2] {
    if n == 0 {
        return [0.0, 1.0];
    }
    let z = 1.959_963_984_540_054_f64;
    let n_f = n as f64;
    let p = successes as f64 / n_f;
    let denom = 1.0 + z * z / n_f;
    let centre = (p + z * z / (2.0 * n_f)) / denom;
    let half = z * (p * (1.0 - p) / n_f + z * z / (4.0 * n_f * n_f)).sqrt() / denom;
    [(centre - half).max(0.0), (centre + half).min(1.0)]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn summary_of_known_values() {
        let s = summarize(&[1.0, 2.0, 3.0, 4.0, f64::NAN]).unwrap();
        assert_eq!(s.n, 4);
        assert!((s.mean - 2.5).abs() < 1e-12);
        assert!((s.std - (5.0f64 / 3.0).sqrt()).abs() < 1e-12);
        let half = 3.182 * s.std / 2.0;
        assert!((s.ci95[1] - (2.5 + half)).abs() < 1e-12);
        assert!((s.median - 2.5).abs() < 1e-12);
        assert!(summarize(&[]).is_none());
        assert_eq!(summarize(&[7.0]).unwrap().ci95, [7.0, 7.0]);
    }

    #[test]
    fn t_quantiles_are_continuous_past_the_table() {
        assert!((t_quantile_975(31) - 2.040).abs() < 2e-3);
        assert!((t_quantile_975(60) - 2.000).abs() < 2e-3);
        assert!((t_quantile_975(1000) - 1.962).abs() < 2e-3);
    }

    #[test]
    fn wilson_interval() {
        // 29 of 30: the interval is about [0.833, 0.994].
        let [lo, hi] = wilson95(29, 30);
        assert!((lo - 0.8333).abs() < 2e-3, "{lo}");
        assert!((hi - 0.9941).abs() < 2e-3, "{hi}");
        assert_eq!(wilson95(0, 0), [0.0, 1.0]);
    }
}
