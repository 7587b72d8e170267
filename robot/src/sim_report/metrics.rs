//! What one run of the gait report measures, from the ground truth of every tick.

use super::rig::TickSample;
use serde::Serialize;
use stoch_hardware::JOINT_COUNT;

/// Below this hip height above the ground under them the robot has fallen (standing is 0.20 m;
/// a folded robot is ~0.08 m). Above the ground, not world z, so walking down a slope is not a
/// fall.
pub const FALL_HEIGHT_M: f64 = 0.10;
/// Tilt past this is a fall.
pub const FALL_TILT_RAD: f64 = std::f64::consts::FRAC_PI_4;
/// Trace points kept per second for the plots.
const TRACE_HZ: f64 = 10.0;
/// A touchdown counts for the footfall order only after the foot was off the ground this many
/// ticks (60 ms at 50 Hz): a foot that bounces on landing touches down once, not three times.
const AIRBORNE_TICKS: usize = 3;

/// Per-tick accumulation, over the whole run (falls) and over the steady window (the rest).
#[derive(Debug, Default)]
pub struct Accumulator {
    frequency_hz: f64,
    window_start_s: f64,
    total_mass_kg: f64,
    gravity_m_s2: f64,
    fell_at_s: Option<f64>,
    fall_reason: Option<&'static str>,
    first: Option<TickSample>,
    last: Option<TickSample>,
    n: usize,
    forward_sum: f64,
    lateral_sum: f64,
    roll_sq: f64,
    pitch_sq: f64,
    roll_max: f64,
    pitch_max: f64,
    tilt_sq: f64,
    tilt_max: f64,
    height_sum: f64,
    height_min: f64,
    contact_ticks: [usize; 4],
    slip_sum: f64,
    slip_n: usize,
    saturated: usize,
    peak_speed: f64,
    peak_tick_speed: f64,
    previous_joint_rad: Option<[f64; JOINT_COUNT]>,
    peak_commanded_speed: f64,
    previous_commanded: Option<[f64; JOINT_COUNT]>,
    airborne_ticks: [usize; 4],
    tracking_sq: f64,
    tracking_n: usize,
    power_sum: f64,
    yaw_unwrapped: f64,
    previous_yaw: Option<f64>,
    previous_contact: [bool; 4],
    touchdowns: [Vec<f64>; 4],
    /// Every fault raised, in the order first raised.
    faults: Vec<String>,
    /// How many of `faults` were raised before the fall (`None`: not fallen).
    faults_at_fall: Option<usize>,
    pub trace: Vec<TracePoint>,
}

/// A point of a run's trajectory, for the plots.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct TracePoint {
    pub t_s: f64,
    pub x_m: f64,
    pub y_m: f64,
    pub roll_deg: f64,
    pub pitch_deg: f64,
}

