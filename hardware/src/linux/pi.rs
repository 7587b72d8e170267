//! [`PiHardware`]: the drivers on the Pi's I2C and SPI devices.

use super::{LinuxI2c, PiSpi};
use crate::config::HardwareConfig;
use crate::error::{HwError, InitError};
use crate::hardware::{HardwareKind, RobotHardware};
use crate::readings::{ReadReport, SensorReadings, JOINT_COUNT};
use crate::rig::Rig;
use crate::shared::SharedI2c;

/// The real robot.
pub struct PiHardware {
    rig: Rig<SharedI2c<LinuxI2c>, PiSpi>,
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
        let mut rig = Rig::new(i2c, spi, config, prescale)?;
        rig.init()?;
        tracing::info!(
            i2c = %config.i2c.device,
            prescale,
            "Pi hardware ready"
        );
        Ok(PiHardware { rig })
    }
}

impl RobotHardware for PiHardware {
    fn read_sensors(&mut self, dt_s: f64, out: &mut SensorReadings) -> ReadReport {
        self.rig.read_sensors(dt_s, out)
    }

    fn write_servo_counts(&mut self, counts: &[u16; JOINT_COUNT]) -> Result<(), HwError> {
        self.rig.write_servo_counts(counts)
    }

    fn relax(&mut self) -> Result<(), HwError> {
        self.rig.relax()
    }

    fn kind(&self) -> HardwareKind {
        HardwareKind::Pi
    }
}
