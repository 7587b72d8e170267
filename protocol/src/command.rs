//! Commands (operator → robot): types, validation, decoding and encoding.
//!
//! On the wire each command key carries one bare value. JSON: `"trot"`, `2.0` (or `2`), `0.8`,
//! `-0.5`, `0.2`, `"walk"`, `{"operator": "laptop", "seq": 17}`, `"laptop"` (take-control).
//! Postcard: the same value serialized alone (a gait or mode is its varint index, a number is an
//! 8-byte little-endian `f64`, a heartbeat is the string then the varint `seq`, take-control the
//! string). `cmd/velocity` is the one object: JSON `{"forward_m_s": 0.3, "yaw_rate_rad_s": 0.0}`,
//! postcard the two `f64` in that order.
//!
//! Who sent a command is not in its value: the sender puts its operator id in the sample's
//! attachment ([`decode_sender`]), so the robot can tell the operator in control from the others
//! while the zenoh tools can still send bare values.
//!
//! The types, their error sentences, validation and encoding are here; decoding, the part that
//! reads untrusted bytes, is in `command/decode.rs` and re-exported from this module.

use serde::{Deserialize, Serialize};
use std::fmt;
use std::ops::RangeInclusive;

use crate::error::{EncodeError, PayloadError};
use crate::keys::{validate_operator_id, CommandKind, IdError, KeyError};
use crate::schema::{Format, Schema};
use crate::setpoint::{range, Gait, Mode, UnknownName};
use crate::velocity::{VelocityCommand, VelocityField};

mod decode;

pub use decode::{decode_command, decode_command_at, decode_sender, sender_attachment};

/// `cmd/heartbeat`: sent at 10 to 20 Hz; the watchdog stands the robot when it stops.
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Heartbeat {
    /// Operator id, same rule as robot ids.
    pub operator: String,
    /// Increments by one per heartbeat, so the robot can count losses.
    pub seq: u64,
}

/// One command, as decoded from one `cmd/...` sample.
#[derive(Clone, Debug, PartialEq)]
pub enum Command {
    Gait(Gait),
    /// Hz, 0.0 to 3.0.
    Frequency(f64),
    /// -1.0 to 1.0.
    Amplitude(f64),
    /// -1.0 (full right) to 1.0 (full left).
    Turn(f64),
    /// Standing hip height, m, 0.16 to 0.22.
    Height(f64),
    Mode(Mode),
    Heartbeat(Heartbeat),
    /// `cmd/take-control`: this operator takes control authority (same id rule as heartbeats).
    TakeControl(String),
    /// `cmd/velocity`: track this forward speed and yaw rate (velocity drive mode).
    Velocity(VelocityCommand),
}

/// A command that was not accepted. Prints as a sentence naming the key, the value and what is
/// allowed, e.g. `cmd/frequency: 5.0 Hz is out of range; allowed 0.0 to 3.0 Hz`.
#[derive(Clone, Debug, PartialEq)]
pub enum CommandError {
    /// The key is not a command key.
    NotACommand(KeyError),
    /// The payload could not be decoded.
    Payload {
        kind: CommandKind,
        error: PayloadError,
    },
    /// A number outside its range. `field` names the field of a `cmd/velocity` object, `None`
    /// for the commands that carry one number.
    OutOfRange {
        kind: CommandKind,
        field: Option<VelocityField>,
        value: f64,
        min: f64,
        max: f64,
    },
    /// NaN or infinite (`field` as for [`CommandError::OutOfRange`]).
    NotFinite {
        kind: CommandKind,
        field: Option<VelocityField>,
        value: f64,
    },
    /// A gait or mode name that does not exist.
    UnknownName {
        kind: CommandKind,
        error: UnknownName,
    },
    /// A heartbeat or take-control whose operator id is invalid.
    BadOperator { kind: CommandKind, error: IdError },
    /// The sample's attachment, which names the sender, is not a valid operator id.
    BadSender { kind: CommandKind, error: IdError },
    /// The attachment is not UTF-8 text, or too long to be an operator id.
    UnreadableSender { kind: CommandKind, len: usize },
}

