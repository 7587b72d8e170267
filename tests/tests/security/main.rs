//! Security tests (README.md, section Security): the robot configurations shipped in
//! `deploy/zenoh/` (user/password plus an access-control list; mutual TLS plus an anonymous
//! read-only listener) run by a robot started in-process, with credentials and certificates
//! made at test time (`stoch-operator gen-certs`'s code). Each proves that the operator
//! commands, that a viewer reads telemetry but its commands take no effect, and that wrong or
//! missing credentials are refused.
//!
//! `cargo test -p stoch-tests --test security`

mod certs;
mod configs;
mod flags;
mod mtls;
mod roles;
mod support;
mod usrpwd;
