//! The loop's clock, injected so tests can run the real loop on simulated time.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;

/// A monotonic clock with absolute-deadline sleeping.
pub trait Clock: Send {
    /// Monotonic time, ns (CLOCK_MONOTONIC, so other processes on the machine agree).
    fn now_ns(&self) -> u64;
    /// Sleeps until the monotonic time reaches `deadline_ns` (returns at once if it has).
    fn sleep_until_ns(&mut self, deadline_ns: u64);
}

/// CLOCK_MONOTONIC now, ns.
pub fn monotonic_now_ns() -> u64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes one timespec into memory we own.
    unsafe { libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut ts) };
    (ts.tv_sec as u64)
        .saturating_mul(1_000_000_000)
        .saturating_add(ts.tv_nsec as u64)
}

/// The real clock: `clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME)`, so the loop's period
/// does not drift by the time each tick takes (as a relative sleep would).
#[derive(Clone, Copy, Debug, Default)]
pub struct MonotonicClock;

impl Clock for MonotonicClock {
    fn now_ns(&self) -> u64 {
        monotonic_now_ns()
    }

    fn sleep_until_ns(&mut self, deadline_ns: u64) {
        let ts = libc::timespec {
            tv_sec: (deadline_ns / 1_000_000_000) as libc::time_t,
            tv_nsec: (deadline_ns % 1_000_000_000) as libc::c_long,
        };
        loop {
            // SAFETY: clock_nanosleep reads one timespec we own; no remainder is requested.
            let rc = unsafe {
                libc::clock_nanosleep(
                    libc::CLOCK_MONOTONIC,
                    libc::TIMER_ABSTIME,
                    &ts,
                    std::ptr::null_mut(),
                )
            };
            if rc != libc::EINTR {
                return;
            }
        }
    }
}

/// A clock that tests move by hand: sleeping jumps to the deadline plus an optional lateness,
/// so a loop runs as fast as the CPU allows, deterministically.
#[derive(Clone, Debug, Default)]
pub struct ManualClock {
    now_ns: Arc<AtomicU64>,
    lateness_ns: Arc<AtomicU64>,
}

impl ManualClock {
    pub fn new(start_ns: u64) -> Self {
        ManualClock {
            now_ns: Arc::new(AtomicU64::new(start_ns)),
            lateness_ns: Arc::new(AtomicU64::new(0)),
        }
    }

    /// Moves time forward (e.g. to simulate a stall).
    pub fn advance_ns(&self, ns: u64) {
        self.now_ns.fetch_add(ns, Ordering::SeqCst);
    }

    /// Every later wake-up comes this long after its deadline.
    pub fn set_lateness_ns(&self, ns: u64) {
        self.lateness_ns.store(ns, Ordering::SeqCst);
    }
}

impl Clock for ManualClock {
    fn now_ns(&self) -> u64 {
        self.now_ns.load(Ordering::SeqCst)
    }

    fn sleep_until_ns(&mut self, deadline_ns: u64) {
        let wake = deadline_ns + self.lateness_ns.load(Ordering::SeqCst);
        self.now_ns.fetch_max(wake, Ordering::SeqCst);
    }
}
