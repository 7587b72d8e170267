//! End-to-end tests: `stoch-robot` and `stoch-operator` as separate processes over TCP
//! loopback, peer to peer and through a router (a Zenoh router session in this process).
//! They need the built binaries: `cargo build --workspace --bins` first (`cargo test
//! --workspace` builds them too).

mod common;
mod hostile;
mod operator_loss;
mod reconnect;
mod round_trip;
mod support;
