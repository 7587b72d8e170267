//! [`PiHardware`]: the drivers on the Pi's I2C and SPI devices.

use super::{LinuxI2c, PiSpi};
use crate::config::HardwareConfig;
use crate::error::InitError;
use crate::hardware::HardwareKind;
use crate::rig::{Backend, Rig};
use crate::shared::SharedI2c;

/// The real robot: a [`Rig`] on the Pi's devices.
pub type PiHardware = Rig<SharedI2c<LinuxI2c>, PiSpi, PiBackend>;

/// The Pi moves on its own and knows no ground truth: only its kind differs.
pub struct PiBackend;

impl Backend for PiBackend {
    fn kind(&self) -> HardwareKind {
        HardwareKind::Pi
    }
}

impl PiHardware {
    /// Validates `config`, opens the I2C and SPI devices and initialises the chips (servo outputs
    /// full-off). Fails with a sentence naming the device when a file cannot be opened or the servo
    /// board does not answer; a missing IMU or ADC is only logged and retried by the reads.
    /// `prescale`: the caller (the robot) computes it from the calibrated oscillator in its
    /// `[control.pwm]` table, `round(osc / (4096 · f)) − 1` (121 for 25 MHz and 50 Hz).
    pub fn open(config: &HardwareConfig, prescale: u8) -> Result<Self, InitError> {
        config.validate().map_err(InitError::Config)?;
        let i2c = SharedI2c::new(LinuxI2c::open(&config.i2c.device)?);
        let spi = PiSpi::open(&config.encoders)?;
        let mut rig = Rig::on_buses(i2c, spi, config, prescale, PiBackend)?;
        rig.init()?;
        tracing::info!(
            i2c = %config.i2c.device,
            prescale,
            "Pi hardware ready"
        );
        Ok(rig)
    }
}
