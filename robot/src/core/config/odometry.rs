//! `[control.odometry]`: the leg odometry's slip correction (docs/control-law.md, section
//! Odometry).

use super::ConfigError;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use stoch_protocol::setpoint::range::FREQUENCY_HZ;
use stoch_protocol::Gait;

/// The most points a slip table may have: the resolved tables are fixed-size arrays.
pub const MAX_SLIP_POINTS: usize = 8;
/// The smallest scale a table may hold: the trot with the attitude feedback on walks backwards
/// at 1 Hz at 0.17 of what its legs sweep (the feet slip through most of the stance).
const MIN_SLIP_SCALE: f64 = 0.1;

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
    /// The inner side's stride drop 1 − α (|turn| under the default turn law, 2|turn| under
    /// the backward one; the last point's scale holds past it), strictly increasing from 0 to
    /// 1; with `turn_scale`, what turning multiplies the frequency's scale by (the outer feet
    /// skid in a turn). Empty: no turn
    /// correction.
    #[serde(default)]
    pub turn: Vec<f64>,
    /// True over estimated distance at each stride drop, relative to the same frequency straight.
    #[serde(default)]
    pub turn_scale: Vec<f64>,
}

/// The odometry's configuration.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(from = "OdometryToml")]
pub struct OdometryConfig {
    /// One table per gait; a gait without one is not corrected (scale 1).
    pub slip_scale: BTreeMap<Gait, SlipScaleConfig>,
    /// The tables used instead while the attitude feedback is on (`control.attitude.enabled`):
    /// its leg-length corrections change how the feet meet the ground, so the feet slip
    /// differently. A gait without one here falls back to `slip_scale`, and the robot says so
    /// at start-up.
    pub attitude_slip_scale: BTreeMap<Gait, SlipScaleConfig>,
}

/// `[control.odometry]` as written: either map may be left out.
#[derive(Default, Deserialize)]
#[serde(default, deny_unknown_fields)]
struct OdometryToml {
    slip_scale: Option<BTreeMap<Gait, SlipScaleConfig>>,
    attitude_slip_scale: Option<BTreeMap<Gait, SlipScaleConfig>>,
}

impl From<OdometryToml> for OdometryConfig {
    /// A left-out map is the shipped one, except that a user's own `slip_scale` with no
    /// `attitude_slip_scale` gets none: the shipped feedback table was measured on the physics
    /// plant, and pairing it with a robot's own open-loop tables would hide that robot's
    /// feedback slip (the start-up advisory then names the gaits). A config written before the
    /// feedback tables existed (a recording's, say) therefore still reads as it did.
    fn from(toml: OdometryToml) -> Self {
        let shipped = OdometryConfig::default();
        match (toml.slip_scale, toml.attitude_slip_scale) {
            (None, attitude) => OdometryConfig {
                slip_scale: shipped.slip_scale,
                attitude_slip_scale: attitude.unwrap_or(shipped.attitude_slip_scale),
            },
            (Some(slip_scale), attitude) => OdometryConfig {
                slip_scale,
                attitude_slip_scale: attitude.unwrap_or_default(),
            },
        }
    }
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

/// The shipped trot table with the attitude feedback on (its defaults), measured the same way.
pub fn default_trot_attitude_slip_scale() -> SlipScaleConfig {
    SlipScaleConfig {
        source: "odometry_diagnosis example, physics plant, default config with \
                 control.attitude.enabled and swing_scale 2, 2026-12-24"
            .into(),
        frequency_hz: vec![1.0, 1.5, 2.0, 2.5, 3.0],
        forward_scale: vec![0.396, 0.574, 0.663, 0.632, 0.528],
        backward_scale: vec![0.206, 0.455, 0.496, 0.418, 0.421],
        turn: vec![0.0, 0.25, 0.5, 0.75, 0.9, 1.0],
        turn_scale: vec![1.0, 1.017, 1.054, 1.126, 1.152, 1.191],
    }
}

impl OdometryConfig {
    /// The tables in force: `attitude_slip_scale`'s for the gaits it has while the attitude
    /// feedback is on, `slip_scale`'s otherwise.
    pub fn tables(&self, attitude_feedback: bool) -> BTreeMap<Gait, &SlipScaleConfig> {
        let mut tables: BTreeMap<Gait, &SlipScaleConfig> =
            self.slip_scale.iter().map(|(g, t)| (*g, t)).collect();
        if attitude_feedback {
            tables.extend(self.attitude_slip_scale.iter().map(|(g, t)| (*g, t)));
        }
        tables
    }

