//! The flood itself: hostile samples put as fast as the pacing allows, bounded in count and
//! time, every one of them checked to be one the robot must reject.

use std::time::{Duration, Instant};

use stoch_protocol::Keys;
use stoch_tests::wait::put;

use super::inputs::{crafted, oversized, random, Hostile, Rng};

/// At most this many puts, for at most this long, paced to this rate.
pub const MAX_PUTS: usize = 15_000;
pub const FLOOD: Duration = Duration::from_secs(3);
pub const RATE_PER_S: f64 = 5_000.0;

/// What the flood sent.
pub struct Flood {
    pub sent: usize,
    /// Random samples that happened to be valid commands, so were not sent.
    pub skipped: usize,
    pub seconds: f64,
    pub ended: Instant,
}

/// One sample in a hundred is oversized, half are random, the rest crafted, in turn.
fn next_sample(n: usize, keys: &Keys, crafted: &[Hostile], rng: &mut Rng) -> (Hostile, usize) {
    match n % 100 {
        0 => (oversized(keys, rng, n / 100), 0),
        k if k % 2 == 1 => random_rejected(keys, rng),
        _ => (crafted[n % crafted.len()].clone(), 0),
    }
}

/// A random sample that the robot must reject (random bytes are sometimes a valid command:
/// those are skipped and counted).
fn random_rejected(keys: &Keys, rng: &mut Rng) -> (Hostile, usize) {
    let mut skipped = 0;
    loop {
        let h = random(keys, rng);
        if h.is_rejected() {
            return (h, skipped);
        }
        skipped += 1;
    }
}

/// Floods the robot's `cmd/` keys from `session`.
pub fn flood(session: &zenoh::Session, keys: &Keys) -> Flood {
    let crafted = crafted(keys);
    for h in &crafted {
        assert!(
            h.is_rejected(),
            "the crafted {h:?} must be one the robot rejects"
        );
    }
    let mut rng = Rng::new(0x5eed_0000 ^ u64::from(std::process::id()));
    let (start, mut sent, mut skipped) = (Instant::now(), 0, 0);
    while sent < MAX_PUTS && start.elapsed() < FLOOD {
        let (sample, passed_over) = next_sample(sent, keys, &crafted, &mut rng);
        skipped += passed_over;
        put(
            session,
            &sample.key,
            sample.encoding.as_deref(),
            sample.payload,
        );
        sent += 1;
        let due = start + Duration::from_secs_f64(sent as f64 / RATE_PER_S);
        if let Some(wait) = due.checked_duration_since(Instant::now()) {
            std::thread::sleep(wait);
        }
    }
    Flood {
        sent,
        skipped,
        seconds: start.elapsed().as_secs_f64(),
        ended: Instant::now(),
    }
}
