//! The odometry walk of the gait report: a scripted trot of about 20 m with a left and a right
//! turn, where what the robot publishes on `telemetry/odometry` (encoders, IMU, gait phase and
//! the slip scale; never the ground truth) is compared with the plant's ground truth.

use super::rig::{SimRun, TickSample};
use crate::config::RobotConfig;
use crate::core::odometry::PathLength;
use serde::Serialize;
use std::fmt::Write as _;
use stoch_protocol::angle::wrap_to_pi;
use stoch_protocol::{Gait, Setpoints};

/// The script: (seconds, turn) legs of a trot at 2 Hz, amplitude 1. A full turn at 2 Hz turns
/// at about 0.65 rad/s, so 2.4 s is about a right angle.
pub const SCRIPT: [(f64, f64); 5] = [
    (21.0, 0.0),
    (2.4, 1.0),
    (21.0, 0.0),
    (2.4, -1.0),
    (21.0, 0.0),
];
/// Walking before the measurement starts (the odometry's start-up transient), s.
const SETTLE_S: f64 = 1.0;
/// The bars (the issue's): position drift as % of the distance walked, yaw drift in °/min.
pub const MAX_DRIFT_PERCENT: f64 = 5.0;
pub const MAX_YAW_DRIFT_DEG_PER_MIN: f64 = 5.0;

/// What the report says about the odometry walk.
#[derive(Clone, Debug, Default, Serialize)]
pub struct OdometryWalk {
    pub label: &'static str,
    /// Measured time, s.
    pub duration_s: f64,
    /// Path length of the trunk, ground truth, in the odometry's 5 cm chords, m.
    pub distance_m: f64,
    /// The odometry's own distance, m.
    pub estimated_distance_m: f64,
    /// |true − estimated displacement| at the end, m, and as % of `distance_m`.
    pub final_position_error_m: f64,
    pub final_drift_percent: f64,
    /// The largest position error along the way, m, and as % of `distance_m`.
    pub max_position_error_m: f64,
    pub max_drift_percent: f64,
    /// Heading change, ground truth, deg (unwrapped), and the estimate's error at the end.
    pub truth_yaw_change_deg: f64,
    pub yaw_error_deg: f64,
    /// |yaw error| over the duration, deg/min.
    pub yaw_drift_deg_per_min: f64,
    /// The plant's true yaw rate at the ticks' instants, summed over the ticks, deg: what a
    /// perfect gyro read once a tick gives (it differs from `truth_yaw_change_deg` by what
    /// the trunk turns between the samples, which no estimator fed one sample a tick sees; the
    /// IMU driver averages the MPU's FIFO over the tick for that reason).
    pub sampled_truth_yaw_deg: f64,
    pub fell: bool,
}

/// The walk's label, and the label of the same walk with the attitude feedback on.
pub const LABEL: &str = "odometry walk";
pub const FEEDBACK_LABEL: &str = "odometry walk with attitude feedback";

/// How far the trunk went (ground truth), measured as the odometry measures its own: in chords,
/// so the trunk's sway within a stride is not distance walked.
pub fn truth_distance_m(samples: &[TickSample]) -> f64 {
    PathLength::length_of(
        samples
            .iter()
            .map(|s| [s.truth.position_m[0], s.truth.position_m[1]]),
    )
}

/// Whether a report runs the walk labelled `label`: the full report, or `--only` with text the
/// label contains.
pub fn wanted(quick: bool, only: Option<&str>, label: &str) -> bool {
    !quick && only.is_none_or(|text| label.contains(text))
}

/// The same walk with `control.attitude.enabled` on (the feedback's own slip tables then
/// correct the odometry).
pub fn execute_with_feedback(config: &RobotConfig) -> anyhow::Result<OdometryWalk> {
    let mut config = config.clone();
    config.control.attitude.enabled = true;
    let walk = execute(&config)?;
    Ok(OdometryWalk {
        label: FEEDBACK_LABEL,
        ..walk
    })
}

/// Walks the script on a fresh robot and measures the drift.
pub fn execute(config: &RobotConfig) -> anyhow::Result<OdometryWalk> {
    let mut sim = SimRun::new(config)?;
    let setpoints = Setpoints {
        gait: Gait::Trot,
        frequency_hz: 2.0,
        amplitude: 1.0,
        turn: 0.0,
        ..config.setpoints
    };
    sim.setpoints(setpoints);
    if !sim.start_walking() {
        anyhow::bail!("the robot did not reach walk mode");
    }
    sim.run_for(SETTLE_S, |_| {});
    let mut samples: Vec<TickSample> = Vec::new();
    for (seconds, turn) in SCRIPT {
        sim.setpoints(Setpoints { turn, ..setpoints });
        sim.run_for(seconds, |s| samples.push(*s));
    }
    Ok(measure(&samples))
}

