//! End-to-end tests: `stoch-robot` and `stoch-operator` as separate processes over TCP
//! loopback, peer to peer and through a router (a Zenoh router session in this process).
//! They need the built binaries: `cargo build --workspace --bins` first (`cargo test
//! --workspace` builds them too).

mod authority;
mod common;
mod dashboard;
mod hardening;
mod hostile;
mod operator_loss;
mod reconnect;
mod recorder;
mod round_trip;
mod slow_readers;
mod support;
