//! The loop's timing statistics and the `telemetry/loop` health report built from them. The
//! histograms are preallocated (`health.rs`); the scheduler records into them and the tick
//! reads and clears a window of them, without allocating. A child module of `control_loop`,
//! so it reads the loop's private state without widening its interface.

use super::ControlLoop;
use crate::runtime::health::Histogram;
use stoch_protocol::telemetry::LoopHealth;

/// Loop timing kept for `telemetry/loop` and the benchmark.
#[derive(Clone, Debug, Default)]
pub struct LoopStats {
    pub lateness: Histogram,
    pub compute: Histogram,
    pub lateness_total: Histogram,
    pub compute_total: Histogram,
    pub overruns: u64,
    pub missed_ticks: u64,
}

impl ControlLoop {
    /// Loop health over the window since the last report; clears the window.
    pub(super) fn health(&mut self, stamp_ns: u64) -> LoopHealth {
        let s = &mut self.stats;
        let health = LoopHealth {
            tick: self.tick,
            stamp_ns,
            rate_hz: self.rate_hz,
            lateness_p50_us: s.lateness.quantile_us(0.5),
            lateness_p99_us: s.lateness.quantile_us(0.99),
            lateness_max_us: s.lateness.max_us(),
            compute_p50_us: s.compute.quantile_us(0.5),
            compute_p99_us: s.compute.quantile_us(0.99),
            compute_max_us: s.compute.max_us(),
            ticks: self.tick,
            overruns: s.overruns,
            missed_ticks: s.missed_ticks,
            i2c_errors: self.faults.i2c_errors,
            spi_errors: self.faults.spi_errors,
            telemetry_drops: self.channels.telemetry_drops,
        };
        s.lateness.clear();
        s.compute.clear();
        health
    }
}
