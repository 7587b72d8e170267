//! The measured velocity map of a gait and its inverse (docs/control-law.md, section Velocity
//! commands): which frequency, amplitude and turn give a forward speed and a yaw rate.
//!
//! The tables are fixed-size arrays (no allocation per tick) and strictly increasing (the
//! configuration checks it), so the inverse is piecewise-linear interpolation and monotone:
//! asking for more speed never gives less frequency or amplitude.

use super::config::{VelocityMapConfig, MAX_MAP_POINTS};

/// A strictly increasing table y(x), inverted by linear interpolation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MonotoneTable {
    x: [f64; MAX_MAP_POINTS],
    y: [f64; MAX_MAP_POINTS],
    len: usize,
}

impl MonotoneTable {
    /// `None` unless the columns are equally long, 2 to [`MAX_MAP_POINTS`] long, finite and
    /// strictly increasing.
    pub fn new(x: &[f64], y: &[f64]) -> Option<Self> {
        let len = x.len();
        let increasing =
            |c: &[f64]| c.iter().all(|v| v.is_finite()) && c.windows(2).all(|w| w[1] > w[0]);
        if len != y.len()
            || !(2..=MAX_MAP_POINTS).contains(&len)
            || !increasing(x)
            || !increasing(y)
        {
            return None;
        }
        let mut table = MonotoneTable {
            x: [0.0; MAX_MAP_POINTS],
            y: [0.0; MAX_MAP_POINTS],
            len,
        };
        table.x[..len].copy_from_slice(x);
        table.y[..len].copy_from_slice(y);
        Some(table)
    }

    pub fn first(&self) -> (f64, f64) {
        (self.x[0], self.y[0])
    }

    pub fn last(&self) -> (f64, f64) {
        (self.x[self.len - 1], self.y[self.len - 1])
    }

    /// y at `x`, linear between points, clamped to the table's ends.
    pub fn forward(&self, x: f64) -> f64 {
        interpolate_clamped(&self.x[..self.len], &self.y[..self.len], x)
    }

    /// The x at which y is `y`, linear between points, clamped to the table's ends.
    pub fn inverse(&self, y: f64) -> f64 {
        interpolate_clamped(&self.y[..self.len], &self.x[..self.len], y)
    }
}

/// `to` at `at` over the increasing column `from`, linear between points, the end values
/// outside them (NaN takes the first). `from` and `to` are equally long and not empty.
pub fn interpolate_clamped(from: &[f64], to: &[f64], at: f64) -> f64 {
    let n = from.len();
    if at.is_nan() || at <= from[0] {
        return to[0];
    }
    if at >= from[n - 1] {
        return to[n - 1];
    }
    let upper = from.partition_point(|v| *v < at).clamp(1, n - 1);
    let (x0, x1) = (from[upper - 1], from[upper]);
    let t = (at - x0) / (x1 - x0);
    to[upper - 1] + t * (to[upper] - to[upper - 1])
}

/// Frequency, amplitude and turn for a velocity: what the map says to set.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GaitCommand {
    pub frequency_hz: f64,
    pub amplitude: f64,
    pub turn: f64,
}

/// One gait's map, resolved.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VelocityMap {
    /// Forward speed over frequency at amplitude 1.
    forward: MonotoneTable,
    /// Yaw rate over turn (from 0) at `turn_frequency_hz`, amplitude 1.
    yaw: MonotoneTable,
    /// The straight speed at the frequency the yaw rates were measured at, m/s.
    turn_reference_m_s: f64,
    turn_frequency_hz: f64,
    /// Yaw rates (at the reference stride) below this give turn 0, rad/s.
    yaw_deadband_rad_s: f64,
    /// Forward speed at each of `yaw`'s turns over the straight speed (1 without the column).
    turn_forward_scale: [f64; MAX_MAP_POINTS],
    /// The turn law the yaw table was measured under.
    inner_side_backward: bool,
}

/// A turn and the straight stride to walk it with, for a forward speed and yaw rate.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Steering {
    /// The turn setpoint, signed.
    pub turn: f64,
    /// The straight speed of the stride (frequency and amplitude), signed like the walk, m/s.
    pub stride_m_s: f64,
    /// The stride is at the map's top speed: a faster forward speed cannot be had.
    pub stride_at_top: bool,
    /// The turn is the map's largest and the forward speed is still above the one asked: a
    /// slower forward speed (for this yaw) cannot be had. With `stride_at_top` as well, the
    /// forward speed cannot be changed either way.
    pub turn_at_most: bool,
}

