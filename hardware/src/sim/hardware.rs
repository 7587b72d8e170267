//! [`SimHardware`]: the real drivers ([`Rig`]) on the simulated bus.

use super::bus::{SimBus, SimI2c, SimSpi};
use super::faults::Fault;
use super::world::SimWorld;
use crate::config::HardwareConfig;
use crate::error::InitError;
use crate::hardware::HardwareKind;
use crate::rig::{Backend, Rig};

/// The simulated robot behind the same drivers as the real one: a [`Rig`] on the simulated
/// bus, whose backend is the bus itself (it advances the world and reports its ground truth).
pub type SimHardware = Rig<SimI2c, SimSpi, SimBus>;

impl Backend for SimBus {
    fn kind(&self) -> HardwareKind {
        HardwareKind::Sim
    }

    fn advance(&mut self, dt_s: f64) {
        self.lock().advance(dt_s);
    }

    fn ground_truth(&self) -> Option<super::plant::GroundTruth> {
        self.lock().ground_truth()
    }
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
        let mut rig = Rig::on_buses(bus.i2c(), bus.spi(), config, prescale, bus.clone())?;
        rig.init()?;
        Ok(rig)
    }

    /// The bus handle: lock it to inspect the world, inject faults or read the I2C log.
    pub fn bus(&self) -> &SimBus {
        self.backend()
    }

    pub fn inject(&self, fault: Fault) {
        self.bus().lock().inject(fault);
    }

    pub fn clear(&self, fault: Fault) {
        self.bus().lock().clear(fault);
    }
}
