//! A healthy reader: counts `telemetry/joints` frames by their tick numbers (the loop publishes
//! one every tick it runs, numbered consecutively), so a lost frame is a gap in the sequence,
//! whatever the machine's speed; and keeps the largest delay from a frame's stamp to its
//! arrival (both on this machine's CLOCK_MONOTONIC).

use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use stoch_protocol::{JointsFrame, Keys, TelemetryKind, WireMessage};
use stoch_robot::runtime::clock::monotonic_now_ns;
use zenoh::{Session, Wait};

/// What a reader has seen so far.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Seen {
    /// Frames received.
    pub received: u64,
    /// The highest tick received (0 before the first).
    pub last_tick: u64,
    /// Ticks skipped over between consecutive frames: frames lost.
    pub lost: u64,
    /// Frames that came with a tick not above the last one (never expected).
    pub out_of_order: u64,
}

impl Seen {
    /// Frames lost between `self` (earlier) and `later`, by tick numbers.
    pub fn lost_until(&self, later: &Seen) -> u64 {
        later.lost - self.lost
    }
}

#[derive(Default)]
struct State {
    seen: Seen,
    max_delay_ns: u64,
}

pub struct TickCounter {
    state: Arc<Mutex<State>>,
    _subscriber: zenoh::pubsub::Subscriber<()>,
}

impl TickCounter {
    /// Subscribes `session` to the robot's `telemetry/joints`.
    pub fn new(session: &Session, keys: &Keys) -> TickCounter {
        let state = Arc::new(Mutex::new(State::default()));
        let shared = state.clone();
        let subscriber = session
            .declare_subscriber(keys.telemetry(TelemetryKind::Joints))
            .callback(move |sample| {
                let arrived_ns = monotonic_now_ns();
                let encoding = sample.encoding().to_string();
                let bytes = sample.payload().to_bytes();
                let Ok(frame) = JointsFrame::decode(Some(&encoding), &bytes) else {
                    return;
                };
                let Ok(mut s) = shared.lock() else { return };
                let seen = &mut s.seen;
                if seen.received > 0 && frame.tick <= seen.last_tick {
                    seen.out_of_order += 1;
                    return;
                }
                if seen.received > 0 {
                    seen.lost += frame.tick - seen.last_tick - 1;
                }
                seen.received += 1;
                seen.last_tick = frame.tick;
                s.max_delay_ns = s
                    .max_delay_ns
                    .max(arrived_ns.saturating_sub(frame.stamp_ns));
            })
            .wait()
            .unwrap_or_else(|e| panic!("subscribe to telemetry/joints: {e}"));
        TickCounter {
            state,
            _subscriber: subscriber,
        }
    }

    pub fn seen(&self) -> Seen {
        self.state.lock().map(|s| s.seen).unwrap_or_default()
    }

    /// The largest stamp-to-arrival delay since the last [`TickCounter::take_max_delay_s`], s.
    pub fn max_delay_s(&self) -> f64 {
        self.state
            .lock()
            .map(|s| s.max_delay_ns)
            .unwrap_or_default() as f64
            * 1e-9
    }

    /// The largest stamp-to-arrival delay since the last call, s.
    pub fn take_max_delay_s(&self) -> f64 {
        let mut s = self.state.lock().expect("the counter's lock");
        std::mem::take(&mut s.max_delay_ns) as f64 * 1e-9
    }

    /// Blocks until a frame of a tick past `tick` has arrived; panics after `timeout`.
    pub fn past(&self, tick: u64, timeout: Duration, what: &str) -> Seen {
        let deadline = Instant::now() + timeout;
        loop {
            let seen = self.seen();
            if seen.received > 0 && seen.last_tick > tick {
                return seen;
            }
            assert!(
                Instant::now() < deadline,
                "{what}: no telemetry past tick {tick} within {timeout:?} (seen {seen:?})"
            );
            std::thread::sleep(Duration::from_millis(10));
        }
    }
}
