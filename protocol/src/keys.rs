//! Key expressions (protocol/PROTOCOL.md, section 1): builders, a parser, and id validation.
//!
//! Keys are plain strings so that this crate needs no zenoh; hand them to
//! `session.declare_subscriber(...)` / `session.put(...)` as they are.

use std::fmt;

use crate::schema::Schema;

/// First segment of every key.
pub const ROOT: &str = "stoch";
/// The robot id used when none is configured.
pub const DEFAULT_ROBOT_ID: &str = "stoch";
/// Longest robot or operator id, in bytes.
pub const MAX_ID_LEN: usize = 32;
/// Liveliness key expression matching every robot's presence token (discovery).
pub const ALL_ALIVE: &str = "stoch/*/alive";
/// The id rule, as printed in errors.
pub const ID_RULE: &str = "[a-z0-9][a-z0-9_-]{0,31}";

/// One command key, `stoch/<id>/cmd/<name>`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum CommandKind {
    Gait,
    Frequency,
    Amplitude,
    Turn,
    Height,
    Mode,
    Heartbeat,
    /// `cmd/take-control`: the operator id that takes control authority.
    TakeControl,
    /// `cmd/velocity`: a forward speed and yaw rate to track (velocity drive mode).
    Velocity,
}

impl CommandKind {
    pub const ALL: [CommandKind; 9] = [
        CommandKind::Gait,
        CommandKind::Frequency,
        CommandKind::Amplitude,
        CommandKind::Turn,
        CommandKind::Height,
        CommandKind::Mode,
        CommandKind::Heartbeat,
        CommandKind::TakeControl,
        CommandKind::Velocity,
    ];

    /// Last key segment, e.g. `"frequency"`.
    pub const fn name(self) -> &'static str {
        match self {
            CommandKind::Gait => "gait",
            CommandKind::Frequency => "frequency",
            CommandKind::Amplitude => "amplitude",
            CommandKind::Turn => "turn",
            CommandKind::Height => "height",
            CommandKind::Mode => "mode",
            CommandKind::Heartbeat => "heartbeat",
            CommandKind::TakeControl => "take-control",
            CommandKind::Velocity => "velocity",
        }
    }

    /// Key suffix after `stoch/<id>/`, e.g. `"cmd/frequency"`; also what errors are prefixed with.
    pub const fn suffix(self) -> &'static str {
        Schema::Command(self).suffix()
    }

    fn from_name(name: &str) -> Option<CommandKind> {
        CommandKind::ALL.into_iter().find(|k| k.name() == name)
    }
}

impl fmt::Display for CommandKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.suffix())
    }
}

/// One telemetry key, `stoch/<id>/telemetry/<name>`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum TelemetryKind {
    Joints,
    Cpg,
    Imu,
    Limits,
    Loop,
    /// Simulation only: the physics plant's ground truth.
    Body,
    /// The robot's own estimate of its planar motion (leg kinematics and IMU).
    Odometry,
}

impl TelemetryKind {
    pub const ALL: [TelemetryKind; 7] = [
        TelemetryKind::Joints,
        TelemetryKind::Cpg,
        TelemetryKind::Imu,
        TelemetryKind::Limits,
        TelemetryKind::Loop,
        TelemetryKind::Body,
        TelemetryKind::Odometry,
    ];

    /// Last key segment, e.g. `"joints"`.
    pub const fn name(self) -> &'static str {
        match self {
            TelemetryKind::Joints => "joints",
            TelemetryKind::Cpg => "cpg",
            TelemetryKind::Imu => "imu",
            TelemetryKind::Limits => "limits",
            TelemetryKind::Loop => "loop",
            TelemetryKind::Body => "body",
            TelemetryKind::Odometry => "odometry",
        }
    }

    /// Key suffix after `stoch/<id>/`, e.g. `"telemetry/joints"`.
    pub const fn suffix(self) -> &'static str {
        Schema::Telemetry(self).suffix()
    }

    fn from_name(name: &str) -> Option<TelemetryKind> {
        TelemetryKind::ALL.into_iter().find(|k| k.name() == name)
    }
}

/// Whose id failed validation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum IdKind {
    Robot,
    Operator,
}

impl fmt::Display for IdKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            IdKind::Robot => "robot",
            IdKind::Operator => "operator",
        })
    }
}

/// Why an id is invalid.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum IdProblem {
    Empty,
    TooLong { len: usize },
    BadFirst { ch: char },
    BadChar { ch: char, index: usize },
}

