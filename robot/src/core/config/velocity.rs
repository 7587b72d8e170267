//! `[control.velocity]`: the velocity drive mode's gains, rate limits and measured maps
//! (docs/control-law.md, section Velocity commands).

use super::ConfigError;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use stoch_protocol::setpoint::range::{FREQUENCY_HZ, TURN};
use stoch_protocol::Gait;

/// The most points a map's table may have: the resolved tables are fixed-size arrays.
pub const MAX_MAP_POINTS: usize = 12;

/// One gait's map, measured in the physics simulation (`stoch-robot sim-report
/// --velocity-map`): forward speed over frequency at amplitude 1, and yaw rate over turn at
/// one frequency and amplitude 1.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VelocityMapConfig {
    /// Where the table came from (command, commit, date): for the reader, never parsed.
    #[serde(default)]
    pub source: String,
    /// Stride frequencies, Hz, strictly increasing.
    pub frequency_hz: Vec<f64>,
    /// The ground-truth forward speed at each frequency, amplitude 1, m/s, strictly increasing.
    pub forward_m_s: Vec<f64>,
    /// The frequency the yaw rates were measured at, Hz.
    pub turn_frequency_hz: f64,
    /// Turn setpoints, strictly increasing, in [0, 1]; the first is where the yaw rate
    /// starts (turns below it measured no yaw, or the wrong way, so they are never used).
    pub turn: Vec<f64>,
    /// The ground-truth yaw rate at each turn, rad/s, from 0, strictly increasing.
    pub yaw_rate_rad_s: Vec<f64>,
    /// Yaw rates asked of the map below this give turn 0, rad/s (the turns that give less
    /// yaw are not in the table).
    #[serde(default = "default_yaw_deadband_rad_s")]
    pub yaw_deadband_rad_s: f64,
    /// The ground-truth forward speed at each turn over the straight speed at
    /// `turn_frequency_hz` (a turn slows the walk; under the backward law the full turn
    /// nearly stops it). Absent: 1 at every turn, the forward speed taken not to depend on
    /// the turn.
    #[serde(default)]
    pub turn_forward_scale: Vec<f64>,
    /// The turn law the yaw column was measured under, and the one the controller uses while
    /// velocity drive walks this gait: `true` steps the inner side backwards past turn 0.5
    /// (α = 1 − 2|turn|, turning on the spot at 1), whatever `[control.turning]` says for the
    /// operator's own setpoints.
    #[serde(default)]
    pub inner_side_backward: bool,
}

/// Gains, filter, limits and maps of the velocity drive mode.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct VelocityConfig {
    /// Time constant of the low-pass on the odometry's speed and yaw rate, s: rejects the
    /// sway within a stride.
    pub measurement_time_constant_s: f64,
    /// Forward PI: proportional gain (m/s asked of the map per m/s of error).
    pub forward_kp: f64,
    /// Forward PI: integral gain, 1/s.
    pub forward_ki_per_s: f64,
    /// The forward integral's clamp, m/s.
    pub forward_integral_max_m_s: f64,
    /// Yaw PI: proportional gain (rad/s asked of the map per rad/s of error).
    pub yaw_kp: f64,
    /// Yaw PI: integral gain, 1/s.
    pub yaw_ki_per_s: f64,
    /// The yaw integral's clamp, rad/s.
    pub yaw_integral_max_rad_s: f64,
    /// The fastest change of the frequency setpoint, Hz/s.
    pub frequency_rate_hz_s: f64,
    /// The fastest change of the amplitude setpoint, 1/s.
    pub amplitude_rate_per_s: f64,
    /// The fastest change of the turn setpoint, 1/s.
    pub turn_rate_per_s: f64,
    /// The integrals start this long after walking starts, s: while the stride ramps in and
    /// the measurement's filter catches up, the error is the start's, not the map's.
    pub integral_delay_s: f64,
    /// One map per gait that accepts `cmd/velocity`; a gait without one refuses it.
    pub maps: BTreeMap<Gait, VelocityMapConfig>,
}

