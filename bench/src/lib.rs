//! Benchmarks of BENCHMARKS.md (`stoch-bench ...`): they measure and report, and never fail on
//! slowness. Each one has a short mode that `.ci/run` runs so it cannot rot.
//!
//! They live in their own crate so that the robot library (and everything linking it, such as
//! the operator's demo) carries no measuring code. What they need of the robot is its public
//! library API; the benchmarks that need a robot *process* (`telemetry`, `scale`, `cost`) start
//! the `stoch-robot` binary built beside this one ([`robot_binary`]).
//!
//! - [`loop_timing`]: the real loop on the simulated bus against `cyclictest` ([`cyclictest`]);
//! - [`latency`]: command put → arrival → applying tick, beside raw Zenoh put → callback;
//! - [`telemetry`]: loss and latency of one robot at 50 Hz, and N robots through one router;
//! - [`cost`]: resident memory and stripped binary sizes;
//! - [`tick`]: the control tick against the same tick in Python with numpy;
//! - [`foxglove`]: the live Foxglove bridge's rate and latency, and what it costs the robot;
//! - [`slow_readers`]: what a frozen reader and one behind a slow link cost the others;
//! - [`report`]: figures, targets, machine information, JSON and text output.

pub mod cost;
pub mod cyclictest;
pub mod foxglove;
pub mod latency;
pub mod loop_timing;
pub mod operator;
pub mod procs;
pub mod report;
pub mod slow_readers;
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

/// The running binary's build profile directory (`target/release`), if recognisable.
pub fn profile_dir() -> Option<std::path::PathBuf> {
    let exe = std::env::current_exe().ok()?;
    let dir = exe.parent()?;
    // target/release/stoch-bench, or target/release/deps/stoch_bench-... (tests, benches)
    let dir = if dir.ends_with("deps") {
        dir.parent()?
    } else {
        dir
    };
    Some(dir.to_path_buf())
}

/// The directory of the running binary's build profile's parent (`target/`), if recognisable.
pub fn target_dir() -> Option<std::path::PathBuf> {
    Some(profile_dir()?.parent()?.to_path_buf())
}

/// The environment variable that names the `stoch-robot` binary the process benchmarks start.
pub const ROBOT_BINARY_ENV: &str = "STOCH_BENCH_ROBOT";

/// The `stoch-robot` binary that `telemetry`, `scale` and `cost` start and measure:
/// `$STOCH_BENCH_ROBOT` if set, else the one in this binary's profile directory (where
/// `cargo build --release --workspace --bins` puts both). Cargo cannot make one package's
/// binary a build input of another's on stable, so a missing one is an error that says how to
/// build it, rather than a silent fallback to some other, possibly stale, robot.
pub fn robot_binary() -> Result<std::path::PathBuf, String> {
    if let Some(path) = std::env::var_os(ROBOT_BINARY_ENV) {
        let path = std::path::PathBuf::from(path);
        return if path.is_file() {
            Ok(path)
        } else {
            Err(format!(
                "${ROBOT_BINARY_ENV} is {}, which is not a file",
                path.display()
            ))
        };
    }
    let dir = profile_dir().ok_or("cannot tell where this program was built")?;
    let path = dir.join("stoch-robot");
    if path.is_file() {
        Ok(path)
    } else {
        // Cargo names the profile directory after the profile, except `dev`, which is `debug`.
        let build = match dir.file_name().and_then(|n| n.to_str()) {
            Some("debug") => "`cargo build -p stoch-robot`".to_string(),
            Some("release") => "`cargo build --release -p stoch-robot`".to_string(),
            Some("profiling") => "`cargo build --profile profiling -p stoch-robot`".to_string(),
            _ => "cargo, with the profile stoch-bench was built with".to_string(),
        };
        Err(format!(
            "{} does not exist: build it with {build} \
             (or set ${ROBOT_BINARY_ENV} to a stoch-robot binary)",
            path.display()
        ))
    }
}

/// The workspace root: where `bench/numpy_tick.py` lives.
pub fn workspace_root() -> std::path::PathBuf {
    // This crate is the `bench/` folder itself, so its parent is the workspace root.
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
