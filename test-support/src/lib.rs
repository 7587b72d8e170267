//! What the Stoch test suites share, in one place (it depends on none of the Stoch crates, so
//! any of them may use it as a dev-dependency without a cycle):
//!
//! - [`free_port`], [`endpoint`] and [`unique_id`]: a TCP port and a robot or operator id that
//!   no parallel test uses;
//! - [`zenoh_config`] (feature `zenoh`): a session configuration with multicast and gossip
//!   scouting off, so parallel tests never find each other;
//! - [`alloc`]: a global allocator that counts, per thread, allocations and the largest one;
//! - [`proxy`]: a TCP proxy that paces one direction, a slow link between a reader and a robot.

pub mod alloc;
pub mod proxy;

use std::sync::atomic::{AtomicU32, Ordering};

/// A TCP port on 127.0.0.1 that nobody listened on a moment ago (the OS picks it).
pub fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .map(|a| a.port())
        .expect("a free port on 127.0.0.1")
}

/// `tcp/127.0.0.1:<port>`.
pub fn endpoint(port: u16) -> String {
    format!("tcp/127.0.0.1:{port}")
}

/// An id (robot or operator) no other test of any process uses: `<prefix>-<pid>-<n>`, which
/// keeps to the id rule `[a-z0-9][a-z0-9_-]{0,31}` for a short lower-case prefix.
pub fn unique_id(prefix: &str) -> String {
    static NEXT: AtomicU32 = AtomicU32::new(0);
    format!(
        "{prefix}-{}-{}",
        std::process::id(),
        NEXT.fetch_add(1, Ordering::SeqCst)
    )
}

/// A Zenoh configuration for tests: `mode` ("peer", "client" or "router"), these endpoints,
/// and no multicast or gossip scouting.
#[cfg(feature = "zenoh")]
pub fn zenoh_config(mode: &str, listen: &[String], connect: &[String]) -> zenoh::Config {
    try_zenoh_config(mode, listen, connect).unwrap_or_else(|e| panic!("{e}"))
}

/// [`zenoh_config`], or which setting zenoh refused (for tools such as the benchmarks, which
/// report errors instead of panicking).
#[cfg(feature = "zenoh")]
pub fn try_zenoh_config(
    mode: &str,
    listen: &[String],
    connect: &[String],
) -> Result<zenoh::Config, String> {
    let list = |l: &[String]| serde_json::to_string(l).unwrap_or_else(|_| "[]".into());
    let mut config = zenoh::Config::default();
    for (key, value) in [
        ("mode", format!("\"{mode}\"")),
        ("scouting/multicast/enabled", "false".into()),
        ("scouting/gossip/enabled", "false".into()),
        ("listen/endpoints", list(listen)),
        ("connect/endpoints", list(connect)),
    ] {
        config
            .insert_json5(key, &value)
            .map_err(|e| format!("zenoh setting {key} = {value}: {e}"))?;
    }
    Ok(config)
}