/// What the report says about one run.
#[derive(Clone, Debug, Default, Serialize)]
pub struct RunMetrics {
    pub forward_speed_m_s: f64,
    pub lateral_speed_m_s: f64,
    pub yaw_rate_rad_s: f64,
    /// |mean velocity| (body frame: forward and lateral means) over |yaw rate|: the radius of
    /// the circle the trunk's mean motion follows (null when the robot hardly turns). The mean
    /// ground speed would count the trunk's sway within each stride as progress.
    pub turning_radius_m: Option<f64>,
    pub roll_rms_deg: f64,
    pub roll_max_deg: f64,
    pub pitch_rms_deg: f64,
    pub pitch_max_deg: f64,
    /// The trunk's tilt from vertical (the angle between its up axis and the world's), RMS and
    /// maximum: unlike roll and pitch, which are about the heading, it does not change when the
    /// robot turns on a slope.
    pub tilt_rms_deg: f64,
    pub tilt_max_deg: f64,
    /// Hips above the ground under them (world z on the flat floor).
    pub height_mean_m: f64,
    pub height_min_m: f64,
    pub fell: bool,
    pub fall_reason: Option<&'static str>,
    pub fall_time_s: Option<f64>,
    /// Fraction of the window each foot is on the ground, FL FR HL HR.
    pub duty_factor: [f64; 4],
    /// Mean touchdown of each leg after FL's, in cycles (null: the leg never touched down).
    pub touchdown_lag_cycles: [Option<f64>; 4],
    /// Mean horizontal foot speed while on the ground.
    pub foot_slip_m_s: f64,
    /// Fraction of servo-ticks at the torque-speed limit.
    pub torque_saturation: f64,
    /// Peak measured joint speed (the plant: impacts and gravity can drive a joint past the
    /// servo's no-load speed).
    pub peak_joint_speed_deg_s: f64,
    /// Peak of each joint's mean speed over a tick: the plant's true angle change over the
    /// tick's 20 ms, so a foot strike's millisecond spike is averaged out (an encoder read once
    /// a tick would add its own 0.35° steps).
    pub peak_tick_joint_speed_deg_s: f64,
    /// Peak speed of the joint commands the loop's limiter let through (tick to tick): what the
    /// safety limiter bounds to the servo limit. The pulses round these to the PCA9685's counts
    /// (0.8 to 0.9° each), which can add up to one count per tick at the servo.
    pub peak_commanded_speed_deg_s: f64,
    /// RMS of commanded minus measured joint angle.
    pub tracking_rms_deg: f64,
    /// Mean positive mechanical power over m·g·v (null when the robot hardly moves).
    pub cost_of_transport: Option<f64>,
    /// Every loop fault raised during the run (e.g. a stuck joint), once each.
    pub faults: Vec<String>,
    /// Those first raised before the run fell (all of them when it did not): a robot lying on
    /// its legs cannot follow its commands, so a stuck joint after a fall says nothing.
    pub faults_before_fall: Vec<String>,
}

impl Accumulator {
    pub fn new(frequency_hz: f64, window_start_s: f64, total_mass_kg: f64) -> Self {
        Accumulator {
            frequency_hz,
            window_start_s,
            total_mass_kg,
            gravity_m_s2: 9.80665,
            height_min: f64::INFINITY,
            ..Accumulator::default()
        }
    }

    pub fn add(&mut self, s: &TickSample) {
        let truth = &s.truth;
        for fault in s.record.status.faults.iter() {
            let name = format!("{fault:?}");
            if !self.faults.contains(&name) {
                self.faults.push(name);
            }
        }
        self.track_falls(s);
        let yaw = truth.yaw_rad;
        if let Some(previous) = self.previous_yaw {
            self.yaw_unwrapped += stoch_protocol::angle::wrap_to_pi(yaw - previous);
        }
        self.previous_yaw = Some(yaw);
        if self
            .trace
            .last()
            .is_none_or(|p| s.time_s - p.t_s >= 1.0 / TRACE_HZ - 1e-9)
        {
            self.trace.push(TracePoint {
                t_s: s.time_s,
                x_m: truth.position_m[0],
                y_m: truth.position_m[1],
                roll_deg: truth.roll_rad.to_degrees(),
                pitch_deg: truth.pitch_rad.to_degrees(),
            });
        }
        if s.time_s < self.window_start_s {
            self.previous_contact = truth.contacts;
            return;
        }
        let mut sample = *s;
        sample.truth.yaw_rad = self.yaw_unwrapped;
        let last_time_s = self.last.map_or(s.time_s, |l| l.time_s);
        self.first.get_or_insert(sample);
        self.last = Some(sample);
        self.n += 1;
        self.track_trunk(s);
        self.track_feet(s);
        self.previous_contact = truth.contacts;
        self.track_joints(s, last_time_s);
    }

    /// The trunk's speed in its heading frame, attitude and height.
    fn track_trunk(&mut self, s: &TickSample) {
        let truth = &s.truth;
        let (sin, cos) = truth.yaw_rad.sin_cos();
        let [vx, vy, _] = truth.velocity_m_s;
        self.forward_sum += vx * cos + vy * sin;
        self.lateral_sum += -vx * sin + vy * cos;
        self.roll_sq += truth.roll_rad.powi(2);
        self.pitch_sq += truth.pitch_rad.powi(2);
        self.roll_max = self.roll_max.max(truth.roll_rad.abs());
        self.pitch_max = self.pitch_max.max(truth.pitch_rad.abs());
        let tilt = tilt_rad(truth.roll_rad, truth.pitch_rad);
        self.tilt_sq += tilt * tilt;
        self.tilt_max = self.tilt_max.max(tilt);
        let height = truth.position_m[2] - s.ground_m;
        self.height_sum += height;
        self.height_min = self.height_min.min(height);
    }

