//! Shared support for the process-level tests of this crate (`tests/e2e/`, `tests/security/`).
//!
//! - [`bins`]: the built `stoch-robot` and `stoch-operator` next to the test executable;
//! - [`procs`]: those binaries as child processes with unique ports and ids, killed on drop,
//!   their standard output read line by line with arrival times;
//! - [`net`]: free ports, unique ids, client sessions with multicast and gossip scouting off,
//!   and an in-process Zenoh router that can be closed and reopened on the same port;
//! - [`wait`]: waiting for a robot's liveliness before the first send, decoded subscriptions
//!   whose every receive has a deadline, and publishing commands.
//!
//! Everything here panics with a sentence saying what did not happen: it is test support.

pub mod bins;
pub mod net;
pub mod procs;
pub mod wait;

pub use net::{free_port, unique_id, Router};
pub use procs::{OperatorProc, Proc, RobotNet, RobotProc, RobotSpec};
pub use wait::{wait_for_robot, Feed};

use std::time::Duration;

/// The longest any single wait in these tests takes before it fails.
pub const TIMEOUT: Duration = Duration::from_secs(15);
