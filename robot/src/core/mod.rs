//! The pure control core (docs/control-law.md): no clock, no I/O, no threads.
//!
//! Everything here is plain data and functions of (setpoints, time step). The loop, the
//! hardware and the network live elsewhere and feed this through [`Controller::step`].
//! Nothing in the per-tick path allocates, so the same code runs in the real-time loop.
//!
//! Transcendental functions (sin, cos, exp, acos, atan2, hypot) come from the `libm` crate, not
//! from `f64`'s methods: those call the platform's C library, whose last bits differ between
//! architectures and glibc versions, and a flight recording made on the Pi must replay bit for
//! bit on a laptop (docs/recorder.md).

pub mod attitude;
pub mod config;
pub mod controller;
pub mod cpg;
pub mod foot_filter;
pub mod gait;
pub mod geometry;
pub mod kinematics;
pub mod limits;
pub mod odometry;
pub mod output;
pub mod params;
pub mod servo;
pub mod slip;
pub mod speed;
pub mod trajectory;
pub mod turning;
pub mod velocity;
pub mod velocity_map;

pub use config::{ConfigError, ControlConfig};
pub use controller::Controller;
pub use geometry::{FootPosition, Leg, LegJoints, JOINT_COUNT, LEG_COUNT};
pub use output::{LegFlags, LegOutput, TickOutput};