impl VelocityMap {
    /// `None` if the tables are not valid (the configuration's check refuses them first).
    pub fn new(config: &VelocityMapConfig) -> Option<Self> {
        let forward = MonotoneTable::new(&config.frequency_hz, &config.forward_m_s)?;
        let yaw = MonotoneTable::new(&config.turn, &config.yaw_rate_rad_s)?;
        let mut turn_forward_scale = [1.0; MAX_MAP_POINTS];
        match config.turn_forward_scale.len() {
            0 => {}
            n if n == config.turn.len() => {
                turn_forward_scale[..n].copy_from_slice(&config.turn_forward_scale)
            }
            _ => return None,
        }
        if turn_forward_scale[0] <= 0.0 || turn_forward_scale.iter().any(|v| !v.is_finite()) {
            return None;
        }
        Some(VelocityMap {
            forward,
            yaw,
            turn_reference_m_s: forward.forward(config.turn_frequency_hz),
            turn_frequency_hz: config.turn_frequency_hz,
            yaw_deadband_rad_s: config.yaw_deadband_rad_s,
            turn_forward_scale,
            inner_side_backward: config.inner_side_backward,
        })
    }

    /// The turn law the controller must use while this map drives.
    pub fn inner_side_backward(&self) -> bool {
        self.inner_side_backward
    }

    /// The turn and stride that give `forward_m_s` and `yaw_rate_rad_s` together.
    ///
    /// Both speeds are taken to scale with the stride's straight speed s, the turn c setting
    /// their ratio: forward = s·φ(c), yaw = s·Y(c)/s_ref (Y the yaw table at the reference
    /// stride s_ref, φ the forward-scale column). So c solves Y(c)·|v| = φ(c)·|r|·s_ref,
    /// found exactly on the piecewise-linear tables, and s = |r|·s_ref / Y(c). Asking more
    /// yaw per metre than the largest turn gives takes that turn (under the shipped backward
    /// law, nearly on the spot) with the stride its yaw needs. A stride past the top speed is
    /// held there and the turn chosen for the yaw at it: the yaw rate is kept, the forward
    /// speed gives. Below the dead band (at the stride used) the turn is 0. The sign of `forward_m_s` (−0 too)
    /// is the direction of walking; walking backwards turns the other way for the same turn.
    pub fn steer(&self, forward_m_s: f64, yaw_rate_rad_s: f64) -> Steering {
        let finite = |v: f64| if v.is_finite() { v } else { 0.0 };
        let (v, r) = (finite(forward_m_s), finite(yaw_rate_rad_s));
        let walk_sign = if v.is_sign_negative() { -1.0 } else { 1.0 };
        let straight = Steering {
            turn: 0.0,
            stride_m_s: v.clamp(-self.max_forward_m_s(), self.max_forward_m_s()),
            stride_at_top: v.abs() >= self.max_forward_m_s(),
            turn_at_most: false,
        };
        if r == 0.0 {
            return straight;
        }
        let (turn, turn_at_most) = self.turn_for_ratio(v.abs(), r.abs());
        let yaw_at_reference = self.yaw.forward(turn);
        let stride = if yaw_at_reference > 0.0 {
            r.abs() * self.turn_reference_m_s / yaw_at_reference
        } else {
            f64::INFINITY
        };
        if stride >= self.max_forward_m_s() {
            // The dead band applies at this stride, inside `turn_for`.
            let top = self.max_forward_m_s();
            let turn = self.turn_for(r, top * walk_sign);
            let at_most = turn.abs() >= self.max_turn();
            return Steering {
                turn,
                stride_m_s: top * walk_sign,
                stride_at_top: true,
                turn_at_most: at_most && top * self.forward_scale_at(turn.abs()) > v.abs(),
            };
        }
        if yaw_at_reference < self.yaw_deadband_rad_s {
            return straight;
        }
        Steering {
            turn: turn * r.signum() * walk_sign,
            stride_m_s: stride * walk_sign,
            stride_at_top: false,
            turn_at_most,
        }
    }

    /// T at a turn from 0: the yaw rate at the reference stride, rad/s.
    pub fn yaw_at_reference(&self, turn: f64) -> f64 {
        self.yaw.forward(turn)
    }

    /// φ at a turn from 0, linear between the yaw table's turns.
    pub fn forward_scale_at(&self, turn: f64) -> f64 {
        let n = self.yaw.len;
        interpolate_clamped(&self.yaw.x[..n], &self.turn_forward_scale[..n], turn)
    }

