//! Leg-and-gyro odometry: the trunk's planar velocity, heading and position from what the robot
//! measures, once per tick, for `telemetry/odometry`.
//!
//! A foot in stance is taken not to slip, so the trunk moves opposite to it: with the foot at `p`
//! in the body frame (encoder angles through the forward kinematics, hip offset added) and the
//! gyro's body rate ω, the trunk's velocity is `v = −ṗ − ω × p`, averaged over the stance legs.
//! The ω × p term removes what the trunk's pitching and yawing make the feet appear to do. The
//! IMU's roll and pitch rotate `v` onto the ground (the body's heading frame); the heading rate
//! is the gyro's body rate turned into the Euler yaw rate; the position integrates the velocity
//! at the mid-tick heading. Nothing here reads the simulation's ground truth.
//!
//! A walking robot's feet do slip, and the phase window counts some legs before touchdown and
//! after lift-off: the caller passes a slip scale for the gait's setpoints (measured on the
//! physics plant, [`super::slip`]) that multiplies the leg velocity.
//!
//! Which legs are in stance comes from the caller ([`StanceWindows`] while walking). A leg
//! counts for a tick only if it was in stance with a valid encoder pair at both ends of it, so
//! a touchdown never differentiates a swing motion. With no such leg the velocity is the last
//! estimate, decaying (a short flight keeps its momentum; a limp robot comes to rest in the
//! estimate within a second). The estimate is never reset here: [`Odometry::new`] is the start.

use super::gait::GaitTable;
use super::geometry::{wrap_to_pi, LegJoints, LEG_COUNT};
use super::kinematics::LegKinematics;
use super::trajectory::{basis_derivative, PathWeights, BASIS_LEN};
use std::f64::consts::TAU;
use stoch_protocol::Gait;

/// Stoch's hip axes, front to hind and left to right, m (the paper's 0.25 m and 0.24 m).
pub const STOCH_HIP_SPACING_M: [f64; 2] = [0.25, 0.24];

/// With no leg in stance the velocity decays at this rate, 1/s (a 0.2 s time constant).
pub const NO_STANCE_DECAY_PER_S: f64 = 5.0;

/// Samples over a cycle when finding a path's back sweep (0.5° apart).
const SWEEP_SAMPLES: usize = 720;

/// Left-side legs (FL, HL) are at +y: the sign of each leg's hip y.
pub(super) const SIDE: [f64; LEG_COUNT] = [1.0, -1.0, 1.0, -1.0];
/// Fore legs (FL, FR) are at +x.
pub(super) const END: [f64; LEG_COUNT] = [1.0, 1.0, -1.0, -1.0];

/// The phases of a cycle in which a leg is taken to be in stance: `[start, start + length)`,
/// wrapping at 2π.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PhaseWindow {
    pub start_rad: f64,
    pub length_rad: f64,
}

impl PhaseWindow {
    pub fn contains(&self, phase_rad: f64) -> bool {
        (phase_rad - self.start_rad).rem_euclid(TAU) < self.length_rad
    }

    /// The back sweep of a path: the longest run of phases where the unscaled foot x moves
    /// backwards (dx/dφ < 0), which is where the path is flat and the foot carries the trunk.
    /// It does not depend on the stride scale: a negative amplitude or a backward inner side
    /// reverses the sweep, not when the foot is down.
    pub fn back_sweep(weights: &PathWeights) -> PhaseWindow {
        let backwards = |i: usize| {
            let df = basis_derivative(TAU * i as f64 / SWEEP_SAMPLES as f64);
            let dx: f64 = (0..BASIS_LEN).map(|k| df[k] * weights.x[k]).sum();
            dx < 0.0
        };
        let (mut best_start, mut best_len) = (0, 0);
        for start in 0..SWEEP_SAMPLES {
            if !backwards(start) || backwards((start + SWEEP_SAMPLES - 1) % SWEEP_SAMPLES) {
                continue;
            }
            let len = (0..SWEEP_SAMPLES)
                .take_while(|k| backwards((start + k) % SWEEP_SAMPLES))
                .count();
            if len > best_len {
                (best_start, best_len) = (start, len);
            }
        }
        let step = TAU / SWEEP_SAMPLES as f64;
        PhaseWindow {
            start_rad: best_start as f64 * step,
            length_rad: best_len as f64 * step,
        }
    }
}

/// Every gait's stance window per leg, found once at start-up so the tick only compares phases.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StanceWindows {
    windows: [[PhaseWindow; LEG_COUNT]; Gait::ALL.len()],
}

impl StanceWindows {
    pub fn new(gaits: &GaitTable) -> Self {
        StanceWindows {
            windows: Gait::ALL.map(|g| gaits.get(g).weights.map(|w| PhaseWindow::back_sweep(&w))),
        }
    }

