//! proptest strategies for every message type.

use proptest::prelude::*;
use stoch_protocol::*;

pub fn f() -> impl Strategy<Value = f64> {
    any::<f64>().prop_filter("finite", |v| v.is_finite())
}

fn f3() -> impl Strategy<Value = [f64; 3]> {
    prop::array::uniform3(f())
}

fn f4() -> impl Strategy<Value = [f64; 4]> {
    prop::array::uniform4(f())
}

pub fn gait() -> impl Strategy<Value = Gait> {
    prop::sample::select(Gait::ALL.to_vec())
}

pub fn mode() -> impl Strategy<Value = Mode> {
    prop::sample::select(Mode::ALL.to_vec())
}

pub fn joint() -> impl Strategy<Value = Joint> {
    prop::sample::select(Joint::ALL.to_vec())
}

pub fn id() -> impl Strategy<Value = String> {
    "[a-z0-9][a-z0-9_-]{0,31}"
}

pub fn joints() -> impl Strategy<Value = JointsFrame> {
    let sample = (f(), f(), f(), f(), any::<bool>()).prop_map(|(t, c, m, p, l)| JointSample {
        target_rad: t,
        commanded_rad: c,
        measured_rad: m,
        pulse_us: p,
        limited: l,
    });
    (any::<u64>(), any::<u64>(), prop::array::uniform8(sample)).prop_map(
        |(tick, stamp_ns, joints)| JointsFrame {
            tick,
            stamp_ns,
            joints,
        },
    )
}

pub fn cpg() -> impl Strategy<Value = CpgFrame> {
    let head = (any::<u64>(), any::<u64>(), gait(), f(), f(), f());
    let arrays = (f4(), f4(), f4(), f4(), f4(), f4(), f4());
    let flags = (
        prop::array::uniform4(any::<bool>()),
        prop::array::uniform4(any::<bool>()),
        any::<u64>(),
        any::<u64>(),
        f4(),
    );
    (head, arrays, flags).prop_map(
        |((tick, stamp_ns, gait, w, wd, a), (p, o, t, x, y, tx, ty), (rc, ss, cs, cr, ac))| {
            CpgFrame {
                tick,
                stamp_ns,
                gait,
                omega_rad_s: w,
                omega_desired_rad_s: wd,
                amplitude: a,
                phase_rad: p,
                offset_rad: o,
                turn_alpha: t,
                foot_x_m: x,
                foot_y_m: y,
                foot_target_x_m: tx,
                foot_target_y_m: ty,
                reach_clamped: rc,
                speed_scaled: ss,
                command_seq: cs,
                command_received_ns: cr,
                attitude_correction_m: ac,
            }
        },
    )
}

pub fn body() -> impl Strategy<Value = BodyFrame> {
    (
        (any::<u64>(), any::<u64>(), f3(), f3()),
        (f(), f(), f(), f()),
        (any::<[bool; 4]>(), [f(), f(), f(), f(), f(), f(), f(), f()]),
    )
        .prop_map(
            |((tick, stamp_ns, p, v), (r, pi, y, w), (contacts, torque_n_m))| BodyFrame {
                tick,
                stamp_ns,
                position_m: p,
                velocity_m_s: v,
                roll_rad: r,
                pitch_rad: pi,
                yaw_rad: y,
                yaw_rate_rad_s: w,
                contacts,
                torque_n_m,
            },
        )
}

pub fn odometry() -> impl Strategy<Value = OdometryFrame> {
    (
        (any::<u64>(), any::<u64>(), prop::array::uniform2(f())),
        (f(), prop::array::uniform2(f()), f(), f()),
        any::<[bool; 4]>(),
    )
        .prop_map(
            |((tick, stamp_ns, p), (yaw, v, w, d), stance)| OdometryFrame {
                tick,
                stamp_ns,
                position_m: p,
                yaw_rad: yaw,
                velocity_m_s: v,
                yaw_rate_rad_s: w,
                distance_m: d,
                stance,
            },
        )
}

pub fn imu() -> impl Strategy<Value = ImuFrame> {
    (
        any::<u64>(),
        any::<u64>(),
        f3(),
        f3(),
        f3(),
        f(),
        f(),
        f(),
        any::<bool>(),
    )
        .prop_map(|(tick, stamp_ns, a, g, m, r, p, y, valid)| ImuFrame {
            tick,
            stamp_ns,
            accel_m_s2: a,
            gyro_rad_s: g,
            mag_ut: m,
            roll_rad: r,
            pitch_rad: p,
            yaw_rad: y,
            valid,
        })
}