    /// The turn c whose yaw over forward speed is `yaw / forward` (at the reference stride),
    /// the root of Y(c)·forward − φ(c)·yaw·s_ref on the tables; the largest turn (and `true`)
    /// if even that one gives too little yaw per metre. `yaw` > 0, `forward` ≥ 0.
    fn turn_for_ratio(&self, forward: f64, yaw: f64) -> (f64, bool) {
        let n = self.yaw.len;
        let (c, y, phi) = (&self.yaw.x, &self.yaw.y, &self.turn_forward_scale);
        let gap = |i: usize| y[i] * forward - phi[i] * yaw * self.turn_reference_m_s;
        for i in 1..n {
            let (g0, g1) = (gap(i - 1), gap(i));
            if g1 >= 0.0 {
                let t = if g1 > g0 { -g0 / (g1 - g0) } else { 1.0 };
                return (c[i - 1] + t.clamp(0.0, 1.0) * (c[i] - c[i - 1]), false);
            }
        }
        (c[n - 1], true)
    }

    /// The fastest forward speed the map reaches, m/s.
    pub fn max_forward_m_s(&self) -> f64 {
        self.forward.last().1
    }

    /// The fastest yaw rate the map reaches (at the reference stride), rad/s.
    pub fn max_yaw_rate_rad_s(&self) -> f64 {
        self.yaw.last().1
    }

    /// The largest tabulated turn.
    pub fn max_turn(&self) -> f64 {
        self.yaw.last().0
    }

    /// The straight speed at the frequency the yaw rates were measured at, m/s.
    pub fn turn_reference_m_s(&self) -> f64 {
        self.turn_reference_m_s
    }

    /// The straight speed the map predicts for a frequency and amplitude, m/s (signed like the
    /// amplitude: walking backwards is taken to mirror walking forwards).
    pub fn speed_m_s(&self, frequency_hz: f64, amplitude: f64) -> f64 {
        amplitude * self.forward.forward(frequency_hz)
    }

    /// Frequency and amplitude for a forward speed: above the slowest tabulated speed, the
    /// frequency that gives it at amplitude ±1; below it, the lowest frequency with the
    /// amplitude scaled down in proportion (stride length is speed at a fixed frequency). The
    /// speed is clamped to ± the map's top speed.
    pub fn stride_for(&self, forward_m_s: f64) -> (f64, f64) {
        let (f_min, v_min) = self.forward.first();
        let speed = forward_m_s.abs().min(self.max_forward_m_s());
        let sign = if forward_m_s < 0.0 { -1.0 } else { 1.0 };
        if speed >= v_min {
            (self.forward.inverse(speed), sign)
        } else {
            (f_min, sign * speed / v_min)
        }
    }

    /// Frequency and amplitude for a turning stride: below the straight speed at the frequency
    /// the turn columns were measured at, that frequency with the amplitude scaled down (where
    /// the columns hold), above it as [`Self::stride_for`].
    pub fn turning_stride_for(&self, stride_m_s: f64) -> (f64, f64) {
        if stride_m_s.abs() >= self.turn_reference_m_s || self.turn_reference_m_s <= 0.0 {
            return self.stride_for(stride_m_s);
        }
        (self.turn_frequency_hz, stride_m_s / self.turn_reference_m_s)
    }

    /// The turn (signed) for a yaw rate with a stride that walks straight at `stride_m_s`: the
    /// yaw of a turn is taken to scale with the stride's speed, so the map's rate is scaled
    /// from its reference stride. Below the dead band the turn is 0; above it the table's,
    /// from its first turn (where the measured yaw starts) up. Walking backwards turns the other way for the same turn, so
    /// the turn's sign follows the direction of walking. 0 without a stride.
    pub fn turn_for(&self, yaw_rate_rad_s: f64, stride_m_s: f64) -> f64 {
        let stride = stride_m_s.abs();
        if stride <= 1e-6 || !yaw_rate_rad_s.is_finite() {
            return 0.0;
        }
        let at_reference = yaw_rate_rad_s.abs() * self.turn_reference_m_s / stride;
        if at_reference < self.yaw_deadband_rad_s {
            return 0.0;
        }
        let turn = self.yaw.inverse(at_reference);
        let direction = if stride_m_s < 0.0 { -1.0 } else { 1.0 };
        turn * yaw_rate_rad_s.signum() * direction
    }
}