fn default_yaw_deadband_rad_s() -> f64 {
    0.1
}

/// The shipped trot map (robot/default-config.toml names how it was measured).
pub fn default_trot_map() -> VelocityMapConfig {
    VelocityMapConfig {
        source: "stoch-robot sim-report --velocity-map, default config, 2026-12-24".into(),
        frequency_hz: vec![0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0, 2.25, 2.5],
        forward_m_s: vec![
            0.127, 0.195, 0.212, 0.232, 0.251, 0.264, 0.308, 0.445, 0.525,
        ],
        turn_frequency_hz: 2.0,
        turn: vec![0.3148, 0.375, 0.4375, 0.5, 0.75, 0.875, 1.0],
        yaw_rate_rad_s: vec![0.0, 0.165, 0.504, 0.648, 0.867, 1.016, 1.237],
        yaw_deadband_rad_s: default_yaw_deadband_rad_s(),
        turn_forward_scale: vec![0.409, 0.423, 0.486, 0.544, 0.236, 0.156, 0.084],
        inner_side_backward: true,
    }
}

impl Default for VelocityConfig {
    fn default() -> Self {
        VelocityConfig {
            measurement_time_constant_s: 0.5,
            forward_kp: 0.3,
            forward_ki_per_s: 0.8,
            forward_integral_max_m_s: 0.25,
            yaw_kp: 0.3,
            yaw_ki_per_s: 0.8,
            yaw_integral_max_rad_s: 0.5,
            frequency_rate_hz_s: 1.0,
            amplitude_rate_per_s: 1.0,
            turn_rate_per_s: 1.0,
            integral_delay_s: 1.5,
            maps: BTreeMap::from([(Gait::Trot, default_trot_map())]),
        }
    }
}

type Check = Result<(), ConfigError>;

fn range(key: &str, value: f64, lo: f64, hi: f64, unit: &str) -> Check {
    super::validate::in_range(key, value, lo, hi, unit)
}

/// Two equally long columns of 2 to [`MAX_MAP_POINTS`] finite, strictly increasing values.
fn column_pair(key: &str, xs: (&str, &[f64]), ys: (&str, &[f64])) -> Check {
    let count = xs.1.len();
    if !(2..=MAX_MAP_POINTS).contains(&count) {
        return Err(ConfigError::invalid(
            format!("{key}.{}", xs.0),
            format!("a table of {count} points"),
            &format!("2 to {MAX_MAP_POINTS} points"),
        ));
    }
    if ys.1.len() != count {
        return Err(ConfigError::invalid(
            format!("{key}.{}", ys.0),
            format!("a table of {} points", ys.1.len()),
            &format!("as many points as {} ({count})", xs.0),
        ));
    }
    for (name, column) in [xs, ys] {
        let increasing = column.windows(2).all(|w| w[1] > w[0]);
        if column.iter().any(|v| !v.is_finite()) || !increasing {
            return Err(ConfigError::invalid(
                format!("{key}.{name}"),
                format!("{column:?}"),
                "finite numbers, strictly increasing (the map must be monotone to invert)",
            ));
        }
    }
    Ok(())
}

