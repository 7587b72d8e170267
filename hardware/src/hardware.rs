//! The interface the real-time loop owns: [`RobotHardware`], and choosing a backend.

use crate::config::HardwareConfig;
use crate::error::{HwError, InitError};
use crate::readings::{ReadReport, SensorReadings, JOINT_COUNT};

/// The robot's hardware as the control loop drives it, once per tick and on one thread.
///
/// Contract: no method panics on anything the devices send, none allocates in steady state, and
/// each returns after a bounded number of bus transactions (about a dozen per tick). Errors are
/// reported, never retried here: the loop counts them, retries next tick and decides on faults.
pub trait RobotHardware: Send {
    /// Reads all sensors into `out`. `dt_s` is the time since the previous read (the attitude
    /// filter integrates over it). Every device is tried even if another fails; each failure is in
    /// the report, and the matching readings have `valid = false` (keeping their last values).
    fn read_sensors(&mut self, dt_s: f64, out: &mut SensorReadings) -> ReadReport;

    /// Writes the PCA9685 OFF counts (ON = 0) of channels 0 to 7 in one I2C transaction.
    /// Counts above 4095 are refused before anything is sent.
    fn write_servo_counts(&mut self, counts: &[u16; JOINT_COUNT]) -> Result<(), HwError>;

    /// All PWM outputs full-off in one transaction: the servos go limp (relax and e-stop).
    fn relax(&mut self) -> Result<(), HwError>;

    /// Which backend this is.
    fn kind(&self) -> HardwareKind;

    /// Advances simulated time by `dt_s` (servos move, sensors sample). Real hardware moves on
    /// its own, so the default does nothing; the loop may call it every tick regardless.
    fn advance_simulation(&mut self, dt_s: f64) {
        let _ = dt_s;
    }

    /// The simulated body's ground truth (`telemetry/body`), when a physics plant provides one;
    /// real hardware has none. `Copy`, so asking every tick does not allocate.
    fn ground_truth(&self) -> Option<crate::sim::GroundTruth> {
        None
    }
}

/// `--hardware pi` or `--sim` (the default).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum HardwareKind {
    #[default]
    Sim,
    Pi,
}

impl HardwareKind {
    pub fn name(self) -> &'static str {
        match self {
            HardwareKind::Sim => "sim",
            HardwareKind::Pi => "pi",
        }
    }
}

impl core::fmt::Display for HardwareKind {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.name())
    }
}

impl core::str::FromStr for HardwareKind {
    type Err = String;
    fn from_str(text: &str) -> Result<Self, Self::Err> {
        match text {
            "sim" => Ok(HardwareKind::Sim),
            "pi" => Ok(HardwareKind::Pi),
            other => Err(format!(
                "unknown hardware '{other}': use 'pi' for the real robot or 'sim' for the simulated bus"
            )),
        }
    }
}

/// Opens the chosen backend and initialises it (servo outputs start full-off).
/// `prescale`: the caller (the robot) computes it from the calibrated oscillator in its
/// `[control.pwm]` table, `round(osc / (4096 · f)) − 1` (121 for 25 MHz and 50 Hz).
pub fn open_hardware(
    kind: HardwareKind,
    config: &HardwareConfig,
    prescale: u8,
) -> Result<Box<dyn RobotHardware>, InitError> {
    match kind {
        HardwareKind::Sim => Ok(Box::new(crate::sim::SimHardware::new(config, prescale)?)),
        HardwareKind::Pi => open_pi(config, prescale),
    }
}

#[cfg(target_os = "linux")]
fn open_pi(config: &HardwareConfig, prescale: u8) -> Result<Box<dyn RobotHardware>, InitError> {
    Ok(Box::new(crate::linux::PiHardware::open(config, prescale)?))
}

#[cfg(not(target_os = "linux"))]
fn open_pi(_config: &HardwareConfig, _prescale: u8) -> Result<Box<dyn RobotHardware>, InitError> {
    Err(InitError::Unsupported)
}
