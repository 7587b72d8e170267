//! Percentiles, computed one way for every figure: the upper edge of the 1 µs bucket that holds
//! the rank ⌈q·n⌉, never above the maximum (as `runtime::health::Histogram::quantile_us`).

/// Quantiles of a histogram with 1 µs buckets: `counts[i]` holds samples in [i, i+1) µs;
/// `overflow` counts samples beyond the last bucket; `max_us` is the largest sample.
pub fn histogram_quantile_us(counts: &[u64], overflow: u64, max_us: f64, q: f64) -> Option<f64> {
    let total: u64 = counts.iter().sum::<u64>() + overflow;
    if total == 0 {
        return None;
    }
    let rank = ((q.clamp(0.0, 1.0) * total as f64).ceil() as u64).max(1);
    let mut seen = 0u64;
    for (bucket, count) in counts.iter().enumerate() {
        seen += count;
        if seen >= rank {
            return Some(((bucket + 1) as f64).min(max_us));
        }
    }
    Some(max_us)
}

/// p50, p99, p99.9 and max of a sample set, µs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Summary {
    pub count: usize,
    pub p50_us: f64,
    pub p99_us: f64,
    pub p999_us: f64,
    pub max_us: f64,
}

impl Summary {
    /// Exact order statistics (rank ⌈q·n⌉) of signed nanosecond samples, in µs.
    pub fn of_ns(samples: &[i64]) -> Option<Summary> {
        if samples.is_empty() {
            return None;
        }
        let mut sorted = samples.to_vec();
        sorted.sort_unstable();
        let at = |q: f64| {
            let rank = ((q * sorted.len() as f64).ceil() as usize).clamp(1, sorted.len());
            sorted[rank - 1] as f64 / 1000.0
        };
        Some(Summary {
            count: sorted.len(),
            p50_us: at(0.5),
            p99_us: at(0.99),
            p999_us: at(0.999),
            max_us: sorted[sorted.len() - 1] as f64 / 1000.0,
        })
    }

    pub fn of_unsigned_ns(samples: &[u64]) -> Option<Summary> {
        let signed: Vec<i64> = samples
            .iter()
            .map(|&ns| i64::try_from(ns).unwrap_or(i64::MAX))
            .collect();
        Summary::of_ns(&signed)
    }
}

/// The median of a few measurements.
pub fn median(values: &[f64]) -> Option<f64> {
    let mut sorted: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
    if sorted.is_empty() {
        return None;
    }
    sorted.sort_by(f64::total_cmp);
    let mid = sorted.len() / 2;
    Some(if sorted.len() % 2 == 1 {
        sorted[mid]
    } else {
        0.5 * (sorted[mid - 1] + sorted[mid])
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use stoch_robot::runtime::health::Histogram;

    #[test]
    fn histogram_quantiles_agree_with_the_loop_histogram() {
        let mut ours = Histogram::default();
        let mut counts = vec![0u64; 200];
        for us in [3u64, 3, 4, 7, 7, 7, 9, 12, 40, 150] {
            ours.record_ns(us * 1000 + 250);
            counts[us as usize] += 1;
        }
        for q in [0.5, 0.9, 0.99, 0.999] {
            let theirs = histogram_quantile_us(&counts, 0, 150.25, q);
            assert_eq!(theirs, Some(ours.quantile_us(q)), "q = {q}");
        }
        assert_eq!(histogram_quantile_us(&counts, 0, 150.25, 0.5), Some(8.0));
    }

    #[test]
    fn overflow_rank_gives_the_max_and_empty_gives_none() {
        let counts = [0u64, 5, 4];
        assert_eq!(histogram_quantile_us(&counts, 1, 950.0, 0.99), Some(950.0));
        assert_eq!(histogram_quantile_us(&counts, 1, 950.0, 0.5), Some(2.0));
        assert_eq!(histogram_quantile_us(&[0, 0], 0, 0.0, 0.5), None);
    }

    #[test]
    fn summary_uses_exact_ranks() {
        let samples: Vec<i64> = (1..=1000).map(|k| k * 1000).collect();
        let s = Summary::of_ns(&samples).unwrap();
        assert_eq!(
            (s.p50_us, s.p99_us, s.p999_us, s.max_us),
            (500.0, 990.0, 999.0, 1000.0)
        );
        assert_eq!(median(&[3.0, 1.0, 2.0]), Some(2.0));
    }
}
