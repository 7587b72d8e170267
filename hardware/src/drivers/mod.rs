//! Drivers generic over embedded-hal 1.0 traits: the same code runs on Linux devices and on the
//! simulated bus.

pub mod ak8975;
pub mod attitude;
pub mod encoders;
pub mod imu;
pub mod limit_switches;
pub mod mpu9150;
pub mod servo_board;

pub use ak8975::Ak8975;
pub use attitude::{Attitude, AttitudeFilter};
pub use encoders::{EncoderCalibration, EncoderChain};
pub use imu::Imu;
pub use limit_switches::LimitSwitches;
pub use mpu9150::Mpu9150;
pub use servo_board::ServoBoard;
