//! Hardware configuration (docs/hardware.md). The robot crate embeds [`HardwareConfig`] in its
//! TOML file as the `[hardware]` table; every field has a default, so an empty table is valid.

use serde::{Deserialize, Serialize};

use crate::readings::JOINT_COUNT;
pub use physics::{PhysicsParams, PlantKind};
pub use sim::{SimConfig, SimImuConfig, SimServoConfig, SwitchSide};
pub use terrain::{PushConfig, PushFrame, TerrainConfig, TerrainKind};

mod physics;
mod sim;
mod terrain;

/// A mounting direction: `1` (same sense as the joint) or `-1` (reversed) in TOML.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(try_from = "i8", into = "i8")]
pub enum Direction {
    #[default]
    Forward,
    Reversed,
}

impl Direction {
    /// `1.0` or `-1.0`.
    pub fn sign(self) -> f64 {
        match self {
            Direction::Forward => 1.0,
            Direction::Reversed => -1.0,
        }
    }
}

impl TryFrom<i8> for Direction {
    type Error = String;
    fn try_from(value: i8) -> Result<Self, Self::Error> {
        match value {
            1 => Ok(Direction::Forward),
            -1 => Ok(Direction::Reversed),
            other => Err(format!("a direction must be 1 or -1, not {other}")),
        }
    }
}

impl From<Direction> for i8 {
    fn from(direction: Direction) -> i8 {
        match direction {
            Direction::Forward => 1,
            Direction::Reversed => -1,
        }
    }
}

/// The whole `[hardware]` table.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HardwareConfig {
    pub i2c: I2cConfig,
    pub servo_board: ServoBoardConfig,
    pub encoders: EncoderConfig,
    pub imu: ImuConfig,
    pub limit_switches: LimitSwitchConfig,
    pub sim: SimConfig,
}

/// The I2C bus shared by the servo board, the IMU and the limit-switch ADCs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct I2cConfig {
    pub device: String,
}

impl Default for I2cConfig {
    fn default() -> Self {
        I2cConfig {
            device: "/dev/i2c-1".to_owned(),
        }
    }
}

/// The PCA9685. Its PWM timing (calibrated oscillator, frequency, prescale) is not configured here:
/// the robot's `[control.pwm]` table is the one source and passes the prescale to the constructors.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ServoBoardConfig {
    pub address: u8,
}

impl Default for ServoBoardConfig {
    fn default() -> Self {
        ServoBoardConfig { address: 0x40 }
    }
}

/// The eight EMS22A encoders on one SPI chip select. A joint angle is
/// `direction * (encoder_angle - offset_rad)`, wrapped to (-π, π]: `offset_rad` is what the encoder
/// reads with the joint at zero.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EncoderConfig {
    pub spi_bus: u8,
    pub slave_select: u8,
    pub clock_hz: u32,
    pub offset_rad: [f64; JOINT_COUNT],
    pub direction: [Direction; JOINT_COUNT],
}

impl Default for EncoderConfig {
    fn default() -> Self {
        EncoderConfig {
            spi_bus: 0,
            slave_select: 0,
            clock_hz: 1_000_000,
            offset_rad: [0.0; JOINT_COUNT],
            direction: [Direction::Forward; JOINT_COUNT],
        }
    }
}

/// The MPU-9150 and its AK8975, assumed mounted with x forward, y left, z up.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ImuConfig {
    pub address: u8,
    pub magnetometer_address: u8,
    /// Fuse the magnetometer for yaw; without it yaw drifts with the gyro bias.
    pub use_magnetometer: bool,
    /// Madgwick filter gain (rad/s): higher trusts the accelerometer more.
    pub filter_beta: f64,
    /// Consecutive failed reads after which the IMU is reported as lost.
    pub lost_after_failures: u32,
}

impl Default for ImuConfig {
    fn default() -> Self {
        ImuConfig {
            address: 0x68,
            magnetometer_address: 0x0C,
            use_magnetometer: true,
            filter_beta: 0.1,
            lost_after_failures: 3,
        }
    }
}

/// Two ADS1115, four single-ended inputs each: ADC 0 inputs 0..3 are joints 0..3, ADC 1 inputs
/// 0..3 are joints 4..7. The switches pull their input down when pressed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LimitSwitchConfig {
    pub adc_addresses: [u8; 2],
    pub pressed_below_v: f64,
}

impl Default for LimitSwitchConfig {
    fn default() -> Self {
        LimitSwitchConfig {
            adc_addresses: [0x48, 0x49],
            pressed_below_v: 1.0,
        }
    }
}

impl HardwareConfig {
    /// Checks ranges that serde cannot; the message names the offending field.
    pub fn validate(&self) -> Result<(), String> {
        self.servo_board.validate()?;
        self.encoders.validate()?;
        self.imu.validate()?;
        self.limit_switches.validate()?;
        self.sim.validate()
    }
}