    /// Contacts, slip and touchdowns (against last tick's contacts).
    fn track_feet(&mut self, s: &TickSample) {
        let truth = &s.truth;
        for leg in 0..4 {
            if truth.contacts[leg] {
                self.contact_ticks[leg] += 1;
                self.slip_sum += truth.foot_speed_m_s[leg];
                self.slip_n += 1;
                if !self.previous_contact[leg] && self.airborne_ticks[leg] >= AIRBORNE_TICKS {
                    self.touchdowns[leg].push(s.time_s);
                }
                self.airborne_ticks[leg] = 0;
            } else {
                self.airborne_ticks[leg] += 1;
            }
        }
    }

    /// Commanded and measured joint speeds, torque saturation, tracking and power; speeds over
    /// a tick are against the last sample, at `last_time_s`.
    fn track_joints(&mut self, s: &TickSample, last_time_s: f64) {
        let truth = &s.truth;
        let dt_s = (s.time_s - last_time_s).max(1e-6);
        let commanded = s.record.joints.joints.map(|j| j.commanded_rad);
        let rate = fastest_change_rad_s(&commanded, self.previous_commanded, dt_s);
        self.peak_commanded_speed = self.peak_commanded_speed.max(rate);
        self.previous_commanded = Some(commanded);
        let rate = fastest_change_rad_s(&s.joint_rad, self.previous_joint_rad, dt_s);
        self.peak_tick_speed = self.peak_tick_speed.max(rate);
        self.previous_joint_rad = Some(s.joint_rad);
        for joint in 0..JOINT_COUNT {
            self.saturated += usize::from(truth.saturated[joint]);
            self.peak_speed = self.peak_speed.max(s.joint_speed_rad_s[joint].abs());
            if let Some(target) = s.commanded_rad[joint] {
                self.tracking_sq += (target - s.joint_rad[joint]).powi(2);
                self.tracking_n += 1;
            }
            self.power_sum += (truth.torque_n_m[joint] * s.joint_speed_rad_s[joint]).max(0.0);
        }
    }

    fn track_falls(&mut self, s: &TickSample) {
        if self.fell_at_s.is_some() {
            return;
        }
        let truth = &s.truth;
        let reason = if truth.position_m[2] - s.ground_m < FALL_HEIGHT_M {
            Some("trunk low")
        } else if truth.roll_rad.abs() > FALL_TILT_RAD || truth.pitch_rad.abs() > FALL_TILT_RAD {
            Some("tilt past 45 degrees")
        } else if truth.trunk_contact {
            Some("trunk touched the ground")
        } else {
            None
        };
        if reason.is_some() {
            self.fell_at_s = Some(s.time_s);
            self.fall_reason = reason;
            self.faults_at_fall = Some(self.faults.len());
        }
    }

    /// Mean lag of each leg's touchdowns after the latest FL touchdown before them, in cycles.
    fn touchdown_lags(&self) -> [Option<f64>; 4] {
        let period_s = 1.0 / self.frequency_hz.max(1e-6);
        let fl = &self.touchdowns[0];
        core::array::from_fn(|leg| {
            let (mut sin, mut cos, mut n) = (0.0, 0.0, 0);
            for &t in &self.touchdowns[leg] {
                let Some(&t0) = fl.iter().rev().find(|&&t0| t0 <= t) else {
                    continue;
                };
                let angle = std::f64::consts::TAU * (t - t0) / period_s;
                sin += angle.sin();
                cos += angle.cos();
                n += 1;
            }
            (n > 0).then(|| (sin.atan2(cos) / std::f64::consts::TAU).rem_euclid(1.0))
        })
    }

