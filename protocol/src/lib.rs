//! Stoch wire protocol v1 (DESIGN.md section 3).
//!
//! This crate depends on neither zenoh nor tokio so that any tool can use it.

pub mod setpoint;

pub use setpoint::{Gait, Mode, Setpoints, UnknownName};
