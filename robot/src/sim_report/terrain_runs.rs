//! The terrain matrix of the gait report: trot on each terrain and under each push, open loop
//! and with attitude feedback (SIMULATION.md, section Attitude feedback). Both runs of a pair
//! have the same setpoints, the same terrain and the same pushes; only
//! `control.attitude.enabled` differs, so any difference is the feedback's.

use super::runs::RunResult;
use crate::config::RobotConfig;
use serde::Serialize;
use stoch_hardware::config::{PushConfig, PushFrame, TerrainKind};

/// Slopes of the matrix, degrees.
const SLOPE_DEG: f64 = 10.0;
/// Steps of the matrix, m, and how far ahead their edge is: the trot covers about 1.5 m in the
/// stand-up and settling time, so the edge at 2 m is crossed inside the measured window.
const STEP_M: f64 = 0.03;
const STEP_DISTANCE_M: f64 = 2.0;
/// When the push comes, simulated seconds since the plant was built: walking starts about 2 s
/// in and the window 3 s later, so the push lands 5 s into the window (checked per run).
pub const PUSH_TIME_S: f64 = 10.0;

/// A terrain, or a push on the flat floor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TerrainCase {
    Flat,
    Rough,
    /// 10° side slope; `true`: left side up.
    SideSlope(bool),
    /// 10° slope ahead; `true`: uphill.
    PitchSlope(bool),
    /// 3 cm step; `true`: up.
    Step(bool),
    /// A push in the heading frame, N·s: `[forward, left]`.
    Push([f64; 2]),
}

impl TerrainCase {
    /// Every case of the matrix, in report order.
    pub fn all() -> Vec<TerrainCase> {
        let mut cases = vec![
            TerrainCase::Flat,
            TerrainCase::Rough,
            TerrainCase::SideSlope(true),
            TerrainCase::SideSlope(false),
            TerrainCase::PitchSlope(true),
            TerrainCase::PitchSlope(false),
            TerrainCase::Step(true),
            TerrainCase::Step(false),
        ];
        for push in [
            [0.0, 3.0],
            [0.0, -3.0],
            [0.0, 5.0],
            [0.0, -5.0],
            [3.0, 0.0],
            [-3.0, 0.0],
        ] {
            cases.push(TerrainCase::Push(push));
        }
        cases
    }

    /// A short name for labels and the report, e.g. `side-slope-left` or `push-left-5`.
    pub fn name(self) -> String {
        let side = |b: bool, yes: &str, no: &str| if b { yes } else { no }.to_owned();
        match self {
            TerrainCase::Flat => "flat".to_owned(),
            TerrainCase::Rough => "rough".to_owned(),
            TerrainCase::SideSlope(l) => format!("side-slope-{}", side(l, "left", "right")),
            TerrainCase::PitchSlope(u) => format!("slope-{}", side(u, "up", "down")),
            TerrainCase::Step(u) => format!("step-{}", side(u, "up", "down")),
            TerrainCase::Push([fore, left]) => {
                let (dir, j) = if left != 0.0 {
                    (side(left > 0.0, "left", "right"), left.abs())
                } else {
                    (side(fore > 0.0, "forward", "back"), fore.abs())
                };
                format!("push-{dir}-{j:.0}")
            }
        }
    }

    pub fn is_push(self) -> bool {
        matches!(self, TerrainCase::Push(_))
    }

    /// `config` with this case's ground and pushes, and the feedback on or off.
    pub fn apply(self, config: &RobotConfig, feedback: bool) -> RobotConfig {
        let mut config = config.clone();
        config.control.attitude.enabled = feedback;
        let physics = &mut config.hardware.sim.physics;
        physics.pushes.clear();
        let terrain = &mut physics.terrain;
        terrain.kind = TerrainKind::Flat;
        match self {
            TerrainCase::Flat => {}
            TerrainCase::Rough => terrain.kind = TerrainKind::Rough,
            TerrainCase::SideSlope(left_up) => {
                terrain.kind = TerrainKind::Slope;
                terrain.slope_pitch_deg = 0.0;
                terrain.slope_roll_deg = if left_up { SLOPE_DEG } else { -SLOPE_DEG };
            }
            TerrainCase::PitchSlope(up) => {
                terrain.kind = TerrainKind::Slope;
                terrain.slope_roll_deg = 0.0;
                // Positive pitch is downhill ahead.
                terrain.slope_pitch_deg = if up { -SLOPE_DEG } else { SLOPE_DEG };
            }
            TerrainCase::Step(up) => {
                terrain.kind = TerrainKind::Step;
                terrain.step_height_m = if up { STEP_M } else { -STEP_M };
                terrain.step_distance_m = STEP_DISTANCE_M;
            }
            TerrainCase::Push([fore, left]) => physics.pushes.push(PushConfig {
                time_s: PUSH_TIME_S,
                impulse_n_s: [fore, left, 0.0],
                frame: PushFrame::Heading,
            }),
        }
        config
    }
}

