//! Parameters of the simulated robot (`[hardware.sim]`): the physical truth that the simulated
//! bus reports, which may differ on purpose from the calibration the drivers are configured with.

use serde::{Deserialize, Serialize};

use super::{check_positive, Direction, PhysicsParams, PlantKind};
use crate::readings::JOINT_COUNT;

/// The standing pose's hip angle for 0.12 + 0.12 m links at 0.20 m (docs/control-law.md,
/// section IK and FK).
const STAND_HIP_RAD: f64 = -0.585_685_543_457_150_8;

/// Which side of `switch_rad` presses a limit switch.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SwitchSide {
    /// Pressed when the joint angle is at or above `switch_rad`.
    Above,
    /// Pressed when the joint angle is at or below `switch_rad`.
    Below,
}

/// The whole simulated robot.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimConfig {
    /// Seed of the noise generator: equal seeds and equal call sequences give equal runs.
    pub seed: u64,
    /// The simulated PCA9685's true oscillator; set it away from the robot's `[control.pwm]
    /// oscillator_hz` to model an uncalibrated board.
    pub oscillator_hz: f64,
    /// Joint angles at start-up (the servos are limp until the first command).
    pub initial_joint_rad: [f64; JOINT_COUNT],
    /// One servo per joint, in joint order.
    pub servos: [SimServoConfig; JOINT_COUNT],
    /// How each encoder is mounted: it reads `direction * joint + offset_rad` (mod 2π).
    pub encoder_offset_rad: [f64; JOINT_COUNT],
    pub encoder_direction: [Direction; JOINT_COUNT],
    pub imu: SimImuConfig,
    /// Limit-switch input voltage when open (pulled up) and when closed.
    pub switch_released_v: f64,
    pub switch_pressed_v: f64,
    /// What moves the joints: `"kinematic"` (servo models on a fixed body, the default) or
    /// `"physics"` (the rigid-body robot of `stoch-physics`; `stoch-robot --physics`).
    pub plant: PlantKind,
    /// The physical truth of the physics plant.
    pub physics: PhysicsParams,
}

impl Default for SimConfig {
    fn default() -> Self {
        // Right-side servos (FR, HR: joints 2, 3, 6, 7) are mounted mirrored.
        let servos = core::array::from_fn(|joint| {
            let mut servo = if joint % 2 == 0 {
                SimServoConfig::hip()
            } else {
                SimServoConfig::knee()
            };
            if matches!(joint / 2, 1 | 3) {
                servo.direction = Direction::Reversed;
            }
            servo
        });
        SimConfig {
            seed: 0x5_70C4,
            oscillator_hz: 25_000_000.0,
            initial_joint_rad: core::array::from_fn(|joint| servos[joint].offset_rad),
            servos,
            encoder_offset_rad: [0.0; JOINT_COUNT],
            encoder_direction: [Direction::Forward; JOINT_COUNT],
            imu: SimImuConfig::default(),
            switch_released_v: 3.3,
            switch_pressed_v: 0.05,
            plant: PlantKind::Kinematic,
            physics: PhysicsParams::default(),
        }
    }
}

/// One servo and the joint it drives. The joint angle it aims for is
/// `offset_rad + direction * (pulse_us - neutral_us) / us_per_deg` (in degrees, converted),
/// clamped to `[min_rad, max_rad]`; it moves there with a first-order lag of `time_constant_s`
/// and never faster than `max_speed_deg_s`. Without pulses (full-off, sleep) it goes limp and holds
/// its position (the gearbox friction of these servos carries the leg's weight).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimServoConfig {
    pub neutral_us: f64,
    pub us_per_deg: f64,
    pub direction: Direction,
    /// The joint angle at the neutral pulse.
    pub offset_rad: f64,
    /// Hard mechanical range of the joint.
    pub min_rad: f64,
    pub max_rad: f64,
    pub time_constant_s: f64,
    pub max_speed_deg_s: f64,
    /// Where this joint's limit switch closes, near a mechanical stop.
    pub switch_rad: f64,
    pub switch_side: SwitchSide,
}

