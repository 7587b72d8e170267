//! Helpers shared by the tests: ports, ids, session options.

use stoch_operator::SessionOptions;

pub use stoch_test_support::free_port;

/// `tcp/127.0.0.1:<free port>`.
pub fn free_endpoint() -> String {
    format!("tcp/127.0.0.1:{}", free_port())
}

/// A robot id no other test uses.
pub fn unique_robot(prefix: &str) -> String {
    stoch_test_support::unique_id(prefix)
}

/// Peer mode, connecting to `endpoints`, no scouting.
pub fn operator_session(endpoints: &[&str]) -> SessionOptions {
    SessionOptions {
        connect: endpoints.iter().map(|e| e.to_string()).collect(),
        ..SessionOptions::loopback(endpoints[0])
    }
}
