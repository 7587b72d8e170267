//! What this machine's own stalls cost a 50 Hz loop: a thread of the test sleeping to absolute
//! deadlines, as the robot's scheduler does, counting the periods it missed. On a shared VM a
//! loop misses ticks in bursts even at SCHED_FIFO and with nothing else running, and that is
//! not the robot's doing.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

pub struct StallProbe {
    stop: Arc<AtomicBool>,
    thread: JoinHandle<u64>,
}

impl StallProbe {
    pub fn start(rate_hz: f64) -> StallProbe {
        let stop = Arc::new(AtomicBool::new(false));
        let flag = stop.clone();
        let period = Duration::from_secs_f64(1.0 / rate_hz);
        let thread = std::thread::spawn(move || {
            let (mut deadline, mut missed) = (Instant::now() + period, 0u64);
            while !flag.load(Ordering::Relaxed) {
                if let Some(wait) = deadline.checked_duration_since(Instant::now()) {
                    std::thread::sleep(wait);
                }
                let late = Instant::now().saturating_duration_since(deadline);
                let skipped = (late.as_nanos() / period.as_nanos()) as u32;
                missed += u64::from(skipped);
                deadline += period * (skipped + 1);
            }
            missed
        });
        StallProbe { stop, thread }
    }

    /// Stops it; returns the periods it missed.
    pub fn missed(self) -> u64 {
        self.stop.store(true, Ordering::Relaxed);
        self.thread.join().expect("the probe thread")
    }
}
