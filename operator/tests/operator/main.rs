//! The operator's one integration-test binary (each test binary links zenoh, so there is one).
//!
//! Most tests that need a robot on the wire use [`fake_robot::FakeRobot`], a wire-level fake (not
//! the real robot): it speaks the protocol through `stoch-protocol`, nothing more. `real_robot`
//! runs the same commands against the real robot on the simulated bus, started in-process.

mod authority;
mod body;
mod cli;
mod common;
mod estop;
mod fake_robot;
mod fixture;
mod foxglove;
mod gamepad;
mod gamepad_reducer;
mod gamepad_velocity;
mod heartbeat;
// These two start the real robot in-process, which only the `demo` feature links.
#[cfg(feature = "demo")]
mod hold;
mod keys;
mod outbox;
#[cfg(feature = "demo")]
mod real_robot;
mod record;
mod reducer;
mod render;
mod send;
mod session;
mod velocity;
mod watch;
