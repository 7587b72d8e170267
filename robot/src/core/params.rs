//! The configuration resolved once at start-up into what the tick uses directly: radians,
//! per-channel servo maps, the gait table as an array and the speed envelope.

use super::config::{AttitudeConfig, ConfigError, ControlConfig, GaitConfig, VelocityConfig};
use super::cpg::CpgGains;
use super::gait::{GaitParams, GaitTable};
use super::geometry::{FootPosition, LegJoints, JOINT_COUNT, LEG_COUNT};
use super::kinematics::LegKinematics;
use super::limits::{JointLimits, JointRange};
use super::servo::{PwmTiming, ServoMap};
use super::speed::SpeedEnvelope;
use super::trajectory::PathWeights;
use std::f64::consts::TAU;
use stoch_protocol::Gait;

/// Resolved control parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct ControlParams {
    pub kinematics: LegKinematics,
    pub limits: JointLimits,
    pub cpg: CpgGains,
    pub foot_filter_gain_per_s: f64,
    pub turn_gain_per_s: f64,
    pub inner_side_backward: bool,
    pub nominal_height_m: f64,
    /// The calibrated standing pose: IK of the stand foot at nominal height.
    pub stand_pose: LegJoints,
    pub servos: [ServoMap; 8],
    pub pwm: PwmTiming,
    pub gaits: GaitTable,
    pub envelope: SpeedEnvelope,
    /// The speed the stride scaling aims for: the servo limit times the headroom, rad/s.
    pub stride_speed_target_rad_s: f64,
    /// `[control.attitude]` as it was given (the loop adds the hip spacing).
    pub attitude: AttitudeConfig,
    /// `[control.velocity]` as it was given (the loop builds the velocity controller from it).
    pub velocity: VelocityConfig,
    /// The odometry's slip correction per gait (`[control.odometry]`).
    pub slip: super::slip::SlipScale,
}

impl ControlParams {
    /// Validates `config` and resolves it (builds the speed envelope: 36 ms in release on an
    /// x86_64 development machine for the default config, nearly all of it the envelope).
    pub fn resolve(config: &ControlConfig) -> Result<Self, ConfigError> {
        config.validate("")?;
        let geo = &config.geometry;
        let kinematics = LegKinematics {
            thigh_m: geo.thigh_m,
            shank_m: geo.shank_m,
            reach_margin_m: geo.reach_margin_m,
        };
        let stand_ik =
            kinematics.inverse(FootPosition::new(geo.stand_foot_x_m, -geo.nominal_height_m));
        if stand_ik.reach_clamped {
            return Err(ConfigError::invalid(
                "geometry.nominal_height_m",
                geo.nominal_height_m,
                "a standing height the legs can reach",
            ));
        }
        let stand_pose = stand_ik.joints;
        let lim = &config.limits;
        let limits = JointLimits {
            hip: JointRange::about(stand_pose.hip_rad, lim.hip_range_deg.to_radians()),
            knee: JointRange::about(stand_pose.knee_rad, lim.knee_range_deg.to_radians()),
            max_speed_rad_s: lim.servo_max_speed_deg_s.to_radians(),
            max_lead_rad: lim.servo_max_lead_deg.to_radians(),
        };
        let gaits = GaitTable::new(Gait::ALL.map(|g| gait_params(config.gaits.get(g))));
        let envelope = SpeedEnvelope::build(&gaits, &kinematics, geo.nominal_height_m);
        Ok(ControlParams {
            kinematics,
            limits,
            cpg: CpgGains {
                coupling_k_per_s: config.gains.coupling_k_per_s,
                omega_gain_per_s: config.gains.omega_gain_per_s,
                offset_gain_per_s: config.gains.offset_gain_per_s,
            },
            foot_filter_gain_per_s: config.gains.foot_filter_gain_per_s,
            turn_gain_per_s: config.gains.turn_gain_per_s,
            inner_side_backward: config.turning.inner_side_backward,
            nominal_height_m: geo.nominal_height_m,
            stand_pose,
            servos: servo_maps(config, stand_pose),
            pwm: PwmTiming::new(config.pwm.oscillator_hz, config.pwm.frequency_hz),
            gaits,
            envelope,
            stride_speed_target_rad_s: limits.max_speed_rad_s * lim.speed_headroom,
            attitude: config.attitude,
            velocity: config.velocity.clone(),
            slip: super::slip::SlipScale::new(&config.odometry, config.attitude.enabled),
        })
    }
}

/// What is written to the servo board in one tick: pulse widths and PCA9685 OFF counts in
/// channel order, computed once from the commanded joints and used for the write and telemetry.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ServoFrame {
    pub pulses_us: [f64; JOINT_COUNT],
    pub counts: [u16; JOINT_COUNT],
}

impl ControlParams {
    /// The PCA9685 OFF count that puts servo `channel` (0 FL hip … 7 HR knee) at `joint_rad`:
    /// the servo's pulse map, then the calibrated PWM timing.
    pub fn servo_counts(&self, channel: usize, joint_rad: f64) -> u16 {
        self.pwm.counts(self.servos[channel].pulse_us(joint_rad))
    }

    /// The one joint-to-servo map: pulses and counts of a whole pose.
    pub fn servo_frame(&self, pose: &[LegJoints; LEG_COUNT]) -> ServoFrame {
        let pulses_us: [f64; JOINT_COUNT] =
            std::array::from_fn(|j| self.servos[j].pulse_us(pose[j / 2].as_array()[j % 2]));
        ServoFrame {
            pulses_us,
            counts: pulses_us.map(|us| self.pwm.counts(us)),
        }
    }
}

fn gait_params(gc: &GaitConfig) -> GaitParams {
    let shared = PathWeights {
        x: gc.weights_x,
        y: gc.weights_y,
    };
    let per_leg = gc.legs.in_leg_order();
    GaitParams {
        offsets_rad: gc.offsets_cycles.map(|c| c * TAU),
        weights: std::array::from_fn(|leg| per_leg[leg].map_or(shared, PathWeights::from)),
        frequency_band_hz: gc.frequency_band_hz,
    }
}

fn servo_maps(config: &ControlConfig, stand: LegJoints) -> [ServoMap; 8] {
    let servos = config.servos.in_channel_order();
    std::array::from_fn(|channel| {
        let s = servos[channel];
        let stand_angle = if channel % 2 == 0 {
            stand.hip_rad
        } else {
            stand.knee_rad
        };
        ServoMap {
            neutral_us: s.neutral_us,
            direction: f64::from(s.direction),
            us_per_rad: s.us_per_deg.to_degrees(),
            joint_at_neutral_rad: s.joint_at_neutral_deg.map_or(stand_angle, f64::to_radians),
            min_us: s.min_us,
            max_us: s.max_us,
        }
    })
}

/// The pose used before anything is known: every leg at the standing pose.
pub fn standing_pose(params: &ControlParams) -> [LegJoints; LEG_COUNT] {
    [params.stand_pose; LEG_COUNT]
}
