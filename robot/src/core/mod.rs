//! The pure control core (DESIGN.md section 4): no clock, no I/O, no threads.
//!
//! Everything here is plain data and functions of (setpoints, time step). The loop, the
//! hardware and the network live elsewhere and feed this through [`Controller::step`].
//! Nothing in the per-tick path allocates, so the same code runs in the real-time loop.

pub mod config;
pub mod controller;
pub mod cpg;
pub mod foot_filter;
pub mod gait;
pub mod geometry;
pub mod kinematics;
pub mod limits;
pub mod output;
pub mod params;
pub mod servo;
pub mod speed;
pub mod trajectory;
pub mod turning;

pub use config::{ConfigError, ControlConfig};
pub use controller::Controller;
pub use geometry::{FootPosition, Leg, LegJoints, JOINT_COUNT, LEG_COUNT};
pub use output::{LegFlags, LegOutput, TickOutput};
