//! Typed configuration of the control core, with the documented defaults (docs/control-law.md),
//! loadable from TOML.
//!
//! Every section has `#[serde(default)]`, so a file only names what it changes, and
//! `deny_unknown_fields`, so a misspelt key is an error rather than a silently ignored line.
//! After parsing, [`ControlConfig::validate`] checks every value and names the key, the value
//! and what is allowed.

mod attitude;
mod error;
mod gaits;
mod odometry;
mod servos;
mod validate;
mod velocity;

pub use attitude::AttitudeConfig;
pub use error::{parse_toml, ConfigError};
pub use gaits::{GaitConfig, GaitsConfig, LegPaths, PathWeightsConfig};
pub use odometry::{
    default_trot_attitude_slip_scale, default_trot_slip_scale, OdometryConfig, SlipScaleConfig,
    MAX_SLIP_POINTS,
};
pub use servos::{ServoConfig, ServosConfig};
pub use velocity::{default_trot_map, VelocityConfig, VelocityMapConfig, MAX_MAP_POINTS};

use serde::{Deserialize, Serialize};

/// Everything the control core needs.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ControlConfig {
    pub gains: GainsConfig,
    pub geometry: GeometryConfig,
    pub limits: LimitsConfig,
    pub turning: TurningConfig,
    pub pwm: PwmConfig,
    pub servos: ServosConfig,
    pub gaits: GaitsConfig,
    pub attitude: AttitudeConfig,
    pub velocity: VelocityConfig,
    pub odometry: OdometryConfig,
}

/// Filter and coupling gains (docs/control-law.md, section Default gains).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GainsConfig {
    /// CPG coupling K, 1/s (phase errors decay at 4K).
    pub coupling_k_per_s: f64,
    /// Frequency filter a_ω, 1/s.
    pub omega_gain_per_s: f64,
    /// Phase-offset filter a_Φ, 1/s.
    pub offset_gain_per_s: f64,
    /// Foot low-pass filter a_X, 1/s.
    pub foot_filter_gain_per_s: f64,
    /// Turning filter a_t, 1/s.
    pub turn_gain_per_s: f64,
}

impl Default for GainsConfig {
    fn default() -> Self {
        GainsConfig {
            coupling_k_per_s: 2.0,
            omega_gain_per_s: 1.25,
            offset_gain_per_s: 1.25,
            foot_filter_gain_per_s: 10.0,
            turn_gain_per_s: 3.0,
        }
    }
}

/// Leg geometry.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GeometryConfig {
    pub thigh_m: f64,
    pub shank_m: f64,
    /// Distance kept from the stretched and folded singularities; targets beyond are projected.
    pub reach_margin_m: f64,
    /// The hip height the gait weights were fitted at; `height_m` shifts the path from it.
    pub nominal_height_m: f64,
    /// Foot x of the standing pose, m (the calibrated standing pose is IK of this at nominal height).
    pub stand_foot_x_m: f64,
}

impl Default for GeometryConfig {
    fn default() -> Self {
        GeometryConfig {
            thigh_m: 0.12,
            shank_m: 0.12,
            reach_margin_m: 0.002,
            nominal_height_m: 0.20,
            stand_foot_x_m: 0.0,
        }
    }
}

/// Joint and servo limits (docs/control-law.md, sections Joint limits and Servo speed scaling).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LimitsConfig {
    /// Hip travel either side of the standing pose, degrees.
    pub hip_range_deg: f64,
    /// Knee (shank) travel either side of the standing pose, degrees.
    pub knee_range_deg: f64,
    /// Servo speed limit, degrees per second.
    pub servo_max_speed_deg_s: f64,
    /// Fraction of the servo limit the stride scaling aims for, leaving room for the filter.
    pub speed_headroom: f64,
    /// How far a command may lead its joint's measured angle (the encoders'), degrees; 0 is
    /// off. About one tick's travel at the servo's no-load speed (10° against 9.2°) keeps a joint
    /// that a landing back-drove from being driven past that speed (SIMULATION.md, Joint
    /// speeds).
    pub servo_max_lead_deg: f64,
}

impl Default for LimitsConfig {
    fn default() -> Self {
        LimitsConfig {
            hip_range_deg: 45.0,
            knee_range_deg: 70.0,
            servo_max_speed_deg_s: 461.0,
            speed_headroom: 0.98,
            servo_max_lead_deg: 10.0,
        }
    }
}

/// Turning options (docs/control-law.md, section Turning).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TurningConfig {
    /// Let the inner side step backwards (α down to −1) to turn on the spot.
    pub inner_side_backward: bool,
}

/// PCA9685 timing.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PwmConfig {
    /// The board's calibrated oscillator frequency, Hz (nominally 25 MHz, varies by several %).
    pub oscillator_hz: f64,
    /// Servo frame rate, Hz.
    pub frequency_hz: f64,
}

impl Default for PwmConfig {
    fn default() -> Self {
        PwmConfig {
            oscillator_hz: 25_000_000.0,
            frequency_hz: 50.0,
        }
    }
}

impl ControlConfig {
    /// Parses and validates a TOML document holding a control configuration.
    pub fn from_toml(text: &str) -> Result<Self, ConfigError> {
        let config: ControlConfig = parse_toml(text)?;
        config.validate("")?;
        Ok(config)
    }

    /// Checks every value; `prefix` is the table this config sits in (e.g. `control.`).
    pub fn validate(&self, prefix: &str) -> Result<(), ConfigError> {
        validate::control(self, prefix)
    }

    /// A valid combination that will not do what a user expects, said at start-up: the attitude
    /// feedback on, with a gait whose odometry slip table was measured with it off
    /// (`odometry.slip_scale` but no `odometry.attitude_slip_scale`). The feedback changes how
    /// the feet meet the ground: on the physics plant the trot's odometry read up to 44 % fast
    /// with the open-loop table (2.5 Hz; 19 % at 1.5 Hz), so velocity drive walked slower than
    /// asked.
    pub fn advisory(&self, prefix: &str) -> Option<String> {
        if !self.attitude.enabled {
            return None;
        }
        let gaits = self.odometry.open_loop_only_gaits();
        if gaits.is_empty() {
            return None;
        }
        let names: Vec<&str> = gaits.iter().map(|g| g.name()).collect();
        Some(format!(
            "{prefix}attitude.enabled is on, and the odometry's slip tables for {} were measured \
             with it off ({prefix}odometry.slip_scale, with no \
             {prefix}odometry.attitude_slip_scale for them): with the feedback the feet slip \
             differently and the odometry can read the speed up to 44 % high (cmd/velocity then \
             walks slower than asked); measure {prefix}odometry.attitude_slip_scale for this \
             robot",
            names.join(", ")
        ))
    }
}
