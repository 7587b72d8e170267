//! Helpers shared by the tests: ports, ids, session options.

use stoch_operator::tui::lane::{zenoh_publisher, Lanes, Published};
use stoch_operator::SessionOptions;
use tokio::sync::mpsc::{unbounded_channel, UnboundedReceiver};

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

/// Both publisher lanes on `session`, naming `operator` as the sender, and their reports (call
/// inside a tokio runtime).
pub fn spawn_lanes(
    session: &zenoh::Session,
    operator: &str,
) -> (Lanes, UnboundedReceiver<Published>) {
    let (report_tx, reports) = unbounded_channel();
    let publisher = zenoh_publisher(
        session.clone(),
        tokio::runtime::Handle::current(),
        operator.to_string(),
    );
    (Lanes::spawn(publisher, report_tx).expect("lanes"), reports)
}