impl CommandError {
    /// The key suffix the error is about, e.g. `"cmd/frequency"`, for [`crate::Event::key`].
    pub fn key(&self) -> &str {
        match self {
            CommandError::NotACommand(_) => "cmd",
            CommandError::Payload { kind, .. }
            | CommandError::OutOfRange { kind, .. }
            | CommandError::NotFinite { kind, .. }
            | CommandError::UnknownName { kind, .. }
            | CommandError::BadOperator { kind, .. }
            | CommandError::BadSender { kind, .. }
            | CommandError::UnreadableSender { kind, .. } => kind.suffix(),
        }
    }
}

impl fmt::Display for CommandError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let key = self.key();
        match self {
            CommandError::NotACommand(e) => write!(f, "{e}"),
            CommandError::Payload { kind, error } => {
                write!(f, "{key}: {error}; expected {}", expected(*kind))
            }
            CommandError::OutOfRange {
                kind,
                field,
                value,
                min,
                max,
            } => {
                let u = field.map_or(unit(*kind), VelocityField::unit);
                let name = field_prefix(*field);
                write!(
                    f,
                    "{key}: {name}{value:?}{u} is out of range; allowed {min:?} to {max:?}{u}"
                )
            }
            CommandError::NotFinite { kind, field, value } => {
                let allowed = match field {
                    Some(field) => allowed_field(*field),
                    None => allowed(*kind),
                };
                let name = field_prefix(*field);
                write!(
                    f,
                    "{key}: {name}{value:?} is not a finite number; allowed {allowed}"
                )
            }
            CommandError::UnknownName { error, .. } => write!(f, "{key}: {error}"),
            CommandError::BadOperator { error, .. } => write!(f, "{key}: {error}"),
            CommandError::BadSender { error, .. } => {
                write!(f, "{key}: the attachment names the sender, and {error}")
            }
            CommandError::UnreadableSender { len, .. } => write!(
                f,
                "{key}: the attachment ({len} bytes) is not an operator id; it must be the \
                 sender's operator id as UTF-8 text"
            ),
        }
    }
}

impl std::error::Error for CommandError {}

/// `"forward_m_s "` before a value in an error sentence, or nothing.
fn field_prefix(field: Option<VelocityField>) -> String {
    field.map(|f| format!("{} ", f.name())).unwrap_or_default()
}

fn allowed_field(field: VelocityField) -> String {
    let r = field.range();
    format!("{:?} to {:?}{}", r.start(), r.end(), field.unit())
}

/// The range of a command that carries one number (`cmd/velocity` carries two: see
/// [`VelocityField::range`]).
pub const fn range_of(kind: CommandKind) -> Option<RangeInclusive<f64>> {
    match kind {
        CommandKind::Frequency => Some(range::FREQUENCY_HZ),
        CommandKind::Amplitude => Some(range::AMPLITUDE),
        CommandKind::Turn => Some(range::TURN),
        CommandKind::Height => Some(range::HEIGHT_M),
        _ => None,
    }
}

fn unit(kind: CommandKind) -> &'static str {
    match kind {
        CommandKind::Frequency => " Hz",
        CommandKind::Height => " m",
        _ => "",
    }
}

fn allowed(kind: CommandKind) -> String {
    match range_of(kind) {
        Some(r) => format!("{:?} to {:?}{}", r.start(), r.end(), unit(kind)),
        None => String::new(),
    }
}

/// What a command key takes, for decode errors.
fn expected(kind: CommandKind) -> String {
    match kind {
        CommandKind::Gait => format!("a gait name, one of {}", Gait::names()),
        CommandKind::Mode => format!("a mode name, one of {}", Mode::names()),
        CommandKind::Heartbeat => r#"{"operator": "<id>", "seq": <integer>}"#.to_string(),
        CommandKind::TakeControl => "an operator id as a string".to_string(),
        CommandKind::Velocity => format!(
            r#"{{"forward_m_s": <{}>, "yaw_rate_rad_s": <{}>}}"#,
            allowed_field(VelocityField::Forward),
            allowed_field(VelocityField::YawRate)
        ),
        _ => format!("a number from {}", allowed(kind)),
    }
}

