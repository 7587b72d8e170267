//! Modes and safety (docs/safety.md), as pure state machines the loop drives each tick.
//!
//! Like the control core, nothing here reads a clock, touches a device or allocates: the loop
//! passes in the time, the sensor readings and the latest commands, and gets back what to
//! actuate and which events to report. That keeps every rule testable with an injected clock.

pub mod config;
pub mod events;
pub mod faults;
pub mod modes;
pub mod ramp;
pub mod watchdog;

pub use config::SafetyConfig;
pub use events::{FaultCode, FaultSet, LoopEvent, ModeReason};
pub use faults::FaultMonitor;
pub use modes::{Actuation, ModeMachine};
pub use watchdog::{OperatorToken, OperatorWatchdog};