    /// The gaits whose odometry the attitude feedback would correct with a table measured
    /// without it (they have a `slip_scale` but no `attitude_slip_scale`).
    pub fn open_loop_only_gaits(&self) -> Vec<Gait> {
        self.slip_scale
            .keys()
            .filter(|gait| !self.attitude_slip_scale.contains_key(gait))
            .copied()
            .collect()
    }
}

impl Default for OdometryConfig {
    fn default() -> Self {
        OdometryConfig {
            slip_scale: BTreeMap::from([(Gait::Trot, default_trot_slip_scale())]),
            attitude_slip_scale: BTreeMap::from([(Gait::Trot, default_trot_attitude_slip_scale())]),
        }
    }
}

type Check = Result<(), ConfigError>;

impl SlipScaleConfig {
    pub fn validate(&self, key: &str) -> Check {
        let (f_lo, f_hi) = (*FREQUENCY_HZ.start(), *FREQUENCY_HZ.end());
        let frequencies = Axis {
            name: "frequency_hz",
            values: &self.frequency_hz,
            fewest: 1,
            range: (f_lo.max(0.1), f_hi),
            unit: "Hz",
            what: "frequencies",
        };
        frequencies.check(key)?;
        frequencies.check_column(key, "forward_scale", &self.forward_scale)?;
        frequencies.check_column(key, "backward_scale", &self.backward_scale)?;
        // The turn column is optional: none at all, or points in [0, 1] with a scale for each.
        let turns = Axis {
            name: "turn",
            values: &self.turn,
            fewest: 0,
            range: (0.0, 1.0),
            unit: "(stride drop)",
            what: "stride drops",
        };
        turns.check(key)?;
        turns.check_column(key, "turn_scale", &self.turn_scale)
    }
}

/// One table axis as configured: its points must number `fewest` to [`MAX_SLIP_POINTS`], lie in
/// `range` and strictly increase; each column over it has a scale in [0.1, 2] per point.
struct Axis<'a> {
    name: &'static str,
    values: &'a [f64],
    fewest: usize,
    range: (f64, f64),
    unit: &'static str,
    what: &'static str,
}

impl Axis<'_> {
    fn check(&self, key: &str) -> Check {
        let field = format!("{key}.{}", self.name);
        let count = self.values.len();
        if !(self.fewest..=MAX_SLIP_POINTS).contains(&count) {
            return Err(ConfigError::invalid(
                field,
                format!("a table of {count} points"),
                &format!("{} to {MAX_SLIP_POINTS} points", self.fewest),
            ));
        }
        for v in self.values {
            super::validate::in_range(&field, *v, self.range.0, self.range.1, self.unit)?;
        }
        if !self.values.windows(2).all(|w| w[1] > w[0]) {
            return Err(ConfigError::invalid(
                field,
                format!("{:?}", self.values),
                &format!("strictly increasing {}", self.what),
            ));
        }
        Ok(())
    }

    fn check_column(&self, key: &str, name: &str, column: &[f64]) -> Check {
        let field = format!("{key}.{name}");
        let count = self.values.len();
        if column.len() != count {
            return Err(ConfigError::invalid(
                field,
                format!("a table of {} points", column.len()),
                &format!("as many points as {} ({count})", self.name),
            ));
        }
        for scale in column {
            super::validate::in_range(&field, *scale, MIN_SLIP_SCALE, 2.0, "(dimensionless)")?;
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
        for (gait, table) in &self.attitude_slip_scale {
            table.validate(&format!("{prefix}attitude_slip_scale.{gait}"))?;
        }
        Ok(())
    }
}
