//! One fixed message of each type, the inputs of the golden postcard bytes. Shared by the
//! golden test (tests/protocol/golden.rs) and the tool that prints new goldens after a deliberate
//! protocol version bump: `cargo run -p stoch-protocol --example print-goldens`.

use stoch_protocol::*;

/// Distinct, exactly representable values, so swapped fields change the bytes.
pub fn v(i: usize) -> f64 {
    i as f64 + 0.5
}

pub fn joints() -> JointsFrame {
    let mut m = JointsFrame {
        tick: 300,
        stamp_ns: 6_000_000_000,
        ..Default::default()
    };
    for (i, j) in m.joints.iter_mut().enumerate() {
        *j = JointSample {
            target_rad: v(4 * i),
            commanded_rad: v(4 * i + 1),
            measured_rad: v(4 * i + 2),
            pulse_us: 1000.0 + i as f64,
            limited: i == 3,
        };
    }
    m
}

pub fn cpg() -> CpgFrame {
    CpgFrame {
        tick: 1,
        stamp_ns: 2,
        gait: Gait::ModifiedTrot2,
        omega_rad_s: 12.5,
        omega_desired_rad_s: 12.75,
        amplitude: -0.5,
        phase_rad: [0.0, 0.25, 0.5, 0.75],
        offset_rad: [1.0, 1.25, 1.5, 1.75],
        turn_alpha: [2.0, 2.25, 2.5, 2.75],
        foot_x_m: [0.125, -0.125, 0.0625, -0.0625],
        foot_y_m: [-0.25, -0.1875, -0.125, -0.0625],
        foot_target_x_m: [3.0, 3.25, 3.5, 3.75],
        foot_target_y_m: [4.0, 4.25, 4.5, 4.75],
        reach_clamped: [true, false, false, true],
        speed_scaled: [false, true, true, false],
        command_seq: 5,
        command_received_ns: 6,
        attitude_correction_m: [0.0078125, -0.0078125, 0.015625, -0.015625],
    }
}

pub fn imu() -> ImuFrame {
    ImuFrame {
        tick: 127,
        stamp_ns: 128,
        accel_m_s2: [0.5, -0.25, 9.75],
        gyro_rad_s: [0.125, 0.0, -0.125],
        mag_ut: [20.0, -5.5, 40.25],
        roll_rad: 0.0625,
        pitch_rad: -0.03125,
        yaw_rad: 1.5,
        valid: true,
    }
}

pub fn body() -> BodyFrame {
    BodyFrame {
        tick: 129,
        stamp_ns: 130,
        position_m: [1.5, -0.25, 0.2],
        velocity_m_s: [0.5, 0.0625, -0.125],
        roll_rad: 0.03125,
        pitch_rad: -0.0625,
        yaw_rad: 0.75,
        yaw_rate_rad_s: 0.25,
        contacts: [true, false, false, true],
        torque_n_m: [0.5, -0.75, 1.0, -1.25, 1.5, -1.75, 2.0, -2.25],
    }
}

pub fn odometry() -> OdometryFrame {
    OdometryFrame {
        tick: 131,
        stamp_ns: 132,
        position_m: [2.5, -0.75],
        yaw_rad: -0.5,
        velocity_m_s: [0.25, -0.03125],
        yaw_rate_rad_s: 0.125,
        distance_m: 3.0,
        stance: [false, true, true, false],
    }
}

pub fn limits() -> LimitsFrame {
    LimitsFrame {
        tick: 9,
        stamp_ns: 10,
        pressed: [false, true, false, false, false, false, true, false],
        voltage_v: [0.0, 3.25, 0.0, 0.0, 0.0, 0.0, 3.5, 0.0],
    }
}

pub fn loop_health() -> LoopHealth {
    LoopHealth {
        tick: 1000,
        stamp_ns: 20_000_000_000,
        rate_hz: 50.0,
        lateness_p50_us: 12.5,
        lateness_p99_us: 48.0,
        lateness_max_us: 210.25,
        compute_p50_us: 1.5,
        compute_p99_us: 2.0,
        compute_max_us: 9.75,
        ticks: 1000,
        overruns: 1,
        missed_ticks: 2,
        i2c_errors: 3,
        spi_errors: 4,
        telemetry_drops: 5,
    }
}

pub fn status() -> Status {
    Status {
        tick: 50,
        stamp_ns: 1_000_000_000,
        mode: RobotMode::Walk,
        estop_latched: false,
        gait: Gait::Bound,
        frequency_hz: 2.5,
        amplitude: 0.75,
        turn: -0.25,
        height_m: 0.1875,
        faults: vec![Fault::StuckJoint(Joint::HlKnee), Fault::ImuLost],
        watchdog: Watchdog::Ok,
        active_operator: Some("laptop".into()),
        rejected_commands: 3,
        accepted_commands: 200,
        controlled_by: Some("laptop".into()),
        applied: Setpoints {
            gait: Gait::Bound,
            frequency_hz: 0.0,
            amplitude: 0.0,
            turn: -0.25,
            height_m: 0.1875,
        },
        operators: vec![OperatorState {
            id: "laptop".into(),
            token_present: true,
            heartbeats: 300,
            lost_heartbeats: 2,
            stale_heartbeats: 1,
            holds_control: true,
        }],
        dropped_events: 4,
        drive_mode: DriveMode::Velocity,
        velocity: Some(VelocityCommand {
            forward_m_s: 0.25,
            yaw_rate_rad_s: -0.125,
        }),
    }
}

pub fn event() -> Event {
    Event {
        tick: 51,
        stamp_ns: 1_020_000_000,
        kind: EventKind::Rejected,
        message: "cmd/turn: 2.0 is out of range; allowed -1.0 to 1.0".into(),
        key: Some("cmd/turn".into()),
        detail: Some(EventDetail::Rejected {
            key: "cmd/turn".into(),
            reason: RejectReason::OutOfRange,
            operator: Some("laptop".into()),
            holder: None,
            count: 1,
        }),
    }
}

pub fn info() -> Info {
    Info::new("stoch", "0.1.0", true, 50.0, "rate_hz = 50\n")
}
