//! The physics plant of the Stoch simulation (SIMULATION.md): the robot as a rapier3d multibody
//! on a flat floor, a slope, rough ground or a step (`[hardware.sim.physics.terrain]`), pushed
//! when `[[hardware.sim.physics.pushes]]` says, under the unchanged simulated bus.
//!
//! [`PhysicsPlant`] implements `stoch_hardware::sim::Plant`: the PCA9685 model decodes pulses into
//! servo targets as before, and the plant turns them into servo torques (torque-speed line,
//! back-EMF, limp when the output is off), steps the rigid bodies and reports the joint angles
//! (to the encoder and limit-switch models) and the trunk's attitude, rate and specific force (to
//! the IMU model). [`physics_hardware`] builds a `SimHardware` on it. The hardware crate stays free
//! of the physics engine; the robot crate picks the plant (`--physics`, `[hardware.sim] plant`).

mod model;
mod plant;
pub mod servo;
pub mod terrain;

pub use plant::PhysicsPlant;

use stoch_hardware::config::HardwareConfig;
use stoch_hardware::{InitError, SimHardware, SimWorld};

/// The leg lengths the controller's IK uses (`[control.geometry]`), passed in at launch so that
/// the simulated legs and the IK cannot disagree.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LegLengths {
    pub thigh_m: f64,
    pub shank_m: f64,
}

/// The simulated robot's drivers on a [`SimWorld`] whose plant is a [`PhysicsPlant`].
/// `prescale` as in `SimHardware::new`.
pub fn physics_hardware(
    config: &HardwareConfig,
    legs: LegLengths,
    prescale: u8,
) -> Result<SimHardware, InitError> {
    config.validate().map_err(InitError::Config)?;
    let plant = PhysicsPlant::new(&config.sim, legs);
    SimHardware::with_world(
        SimWorld::with_plant(config, Box::new(plant)),
        config,
        prescale,
    )
}