fn check_address(field: &str, address: u8) -> Result<(), String> {
    if (0x08..=0x77).contains(&address) {
        Ok(())
    } else {
        Err(format!(
            "{field} = {address:#04x} is not a 7-bit I2C device address (0x08 to 0x77)"
        ))
    }
}

pub(crate) fn check_positive(field: &str, value: f64) -> Result<(), String> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(format!("{field} = {value} must be a positive number"))
    }
}

impl ServoBoardConfig {
    fn validate(&self) -> Result<(), String> {
        check_address("hardware.servo_board.address", self.address)
    }
}

impl EncoderConfig {
    fn validate(&self) -> Result<(), String> {
        if self.clock_hz == 0 || self.clock_hz > 1_000_000 {
            return Err(format!(
                "hardware.encoders.clock_hz = {} must be 1 to 1000000 (the EMS22A's limit is 1 MHz)",
                self.clock_hz
            ));
        }
        match self.offset_rad.iter().position(|o| !o.is_finite()) {
            Some(joint) => Err(format!(
                "hardware.encoders.offset_rad[{joint}] must be a finite number"
            )),
            None => Ok(()),
        }
    }
}

impl ImuConfig {
    fn validate(&self) -> Result<(), String> {
        check_address("hardware.imu.address", self.address)?;
        check_address(
            "hardware.imu.magnetometer_address",
            self.magnetometer_address,
        )?;
        if !(self.filter_beta.is_finite() && self.filter_beta >= 0.0) {
            return Err(format!(
                "hardware.imu.filter_beta = {} must be zero or positive",
                self.filter_beta
            ));
        }
        if self.lost_after_failures == 0 {
            return Err("hardware.imu.lost_after_failures must be at least 1".to_owned());
        }
        Ok(())
    }
}

impl LimitSwitchConfig {
    fn validate(&self) -> Result<(), String> {
        for (i, address) in self.adc_addresses.iter().enumerate() {
            if !(0x48..=0x4B).contains(address) {
                return Err(format!(
                    "hardware.limit_switches.adc_addresses[{i}] = {address:#04x} is not an ADS1115 \
                     address (0x48 to 0x4b)"
                ));
            }
        }
        if self.adc_addresses[0] == self.adc_addresses[1] {
            return Err(
                "hardware.limit_switches.adc_addresses must be two different addresses".into(),
            );
        }
        check_positive(
            "hardware.limit_switches.pressed_below_v",
            self.pressed_below_v,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_match_the_design() {
        let config = HardwareConfig::default();
        assert_eq!(config.i2c.device, "/dev/i2c-1");
        assert_eq!(config.servo_board.address, 0x40);
        assert_eq!(config.encoders.clock_hz, 1_000_000);
        assert_eq!(config.imu.address, 0x68);
        assert_eq!(config.imu.magnetometer_address, 0x0C);
        assert_eq!(config.limit_switches.adc_addresses, [0x48, 0x49]);
        assert_eq!(config.validate(), Ok(()));
    }

    #[test]
    fn empty_toml_gives_defaults_and_unknown_fields_are_rejected() {
        let config: HardwareConfig = toml::from_str("").expect("empty table parses");
        assert_eq!(config, HardwareConfig::default());
        let err = toml::from_str::<HardwareConfig>("[servo_board]\nadress = 0x41\n")
            .expect_err("a misspelt key must be rejected");
        assert!(err.to_string().contains("adress"), "{err}");
    }

    #[test]
    fn directions_parse_from_plus_minus_one_only() {
        let text = "[encoders]\ndirection = [1, -1, 1, -1, 1, -1, 1, -1]\n";
        let config: HardwareConfig = toml::from_str(text).expect("valid directions");
        assert_eq!(config.encoders.direction[1], Direction::Reversed);
        let bad = "[encoders]\ndirection = [1, 0, 1, 1, 1, 1, 1, 1]\n";
        let err = toml::from_str::<HardwareConfig>(bad).expect_err("0 is not a direction");
        assert!(err.to_string().contains("1 or -1"), "{err}");
    }

    #[test]
    fn validate_names_the_field() {
        let mut config = HardwareConfig::default();
        config.limit_switches.adc_addresses = [0x48, 0x50];
        let err = config.validate().expect_err("0x50 is no ADS1115 address");
        assert!(err.contains("adc_addresses[1]"), "{err}");
        let mut config = HardwareConfig::default();
        config.encoders.clock_hz = 2_000_000;
        assert!(config.validate().is_err());
    }

    #[test]
    fn config_round_trips_through_toml() {
        let config = HardwareConfig::default();
        let text = toml::to_string(&config).expect("serialises");
        let back: HardwareConfig = toml::from_str(&text).expect("parses back");
        assert_eq!(back, config);
    }
}