impl fmt::Display for IdProblem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            IdProblem::Empty => f.write_str("it is empty"),
            IdProblem::TooLong { len } => {
                write!(f, "it is {len} bytes long, more than {MAX_ID_LEN}")
            }
            IdProblem::BadFirst { ch } => write!(f, "it starts with {ch:?}"),
            IdProblem::BadChar { ch, index } => {
                write!(f, "character {ch:?} at position {index} is not allowed")
            }
        }
    }
}

/// A robot or operator id that does not match [`ID_RULE`].
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{kind} id {id:?} is invalid: {problem}; ids match {ID_RULE}")]
pub struct IdError {
    pub kind: IdKind,
    /// The offending id, cut to 64 characters.
    pub id: String,
    pub problem: IdProblem,
}

fn validate_id(kind: IdKind, id: &str) -> Result<(), IdError> {
    let problem = if id.is_empty() {
        Some(IdProblem::Empty)
    } else if id.len() > MAX_ID_LEN {
        Some(IdProblem::TooLong { len: id.len() })
    } else {
        id.chars().enumerate().find_map(|(index, ch)| {
            let ok_first = ch.is_ascii_lowercase() || ch.is_ascii_digit();
            match (index, ok_first || ch == '_' || ch == '-') {
                (0, _) if !ok_first => Some(IdProblem::BadFirst { ch }),
                (_, false) => Some(IdProblem::BadChar { ch, index }),
                _ => None,
            }
        })
    };
    match problem {
        None => Ok(()),
        Some(problem) => Err(IdError {
            kind,
            id: crate::error::cut(id, 64),
            problem,
        }),
    }
}

/// Checks a robot id against `[a-z0-9][a-z0-9_-]{0,31}`.
pub fn validate_robot_id(id: &str) -> Result<(), IdError> {
    validate_id(IdKind::Robot, id)
}

/// Checks an operator id; same rule as robot ids.
pub fn validate_operator_id(id: &str) -> Result<(), IdError> {
    validate_id(IdKind::Operator, id)
}

/// Key builder for one robot. Every method returns a complete key expression.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Keys {
    robot_id: String,
}

impl Keys {
    /// Fails if `robot_id` is not a valid robot id.
    pub fn new(robot_id: &str) -> Result<Keys, IdError> {
        validate_robot_id(robot_id)?;
        Ok(Keys {
            robot_id: robot_id.to_string(),
        })
    }

    pub fn robot_id(&self) -> &str {
        &self.robot_id
    }

    /// `stoch/<id>/<suffix>`, no checks on `suffix`.
    fn at(&self, suffix: &str) -> String {
        format!("{ROOT}/{}/{suffix}", self.robot_id)
    }

    /// `stoch/<id>/cmd/<kind>`.
    pub fn cmd(&self, kind: CommandKind) -> String {
        self.at(kind.suffix())
    }

    /// `stoch/<id>/cmd/**`: what the robot subscribes to.
    pub fn cmd_all(&self) -> String {
        self.at("cmd/**")
    }

    /// `stoch/<id>/telemetry/<kind>`.
    pub fn telemetry(&self, kind: TelemetryKind) -> String {
        self.at(kind.suffix())
    }

    /// `stoch/<id>/telemetry/**`.
    pub fn telemetry_all(&self) -> String {
        self.at("telemetry/**")
    }

    /// `stoch/<id>/json/<suffix>`, e.g. `json("telemetry/joints")` or `json("telemetry/**")`.
    pub fn json(&self, suffix: &str) -> String {
        self.at(&format!("json/{suffix}"))
    }

    /// `stoch/<id>/json/telemetry/<kind>`.
    pub fn json_telemetry(&self, kind: TelemetryKind) -> String {
        self.json(kind.suffix())
    }

    /// `stoch/<id>/json/telemetry/**`.
    pub fn json_telemetry_all(&self) -> String {
        self.json("telemetry/**")
    }

    /// The primary key of a payload schema (`stoch/<id>/telemetry/joints`, `stoch/<id>/status`, ...).
    pub fn key(&self, schema: Schema) -> String {
        self.at(schema.suffix())
    }

    /// The JSON mirror of a published schema, `stoch/<id>/json/<suffix>`.
    /// Commands have no mirror (they take either encoding on their own key), so this returns `None`.
    pub fn mirror(&self, schema: Schema) -> Option<String> {
        match schema {
            Schema::Command(_) => None,
            _ => Some(self.json(schema.suffix())),
        }
    }

    /// `stoch/<id>/status`.
    pub fn status(&self) -> String {
        self.at("status")
    }

    /// `stoch/<id>/events`.
    pub fn events(&self) -> String {
        self.at("events")
    }

    /// `stoch/<id>/info` (a queryable).
    pub fn info(&self) -> String {
        self.at("info")
    }