pub fn limits() -> impl Strategy<Value = LimitsFrame> {
    (
        any::<u64>(),
        any::<u64>(),
        prop::array::uniform8(any::<bool>()),
        prop::array::uniform8(f()),
    )
        .prop_map(|(tick, stamp_ns, pressed, voltage_v)| LimitsFrame {
            tick,
            stamp_ns,
            pressed,
            voltage_v,
        })
}

pub fn loop_health() -> impl Strategy<Value = LoopHealth> {
    let floats = (f(), f(), f(), f(), f(), f(), f());
    let counts = prop::array::uniform8(any::<u64>());
    (floats, counts).prop_map(|((rate, l50, l99, lmax, c50, c99, cmax), n)| LoopHealth {
        tick: n[0],
        stamp_ns: n[1],
        rate_hz: rate,
        lateness_p50_us: l50,
        lateness_p99_us: l99,
        lateness_max_us: lmax,
        compute_p50_us: c50,
        compute_p99_us: c99,
        compute_max_us: cmax,
        ticks: n[2],
        overruns: n[3],
        missed_ticks: n[4],
        i2c_errors: n[5],
        spi_errors: n[6],
        telemetry_drops: n[7],
    })
}

pub fn fault() -> impl Strategy<Value = Fault> {
    prop_oneof![
        Just(Fault::ServoBoard),
        joint().prop_map(Fault::Encoder),
        joint().prop_map(Fault::StuckJoint),
        Just(Fault::ImuLost),
        Just(Fault::LoopOverrun),
        "x-[a-z0-9:-]{0,12}".prop_map(Fault::Other),
    ]
}

fn robot_mode() -> impl Strategy<Value = RobotMode> {
    prop::sample::select(RobotMode::ALL.to_vec())
}

fn watchdog() -> impl Strategy<Value = Watchdog> {
    prop::sample::select(vec![
        Watchdog::Ok,
        Watchdog::NoOperator,
        Watchdog::OperatorLostStand,
        Watchdog::OperatorLostSit,
    ])
}

pub fn status() -> impl Strategy<Value = Status> {
    let head = (any::<u64>(), any::<u64>(), robot_mode(), any::<bool>());
    let sp = (gait(), f(), f(), f(), f());
    let tail = (
        prop::collection::vec(fault(), 0..5),
        watchdog(),
        prop::option::of(id()),
        any::<u64>(),
        any::<u64>(),
    );
    let appended = (
        prop::option::of(id()),
        setpoints(),
        prop::collection::vec(operator_state(), 0..4),
        any::<u64>(),
        drive_mode(),
        prop::option::of(velocity()),
    );
    (head, sp, tail, appended).prop_map(
        |(
            (tick, stamp_ns, mode, estop),
            (g, fr, a, t, h),
            (faults, wd, op, rej, acc),
            (controlled_by, applied, operators, dropped_events, drive_mode, velocity),
        )| Status {
            tick,
            stamp_ns,
            mode,
            estop_latched: estop,
            gait: g,
            frequency_hz: fr,
            amplitude: a,
            turn: t,
            height_m: h,
            faults,
            watchdog: wd,
            active_operator: op,
            rejected_commands: rej,
            accepted_commands: acc,
            controlled_by,
            applied,
            operators,
            dropped_events,
            drive_mode,
            velocity,
        },
    )
}

fn drive_mode() -> impl Strategy<Value = DriveMode> {
    prop::sample::select(DriveMode::ALL.to_vec())
}

/// Any finite pair, in range or not (status echoes what the robot holds).
fn velocity() -> impl Strategy<Value = VelocityCommand> {
    (f(), f()).prop_map(|(forward_m_s, yaw_rate_rad_s)| VelocityCommand {
        forward_m_s,
        yaw_rate_rad_s,
    })
}

fn setpoints() -> impl Strategy<Value = Setpoints> {
    (gait(), f(), f(), f(), f()).prop_map(|(gait, frequency_hz, amplitude, turn, height_m)| {
        Setpoints {
            gait,
            frequency_hz,
            amplitude,
            turn,
            height_m,
        }
    })
}

fn operator_state() -> impl Strategy<Value = OperatorState> {
    (id(), any::<bool>(), any::<[u64; 3]>(), any::<bool>()).prop_map(|(id, token, n, holds)| {
        OperatorState {
            id,
            token_present: token,
            heartbeats: n[0],
            lost_heartbeats: n[1],
            stale_heartbeats: n[2],
            holds_control: holds,
        }
    })
}

fn reject_reason() -> impl Strategy<Value = RejectReason> {
    prop::sample::select(vec![
        RejectReason::NotACommand,
        RejectReason::Undecodable,
        RejectReason::OutOfRange,
        RejectReason::NotFinite,
        RejectReason::UnknownName,
        RejectReason::BadOperator,
        RejectReason::BadSender,
        RejectReason::NotInControl,
        RejectReason::StaleHeartbeat,
        RejectReason::NoToken,
        RejectReason::NoHeartbeats,
        RejectReason::SenderMismatch,
        RejectReason::Suppressed,
        RejectReason::EstopLatched,
        RejectReason::NoLiveOperator,
        RejectReason::NoMeasuredPose,
        RejectReason::NothingToReset,
        RejectReason::Faulted,
        RejectReason::ShuttingDown,
    ])
}