impl VelocityMapConfig {
    pub fn validate(&self, key: &str) -> Check {
        let field = |name: &str| format!("{key}.{name}");
        column_pair(
            key,
            ("frequency_hz", &self.frequency_hz),
            ("forward_m_s", &self.forward_m_s),
        )?;
        let (f_lo, f_hi) = (*FREQUENCY_HZ.start(), *FREQUENCY_HZ.end());
        for f in &self.frequency_hz {
            range(&field("frequency_hz"), *f, f_lo.max(0.1), f_hi, "Hz")?;
        }
        for v in &self.forward_m_s {
            range(
                &field("forward_m_s"),
                *v,
                0.001,
                2.0,
                "m/s (walking forward)",
            )?;
        }
        range(
            &field("turn_frequency_hz"),
            self.turn_frequency_hz,
            f_lo.max(0.1),
            f_hi,
            "Hz",
        )?;
        let (first, last) = (
            self.frequency_hz[0],
            self.frequency_hz[self.frequency_hz.len() - 1],
        );
        if !(first..=last).contains(&self.turn_frequency_hz) {
            return Err(ConfigError::invalid(
                field("turn_frequency_hz"),
                format!("{} Hz", self.turn_frequency_hz),
                &format!(
                    "a frequency inside frequency_hz's table ({first} to {last} Hz): slow turns \
                     walk at it, at the speed the table gives there"
                ),
            ));
        }
        column_pair(
            key,
            ("turn", &self.turn),
            ("yaw_rate_rad_s", &self.yaw_rate_rad_s),
        )?;
        for t in &self.turn {
            range(&field("turn"), *t, 0.0, *TURN.end(), "(turn from 0)")?;
        }
        for r in &self.yaw_rate_rad_s {
            range(&field("yaw_rate_rad_s"), *r, 0.0, 5.0, "rad/s (from 0)")?;
        }
        self.validate_turn_forward_scale(key)?;
        if self.yaw_rate_rad_s[0] != 0.0 {
            return Err(ConfigError::invalid(
                field("yaw_rate_rad_s"),
                format!("a table starting at {} rad/s", self.yaw_rate_rad_s[0]),
                "a table starting at yaw rate 0 (at the turn where the yaw starts)",
            ));
        }
        range(
            &field("yaw_deadband_rad_s"),
            self.yaw_deadband_rad_s,
            0.0,
            1.0,
            "rad/s",
        )
    }

    /// Empty, or one factor per turn point, each finite in [−0.5, 1.5], the first positive
    /// (where the yaw starts the robot still walks forwards).
    fn validate_turn_forward_scale(&self, key: &str) -> Check {
        let scale = &self.turn_forward_scale;
        if scale.is_empty() {
            return Ok(());
        }
        let name = format!("{key}.turn_forward_scale");
        if scale.len() != self.turn.len() {
            return Err(ConfigError::invalid(
                name,
                format!("a table of {} points", scale.len()),
                &format!("as many points as turn ({})", self.turn.len()),
            ));
        }
        for v in scale {
            range(
                &name,
                *v,
                -0.5,
                1.5,
                "(forward speed over the straight speed)",
            )?;
        }
        if scale[0] <= 0.0 {
            return Err(ConfigError::invalid(
                name,
                format!("a table starting at {}", scale[0]),
                "a positive first factor (the robot walks forwards where the yaw starts)",
            ));
        }
        Ok(())
    }
}

impl VelocityConfig {
    /// Checks every value; `prefix` is the table this section sits in (e.g. `control.velocity.`).
    pub fn validate(&self, prefix: &str) -> Check {
        let key = |name: &str| format!("{prefix}{name}");
        range(
            &key("measurement_time_constant_s"),
            self.measurement_time_constant_s,
            0.0,
            5.0,
            "s",
        )?;
        for (name, value, hi) in [
            ("forward_kp", self.forward_kp, 5.0),
            ("forward_ki_per_s", self.forward_ki_per_s, 10.0),
            (
                "forward_integral_max_m_s",
                self.forward_integral_max_m_s,
                1.0,
            ),
            ("yaw_kp", self.yaw_kp, 5.0),
            ("yaw_ki_per_s", self.yaw_ki_per_s, 10.0),
            ("yaw_integral_max_rad_s", self.yaw_integral_max_rad_s, 2.0),
        ] {
            range(&key(name), value, 0.0, hi, "")?;
        }
        range(
            &key("integral_delay_s"),
            self.integral_delay_s,
            0.0,
            10.0,
            "s",
        )?;
        for (name, value, hi) in [
            ("frequency_rate_hz_s", self.frequency_rate_hz_s, 20.0),
            ("amplitude_rate_per_s", self.amplitude_rate_per_s, 20.0),
            ("turn_rate_per_s", self.turn_rate_per_s, 20.0),
        ] {
            range(&key(name), value, 0.01, hi, "per second")?;
        }
        for (gait, map) in &self.maps {
            map.validate(&key(&format!("maps.{gait}")))?;
        }
        Ok(())
    }
}
