//! Absolute-deadline scheduling of the loop (the contract, in the manner of tokio's
//! `time::interval` docs):
//!
//! - Deadlines are `start + k · period`; a tick never drifts by the time the last one took.
//! - A tick that wakes late still runs, at once; its lateness is recorded.
//! - If whole periods passed (the loop stalled), the deadlines in between are skipped, not
//!   run in a burst: they are counted as missed and the tick's dt covers the gap.
//! - A tick that ends after the next deadline counts as an overrun.

use super::clock::Clock;
use super::control_loop::{ControlLoop, TickTiming};

/// How a run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RunSummary {
    pub ticks: u64,
    pub missed_ticks: u64,
    pub overruns: u64,
}

/// Runs `control` until it reports that a shutdown is complete, or for `max_ticks` ticks.
pub fn run(control: &mut ControlLoop, clock: &mut dyn Clock, max_ticks: Option<u64>) -> RunSummary {
    let period_ns = (1e9 / control.rate_hz()).round() as u64;
    let mut deadline_ns = clock.now_ns() + period_ns;
    let mut previous_deadline_ns = deadline_ns - period_ns;
    let mut ticks = 0u64;
    loop {
        clock.sleep_until_ns(deadline_ns);
        let woke_ns = clock.now_ns();
        let late_ns = woke_ns.saturating_sub(deadline_ns);
        let skipped = late_ns / period_ns;
        if skipped > 0 {
            deadline_ns += skipped * period_ns;
            control.stats.missed_ticks += skipped;
        }
        control
            .stats
            .lateness
            .record_ns(woke_ns.saturating_sub(deadline_ns));
        control
            .stats
            .lateness_total
            .record_ns(woke_ns.saturating_sub(deadline_ns));
        let dt_s = (deadline_ns - previous_deadline_ns) as f64 * 1e-9;
        let keep_running = control.tick(TickTiming {
            now_ns: woke_ns,
            dt_s,
        });
        let done_ns = clock.now_ns();
        control
            .stats
            .compute
            .record_ns(done_ns.saturating_sub(woke_ns));
        control
            .stats
            .compute_total
            .record_ns(done_ns.saturating_sub(woke_ns));
        previous_deadline_ns = deadline_ns;
        deadline_ns += period_ns;
        if done_ns > deadline_ns {
            control.stats.overruns += 1;
        }
        ticks += 1;
        if !keep_running || max_ticks.is_some_and(|m| ticks >= m) {
            return RunSummary {
                ticks,
                missed_ticks: control.stats.missed_ticks,
                overruns: control.stats.overruns,
            };
        }
    }
}
