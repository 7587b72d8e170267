//! A tiny deterministic noise source (xorshift64* with Box-Muller), so a seed fixes a run.

/// Seeded pseudo-random numbers; not for cryptography.
#[derive(Clone, Debug)]
pub struct NoiseRng {
    state: u64,
}

impl NoiseRng {
    pub fn new(seed: u64) -> Self {
        // xorshift must not start at zero; mix the seed so nearby seeds diverge at once.
        let state = (seed ^ 0x9E37_79B9_7F4A_7C15).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        NoiseRng {
            state: state.max(1),
        }
    }

    fn next_u64(&mut self) -> u64 {
        let mut x = self.state;
        x ^= x >> 12;
        x ^= x << 25;
        x ^= x >> 27;
        self.state = x;
        x.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }

    /// Uniform in (0, 1].
    fn unit(&mut self) -> f64 {
        ((self.next_u64() >> 11) as f64 + 1.0) / (1u64 << 53) as f64
    }

    /// A normal sample with standard deviation `sigma` (0 gives exactly 0 and draws nothing).
    pub fn gaussian(&mut self, sigma: f64) -> f64 {
        if sigma == 0.0 {
            return 0.0;
        }
        let (u1, u2) = (self.unit(), self.unit());
        sigma * (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }

    /// Three independent samples.
    pub fn gaussian3(&mut self, sigma: f64) -> [f64; 3] {
        [
            self.gaussian(sigma),
            self.gaussian(sigma),
            self.gaussian(sigma),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equal_seeds_give_equal_streams_and_the_spread_is_right() {
        let mut a = NoiseRng::new(7);
        let mut b = NoiseRng::new(7);
        let samples: Vec<f64> = (0..20_000).map(|_| a.gaussian(2.0)).collect();
        assert!(samples.iter().all(|s| *s == b.gaussian(2.0)));
        let mean = samples.iter().sum::<f64>() / samples.len() as f64;
        let var = samples.iter().map(|s| (s - mean).powi(2)).sum::<f64>() / samples.len() as f64;
        assert!(mean.abs() < 0.05, "{mean}");
        assert!((var.sqrt() - 2.0).abs() < 0.05, "{var}");
    }
}