    pub fn window(&self, gait: Gait, leg: usize) -> PhaseWindow {
        self.windows[gait.index()][leg]
    }

    /// Which legs are in stance at these phases of `gait`.
    pub fn stance(&self, gait: Gait, phases_rad: [f64; LEG_COUNT]) -> [bool; LEG_COUNT] {
        let windows = &self.windows[gait.index()];
        std::array::from_fn(|leg| windows[leg].contains(phases_rad[leg]))
    }
}

/// What the IMU gives the odometry.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ImuSample {
    /// Body rate x, y, z, rad/s.
    pub gyro_rad_s: [f64; 3],
    pub roll_rad: f64,
    /// Positive: nose down (a rotation about the left-pointing y axis).
    pub pitch_rad: f64,
}

impl ImuSample {
    pub fn is_finite(&self) -> bool {
        self.gyro_rad_s.iter().all(|w| w.is_finite())
            && self.roll_rad.is_finite()
            && self.pitch_rad.is_finite()
    }
}

/// One tick's measurements.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OdometryInput {
    /// Each leg's measured joints; `None` when an encoder of the leg did not read.
    pub joints: [Option<LegJoints>; LEG_COUNT],
    pub stance: [bool; LEG_COUNT],
    /// `None` when the IMU could not be read this tick.
    pub imu: Option<ImuSample>,
    pub dt_s: f64,
    /// What the no-slip leg velocity is multiplied by: the slip correction for the gait's
    /// setpoints ([`super::slip::SlipScale`]), 1 for none. A non-finite or non-positive value
    /// counts as 1.
    pub slip_scale: f64,
}

impl Default for OdometryInput {
    fn default() -> Self {
        OdometryInput {
            joints: [None; LEG_COUNT],
            stance: [false; LEG_COUNT],
            imu: None,
            dt_s: 0.0,
            slip_scale: 1.0,
        }
    }
}

/// The estimate after a tick (the fields of `telemetry/odometry`).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct OdometryEstimate {
    /// Start frame, x forward and y left at start, m.
    pub position_m: [f64; 2],
    /// In [-π, π].
    pub yaw_rad: f64,
    /// Forward, left, in the body's heading frame, m/s.
    pub velocity_m_s: [f64; 2],
    pub yaw_rate_rad_s: f64,
    /// The length of the estimated path, m, measured in chords of [`DISTANCE_CHORD_M`] (and the
    /// chord under way): the estimate sways within each stride, and summing every tick's
    /// speed would add that sway to the distance.
    pub distance_m: f64,
    /// The legs that made this tick's velocity.
    pub stance: [bool; LEG_COUNT],
}

/// What the estimator carries from tick to tick, for the flight recorder's keyframes: a replay
/// that starts inside a run (velocity drive reads the estimate) must start from it.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct OdometryState {
    pub last_stance_foot_m: [Option<[f64; 3]>; LEG_COUNT],
    pub yaw_unwrapped_rad: f64,
    pub path: PathLength,
    pub estimate: OdometryEstimate,
}

/// How long a chord of the path is before it counts towards the distance, m: longer than the
/// estimate's sway within a stride, short enough that a turn of 0.3 m radius reads 0.1 % short.
pub const DISTANCE_CHORD_M: f64 = 0.05;

/// The path's length in whole chords, where the chord under way started, and the length last
/// reported, which never falls.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PathLength {
    pub whole_chords_m: f64,
    pub chord_start_m: [f64; 2],
    pub reported_m: f64,
}

impl PathLength {
    /// A path that starts at `position_m`.
    pub fn starting_at(position_m: [f64; 2]) -> Self {
        PathLength {
            chord_start_m: position_m,
            ..PathLength::default()
        }
    }

    /// The length of the path through `points`, from the first, in chords.
    pub fn length_of(points: impl IntoIterator<Item = [f64; 2]>) -> f64 {
        let mut points = points.into_iter();
        let Some(first) = points.next() else {
            return 0.0;
        };
        let mut path = PathLength::starting_at(first);
        points.fold(0.0, |_, p| path.advance(p))
    }

