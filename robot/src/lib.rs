//! Stoch robot: the pure control core and safety state machines, the real-time loop, and the
//! Zenoh node, each in its own room:
//!
//! - [`core`]: CPG, trajectories, filters, kinematics, limits, servo map (pure, no I/O);
//! - [`safety`]: modes, watchdog and faults (pure state machines driven by the loop);
//! - [`runtime`]: the loop thread, its clock, mailbox and telemetry ring;
//! - [`node`]: Zenoh (commands in, telemetry out, info, liveliness);
//! - [`launch`]: puts them together; [`plan`]: the offline planner; [`config`]: the file.

pub mod calibrate;
pub mod config;
pub mod core;
pub mod describe;
pub mod launch;
pub mod node;
pub mod plan;
pub mod recorder;
pub mod runtime;
pub mod safety;
pub mod sim_report;
