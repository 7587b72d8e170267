//! The physics simulation, headless: [`SimRun`] drives the real loop on the physics plant with an
//! injected clock, and `stoch-robot sim-report` ([`report::run`]) runs the gait report on it
//! (SIMULATION.md): every gait over frequency, turning, amplitude and every transition pair.

mod metrics;
pub mod odometry_run;
mod plots;
pub mod report;
mod rig;
pub mod runs;
pub mod terrain_runs;
pub mod velocity;

pub use metrics::{RunMetrics, TracePoint};
pub use rig::{SimRun, TickSample};
