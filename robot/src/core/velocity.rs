//! Velocity drive (docs/control-law.md, section Velocity commands): a forward speed and a yaw
//! rate turned, each tick, into the frequency, amplitude and turn setpoints.
//!
//! Feedforward from the gait's measured map ([`super::velocity_map`]), corrected online by a PI
//! per axis on the odometry's speed and yaw rate, low-passed (time constant τ) to reject the
//! sway within a stride:
//!
//! ```text
//! v_f += (1 − e^(−dt/τ)) (v_odo − v_f)             (and r_f likewise)
//! e_v = v* − v_f,  ask_v = v* + k_p e_v + I_v,  I_v += k_i e_v dt  (clamped, anti-windup)
//! (turn, stride) = map.steer(ask_v, ask_r)      the turn whose yaw per metre is asked
//! (f, a) = map⁻¹(stride)                         at the turn columns' frequency if turning slowly
//! ```
//!
//! The integral stops growing while the map is saturated in the error's direction (conditional
//! integration), waits `integral_delay_s` after each start, and is clamped to ±I_max, so a
//! command the robot cannot reach does not wind up.
//! The outputs then move at most a set rate per second so the gait stays smooth; the loop hands
//! them to the mode machine exactly as if the operator had sent them, so every range, filter,
//! speed limit, watchdog and e-stop rule applies unchanged. At yaw rate 0 the turn is 0 and the
//! yaw PI is off (no heading hold: the measured trot map has no usable small turn). Outside walk nothing integrates and the outputs
//! are the map's feedforward, so walking starts from them. Pure: no clock, no allocation.

use super::config::VelocityConfig;
use super::controller::MAX_DT_S;
use super::velocity_map::{GaitCommand, VelocityMap};
use stoch_protocol::Gait;

/// Which way, if any, the map cannot follow an axis's correction this tick (it is saturated
/// there), so the integral must not grow that way (anti-windup).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Blocked {
    /// The map can give more and less.
    #[default]
    Free,
    /// More cannot be had (a positive error is blocked).
    More,
    /// Less cannot be had (a negative error is blocked).
    Less,
    /// Neither (forward with the stride at its top and the turn at its largest).
    BothWays,
}

impl Blocked {
    /// Blocked the way of `sign`'s sign: [`Blocked::More`] for a positive one, else
    /// [`Blocked::Less`].
    fn toward(sign: f64) -> Blocked {
        if sign > 0.0 {
            Blocked::More
        } else {
            Blocked::Less
        }
    }

    /// Whether an error of `error`'s sign may grow the integral.
    fn lets(self, error: f64) -> bool {
        match self {
            Blocked::Free => true,
            Blocked::More => error <= 0.0,
            Blocked::Less => error >= 0.0,
            Blocked::BothWays => false,
        }
    }
}

/// What velocity drive is asked to track: the validated `cmd/velocity` itself.
pub type VelocityTarget = stoch_protocol::VelocityCommand;

/// The robot's own estimate of its motion this tick (the odometry's, never ground truth).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct VelocityMeasurement {
    pub forward_m_s: f64,
    pub yaw_rate_rad_s: f64,
}

/// The controller's tick-to-tick state: `Copy` and serialisable like the other cores' states.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct VelocityState {
    /// Low-passed measurement: forward m/s, yaw rad/s.
    pub filtered: [f64; 2],
    /// PI integrals: forward m/s, yaw rad/s.
    pub integral: [f64; 2],
    /// The last setpoints handed out (the rate limiter's memory).
    pub output: GaitCommand,
    /// Time walking since the last start, s (the integrals wait `integral_delay_s`).
    pub walking_s: f64,
}

/// What one tick decided, for tests and diagnosis.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct VelocityStep {
    pub command: GaitCommand,
    /// What was asked of the map (feedforward plus correction): m/s and rad/s.
    pub asked: [f64; 2],
    /// Per axis (forward, yaw), which way the map cannot act on (saturated that way): the
    /// integral does not grow the blocked way (anti-windup).
    pub blocked: [Blocked; 2],
}

