//! Typed hardware errors.
//!
//! Every error is `Copy` and carries no heap data, so the real-time loop can return, count and
//! store them without allocating. Each one prints as a sentence that tells the user what to check.
//! Start-up failures (opening device files) use [`InitError`] instead, which may allocate.

use embedded_hal::i2c::{self, ErrorKind as I2cErrorKind, NoAcknowledgeSource};
use embedded_hal::spi::ErrorKind as SpiErrorKind;

use crate::readings::joint_name;

/// The physical device an error came from, so the loop can count errors per device.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Device {
    /// The PCA9685 PWM board driving the eight servos.
    ServoBoard,
    /// The MPU-9150's accelerometer and gyro (MPU-6050 core).
    Imu,
    /// The AK8975 magnetometer inside the MPU-9150, reached through the I2C bypass.
    Magnetometer,
    /// One of the ADS1115 limit-switch ADCs; `index` 0 serves joints 0 to 3, 1 serves joints 4 to 7.
    LimitAdc { index: u8 },
    /// The daisy-chained EMS22A encoders on SPI.
    EncoderChain,
}

impl core::fmt::Display for Device {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Device::ServoBoard => f.write_str("the servo board (PCA9685)"),
            Device::Imu => f.write_str("the IMU (MPU-9150)"),
            Device::Magnetometer => f.write_str("the magnetometer (AK8975)"),
            Device::LimitAdc { index } => write!(f, "limit-switch ADC {index} (ADS1115)"),
            Device::EncoderChain => f.write_str("the encoder chain (EMS22A)"),
        }
    }
}

/// A hardware error the loop counts, retries and reports. Drivers never panic on bus data.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum HwError {
    #[error(
        "{device} at I2C address {address:#04x} did not acknowledge: check its power, its SDA/SCL \
         wiring and its address jumpers"
    )]
    I2cNack { device: Device, address: u8 },
    #[error(
        "the I2C transfer to {device} at address {address:#04x} timed out: the bus may be held low by \
         a device; check the wiring and power-cycle the I2C devices"
    )]
    I2cTimeout { device: Device, address: u8 },
    #[error(
        "the I2C bus failed while talking to {device} at address {address:#04x} ({kind}): check the \
         pull-ups, the cable length and the bus speed"
    )]
    I2cBus {
        device: Device,
        address: u8,
        kind: I2cErrorKind,
    },
    #[error(
        "the SPI transfer to the encoder chain failed ({kind}): check that SPI is enabled and that \
         the encoders are powered"
    )]
    Spi { kind: SpiErrorKind },
    #[error(
        "the encoder of joint {} ({}) failed its parity check: a noisy or loose line in the \
         daisy chain; check the SPI wiring", .joint, joint_name(*.joint)
    )]
    EncoderParity { joint: usize },
    #[error(
        "the encoder of joint {} ({}) reports status bits {:#07b} (OCF COF LIN MagINC MagDEC): the \
         magnet is missing, misaligned or out of range", .joint, joint_name(*.joint), .bits
    )]
    EncoderStatus { joint: usize, bits: u8 },
    #[error(
        "the IMU (MPU-9150) is lost: {consecutive_failures} reads in a row failed; attitude is not \
         updated until it answers again; check its cable"
    )]
    ImuLost { consecutive_failures: u32 },
    #[error(
        "the IMU (MPU-9150) returned all-zero data, as after a power glitch that reset it to sleep; \
         it is re-initialised on the next read"
    )]
    ImuReset,
    #[error(
        "{device} at I2C address {address:#04x} identifies as {found:#04x}, expected {expected:#04x}: \
         another chip is at that address; check the address setting"
    )]
    WrongDevice {
        device: Device,
        address: u8,
        found: u8,
        expected: u8,
    },
    #[error(
        "the magnetometer (AK8975) overflowed (field above 1229 uT): keep magnets and motor leads away \
         from the IMU"
    )]
    MagnetometerOverflow,
    #[error(
        "servo count {count} for PCA9685 channel {channel} is out of range 0 to 4095: the pulse-to-count \
         mapping is wrong"
    )]
    InvalidCount { channel: u8, count: u16 },
    #[error("invalid hardware setting: {what}")]
    InvalidSetting { what: &'static str },
}

impl HwError {
    /// Classifies an I2C bus error from `device` at `address`.
    pub fn from_i2c<E: BusErrorClass>(device: Device, address: u8, error: &E) -> HwError {
        if error.is_timeout() {
            return HwError::I2cTimeout { device, address };
        }
        match error.kind() {
            I2cErrorKind::NoAcknowledge(_) => HwError::I2cNack { device, address },
            kind => HwError::I2cBus {
                device,
                address,
                kind,
            },
        }
    }

    /// True for errors of the bus itself (NACK, timeout, bus fault, SPI), as opposed to bad data.
    pub fn is_bus_error(&self) -> bool {
        matches!(
            self,
            HwError::I2cNack { .. }
                | HwError::I2cTimeout { .. }
                | HwError::I2cBus { .. }
                | HwError::Spi { .. }
        )
    }
}

/// An I2C error that can also say whether it was a timeout.
///
/// embedded-hal 1.0's `ErrorKind` has no timeout variant, but a stuck bus and an absent device need
/// different fixes, so every bus this crate runs on says which it was. Errors that cannot tell use
/// the default (`false`).
pub trait BusErrorClass: i2c::Error {
    /// True when the transfer timed out rather than being refused.
    fn is_timeout(&self) -> bool {
        false
    }
}

impl BusErrorClass for I2cErrorKind {}

/// The NACK kind a simulated or wrapped bus reports for an absent device.
pub const NACK_ADDRESS: I2cErrorKind = I2cErrorKind::NoAcknowledge(NoAcknowledgeSource::Address);

/// Opening the hardware failed at start-up (allocation is fine here; this never runs per tick).
#[derive(Debug, thiserror::Error)]
pub enum InitError {
    #[error("cannot open {what} at {path}: {reason}; {hint}")]
    Open {
        what: &'static str,
        path: String,
        reason: String,
        hint: &'static str,
    },
    #[error("the hardware configuration is invalid: {0}")]
    Config(String),
    #[error("initialising the hardware failed: {0}")]
    Device(#[from] HwError),
    #[error("the real hardware backend is only available on Linux")]
    Unsupported,
}
