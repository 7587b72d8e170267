//! Helpers shared by the modules: allocation counting, the loop tick, pulse counts and poses.

use std::f64::consts::TAU;

use stoch_hardware::config::{HardwareConfig, SimServoConfig};
use stoch_hardware::sim::I2cLogEntry;
use stoch_hardware::{RobotHardware, SensorReadings, SimHardware, SimWorld, JOINT_COUNT};

// ---------------------------------------------------------------------------------------------
// Allocation counting (per thread, so parallel tests do not disturb each other; the counting
// allocator itself is installed in `main.rs`).

pub(crate) fn allocations() -> u64 {
    stoch_test_support::alloc::allocations_on_this_thread()
}

// ---------------------------------------------------------------------------------------------
// Helpers.

pub(crate) const TICK_S: f64 = 0.02;
/// The PRESCALE the robot computes from its `[control.pwm]` table (25 MHz, 50 Hz).
pub(crate) const PRESCALE: u8 = 121;

/// The OFF count for a pulse of `us` on a board whose oscillator is calibrated at 25 MHz.
fn counts(us: f64, prescale: u8) -> u16 {
    counts_at(us, prescale, 25e6)
}

/// The OFF count for a pulse of `us` with an oscillator calibrated at `oscillator_hz`.
pub(crate) fn counts_at(us: f64, prescale: u8, oscillator_hz: f64) -> u16 {
    let pwm_hz = oscillator_hz / (4096.0 * (f64::from(prescale) + 1.0));
    (us * 4096.0 * pwm_hz / 1e6).round() as u16
}
pub(crate) const ENCODER_RESOLUTION_RAD: f64 = TAU / 1024.0;

pub(crate) fn sim() -> SimHardware {
    SimHardware::new(&HardwareConfig::default(), PRESCALE).expect("the default sim starts")
}

/// A sim whose I2C log runs from power-up, so the init sequence is recorded too.
pub(crate) fn logged_sim(config: &HardwareConfig) -> SimHardware {
    let mut world = SimWorld::new(config);
    world.set_i2c_log(true);
    SimHardware::with_world(world, config, PRESCALE).expect("sim starts")
}

pub(crate) fn log(hw: &SimHardware) -> Vec<I2cLogEntry> {
    hw.bus().lock().take_i2c_log()
}

pub(crate) fn writes_to(entries: &[I2cLogEntry], address: u8) -> Vec<Vec<u8>> {
    let to_address = entries.iter().filter(|e| e.address == address);
    to_address.map(I2cLogEntry::written).collect()
}

/// The OFF count that commands `angle_rad` on the sim servo of `joint`, as the robot would map it.
fn counts_for(config: &SimServoConfig, angle_rad: f64) -> u16 {
    let servo_deg = (angle_rad - config.offset_rad).to_degrees() * config.direction.sign();
    let pulse_us = config.neutral_us + servo_deg * config.us_per_deg;
    counts(pulse_us, PRESCALE)
}

pub(crate) fn pose_counts(config: &HardwareConfig, pose: &[f64; JOINT_COUNT]) -> [u16; 8] {
    core::array::from_fn(|j| counts_for(&config.sim.servos[j], pose[j]))
}

/// Runs `ticks` loop ticks (read, write, advance) and returns the last readings and report.
pub(crate) fn run_ticks(
    hw: &mut SimHardware,
    counts: &[u16; JOINT_COUNT],
    ticks: usize,
    out: &mut SensorReadings,
) -> stoch_hardware::ReadReport {
    let mut report = Default::default();
    for _ in 0..ticks {
        report = hw.read_sensors(TICK_S, out);
        hw.write_servo_counts(counts).expect("servo write");
        hw.advance_simulation(TICK_S);
    }
    report
}

pub(crate) fn standing(config: &HardwareConfig) -> [f64; JOINT_COUNT] {
    core::array::from_fn(|j| config.sim.servos[j].offset_rad)
}

/// A default sim after ten clean ticks at the standing pose: the start of every fault test.
pub(crate) fn warmed_up() -> (SimHardware, [u16; 8], SensorReadings) {
    let config = HardwareConfig::default();
    let mut hw = SimHardware::new(&config, PRESCALE).expect("sim");
    let counts = pose_counts(&config, &standing(&config));
    let mut out = SensorReadings::default();
    let report = run_ticks(&mut hw, &counts, 10, &mut out);
    assert!(report.is_clean());
    (hw, counts, out)
}