/// The velocity controller: gains resolved from `[control.velocity]`, one map per gait.
#[derive(Clone, Debug, PartialEq)]
pub struct VelocityController {
    config: VelocityConfig,
    maps: [Option<VelocityMap>; Gait::ALL.len()],
    state: VelocityState,
}

/// exp(−dt/τ)'s complement: the low-pass's weight of a new sample.
fn smoothing(dt_s: f64, tau_s: f64) -> f64 {
    if tau_s <= 0.0 {
        1.0
    } else {
        1.0 - libm::exp(-dt_s / tau_s)
    }
}

/// `from` moved toward `to` by at most `step`.
fn toward(from: f64, to: f64, step: f64) -> f64 {
    from + (to - from).clamp(-step, step)
}

impl VelocityController {
    /// A controller for a validated configuration (a map that does not resolve is left out).
    pub fn new(config: &VelocityConfig) -> Self {
        VelocityController {
            maps: Gait::ALL.map(|g| config.maps.get(&g).and_then(VelocityMap::new)),
            config: config.clone(),
            state: VelocityState::default(),
        }
    }

    /// Whether `gait` has a map (accepts velocity commands).
    pub fn has_map(&self, gait: Gait) -> bool {
        self.maps[gait.index()].is_some()
    }

    pub fn map(&self, gait: Gait) -> Option<&VelocityMap> {
        self.maps[gait.index()].as_ref()
    }

    pub fn state(&self) -> VelocityState {
        self.state
    }

    pub fn restore(&mut self, state: &VelocityState) {
        self.state = *state;
    }

    /// Enters velocity drive from the setpoints in force: the rate limiter starts there, the
    /// integrals and the filter at zero.
    pub fn reset(&mut self, from: GaitCommand, measured: VelocityMeasurement) {
        self.state = VelocityState {
            filtered: [measured.forward_m_s, measured.yaw_rate_rad_s],
            integral: [0.0; 2],
            output: from,
            walking_s: 0.0,
        };
    }

    /// One tick. `None` when `gait` has no map (the caller keeps the explicit setpoints).
    /// `walking`: the CPG runs, so the measurement answers the setpoints and the PI integrates.
    pub fn step(
        &mut self,
        gait: Gait,
        target: VelocityTarget,
        measured: VelocityMeasurement,
        walking: bool,
        dt_s: f64,
    ) -> Option<VelocityStep> {
        let map = self.maps[gait.index()]?;
        let dt_s = if dt_s.is_finite() {
            dt_s.clamp(0.0, MAX_DT_S)
        } else {
            0.0
        };
        let finite = |v: f64| if v.is_finite() { v } else { 0.0 };
        let target = [finite(target.forward_m_s), finite(target.yaw_rate_rad_s)];
        let c = &self.config;
        let s = &mut self.state;
        if !walking {
            s.integral = [0.0; 2];
            s.filtered = [0.0; 2];
            s.walking_s = 0.0;
            let step = command_for(&map, target, target[0]);
            s.output = step.command;
            return Some(step);
        }
        let alpha = smoothing(dt_s, c.measurement_time_constant_s);
        for (f, m) in s
            .filtered
            .iter_mut()
            .zip([measured.forward_m_s, measured.yaw_rate_rad_s])
        {
            if m.is_finite() {
                *f += alpha * (m - *f);
            }
        }
        let error = [target[0] - s.filtered[0], target[1] - s.filtered[1]];
        let kp = [c.forward_kp, c.yaw_kp];
        let mut asked: [f64; 2] =
            std::array::from_fn(|k| target[k] + kp[k] * error[k] + s.integral[k]);
        if target[1] == 0.0 {
            // Straight: turn 0, no heading hold. The measured map has no usable small turn
            // (turns below its first point yaw the wrong way), so a correction near zero would
            // switch between ±that turn; the straight trot drifts only a few mrad/s.
            asked[1] = 0.0;
            s.integral[1] = 0.0;
        }
        let step = command_for(&map, asked, target[0]);
        let limited = GaitCommand {
            frequency_hz: toward(
                s.output.frequency_hz,
                step.command.frequency_hz,
                c.frequency_rate_hz_s * dt_s,
            ),
            amplitude: toward(
                s.output.amplitude,
                step.command.amplitude,
                c.amplitude_rate_per_s * dt_s,
            ),
            turn: toward(s.output.turn, step.command.turn, c.turn_rate_per_s * dt_s),
        };
        // The integrals wait while the walk settles: an error then says nothing about the map.
        // (Holding them also while the rate limits act froze them for good at 0.1 m/s, where
        // the filtered yaw swings more than the limits follow: 0.29 rad/s for 0.25.)
        s.walking_s = (s.walking_s + dt_s).min(c.integral_delay_s);
        if s.walking_s >= c.integral_delay_s {
            integrate(s, c, &step, error, target[1] == 0.0, dt_s);
        }
        s.output = limited;
        Some(VelocityStep {
            command: s.output,
            ..step
        })
    }
}