/// One case's pair: closed loop over open loop.
#[derive(Clone, Debug, Serialize)]
pub struct TerrainPair {
    pub terrain: String,
    pub open_roll_rms_deg: f64,
    pub open_pitch_rms_deg: f64,
    pub open_tilt_rms_deg: f64,
    pub feedback_roll_rms_deg: f64,
    pub feedback_pitch_rms_deg: f64,
    pub feedback_tilt_rms_deg: f64,
    /// Feedback's RMS over open loop's (below 1: the feedback helps).
    pub roll_ratio: f64,
    pub pitch_ratio: f64,
    pub tilt_ratio: f64,
    pub open_fell: bool,
    pub feedback_fell: bool,
    pub open_forward_m_s: f64,
    pub feedback_forward_m_s: f64,
    pub open_yaw_rate_rad_s: f64,
    pub feedback_yaw_rate_rad_s: f64,
}

/// The matrix's summary: each pair, and the falls across the pushes.
#[derive(Clone, Debug, Default, Serialize)]
pub struct TerrainSummary {
    pub pairs: Vec<TerrainPair>,
    pub push_falls_open: usize,
    pub push_falls_feedback: usize,
    /// Pushes the feedback fell under while open loop walked on (the target: none).
    pub push_falls_feedback_only: usize,
}

/// Pairs the terrain runs of `results` by case; `None` if there are none.
pub fn summary(results: &[RunResult]) -> Option<TerrainSummary> {
    let mut s = TerrainSummary::default();
    for open in results
        .iter()
        .filter(|r| r.attitude_feedback == Some(false))
    {
        let Some(name) = &open.terrain else { continue };
        let Some(closed) = results
            .iter()
            .find(|r| r.attitude_feedback == Some(true) && r.terrain.as_ref() == Some(name))
        else {
            continue;
        };
        let (o, c) = (&open.metrics, &closed.metrics);
        let ratio = |a: f64, b: f64| if b > 0.0 { a / b } else { f64::NAN };
        if name.starts_with("push") {
            s.push_falls_open += usize::from(o.fell);
            s.push_falls_feedback += usize::from(c.fell);
            s.push_falls_feedback_only += usize::from(c.fell && !o.fell);
        }
        s.pairs.push(TerrainPair {
            terrain: name.clone(),
            open_roll_rms_deg: o.roll_rms_deg,
            open_pitch_rms_deg: o.pitch_rms_deg,
            open_tilt_rms_deg: o.tilt_rms_deg,
            feedback_roll_rms_deg: c.roll_rms_deg,
            feedback_pitch_rms_deg: c.pitch_rms_deg,
            feedback_tilt_rms_deg: c.tilt_rms_deg,
            roll_ratio: ratio(c.roll_rms_deg, o.roll_rms_deg),
            pitch_ratio: ratio(c.pitch_rms_deg, o.pitch_rms_deg),
            tilt_ratio: ratio(c.tilt_rms_deg, o.tilt_rms_deg),
            open_fell: o.fell,
            feedback_fell: c.fell,
            open_forward_m_s: o.forward_speed_m_s,
            feedback_forward_m_s: c.forward_speed_m_s,
            open_yaw_rate_rad_s: o.yaw_rate_rad_s,
            feedback_yaw_rate_rad_s: c.yaw_rate_rad_s,
        });
    }
    (!s.pairs.is_empty()).then_some(s)
}

/// The matrix as a Markdown table, for `report.md`.
pub fn markdown(s: &TerrainSummary) -> String {
    use std::fmt::Write as _;
    let mut md = String::from(
        "## Terrain and pushes (trot 2 Hz, open loop vs attitude feedback)\n\n\
         | terrain | roll rms ° open / fb (ratio) | pitch rms ° open / fb (ratio) | tilt rms ° open / fb (ratio) | v m/s open / fb | yaw rad/s open / fb | fell open / fb |\n\
         |---|---|---|---|---|---|---|\n",
    );
    let yes = |b: bool| if b { "yes" } else { "no" };
    for p in &s.pairs {
        let _ = writeln!(
            md,
            "| {} | {:.2} / {:.2} ({:.2}) | {:.2} / {:.2} ({:.2}) | {:.2} / {:.2} ({:.2}) | {:.3} / {:.3} | {:.3} / {:.3} | {} / {} |",
            p.terrain,
            p.open_roll_rms_deg,
            p.feedback_roll_rms_deg,
            p.roll_ratio,
            p.open_pitch_rms_deg,
            p.feedback_pitch_rms_deg,
            p.pitch_ratio,
            p.open_tilt_rms_deg,
            p.feedback_tilt_rms_deg,
            p.tilt_ratio,
            p.open_forward_m_s,
            p.feedback_forward_m_s,
            p.open_yaw_rate_rad_s,
            p.feedback_yaw_rate_rad_s,
            yes(p.open_fell),
            yes(p.feedback_fell),
        );
    }
    let _ = writeln!(
        md,
        "\nFalls under the pushes: {} open loop, {} with feedback ({} only with feedback).\n",
        s.push_falls_open, s.push_falls_feedback, s.push_falls_feedback_only
    );
    md
}