fn mode_cause() -> impl Strategy<Value = ModeCause> {
    prop::sample::select(vec![
        ModeCause::Request,
        ModeCause::Sequence,
        ModeCause::Watchdog,
        ModeCause::Fault,
        ModeCause::Shutdown,
    ])
}

fn control_cause() -> impl Strategy<Value = ControlCause> {
    prop::sample::select(vec![
        ControlCause::FirstHeartbeat,
        ControlCause::TakeControl,
        ControlCause::LeaseLapsed,
        ControlCause::TokenGone,
    ])
}

fn detail() -> impl Strategy<Value = EventDetail> {
    let op = || prop::option::of(id());
    prop_oneof![
        ("[a-z/-]{0,20}", reject_reason(), op(), op(), any::<u64>()).prop_map(
            |(key, reason, operator, holder, count)| EventDetail::Rejected {
                key,
                reason,
                operator,
                holder,
                count,
            }
        ),
        (robot_mode(), robot_mode(), mode_cause())
            .prop_map(|(from, to, cause)| EventDetail::Mode { from, to, cause }),
        fault().prop_map(|fault| EventDetail::Fault { fault }),
        (watchdog(), watchdog()).prop_map(|(from, to)| EventDetail::Watchdog { from, to }),
        (id(), any::<bool>()).prop_map(|(operator, arrived)| EventDetail::Operator {
            operator,
            change: if arrived {
                OperatorChange::Arrived
            } else {
                OperatorChange::Left
            },
        }),
        (op(), op(), control_cause()).prop_map(|(from, to, cause)| EventDetail::Control {
            from,
            to,
            cause
        }),
    ]
}

pub fn event() -> impl Strategy<Value = Event> {
    let kind = prop::sample::select(vec![
        EventKind::Rejected,
        EventKind::Fault,
        EventKind::FaultCleared,
        EventKind::Mode,
        EventKind::Watchdog,
        EventKind::Operator,
        EventKind::Notice,
        EventKind::Control,
    ]);
    (
        any::<u64>(),
        any::<u64>(),
        kind,
        ".{0,80}",
        prop::option::of("[a-z/]{0,20}"),
        prop::option::of(detail()),
    )
        .prop_map(|(tick, stamp_ns, kind, message, key, detail)| Event {
            tick,
            stamp_ns,
            kind,
            message,
            key,
            detail,
        })
}

pub fn info() -> impl Strategy<Value = Info> {
    (
        id(),
        "[0-9.a-z-]{0,12}",
        any::<u32>(),
        any::<bool>(),
        f(),
        ".{0,200}",
    )
        .prop_map(
            |(robot_id, robot_version, protocol_version, sim, rate_hz, config_toml)| Info {
                robot_id,
                robot_version,
                protocol_version,
                sim,
                rate_hz,
                config_toml,
            },
        )
}

/// Commands that pass validation.
pub fn valid_command() -> impl Strategy<Value = Command> {
    prop_oneof![
        gait().prop_map(Command::Gait),
        (0.0f64..=3.0).prop_map(Command::Frequency),
        (-1.0f64..=1.0).prop_map(Command::Amplitude),
        (-1.0f64..=1.0).prop_map(Command::Turn),
        (0.16f64..=0.22).prop_map(Command::Height),
        mode().prop_map(Command::Mode),
        (id(), any::<u64>())
            .prop_map(|(operator, seq)| Command::Heartbeat(Heartbeat { operator, seq })),
        id().prop_map(Command::TakeControl),
        (-0.6f64..=0.6, -1.0f64..=1.0).prop_map(|(forward_m_s, yaw_rate_rad_s)| {
            Command::Velocity(VelocityCommand {
                forward_m_s,
                yaw_rate_rad_s,
            })
        }),
    ]
}

/// Any message, for the generic decoder.
pub fn message() -> impl Strategy<Value = Message> {
    prop_oneof![
        valid_command().prop_map(Message::Command),
        joints().prop_map(Message::Joints),
        cpg().prop_map(Message::Cpg),
        imu().prop_map(Message::Imu),
        limits().prop_map(Message::Limits),
        loop_health().prop_map(Message::Loop),
        body().prop_map(Message::Body),
        odometry().prop_map(Message::Odometry),
        status().prop_map(Message::Status),
        event().prop_map(Message::Event),
        info().prop_map(Message::Info),
    ]
}