    /// The length with the path now at `position_m`: the whole chords and the chord under way,
    /// which ends there and, once it is [`DISTANCE_CHORD_M`] long, counts whole and the next one
    /// starts. The chord under way shortens when the path surges back; the length reported
    /// holds then, so it never falls, and it never passes the whole chords' sum, because a
    /// chord counts the first time it reaches its length. A non-finite position is skipped.
    pub fn advance(&mut self, position_m: [f64; 2]) -> f64 {
        let [x, y] = self.chord_start_m;
        let chord_m = libm::hypot(position_m[0] - x, position_m[1] - y);
        if !chord_m.is_finite() {
            return self.reported_m;
        }
        let length_m = if chord_m >= DISTANCE_CHORD_M {
            self.whole_chords_m += chord_m;
            self.chord_start_m = position_m;
            self.whole_chords_m
        } else {
            self.whole_chords_m + chord_m
        };
        self.reported_m = self.reported_m.max(length_m);
        self.reported_m
    }
}

/// The estimator's state: fixed-size, no allocation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Odometry {
    kinematics: LegKinematics,
    /// Hip axis of each leg in the body frame (x forward, y left), m.
    hips_m: [[f64; 2]; LEG_COUNT],
    /// Each leg's foot in the body frame at the last tick, when it was in stance and read.
    last_stance_foot_m: [Option<[f64; 3]>; LEG_COUNT],
    yaw_unwrapped_rad: f64,
    path: PathLength,
    estimate: OdometryEstimate,
}

impl Odometry {
    /// At the origin of the start frame, heading 0, at rest.
    pub fn new(kinematics: LegKinematics, hip_spacing_m: [f64; 2]) -> Self {
        let [dx, dy] = hip_spacing_m;
        Odometry {
            kinematics,
            hips_m: std::array::from_fn(|leg| [0.5 * dx * END[leg], 0.5 * dy * SIDE[leg]]),
            last_stance_foot_m: [None; LEG_COUNT],
            yaw_unwrapped_rad: 0.0,
            path: PathLength::default(),
            estimate: OdometryEstimate::default(),
        }
    }

    /// The state a keyframe keeps (the rest comes from the configuration).
    pub fn state(&self) -> OdometryState {
        OdometryState {
            last_stance_foot_m: self.last_stance_foot_m,
            yaw_unwrapped_rad: self.yaw_unwrapped_rad,
            path: self.path,
            estimate: self.estimate,
        }
    }

    /// Puts back a state taken by [`Odometry::state`].
    pub fn restore(&mut self, state: &OdometryState) {
        self.last_stance_foot_m = state.last_stance_foot_m;
        self.yaw_unwrapped_rad = state.yaw_unwrapped_rad;
        self.path = state.path;
        self.estimate = state.estimate;
    }

    pub fn estimate(&self) -> &OdometryEstimate {
        &self.estimate
    }

    /// Heading since start without the wrap (a full turn left is 2π), rad.
    pub fn yaw_unwrapped_rad(&self) -> f64 {
        self.yaw_unwrapped_rad
    }

    /// Advances one tick. A non-finite or non-positive `dt_s` only refreshes the feet.
    pub fn step(&mut self, input: &OdometryInput) -> &OdometryEstimate {
        let feet: [Option<[f64; 3]>; LEG_COUNT] =
            std::array::from_fn(|leg| input.joints[leg].and_then(|j| self.foot_in_body_m(leg, j)));
        let dt_s = input.dt_s;
        if dt_s.is_finite() && dt_s > 0.0 {
            self.integrate(input, &feet, dt_s);
        }
        for ((last, foot), stance) in self
            .last_stance_foot_m
            .iter_mut()
            .zip(feet)
            .zip(input.stance)
        {
            *last = foot.filter(|_| stance);
        }
        &self.estimate
    }

    fn integrate(
        &mut self,
        input: &OdometryInput,
        feet: &[Option<[f64; 3]>; LEG_COUNT],
        dt_s: f64,
    ) {
        // Foot velocities in the body frame of the legs in stance at both ends of the tick.
        let foot_velocity: [Option<[f64; 3]>; LEG_COUNT] = std::array::from_fn(|leg| {
            let (now, before) = (feet[leg]?, self.last_stance_foot_m[leg]?);
            input.stance[leg].then(|| std::array::from_fn(|k| (now[k] - before[k]) / dt_s))
        });
        // A non-finite reading would stick in the integrals (and JSON cannot carry it).
        let imu = input.imu.filter(ImuSample::is_finite);
        let yaw_rate_rad_s = match imu {
            Some(imu) => euler_yaw_rate_rad_s(&imu),
            None => self
                .legs_yaw_rate_rad_s(&foot_velocity)
                .unwrap_or(self.estimate.yaw_rate_rad_s),
        };
        let body_rate_rad_s = imu.map_or([0.0, 0.0, yaw_rate_rad_s], |i| i.gyro_rad_s);
        let slip_scale = match input.slip_scale {
            s if s.is_finite() && s > 0.0 => s,
            _ => 1.0,
        };
        let velocity_m_s = match self.trunk_velocity_m_s(feet, &foot_velocity, body_rate_rad_s) {
            Some(v) => level(v, imu.as_ref()).map(|v| v * slip_scale),
            None => {
                let decay = libm::exp(-NO_STANCE_DECAY_PER_S * dt_s);
                self.estimate.velocity_m_s.map(|v| v * decay)
            }
        };
        let yaw_before = self.yaw_unwrapped_rad;
        self.yaw_unwrapped_rad += yaw_rate_rad_s * dt_s;
        let (sin, cos) = libm::sincos(0.5 * (yaw_before + self.yaw_unwrapped_rad));
        let [forward, left] = velocity_m_s;
        let e = &mut self.estimate;
        e.position_m[0] += (forward * cos - left * sin) * dt_s;
        e.position_m[1] += (forward * sin + left * cos) * dt_s;
        e.yaw_rad = wrap_to_pi(self.yaw_unwrapped_rad);
        e.velocity_m_s = velocity_m_s;
        e.yaw_rate_rad_s = yaw_rate_rad_s;
        e.distance_m = self.path.advance(e.position_m);
        e.stance = foot_velocity.map(|v| v.is_some());
    }

