//! Synthetic telemetry (a 2 Hz trot from the default weights and the corrected IK of
//! docs/control-law.md) and
//! a fixed dashboard state for the snapshot tests.

use std::f64::consts::PI;
use std::time::Duration;

use stoch_operator::tui::{App, AppEvent};
use stoch_protocol::{
    BodyFrame, CpgFrame, Event, EventKind, Gait, ImuFrame, JointSample, JointsFrame, LoopHealth,
    Message, RobotMode, Setpoints, Status, Watchdog,
};

const WX: [f64; 6] = [0.0, 0.0638, 0.0173, 0.0045, -0.0075, 0.0015];
const WY: [f64; 6] = [-0.2, -0.0020, -0.0149, -0.0013, -0.0046, -0.0029];
const TROT: [f64; 4] = [0.0, PI, PI, 0.0];
const FREQUENCY_HZ: f64 = 2.0;
const L: f64 = 0.12;

fn foot(phase: f64) -> (f64, f64) {
    let f = [
        1.0,
        phase.cos(),
        phase.sin(),
        (2.0 * phase).cos(),
        (2.0 * phase).sin(),
        (3.0 * phase).sin(),
    ];
    let dot = |w: &[f64; 6]| f.iter().zip(w).map(|(a, b)| a * b).sum::<f64>();
    (dot(&WX), dot(&WY))
}

/// Knee-back IK for l1 = l2 (docs/control-law.md, section IK and FK): (hip, shank absolute angle).
fn ik(x: f64, y: f64) -> (f64, f64) {
    let r2 = x * x + y * y;
    let c = ((r2 - 2.0 * L * L) / (2.0 * L * L)).clamp(-1.0, 1.0);
    let knee = c.acos();
    let theta = x.atan2(-y);
    (theta - knee / 2.0, theta + knee / 2.0)
}

fn phases(t: f64) -> [f64; 4] {
    TROT.map(|offset| (2.0 * PI * FREQUENCY_HZ * t + offset).rem_euclid(2.0 * PI))
}

/// Joints, CPG and IMU frames at time `t` (s) of a steady 2 Hz trot.
pub fn frames(tick: u64, stamp_ns: u64, t: f64) -> (JointsFrame, CpgFrame, ImuFrame) {
    let phase = phases(t);
    let lagged = phases(t - 0.02);
    let mut joints = JointsFrame {
        tick,
        stamp_ns,
        ..JointsFrame::default()
    };
    let mut cpg = CpgFrame {
        tick,
        stamp_ns,
        gait: Gait::Trot,
        omega_rad_s: 2.0 * PI * FREQUENCY_HZ,
        omega_desired_rad_s: 2.0 * PI * FREQUENCY_HZ,
        amplitude: 1.0,
        phase_rad: phase,
        offset_rad: TROT,
        turn_alpha: [1.0; 4],
        ..CpgFrame::default()
    };
    for leg in 0..4 {
        let (x, y) = foot(phase[leg]);
        cpg.foot_x_m[leg] = x;
        cpg.foot_y_m[leg] = y;
        cpg.foot_target_x_m[leg] = x;
        cpg.foot_target_y_m[leg] = y;
        let (hip, shank) = ik(x, y);
        let (mx, my) = foot(lagged[leg]);
        let (mhip, mshank) = ik(mx, my);
        let sample = |target: f64, measured: f64| JointSample {
            target_rad: target,
            commanded_rad: target,
            measured_rad: measured,
            pulse_us: 1500.0 + target.to_degrees() * 10.0,
            limited: false,
        };
        joints.joints[2 * leg] = sample(hip, mhip);
        joints.joints[2 * leg + 1] = sample(shank, mshank);
    }
    let w = 2.0 * PI * FREQUENCY_HZ * t;
    let imu = ImuFrame {
        tick,
        stamp_ns,
        accel_m_s2: [0.1, 0.0, 9.8],
        gyro_rad_s: [0.0; 3],
        mag_ut: [20.0, 0.0, 40.0],
        roll_rad: 0.03 * w.sin(),
        pitch_rad: 0.02 * w.cos(),
        yaw_rad: 0.5 + 0.01 * t,
        valid: true,
    };
    (joints, cpg, imu)
}

pub fn status(tick: u64) -> Status {
    let mut s = Status {
        tick,
        stamp_ns: tick * 20_000_000,
        mode: RobotMode::Walk,
        faults: vec![stoch_protocol::Fault::from_name("stuck-joint:fr-knee")],
        watchdog: Watchdog::Ok,
        active_operator: Some("laptop".to_string()),
        controlled_by: Some("laptop".to_string()),
        accepted_commands: 42,
        rejected_commands: 1,
        ..Status::default()
    };
    s.set_setpoints(Setpoints {
        frequency_hz: FREQUENCY_HZ,
        ..Setpoints::default()
    });
    s
}

fn at(t: f64) -> Duration {
    Duration::from_secs_f64(t)
}

/// A robot's liveliness token appearing (`alive`) or going at `t` s.
pub fn presence(robot: &str, alive: bool, t: f64) -> AppEvent {
    AppEvent::Presence {
        robot: robot.to_string(),
        alive,
        at: at(t),
    }
}

