//! [`SimHardware`]: the real drivers ([`Rig`]) on the simulated bus.

use super::bus::{SimBus, SimI2c, SimSpi};
use super::faults::Fault;
use super::world::SimWorld;
use crate::config::HardwareConfig;
use crate::error::{HwError, InitError};
use crate::hardware::{HardwareKind, RobotHardware};
use crate::readings::{ReadReport, SensorReadings, JOINT_COUNT};
use crate::rig::Rig;

/// The simulated robot behind the same drivers as the real one.
pub struct SimHardware {
    rig: Rig<SimI2c, SimSpi>,
    bus: SimBus,
}

impl SimHardware {
    /// Validates `config`, powers up a [`SimWorld`] from it and initialises the drivers on it.
    /// `prescale`: the caller (the robot) computes it from the calibrated oscillator in its
    /// `[control.pwm]` table, `round(osc / (4096 · f)) − 1` (121 for 25 MHz and 50 Hz).
    pub fn new(config: &HardwareConfig, prescale: u8) -> Result<Self, InitError> {
        config.validate().map_err(InitError::Config)?;
        Self::with_world(SimWorld::new(config), config, prescale)
    }

    /// Runs the drivers configured by `config` on a world you built (e.g. with faults already
    /// injected, or a sim oscillator that differs from the calibration). `prescale` as in
    /// [`SimHardware::new`].
    pub fn with_world(
        world: SimWorld,
        config: &HardwareConfig,
        prescale: u8,
    ) -> Result<Self, InitError> {
        let bus = SimBus::new(world);
        let mut rig = Rig::new(bus.i2c(), bus.spi(), config, prescale)?;
        rig.init()?;
        Ok(SimHardware { rig, bus })
    }

    /// The bus handle: lock it to inspect the world, inject faults or read the I2C log.
    pub fn bus(&self) -> &SimBus {
        &self.bus
    }

    pub fn inject(&self, fault: Fault) {
        self.bus.lock().inject(fault);
    }

    pub fn clear(&self, fault: Fault) {
        self.bus.lock().clear(fault);
    }
}

impl RobotHardware for SimHardware {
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
        HardwareKind::Sim
    }

    fn advance_simulation(&mut self, dt_s: f64) {
        self.bus.lock().advance(dt_s);
    }
}