impl Command {
    pub fn kind(&self) -> CommandKind {
        match self {
            Command::Gait(_) => CommandKind::Gait,
            Command::Frequency(_) => CommandKind::Frequency,
            Command::Amplitude(_) => CommandKind::Amplitude,
            Command::Turn(_) => CommandKind::Turn,
            Command::Height(_) => CommandKind::Height,
            Command::Mode(_) => CommandKind::Mode,
            Command::Heartbeat(_) => CommandKind::Heartbeat,
            Command::TakeControl(_) => CommandKind::TakeControl,
            Command::Velocity(_) => CommandKind::Velocity,
        }
    }

    pub fn schema(&self) -> Schema {
        Schema::Command(self.kind())
    }

    /// The encoding string to publish this command with.
    pub fn encoding(&self, format: Format) -> &'static str {
        self.schema().encoding(format)
    }

    /// Checks ranges (NaN and infinity rejected) and the heartbeat's operator id.
    pub fn validate(&self) -> Result<(), CommandError> {
        let kind = self.kind();
        let value = match self {
            Command::Frequency(v)
            | Command::Amplitude(v)
            | Command::Turn(v)
            | Command::Height(v) => *v,
            Command::Heartbeat(hb) => return operator_id(kind, &hb.operator),
            Command::TakeControl(id) => return operator_id(kind, id),
            Command::Velocity(v) => {
                return VelocityField::ALL.into_iter().try_for_each(|field| {
                    check_range(kind, Some(field), field.of(v), field.range())
                })
            }
            Command::Gait(_) | Command::Mode(_) => return Ok(()),
        };
        match range_of(kind) {
            Some(r) => check_range(kind, None, value, r),
            None => Ok(()),
        }
    }

    /// Encodes the bare value, without validating (tests send bad commands on purpose).
    pub fn encode(&self, format: Format) -> Result<Vec<u8>, EncodeError> {
        let schema = self.schema().suffix();
        match format {
            Format::Postcard => match self {
                Command::Gait(g) => postcard::to_allocvec(g),
                Command::Mode(m) => postcard::to_allocvec(m),
                Command::Heartbeat(hb) => postcard::to_allocvec(hb),
                Command::TakeControl(id) => postcard::to_allocvec(id),
                Command::Velocity(v) => postcard::to_allocvec(v),
                Command::Frequency(v)
                | Command::Amplitude(v)
                | Command::Turn(v)
                | Command::Height(v) => postcard::to_allocvec(v),
            }
            .map_err(|error| EncodeError::Postcard { schema, error }),
            Format::Json => match self {
                Command::Gait(g) => serde_json::to_vec(g),
                Command::Mode(m) => serde_json::to_vec(m),
                Command::Heartbeat(hb) => serde_json::to_vec(hb),
                Command::TakeControl(id) => serde_json::to_vec(id),
                Command::Velocity(v) => serde_json::to_vec(v),
                Command::Frequency(v)
                | Command::Amplitude(v)
                | Command::Turn(v)
                | Command::Height(v) => serde_json::to_vec(v),
            }
            .map_err(|e| EncodeError::Json {
                schema,
                error: e.to_string(),
            }),
        }
    }
}

/// NaN and infinity first, then the inclusive range.
fn check_range(
    kind: CommandKind,
    field: Option<VelocityField>,
    value: f64,
    r: RangeInclusive<f64>,
) -> Result<(), CommandError> {
    if !value.is_finite() {
        Err(CommandError::NotFinite { kind, field, value })
    } else if !r.contains(&value) {
        Err(CommandError::OutOfRange {
            kind,
            field,
            value,
            min: *r.start(),
            max: *r.end(),
        })
    } else {
        Ok(())
    }
}

fn operator_id(kind: CommandKind, id: &str) -> Result<(), CommandError> {
    validate_operator_id(id).map_err(|error| CommandError::BadOperator { kind, error })
}
