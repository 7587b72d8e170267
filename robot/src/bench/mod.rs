//! Benchmarks of DESIGN.md section 7 (`stoch-robot bench ...`): they measure and report, and
//! never fail on slowness. Each one has a short mode that `.ci/run` runs so it cannot rot.
//!
//! - [`loop_timing`]: the real loop on the simulated bus against `cyclictest` ([`cyclictest`]);
//! - [`latency`]: command put → arrival → applying tick, beside raw Zenoh put → callback;
//! - [`telemetry`]: loss and latency of one robot at 50 Hz, and N robots through one router;
//! - [`cost`]: resident memory and stripped binary sizes;
//! - [`tick`]: the control tick against the same tick in Python with numpy;
//! - [`report`]: figures, targets, machine information, JSON and text output.

pub mod cost;
pub mod cyclictest;
pub mod latency;
pub mod loop_timing;
pub mod operator;
pub mod procs;
pub mod report;
pub mod stats;
pub mod telemetry;
pub mod tick;

use std::time::{Duration, Instant};

/// Prints a line per second on stderr while `until` has not passed; `poll` runs every 100 ms
/// and may end the wait early by returning false.
pub fn wait_with_progress(label: &str, total: Duration, mut poll: impl FnMut() -> bool) {
    let start = Instant::now();
    let mut next_line = Duration::from_secs(1);
    while start.elapsed() < total {
        std::thread::sleep(Duration::from_millis(100).min(total.saturating_sub(start.elapsed())));
        if !poll() {
            return;
        }
        if start.elapsed() >= next_line {
            eprintln!(
                "bench {label}: {:.0}/{:.0} s",
                start.elapsed().as_secs_f64(),
                total.as_secs_f64()
            );
            next_line += Duration::from_secs(1);
        }
    }
}

/// The directory of the running binary's build profile's parent (`target/`), if recognisable.
pub fn target_dir() -> Option<std::path::PathBuf> {
    let exe = std::env::current_exe().ok()?;
    let profile_dir = exe.parent()?;
    // target/release/stoch-robot or target/release/deps/stoch_robot-... (tests)
    let profile_dir = if profile_dir.ends_with("deps") {
        profile_dir.parent()?
    } else {
        profile_dir
    };
    Some(profile_dir.parent()?.to_path_buf())
}

/// The workspace root: where `bench/numpy_tick.py` lives.
pub fn workspace_root() -> std::path::PathBuf {
    let built = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let candidates = [
        std::env::current_dir().ok(),
        target_dir().and_then(|t| t.parent().map(|p| p.to_path_buf())),
        Some(built),
    ];
    candidates
        .into_iter()
        .flatten()
        .find(|dir| dir.join("bench/numpy_tick.py").is_file())
        .unwrap_or_else(|| std::path::PathBuf::from("."))
}