    /// The foot in the body frame (x forward, y left, z up from the hips' plane), m.
    fn foot_in_body_m(&self, leg: usize, joints: LegJoints) -> Option<[f64; 3]> {
        if !(joints.hip_rad.is_finite() && joints.knee_rad.is_finite()) {
            return None;
        }
        let foot = self.kinematics.forward(joints);
        let [hx, hy] = self.hips_m[leg];
        Some([hx + foot.x_m, hy, foot.y_m])
    }

    /// v = −ṗ − ω × p averaged over the stance legs, body frame; `None` with none.
    fn trunk_velocity_m_s(
        &self,
        feet: &[Option<[f64; 3]>; LEG_COUNT],
        foot_velocity: &[Option<[f64; 3]>; LEG_COUNT],
        w: [f64; 3],
    ) -> Option<[f64; 3]> {
        let mut sum = [0.0; 3];
        let mut count = 0.0;
        for leg in 0..LEG_COUNT {
            let (Some(v), Some(p)) = (foot_velocity[leg], feet[leg]) else {
                continue;
            };
            let w_cross_p = [
                w[1] * p[2] - w[2] * p[1],
                w[2] * p[0] - w[0] * p[2],
                w[0] * p[1] - w[1] * p[0],
            ];
            for k in 0..3 {
                sum[k] -= v[k] + w_cross_p[k];
            }
            count += 1.0;
        }
        (count > 0.0).then(|| sum.map(|s| s / count))
    }

    /// The yaw rate the stance feet imply when a left and a right leg are down: the left feet
    /// sweep back slower than the right ones when turning left. `None` without both sides.
    fn legs_yaw_rate_rad_s(&self, foot_velocity: &[Option<[f64; 3]>; LEG_COUNT]) -> Option<f64> {
        let side_mean = |side: f64| {
            let xs = (0..LEG_COUNT)
                .filter(|&leg| SIDE[leg] == side)
                .filter_map(|leg| foot_velocity[leg].map(|v| v[0]));
            let (sum, n) = xs.fold((0.0, 0.0), |(s, n), x| (s + x, n + 1.0));
            (n > 0.0).then(|| sum / n)
        };
        let width_m = self.hips_m[0][1] - self.hips_m[1][1];
        Some((side_mean(1.0)? - side_mean(-1.0)?) / width_m)
    }
}

/// ψ̇ = (ω_y sin φ + ω_z cos φ) / cos θ: the heading's rate from the body rate (z-y-x Euler).
fn euler_yaw_rate_rad_s(imu: &ImuSample) -> f64 {
    let [_, wy, wz] = imu.gyro_rad_s;
    let (sin_roll, cos_roll) = libm::sincos(imu.roll_rad);
    let cos_pitch = libm::cos(imu.pitch_rad).max(0.1);
    (wy * sin_roll + wz * cos_roll) / cos_pitch
}

/// A body-frame velocity in the heading frame (level, x along the heading): Ry(θ) Rx(φ) v,
/// horizontal part. Without an IMU the body is taken to be level.
fn level(v: [f64; 3], imu: Option<&ImuSample>) -> [f64; 2] {
    let Some(imu) = imu else {
        return [v[0], v[1]];
    };
    let (sin_roll, cos_roll) = libm::sincos(imu.roll_rad);
    let (sin_pitch, cos_pitch) = libm::sincos(imu.pitch_rad);
    let up = v[1] * sin_roll + v[2] * cos_roll;
    [
        v[0] * cos_pitch + up * sin_pitch,
        v[1] * cos_roll - v[2] * sin_roll,
    ]
}