    /// `stoch/<id>/recorder`: the queryable that answers with the flight recorder's last minute
    /// (a recording file's bytes; `stoch-operator fetch-recording`).
    pub fn recorder(&self) -> String {
        self.at("recorder")
    }

    /// `stoch/<id>/alive`: the robot's liveliness token.
    pub fn alive(&self) -> String {
        self.at("alive")
    }

    /// `stoch/<id>/operators/<op-id>`: an operator's liveliness token.
    pub fn operator(&self, operator_id: &str) -> Result<String, IdError> {
        validate_operator_id(operator_id)?;
        Ok(self.at(&format!("operators/{operator_id}")))
    }

    /// `stoch/<id>/operators/*`: every operator token of this robot.
    pub fn operators_all(&self) -> String {
        self.at("operators/*")
    }

    /// `stoch/*/alive`: every robot's token, for discovery.
    pub fn all_alive() -> &'static str {
        ALL_ALIVE
    }
}

/// What a parsed key points at.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum KeyKind {
    Command(CommandKind),
    Telemetry(TelemetryKind),
    Status,
    Events,
    Info,
    /// The robot's liveliness token (no payload).
    Alive,
    /// An operator's liveliness token (no payload), with the operator id.
    Operator(String),
}

impl KeyKind {
    /// The payload schema, or `None` for liveliness tokens.
    pub fn schema(&self) -> Option<Schema> {
        match self {
            KeyKind::Command(k) => Some(Schema::Command(*k)),
            KeyKind::Telemetry(k) => Some(Schema::Telemetry(*k)),
            KeyKind::Status => Some(Schema::Status),
            KeyKind::Events => Some(Schema::Events),
            KeyKind::Info => Some(Schema::Info),
            KeyKind::Alive | KeyKind::Operator(_) => None,
        }
    }
}

/// A concrete (wildcard-free) key, taken apart.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct ParsedKey {
    pub robot_id: String,
    /// Under the `json/` mirror.
    pub json: bool,
    pub kind: KeyKind,
}

/// A key that is not a Stoch v1 key.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum KeyError {
    #[error("key {key:?} does not start with \"stoch/<robot-id>/\"")]
    NotStoch { key: String },
    #[error("key {key:?}: {error}")]
    BadId { key: String, error: IdError },
    #[error(
        "key {key:?} is not a Stoch v1 key; after stoch/<id>/ expected cmd/<gait|frequency|\
         amplitude|turn|height|mode|heartbeat|take-control|velocity>, telemetry/<joints|cpg|imu|limits|loop|body|odometry>, status, \
         events, info, alive or operators/<op-id>, optionally under json/"
    )]
    Unknown { key: String },
    #[error("key {key:?} is not a command key; commands go to stoch/<id>/cmd/<name>")]
    NotACommand { key: String },
    #[error("key {key:?}: only telemetry, status, events and info are mirrored under json/")]
    NotMirrored { key: String },
}

/// Parses a concrete key such as `stoch/dog1/json/telemetry/cpg` or `stoch/dog1/cmd/gait`.
pub fn parse_key(key: &str) -> Result<ParsedKey, KeyError> {
    let shown = || crate::error::cut(key, 128);
    let mut parts = key.split('/');
    let (Some(ROOT), Some(robot_id)) = (parts.next(), parts.next()) else {
        return Err(KeyError::NotStoch { key: shown() });
    };
    validate_robot_id(robot_id).map_err(|error| KeyError::BadId {
        key: shown(),
        error,
    })?;
    let mut rest: Vec<&str> = parts.take(4).collect();
    let json = rest.first() == Some(&"json");
    if json {
        rest.remove(0);
    }
    let kind = match rest.as_slice() {
        ["cmd", name] => CommandKind::from_name(name).map(KeyKind::Command),
        ["telemetry", name] => TelemetryKind::from_name(name).map(KeyKind::Telemetry),
        ["status"] => Some(KeyKind::Status),
        ["events"] => Some(KeyKind::Events),
        ["info"] => Some(KeyKind::Info),
        ["alive"] => Some(KeyKind::Alive),
        ["operators", op] => {
            validate_operator_id(op).map_err(|error| KeyError::BadId {
                key: shown(),
                error,
            })?;
            Some(KeyKind::Operator(op.to_string()))
        }
        _ => None,
    };
    let Some(kind) = kind else {
        return Err(KeyError::Unknown { key: shown() });
    };
    let mirrored = matches!(
        kind,
        KeyKind::Telemetry(_) | KeyKind::Status | KeyKind::Events | KeyKind::Info
    );
    if json && !mirrored {
        return Err(KeyError::NotMirrored { key: shown() });
    }
    Ok(ParsedKey {
        robot_id: robot_id.to_string(),
        json,
        kind,
    })
}
