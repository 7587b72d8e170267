//! Faults the simulated bus can inject, and what the drivers report for each.

/// A fault to inject with [`super::SimWorld::inject`] and remove with [`super::SimWorld::clear`].
///
/// | fault | what the bus does | what [`crate::RobotHardware`] reports |
/// |---|---|---|
/// | `I2cNack` | every transaction to `address` is not acknowledged | `HwError::I2cNack` for that device (servo writes fail; reads mark only that device invalid) |
/// | `I2cTimeout` | every transaction to `address` times out | `HwError::I2cTimeout` likewise |
/// | `SpiFailure` | every SPI transfer fails | `ReadReport::encoder_bus = HwError::Spi`, all joints invalid |
/// | `EncoderParity` | that encoder's frames have a wrong parity bit | `encoders[joint] = HwError::EncoderParity`, that joint invalid, the others fine |
/// | `EncoderStatus` | that encoder sends these status bits | `HwError::EncoderStatus` if they are bad (OCF clear, COF or LIN set) |
/// | `StuckJoint` | that servo jams at `angle_rad` and ignores pulses | no error: the encoder reports the stuck angle; the loop compares commanded and measured |
/// | `ImuLoss` | the MPU-9150 and its AK8975 stop answering | the NACK for the first failures, then `HwError::ImuLost`; re-initialised when it answers again |
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Fault {
    I2cNack { address: u8 },
    I2cTimeout { address: u8 },
    SpiFailure,
    EncoderParity { joint: usize },
    EncoderStatus { joint: usize, status_bits: u8 },
    StuckJoint { joint: usize, angle_rad: f64 },
    ImuLoss,
}

/// The bus-level faults in force (joint faults live in the servo and encoder models).
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct BusFaults {
    /// Bit `a` set: address `a` NACKs.
    pub nack: u128,
    pub timeout: u128,
    pub spi_failure: bool,
    pub imu_lost: bool,
}

impl BusFaults {
    pub fn nacks(&self, address: u8) -> bool {
        self.nack & bit(address) != 0
    }

    pub fn times_out(&self, address: u8) -> bool {
        self.timeout & bit(address) != 0
    }
}

pub(crate) fn bit(address: u8) -> u128 {
    1u128 << (address & 0x7F)
}
