//! Stoch robot: the pure control core, and (in later rooms) the hardware, the real-time loop
//! and the Zenoh node.

pub mod config;
pub mod core;
pub mod plan;
