//! JSON schemas of the telemetry, status and events payloads (the protocol's JSON shapes), for
//! MCAP channels that Foxglove can open. A test checks them against the protocol's own JSON.

use serde_json::{json, Map, Value};
use stoch_protocol::{Schema, TelemetryKind};

fn num(desc: &str) -> Value {
    json!({"type": "number", "description": desc})
}

fn int(desc: &str) -> Value {
    json!({"type": "integer", "minimum": 0, "description": desc})
}

fn boolean(desc: &str) -> Value {
    json!({"type": "boolean", "description": desc})
}

fn string(desc: &str) -> Value {
    json!({"type": "string", "description": desc})
}

fn nullable_string(desc: &str) -> Value {
    json!({"type": ["string", "null"], "description": desc})
}

fn array(len: usize, items: Value, desc: &str) -> Value {
    json!({"type": "array", "minItems": len, "maxItems": len, "items": items, "description": desc})
}

fn legs(desc: &str) -> Value {
    array(
        4,
        json!({"type": "number"}),
        &format!(
            "{desc}; legs {}",
            stoch_protocol::Leg::ALL.map(|l| l.label()).join(", ")
        ),
    )
}

fn leg_flags(desc: &str) -> Value {
    array(
        4,
        json!({"type": "boolean"}),
        &format!(
            "{desc}; legs {}",
            stoch_protocol::Leg::ALL.map(|l| l.label()).join(", ")
        ),
    )
}

/// "joints FL hip, FL knee, …": the joint order, from the protocol's one table.
fn joints_order() -> String {
    let labels: Vec<&str> = stoch_protocol::Joint::ALL.map(|j| j.label()).into();
    format!("joints {}", labels.join(", "))
}

fn object(title: &str, fields: Vec<(&str, Value)>) -> Value {
    let required: Vec<&str> = fields.iter().map(|(k, _)| *k).collect();
    let properties: Map<String, Value> = fields
        .into_iter()
        .map(|(k, v)| (k.to_string(), v))
        .collect();
    json!({
        "$schema": "http://json-schema.org/draft-07/schema#",
        "title": title,
        "type": "object",
        "properties": properties,
        "required": required,
    })
}

fn stamped(title: &str, mut fields: Vec<(&str, Value)>) -> Value {
    let mut all = vec![
        ("tick", int("control-loop tick the message was produced at")),
        ("stamp_ns", int("robot monotonic clock, ns")),
    ];
    all.append(&mut fields);
    object(title, all)
}