impl SimServoConfig {
    /// Kondo KRS-2350HV: 700 to 2300 µs for 270°, centred on the standing hip angle.
    pub fn hip() -> Self {
        let offset_rad = STAND_HIP_RAD;
        let min_rad = offset_rad - 60f64.to_radians();
        SimServoConfig {
            neutral_us: 1500.0,
            us_per_deg: 800.0 / 135.0,
            direction: Direction::Forward,
            offset_rad,
            min_rad,
            max_rad: offset_rad + 60f64.to_radians(),
            time_constant_s: 0.03,
            max_speed_deg_s: 461.0,
            switch_rad: min_rad + 3f64.to_radians(),
            switch_side: SwitchSide::Below,
        }
    }

    /// Robokits RKI-1203 treated as a generic 1000 to 2000 µs servo for 180°, centred on the
    /// standing knee angle.
    pub fn knee() -> Self {
        let offset_rad = -STAND_HIP_RAD;
        let max_rad = offset_rad + 85f64.to_radians();
        SimServoConfig {
            neutral_us: 1500.0,
            us_per_deg: 500.0 / 90.0,
            direction: Direction::Forward,
            offset_rad,
            min_rad: offset_rad - 85f64.to_radians(),
            max_rad,
            time_constant_s: 0.03,
            max_speed_deg_s: 461.0,
            switch_rad: max_rad - 3f64.to_radians(),
            switch_side: SwitchSide::Above,
        }
    }
}

/// The simulated MPU-9150. World frame: x magnetic north, y west, z up.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimImuConfig {
    pub gravity_mps2: f64,
    /// Standard deviation of white noise on each axis.
    pub accel_noise_mps2: f64,
    pub gyro_noise_rad_s: f64,
    pub mag_noise_ut: f64,
    /// Constant offsets added to each axis (body frame).
    pub accel_bias_mps2: [f64; 3],
    pub gyro_bias_rad_s: [f64; 3],
    /// Earth's field in the world frame (about 45 µT, dipping down at mid latitudes).
    pub mag_field_ut: [f64; 3],
    pub temperature_c: f64,
    /// Initial attitude of the body (roll, pitch, yaw).
    pub attitude_rad: [f64; 3],
}

impl Default for SimImuConfig {
    fn default() -> Self {
        SimImuConfig {
            gravity_mps2: 9.80665,
            accel_noise_mps2: 0.02,
            gyro_noise_rad_s: 0.001,
            mag_noise_ut: 0.2,
            accel_bias_mps2: [0.0; 3],
            gyro_bias_rad_s: [0.0; 3],
            mag_field_ut: [20.0, 0.0, -40.0],
            temperature_c: 25.0,
            attitude_rad: [0.0; 3],
        }
    }
}

impl SimConfig {
    pub(crate) fn validate(&self) -> Result<(), String> {
        if !(20e6..=30e6).contains(&self.oscillator_hz) {
            return Err(format!(
                "hardware.sim.oscillator_hz = {} is not near 25 MHz (20 to 30 MHz)",
                self.oscillator_hz
            ));
        }
        for (joint, servo) in self.servos.iter().enumerate() {
            servo
                .validate()
                .map_err(|e| format!("hardware.sim.servos[{joint}].{e}"))?;
        }
        let noise = [
            self.imu.accel_noise_mps2,
            self.imu.gyro_noise_rad_s,
            self.imu.mag_noise_ut,
        ];
        if noise.iter().any(|n| !(n.is_finite() && *n >= 0.0)) {
            return Err("hardware.sim.imu noise levels must be zero or positive".to_owned());
        }
        check_positive("hardware.sim.switch_released_v", self.switch_released_v)?;
        self.physics.validate()
    }
}

impl SimServoConfig {
    fn validate(&self) -> Result<(), String> {
        check_positive("us_per_deg", self.us_per_deg)?;
        check_positive("time_constant_s", self.time_constant_s)?;
        check_positive("max_speed_deg_s", self.max_speed_deg_s)?;
        let ordered =
            self.min_rad.is_finite() && self.max_rad.is_finite() && self.min_rad < self.max_rad;
        if !ordered {
            return Err(format!(
                "min_rad = {} must be below max_rad = {}",
                self.min_rad, self.max_rad
            ));
        }
        Ok(())
    }
}
