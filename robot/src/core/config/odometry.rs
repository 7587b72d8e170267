//! `[control.odometry]`: the leg odometry's slip correction (docs/control-law.md, section
//! Odometry).

use super::ConfigError;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use stoch_protocol::setpoint::range::FREQUENCY_HZ;
use stoch_protocol::Gait;

/// The most points a slip table may have: the resolved tables are fixed-size arrays.
pub const MAX_SLIP_POINTS: usize = 8;

/// One gait's slip correction: what the no-slip leg velocity is multiplied by, over the stride
/// frequency, for forward (amplitude > 0) and backward (amplitude < 0) walking. Measured on the
/// physics plant against its ground truth (the feet slip back while loaded and are counted for
/// part of the stance window while in the air); a real robot must measure its own on its floor.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SlipScaleConfig {
    /// Where the table came from (command, commit): for the reader, never parsed.
    #[serde(default)]
    pub source: String,
    /// Stride frequencies, Hz, strictly increasing; outside them the end values hold.
    pub frequency_hz: Vec<f64>,
    /// True over estimated distance at each frequency, amplitude +1.
    pub forward_scale: Vec<f64>,
    /// The same at amplitude −1.
    pub backward_scale: Vec<f64>,
    /// Turn setpoints |turn|, strictly increasing from 0 to 1; with `turn_scale`, what turning
    /// multiplies the frequency's scale by (the outer feet skid in a turn). Empty: no turn
    /// correction.
    #[serde(default)]
    pub turn: Vec<f64>,
    /// True over estimated distance at each |turn|, relative to the same frequency straight.
    #[serde(default)]
    pub turn_scale: Vec<f64>,
}

/// The odometry's configuration.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OdometryConfig {
    /// One table per gait; a gait without one is not corrected (scale 1).
    pub slip_scale: BTreeMap<Gait, SlipScaleConfig>,
}

/// The shipped trot table (robot/default-config.toml names how it was measured).
pub fn default_trot_slip_scale() -> SlipScaleConfig {
    SlipScaleConfig {
        source: "odometry_diagnosis example, physics plant, default config".into(),
        frequency_hz: vec![1.0, 1.5, 2.0, 2.5, 3.0],
        forward_scale: vec![0.833, 0.681, 0.655, 0.912, 0.849],
        backward_scale: vec![0.977, 0.805, 0.767, 0.750, 0.814],
        turn: vec![0.0, 0.25, 0.5, 0.75, 0.9, 1.0],
        turn_scale: vec![1.0, 0.957, 0.815, 0.716, 0.736, 0.852],
    }
}

impl Default for OdometryConfig {
    fn default() -> Self {
        OdometryConfig {
            slip_scale: BTreeMap::from([(Gait::Trot, default_trot_slip_scale())]),
        }
    }
}

type Check = Result<(), ConfigError>;

impl SlipScaleConfig {
    pub fn validate(&self, key: &str) -> Check {
        let field = |name: &str| format!("{key}.{name}");
        let count = self.frequency_hz.len();
        if !(1..=MAX_SLIP_POINTS).contains(&count) {
            return Err(ConfigError::invalid(
                field("frequency_hz"),
                format!("a table of {count} points"),
                &format!("1 to {MAX_SLIP_POINTS} points"),
            ));
        }
        let (f_lo, f_hi) = (*FREQUENCY_HZ.start(), *FREQUENCY_HZ.end());
        for f in &self.frequency_hz {
            super::validate::in_range(&field("frequency_hz"), *f, f_lo.max(0.1), f_hi, "Hz")?;
        }
        if !self.frequency_hz.windows(2).all(|w| w[1] > w[0]) {
            return Err(ConfigError::invalid(
                field("frequency_hz"),
                format!("{:?}", self.frequency_hz),
                "strictly increasing frequencies",
            ));
        }
        for (name, column) in [
            ("forward_scale", &self.forward_scale),
            ("backward_scale", &self.backward_scale),
        ] {
            if column.len() != count {
                return Err(ConfigError::invalid(
                    field(name),
                    format!("a table of {} points", column.len()),
                    &format!("as many points as frequency_hz ({count})"),
                ));
            }
            for scale in column {
                super::validate::in_range(&field(name), *scale, 0.2, 2.0, "(dimensionless)")?;
            }
        }
        self.validate_turn(key)
    }

    /// The turn column: none at all, or 1 to MAX_SLIP_POINTS increasing |turn| points in [0, 1]
    /// with a scale for each.
    fn validate_turn(&self, key: &str) -> Check {
        let field = |name: &str| format!("{key}.{name}");
        let count = self.turn.len();
        if count > MAX_SLIP_POINTS {
            return Err(ConfigError::invalid(
                field("turn"),
                format!("a table of {count} points"),
                &format!("0 to {MAX_SLIP_POINTS} points"),
            ));
        }
        if self.turn_scale.len() != count {
            return Err(ConfigError::invalid(
                field("turn_scale"),
                format!("a table of {} points", self.turn_scale.len()),
                &format!("as many points as turn ({count})"),
            ));
        }
        for t in &self.turn {
            super::validate::in_range(&field("turn"), *t, 0.0, 1.0, "(|turn|)")?;
        }
        if !self.turn.windows(2).all(|w| w[1] > w[0]) {
            return Err(ConfigError::invalid(
                field("turn"),
                format!("{:?}", self.turn),
                "strictly increasing |turn| values",
            ));
        }
        for scale in &self.turn_scale {
            super::validate::in_range(&field("turn_scale"), *scale, 0.2, 2.0, "(dimensionless)")?;
        }
        Ok(())
    }
}

impl OdometryConfig {
    /// Checks every table; `prefix` is the table this section sits in (e.g. `control.odometry.`).
    pub fn validate(&self, prefix: &str) -> Check {
        for (gait, table) in &self.slip_scale {
            table.validate(&format!("{prefix}slip_scale.{gait}"))?;
        }
        Ok(())
    }
}
