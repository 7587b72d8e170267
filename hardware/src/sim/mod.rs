//! The simulated bus (docs/hardware.md, section The simulated bus): user-space chips behind the
//! embedded-hal 1.0 traits.
//!
//! A [`SimWorld`] holds register-level models of the PCA9685, the MPU-9150 with its AK8975, two
//! ADS1115 and the EMS22A chain, plus a [`Plant`] that turns the PCA9685's decoded pulses into
//! joint angles (and, for a physics plant, body motion), which the encoders and IMU then report:
//! [`KinematicPlant`] (a servo model per joint, the default) or the rigid-body plant of the
//! `stoch-physics` crate. [`SimBus`] hands out [`SimI2c`] and
//! [`SimSpi`] handles on it; [`SimHardware`] runs the real drivers on them. Faults are injected with
//! [`SimWorld::inject`]; [`Fault`] documents each one's reaction.

mod ads1115;
mod bus;
mod device;
mod encoders;
mod faults;
mod hardware;
mod imu;
mod mpu_dlpf;
mod mpu_fifo;
mod pca9685;
mod plant;
mod rng;
mod servo;
mod world;

pub use ads1115::Ads1115Model;
pub use bus::{I2cLogEntry, LoggedOp, SimBus, SimBusError, SimI2c, SimSpi};
pub use encoders::EncoderChainModel;
pub use faults::Fault;
pub use hardware::SimHardware;
pub use imu::{AkModel, MpuModel, AK_MEASUREMENT_S};
pub use mpu_dlpf::MpuDlpf;
pub use mpu_fifo::MpuFifo;
pub use pca9685::Pca9685Model;
pub use plant::{BodyState, GroundTruth, KinematicPlant, Plant};
pub use rng::NoiseRng;
pub use servo::{switch_pressed_at, target_for_pulse_us, ServoModel};
pub use world::SimWorld;
