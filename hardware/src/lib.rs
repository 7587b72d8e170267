//! The Stoch hardware layer (docs/hardware.md): drivers for the servo board, the encoders, the
//! IMU and the limit switches, written against embedded-hal 1.0, and a register-level simulated bus
//! they run on unchanged.
//!
//! The control loop owns one [`RobotHardware`]: [`PiHardware`] on the robot (`--hardware pi`) or
//! [`SimHardware`] anywhere (`--sim`, the default); [`open_hardware`] picks one from a
//! [`HardwareKind`]. Each tick it calls [`RobotHardware::read_sensors`], then
//! [`RobotHardware::write_servo_counts`] (or [`RobotHardware::relax`]), then
//! [`RobotHardware::advance_simulation`]. Nothing there allocates or panics; failures come back as
//! [`HwError`] values for the loop to count.

pub mod config;
pub mod drivers;
pub mod error;
pub mod hardware;
#[cfg(target_os = "linux")]
pub mod linux;
pub mod readings;
pub mod rig;
pub mod shared;
pub mod sim;

pub use config::{Direction, HardwareConfig};
pub use error::{BusErrorClass, Device, HwError, InitError};
pub use hardware::{open_hardware, HardwareKind, RobotHardware};
#[cfg(target_os = "linux")]
pub use linux::PiHardware;
pub use readings::{
    ImuReading, JointReading, LimitReading, ReadReport, SensorReadings, JOINT_COUNT,
};
pub use rig::Rig;
pub use shared::SharedI2c;
pub use sim::{Fault, SimBus, SimHardware, SimWorld};