    pub fn finish(&self) -> RunMetrics {
        let n = self.n.max(1) as f64;
        let (Some(first), Some(last)) = (self.first, self.last) else {
            return RunMetrics {
                fell: self.fell_at_s.is_some(),
                fall_reason: self.fall_reason,
                fall_time_s: self.fell_at_s,
                faults: self.faults.clone(),
                faults_before_fall: self.faults_before_fall(),
                ..RunMetrics::default()
            };
        };
        let span_s = (last.time_s - first.time_s).max(1e-6);
        let yaw_rate = (last.truth.yaw_rad - first.truth.yaw_rad) / span_s;
        let forward = self.forward_sum / n;
        let mean_speed = forward.hypot(self.lateral_sum / n);
        let cot = (forward.abs() > 0.02).then(|| {
            (self.power_sum / n) / (self.total_mass_kg * self.gravity_m_s2 * forward.abs())
        });
        RunMetrics {
            forward_speed_m_s: forward,
            lateral_speed_m_s: self.lateral_sum / n,
            yaw_rate_rad_s: yaw_rate,
            turning_radius_m: (yaw_rate.abs() > 0.05).then(|| mean_speed / yaw_rate.abs()),
            roll_rms_deg: (self.roll_sq / n).sqrt().to_degrees(),
            roll_max_deg: self.roll_max.to_degrees(),
            pitch_rms_deg: (self.pitch_sq / n).sqrt().to_degrees(),
            pitch_max_deg: self.pitch_max.to_degrees(),
            tilt_rms_deg: (self.tilt_sq / n).sqrt().to_degrees(),
            tilt_max_deg: self.tilt_max.to_degrees(),
            height_mean_m: self.height_sum / n,
            height_min_m: self.height_min,
            fell: self.fell_at_s.is_some(),
            fall_reason: self.fall_reason,
            fall_time_s: self.fell_at_s,
            duty_factor: self.contact_ticks.map(|c| c as f64 / n),
            touchdown_lag_cycles: self.touchdown_lags(),
            foot_slip_m_s: self.slip_sum / self.slip_n.max(1) as f64,
            torque_saturation: self.saturated as f64 / (n * JOINT_COUNT as f64),
            peak_joint_speed_deg_s: self.peak_speed.to_degrees(),
            peak_tick_joint_speed_deg_s: self.peak_tick_speed.to_degrees(),
            peak_commanded_speed_deg_s: self.peak_commanded_speed.to_degrees(),
            tracking_rms_deg: (self.tracking_sq / self.tracking_n.max(1) as f64)
                .sqrt()
                .to_degrees(),
            cost_of_transport: cot,
            faults: self.faults.clone(),
            faults_before_fall: self.faults_before_fall(),
        }
    }

    fn faults_before_fall(&self) -> Vec<String> {
        let n = self.faults_at_fall.unwrap_or(self.faults.len());
        self.faults[..n].to_vec()
    }
}

/// The largest of the joints' angle changes since `previous` (none: the first sample), over
/// `dt_s`, rad/s.
fn fastest_change_rad_s(
    now: &[f64; JOINT_COUNT],
    previous: Option<[f64; JOINT_COUNT]>,
    dt_s: f64,
) -> f64 {
    previous.map_or(0.0, |before| {
        now.iter()
            .zip(before)
            .map(|(n, b)| (n - b).abs() / dt_s)
            .fold(0.0, f64::max)
    })
}

/// The angle between the trunk's up axis and the world's, from ZYX Euler roll and pitch: the
/// up axis's world z is cos(roll)·cos(pitch), whatever the yaw.
pub fn tilt_rad(roll_rad: f64, pitch_rad: f64) -> f64 {
    (roll_rad.cos() * pitch_rad.cos()).clamp(-1.0, 1.0).acos()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(time_s: f64, joint_rad: [f64; JOINT_COUNT]) -> TickSample {
        TickSample {
            time_s,
            joint_rad,
            ..TickSample::default()
        }
    }

    #[test]
    fn tick_joint_speed_is_the_largest_angle_change_over_a_tick() {
        let mut acc = Accumulator::new(2.0, 0.0, 3.5);
        let mut joints = [0.0; JOINT_COUNT];
        acc.add(&sample(0.00, joints));
        joints[3] = -0.1;
        acc.add(&sample(0.02, joints));
        joints[3] = -0.14;
        joints[6] = 0.05;
        acc.add(&sample(0.04, joints));
        let m = acc.finish();
        assert!((m.peak_tick_joint_speed_deg_s - 5.0_f64.to_degrees()).abs() < 1e-9);
        // The instantaneous speeds of these samples are all zero.
        assert_eq!(m.peak_joint_speed_deg_s, 0.0);
    }
}
