//! Helpers shared by the tests: ports, ids, session options.

use std::sync::atomic::{AtomicU32, Ordering};
use stoch_operator::SessionOptions;

/// A TCP port on 127.0.0.1 that was free a moment ago.
pub fn free_port() -> u16 {
    let listener = std::net::TcpListener::bind("127.0.0.1:0").expect("bind 127.0.0.1:0");
    listener.local_addr().expect("local addr").port()
}

/// `tcp/127.0.0.1:<free port>`.
pub fn free_endpoint() -> String {
    format!("tcp/127.0.0.1:{}", free_port())
}

/// A robot id no other test uses.
pub fn unique_robot(prefix: &str) -> String {
    static N: AtomicU32 = AtomicU32::new(0);
    format!(
        "{prefix}-{}-{}",
        std::process::id(),
        N.fetch_add(1, Ordering::Relaxed)
    )
}

/// Peer mode, connecting to `endpoints`, no scouting.
pub fn operator_session(endpoints: &[&str]) -> SessionOptions {
    SessionOptions {
        connect: endpoints.iter().map(|e| e.to_string()).collect(),
        ..SessionOptions::loopback(endpoints[0])
    }
}