/// The newest line of the dashboard's log ("" when it is empty).
pub fn last_log(app: &App) -> String {
    app.log
        .last()
        .map(|(_, l)| l.text.clone())
        .unwrap_or_default()
}

pub fn message(robot: &str, message: Message, t: f64) -> AppEvent {
    AppEvent::Message {
        robot: robot.to_string(),
        message,
        at: at(t),
    }
}

/// The fixed state the snapshots render: robot `dog1` walking a 2 Hz trot for 10 s, with a
/// fault, a rejection in the log, and a frequency step asked for but not yet in force.
pub fn dashboard_app() -> App {
    let mut app = App::new("laptop", Some("dog1".to_string()));
    let robot = "dog1";
    let mut feed = |e: AppEvent| {
        let _ = app.apply(e);
    };
    feed(presence(robot, true, 0.05));
    feed(message(robot, Message::Status(status(0)), 0.1));
    feed(message(
        robot,
        Message::Event(Event::new(
            5,
            100_000_000,
            EventKind::Mode,
            "mode stand -> walk",
        )),
        0.15,
    ));
    for tick in 0..500u64 {
        let t = 0.2 + tick as f64 * 0.02;
        let (j, c, i) = frames(tick, tick * 20_000_000, t);
        feed(message(robot, Message::Joints(j), t));
        feed(message(robot, Message::Cpg(c), t));
        feed(message(robot, Message::Imu(i), t));
        if tick % 25 == 0 {
            let health = LoopHealth {
                tick,
                stamp_ns: tick * 20_000_000,
                rate_hz: 50.0,
                lateness_p50_us: 48.0,
                lateness_p99_us: 112.5,
                lateness_max_us: 310.0,
                compute_p50_us: 1.4,
                compute_p99_us: 2.1,
                compute_max_us: 9.8,
                ticks: tick,
                overruns: 0,
                missed_ticks: 0,
                i2c_errors: 2,
                spi_errors: 0,
                telemetry_drops: 0,
            };
            feed(message(robot, Message::Loop(health), t));
        }
        if tick == 250 {
            let mut e = Event::new(
                tick,
                0,
                EventKind::Rejected,
                "cmd/frequency: 5.0 Hz is out of range; allowed 0.0 to 3.0 Hz",
            );
            e.key = Some("cmd/frequency".to_string());
            feed(message(robot, Message::Event(e), t));
            feed(message(
                robot,
                Message::Event(Event::new(
                    tick,
                    0,
                    EventKind::Fault,
                    "fr-knee is stuck: commanded and measured differ by 0.31 rad",
                )),
                t,
            ));
        }
    }
    feed(AppEvent::Rtt {
        robot: robot.to_string(),
        rtt: Some(Duration::from_micros(1250)),
        at: at(10.0),
    });
    feed(message(robot, Message::Status(status(500)), 10.1));
    feed(AppEvent::Key(super::keys::key(
        ratatui::crossterm::event::KeyCode::Up,
    )));
    feed(AppEvent::Tick { now: at(10.2) });
    app
}

/// The circle the simulated body walks in [`dashboard_app_with_body`]: radius, m, and speed, m/s
/// (0.5 rad/s: 10 s covers 5 rad of it, so the track spans the full circle across and up).
pub const CIRCLE_M: f64 = 0.5;
pub const CIRCLE_SPEED_M_S: f64 = 0.25;

/// Body ground truth `t` s into a walk round a circle of [`CIRCLE_M`], starting at the origin
/// heading +x and turning left, with the trot's diagonal pairs on the ground in turn.
pub fn body_frame(tick: u64, t: f64) -> BodyFrame {
    let omega = CIRCLE_SPEED_M_S / CIRCLE_M;
    let yaw = omega * t;
    let phase = phases(t);
    BodyFrame {
        tick,
        stamp_ns: tick * 20_000_000,
        position_m: [CIRCLE_M * yaw.sin(), CIRCLE_M * (1.0 - yaw.cos()), 0.2],
        velocity_m_s: [
            CIRCLE_SPEED_M_S * yaw.cos(),
            CIRCLE_SPEED_M_S * yaw.sin(),
            0.0,
        ],
        roll_rad: 0.0,
        pitch_rad: 0.0,
        yaw_rad: (yaw + PI).rem_euclid(2.0 * PI) - PI,
        yaw_rate_rad_s: omega,
        contacts: phase.map(|p| p >= PI),
        torque_n_m: [0.0; 8],
    }
}

/// [`dashboard_app`] with body telemetry from a simulated robot walking a circle, sent with the
/// other telemetry (50 Hz from 0.2 s to 10.2 s).
pub fn dashboard_app_with_body() -> App {
    let mut app = dashboard_app();
    for tick in 0..500u64 {
        let t = 0.2 + tick as f64 * 0.02;
        let frame = body_frame(tick, tick as f64 * 0.02);
        let _ = app.apply(message("dog1", Message::Body(frame), t));
    }
    app
}