/// The JSON schema of a payload schema (telemetry, status, events); `None` for others.
pub fn json_schema(schema: Schema) -> Option<Value> {
    let v = match schema {
        Schema::Telemetry(TelemetryKind::Joints) => {
            let joint = object(
                "joint",
                vec![
                    ("target_rad", num("what the control law asked for, rad")),
                    ("commanded_rad", num("what was sent after limits, rad")),
                    ("measured_rad", num("encoder reading, rad")),
                    ("pulse_us", num("servo pulse width, us")),
                    ("limited", boolean("a limit clipped the target this tick")),
                ],
            );
            stamped(
                "stoch/v1/telemetry/joints",
                vec![("joints", array(8, joint, &joints_order()))],
            )
        }
        Schema::Telemetry(TelemetryKind::Cpg) => stamped(
            "stoch/v1/telemetry/cpg",
            vec![
                ("gait", string("gait the offsets converge to")),
                ("omega_rad_s", num("omega, rad/s")),
                ("omega_desired_rad_s", num("omega_d = 2 pi f, rad/s")),
                ("amplitude", num("stride amplitude in force, -1 to 1")),
                ("phase_rad", legs("phase phi_i, rad, in [0, 2 pi)")),
                ("offset_rad", legs("filtered phase offsets Phi_i, rad")),
                ("turn_alpha", legs("turning stride scale alpha_t")),
                ("foot_x_m", legs("foot x after filter and reach clamp, m")),
                ("foot_y_m", legs("foot y after filter and reach clamp, m")),
                ("foot_target_x_m", legs("desired foot x, m")),
                ("foot_target_y_m", legs("desired foot y, m")),
                (
                    "attitude_correction_m",
                    legs("leg-length correction the attitude feedback asks for, m (+: extends)"),
                ),
                ("reach_clamped", leg_flags("foot pulled back inside reach")),
                (
                    "speed_scaled",
                    leg_flags("foot slowed for the servo speed limit"),
                ),
                (
                    "command_seq",
                    int("commands accepted when this tick read its mailbox"),
                ),
                (
                    "command_received_ns",
                    int("arrival of the last of them, robot monotonic ns"),
                ),
            ],
        ),
        Schema::Telemetry(TelemetryKind::Imu) => {
            let xyz = |d: &str| array(3, json!({"type": "number"}), &format!("{d}; x, y, z"));
            stamped(
                "stoch/v1/telemetry/imu",
                vec![
                    ("accel_m_s2", xyz("acceleration, m/s^2")),
                    ("gyro_rad_s", xyz("angular rate, rad/s")),
                    ("mag_ut", xyz("magnetic field, uT")),
                    ("roll_rad", num("roll, rad")),
                    ("pitch_rad", num("pitch, rad")),
                    ("yaw_rad", num("yaw, rad")),
                    ("valid", boolean("false when the IMU could not be read")),
                ],
            )
        }
        Schema::Telemetry(TelemetryKind::Body) => {
            let xyz = |d: &str| array(3, json!({"type": "number"}), &format!("{d}; x, y, z"));
            stamped(
                "stoch/v1/telemetry/body",
                vec![
                    ("position_m", xyz("trunk position, world frame (z up), m")),
                    ("velocity_m_s", xyz("trunk velocity, world frame, m/s")),
                    ("roll_rad", num("roll, rad")),
                    ("pitch_rad", num("pitch, rad")),
                    ("yaw_rad", num("yaw, rad")),
                    ("yaw_rate_rad_s", num("yaw rate about world z, rad/s")),
                    (
                        "contacts",
                        array(
                            4,
                            json!({"type": "boolean"}),
                            "foot on the ground; FL, FR, HL, HR",
                        ),
                    ),
                    (
                        "torque_n_m",
                        array(
                            8,
                            json!({"type": "number"}),
                            &format!("servo torque, N m; {}", joints_order()),
                        ),
                    ),
                ],
            )
        }
        Schema::Telemetry(TelemetryKind::Odometry) => {
            let xy = |d: &str| array(2, json!({"type": "number"}), d);
            stamped(
                "stoch/v1/telemetry/odometry",
                vec![
                    ("position_m", xy("position, start frame, m; x, y")),
                    ("yaw_rad", num("heading, start frame, rad")),
                    (
                        "velocity_m_s",
                        xy("velocity over the ground, heading frame, m/s; forward, left"),
                    ),
                    ("yaw_rate_rad_s", num("heading rate, rad/s")),
                    ("distance_m", num("path length since start, in 5 cm chords, m")),
                    ("stance", leg_flags("legs that made the velocity")),
                ],
            )
        }
        Schema::Telemetry(TelemetryKind::Limits) => stamped(
            "stoch/v1/telemetry/limits",
            vec![
                (
                    "pressed",
                    array(
                        8,
                        json!({"type": "boolean"}),
                        &format!("switch pressed; {}", joints_order()),
                    ),
                ),
                (
                    "voltage_v",
                    array(
                        8,
                        json!({"type": "number"}),
                        &format!("ADC voltage, V; {}", joints_order()),
                    ),
                ),
            ],
        ),
        Schema::Telemetry(TelemetryKind::Loop) => {
            let us = |d: &str| num(&format!("{d}, us"));
            stamped(
                "stoch/v1/telemetry/loop",
                vec![
                    ("rate_hz", num("configured loop rate, Hz")),
                    ("lateness_p50_us", us("wake-up lateness p50")),
                    ("lateness_p99_us", us("wake-up lateness p99")),
                    ("lateness_max_us", us("wake-up lateness max")),
                    ("compute_p50_us", us("tick compute time p50")),
                    ("compute_p99_us", us("tick compute time p99")),
                    ("compute_max_us", us("tick compute time max")),
                    ("ticks", int("ticks run since start")),
                    ("overruns", int("ticks that ended after the next deadline")),
                    ("missed_ticks", int("deadlines skipped")),
                    ("i2c_errors", int("I2C errors (retried)")),
                    ("spi_errors", int("SPI errors (retried)")),
                    (
                        "telemetry_drops",
                        int("frames dropped, telemetry ring full"),
                    ),
                ],
            )
        }
        Schema::Status => stamped(
            "stoch/v1/status",
            vec![
                ("mode", string("relax, stand, walk, sit or estop")),
                (
                    "estop_latched",
                    boolean("reset is needed before moving again"),
                ),
                ("gait", string("gait in force")),
                ("frequency_hz", num("stride frequency in force, Hz")),
                ("amplitude", num("stride amplitude in force")),
                ("turn", num("turn in force, -1 right to 1 left")),
                ("height_m", num("standing hip height in force, m")),
                (
                    "faults",
                    json!({"type": "array", "items": {"type": "string"}, "description": "active faults"}),
                ),
                (
                    "watchdog",
                    string("ok, no-operator, operator-lost-stand or operator-lost-sit"),
                ),
                (
                    "active_operator",
                    nullable_string("operator the watchdog follows"),
                ),
                ("rejected_commands", int("commands rejected since start")),
                ("accepted_commands", int("commands accepted since start")),
                (
                    "controlled_by",
                    nullable_string("operator holding control authority; null when free"),
                ),
                (
                    "applied",
                    json!({
                        "type": "object",
                        "description": "setpoints the loop applied at this tick",
                        "properties": {
                            "gait": string("gait applied"),
                            "frequency_hz": num("stride frequency applied, Hz"),
                            "amplitude": num("stride amplitude applied"),
                            "turn": num("turn applied"),
                            "height_m": num("hip height applied, m"),
                        },
                    }),
                ),
                (
                    "operators",
                    json!({
                        "type": "array",
                        "description": "operators the robot knows of",
                        "items": {
                            "type": "object",
                            "properties": {
                                "id": string("operator id"),
                                "token_present": boolean("its liveliness token is present"),
                                "heartbeats": int("heartbeats accepted"),
                                "lost_heartbeats": int("heartbeats missing from the seq"),
                                "stale_heartbeats": int("heartbeats whose seq did not advance"),
                                "holds_control": boolean("it holds control authority"),
                            },
                        },
                    }),
                ),
                (
                    "dropped_events",
                    int("loop events dropped since start (tick's event ring full)"),
                ),
                (
                    "drive_mode",
                    string("setpoints (explicit frequency, amplitude, turn) or velocity (tracking `velocity`)"),
                ),
                (
                    "velocity",
                    json!({
                        "type": ["object", "null"],
                        "description": "the cmd/velocity in force in velocity drive mode; null otherwise",
                        "properties": {
                            "forward_m_s": num("forward speed commanded, m/s"),
                            "yaw_rate_rad_s": num("yaw rate commanded, rad/s, positive left"),
                        },
                    }),
                ),
            ],
        ),
        Schema::Events => stamped(
            "stoch/v1/events",
            vec![
                (
                    "kind",
                    string("rejected, fault, fault-cleared, mode, watchdog, operator, notice or control"),
                ),
                ("message", string("one sentence")),
                (
                    "key",
                    nullable_string("for rejections: the command key suffix"),
                ),
                (
                    "detail",
                    json!({
                        "type": ["object", "null"],
                        "description": "the same facts as fields, one key named after the kind \
                            (rejected, mode, fault, watchdog, operator, control); null for notices",
                    }),
                ),
            ],
        ),
        Schema::Command(_) | Schema::Info => return None,
    };
    Some(v)
}
