//! Loop-timing statistics in preallocated histograms (no allocation per tick).

/// Buckets: 1 µs wide up to 2048 µs, then 64 µs wide up to about 133 ms.
const FINE_BUCKETS: usize = 2048;
const COARSE_BUCKETS: usize = 2048;
const COARSE_WIDTH_US: u64 = 64;

/// A fixed-size histogram of durations in µs.
#[derive(Clone, Debug)]
pub struct Histogram {
    counts: Box<[u32; FINE_BUCKETS + COARSE_BUCKETS]>,
    total: u64,
    max_ns: u64,
}

impl Default for Histogram {
    fn default() -> Self {
        Histogram {
            counts: Box::new([0; FINE_BUCKETS + COARSE_BUCKETS]),
            total: 0,
            max_ns: 0,
        }
    }
}

fn bucket_of(ns: u64) -> usize {
    let us = ns / 1000;
    if us < FINE_BUCKETS as u64 {
        us as usize
    } else {
        FINE_BUCKETS
            + (((us - FINE_BUCKETS as u64) / COARSE_WIDTH_US) as usize).min(COARSE_BUCKETS - 1)
    }
}

fn bucket_upper_us(bucket: usize) -> f64 {
    if bucket < FINE_BUCKETS {
        (bucket + 1) as f64
    } else {
        (FINE_BUCKETS as u64 + (bucket - FINE_BUCKETS + 1) as u64 * COARSE_WIDTH_US) as f64
    }
}

impl Histogram {
    pub fn record_ns(&mut self, ns: u64) {
        let bucket = bucket_of(ns);
        self.counts[bucket] = self.counts[bucket].saturating_add(1);
        self.total += 1;
        self.max_ns = self.max_ns.max(ns);
    }

    pub fn count(&self) -> u64 {
        self.total
    }

    pub fn max_us(&self) -> f64 {
        self.max_ns as f64 / 1000.0
    }

    /// The `q` quantile (0 to 1) in µs: the upper edge of its bucket, never above the max.
    pub fn quantile_us(&self, q: f64) -> f64 {
        if self.total == 0 {
            return 0.0;
        }
        let rank = ((q.clamp(0.0, 1.0) * self.total as f64).ceil() as u64).max(1);
        let mut seen = 0u64;
        for (bucket, count) in self.counts.iter().enumerate() {
            seen += u64::from(*count);
            if seen >= rank {
                return bucket_upper_us(bucket).min(self.max_us());
            }
        }
        self.max_us()
    }

    pub fn clear(&mut self) {
        self.counts.fill(0);
        self.total = 0;
        self.max_ns = 0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_are_bucket_edges_capped_at_the_max() {
        let mut h = Histogram::default();
        for us in 1..=100u64 {
            h.record_ns(us * 1000 + 300);
        }
        assert_eq!(h.quantile_us(0.5), 51.0);
        assert_eq!(h.quantile_us(0.99), 100.0);
        assert!((h.max_us() - 100.3).abs() < 1e-9);
        h.record_ns(50_000_000);
        assert!(h.quantile_us(1.0) <= 50_000.0 && h.quantile_us(1.0) > 49_000.0);
    }
}