/// The map's setpoints for `asked` (m/s, rad/s), before rate limiting, and per axis the sign
/// of an error that cannot act: forward at the map's top speed (more has no effect) or at its
/// largest turn with the forward speed still above the one asked (less has none), yaw at the
/// largest tabulated turn with the stride at its top (below it, more yaw is a longer stride).
///
/// The commanded forward speed `commanded_m_s` sets the direction of walking (forwards at 0):
/// a correction that asks for less than nothing asks for 0, the slowest walk, and does not
/// turn the robot round. Without this a yaw-only command's correction flipped the stride's
/// sign on noise, through amplitude 0, where the robot cannot turn.
fn command_for(map: &VelocityMap, asked: [f64; 2], commanded_m_s: f64) -> VelocityStep {
    let [forward, yaw] = asked;
    let direction = if commanded_m_s < 0.0 { -1.0 } else { 1.0 };
    // Written out rather than `max(0.0)`, whose sign of zero is unspecified: −0 walks back.
    let along = forward * direction;
    let speed = if along > 0.0 { along } else { 0.0 };
    let steering = map.steer(speed * direction, yaw);
    let (frequency_hz, amplitude) = if steering.turn == 0.0 {
        map.stride_for(steering.stride_m_s)
    } else {
        map.turning_stride_for(steering.stride_m_s)
    };
    let slowest = steering.turn_at_most || along < 0.0;
    let forward_blocked = match (steering.stride_at_top, slowest) {
        (true, true) => Blocked::BothWays,
        (true, false) => Blocked::toward(direction),
        (false, true) => Blocked::toward(-direction),
        (false, false) => Blocked::Free,
    };
    let yaw_blocked =
        if yaw != 0.0 && steering.stride_at_top && steering.turn.abs() >= map.max_turn() {
            Blocked::toward(yaw)
        } else {
            Blocked::Free
        };
    VelocityStep {
        command: GaitCommand {
            frequency_hz,
            amplitude,
            turn: steering.turn,
        },
        asked,
        blocked: [forward_blocked, yaw_blocked],
    }
}

/// One tick of both integrals, clamped, neither growing the way its map is saturated; the yaw
/// integral is held at 0 on a straight command (`straight`).
fn integrate(
    s: &mut VelocityState,
    c: &VelocityConfig,
    step: &VelocityStep,
    error: [f64; 2],
    straight: bool,
    dt_s: f64,
) {
    let ki = [c.forward_ki_per_s, c.yaw_ki_per_s];
    let clamp = [c.forward_integral_max_m_s, c.yaw_integral_max_rad_s];
    for k in 0..2 {
        if k == 1 && straight {
            continue;
        }
        if step.blocked[k].lets(error[k]) {
            s.integral[k] = (s.integral[k] + ki[k] * error[k] * dt_s).clamp(-clamp[k], clamp[k]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Blocked;

    #[test]
    fn a_blocked_way_stops_only_errors_that_way() {
        for (blocked, positive, negative) in [
            (Blocked::Free, true, true),
            (Blocked::More, false, true),
            (Blocked::Less, true, false),
            (Blocked::BothWays, false, false),
        ] {
            assert_eq!(blocked.lets(0.2), positive, "{blocked:?} on +0.2");
            assert_eq!(blocked.lets(-0.2), negative, "{blocked:?} on -0.2");
        }
        assert_eq!(Blocked::toward(1.0), Blocked::More);
        assert_eq!(Blocked::toward(-1.0), Blocked::Less);
    }
}