/// The drift of the samples' odometry against their ground truth, both from the first sample
/// (the odometry's displacement turned into the truth's frame at that sample).
pub fn measure(samples: &[TickSample]) -> OdometryWalk {
    let (Some(first), Some(last)) = (samples.first(), samples.last()) else {
        return OdometryWalk::default();
    };
    let unwrap = |yaw: fn(&TickSample) -> f64| -> f64 {
        samples
            .windows(2)
            .map(|w| wrap_to_pi(yaw(&w[1]) - yaw(&w[0])))
            .sum()
    };
    let truth_yaw_rad = unwrap(|s| s.truth.yaw_rad);
    let odo_yaw_rad = unwrap(|s| s.record.odometry.yaw_rad);
    let distance_m = truth_distance_m(samples);
    let o0 = first.record.odometry;
    let (sin, cos) = wrap_to_pi(first.truth.yaw_rad - o0.yaw_rad).sin_cos();
    let error_m = |s: &TickSample| {
        let o = s.record.odometry.position_m;
        let d = [o[0] - o0.position_m[0], o[1] - o0.position_m[1]];
        let odo = [d[0] * cos - d[1] * sin, d[0] * sin + d[1] * cos];
        let t = s.truth.position_m;
        let truth = [
            t[0] - first.truth.position_m[0],
            t[1] - first.truth.position_m[1],
        ];
        (truth[0] - odo[0]).hypot(truth[1] - odo[1])
    };
    let final_position_error_m = error_m(last);
    let max_position_error_m = samples.iter().map(error_m).fold(0.0, f64::max);
    let duration_s = last.time_s - first.time_s;
    let percent = |e: f64| 100.0 * e / distance_m.max(1e-9);
    let yaw_error_deg = (odo_yaw_rad - truth_yaw_rad).to_degrees();
    OdometryWalk {
        label: LABEL,
        duration_s,
        distance_m,
        estimated_distance_m: last.record.odometry.distance_m - o0.distance_m,
        final_position_error_m,
        final_drift_percent: percent(final_position_error_m),
        max_position_error_m,
        max_drift_percent: percent(max_position_error_m),
        truth_yaw_change_deg: truth_yaw_rad.to_degrees(),
        yaw_error_deg,
        yaw_drift_deg_per_min: yaw_error_deg.abs() / (duration_s / 60.0).max(1e-9),
        sampled_truth_yaw_deg: samples
            .windows(2)
            .map(|w| w[0].truth.yaw_rate_rad_s * (w[1].time_s - w[0].time_s))
            .sum::<f64>()
            .to_degrees(),
        fell: samples.iter().any(|s| s.truth.trunk_contact),
    }
}

/// The report's Markdown section.
pub fn markdown(walk: &OdometryWalk) -> String {
    let mut md = String::new();
    let _ = writeln!(
        md,
        "## {} (trot 2 Hz, straight, left turn, straight, right turn, straight)\n\n\
         {:.1} m walked in {:.0} s (odometry: {:.1} m); position drift {:.2} m = {:.1} % of the \
         distance at the end, at most {:.2} m = {:.1} % along the way; yaw {:+.1}° of {:+.1}°, \
         {:.2}°/min (targets: {MAX_DRIFT_PERCENT} % and {MAX_YAW_DRIFT_DEG_PER_MIN}°/min). The \
         plant's true yaw rate sampled once a tick (not averaged over it) sums to {:+.1}°.\n",
        capitalised(walk.label),
        walk.distance_m,
        walk.duration_s,
        walk.estimated_distance_m,
        walk.final_position_error_m,
        walk.final_drift_percent,
        walk.max_position_error_m,
        walk.max_drift_percent,
        walk.yaw_error_deg,
        walk.truth_yaw_change_deg,
        walk.yaw_drift_deg_per_min,
        walk.sampled_truth_yaw_deg,
    );
    md
}

/// `label` with its first letter in upper case, for a heading.
fn capitalised(label: &str) -> String {
    let mut chars = label.chars();
    chars.next().map_or(String::new(), |first| {
        first.to_uppercase().chain(chars).collect()
    })
}
