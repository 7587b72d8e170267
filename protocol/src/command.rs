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

use serde::{Deserialize, Serialize};
use std::fmt;
use std::ops::RangeInclusive;

use crate::error::{EncodeError, PayloadError};
use crate::keys::{parse_key, validate_operator_id, CommandKind, IdError, KeyError, KeyKind};
use crate::schema::{parse_encoding, Format, Marking, Schema};
use crate::setpoint::{range, Gait, Mode, UnknownName};
use crate::velocity::{VelocityCommand, VelocityField};
use crate::MAX_PAYLOAD_BYTES;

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

/// The sender of a command, from the sample's attachment: the operator id as UTF-8 text, or
/// `None` when the sample has no attachment (the zenoh tools, a script). Surrounding whitespace
/// is ignored; anything else that is not a valid operator id is an error.
pub fn decode_sender(
    kind: CommandKind,
    attachment: Option<&[u8]>,
) -> Result<Option<String>, CommandError> {
    let Some(bytes) = attachment else {
        return Ok(None);
    };
    let unreadable = || CommandError::UnreadableSender {
        kind,
        len: bytes.len(),
    };
    if bytes.len() > 4 * crate::keys::MAX_ID_LEN {
        return Err(unreadable());
    }
    let text = std::str::from_utf8(bytes).map_err(|_| unreadable())?.trim();
    validate_operator_id(text).map_err(|error| CommandError::BadSender { kind, error })?;
    Ok(Some(text.to_string()))
}

/// The attachment that names `operator` as a command's sender (see [`decode_sender`]).
pub fn sender_attachment(operator: &str) -> Vec<u8> {
    operator.as_bytes().to_vec()
}

/// Decodes and validates one command. `encoding` is the sample's encoding string: postcard when
/// it says so, JSON otherwise (`application/json`, `text/plain`, unknown or absent). For
/// `text/plain` and unmarked payloads a bare word (`trot`) or number (`2`, `nan`) is accepted too.
pub fn decode_command(
    kind: CommandKind,
    encoding: Option<&str>,
    payload: &[u8],
) -> Result<Command, CommandError> {
    let command = decode_unvalidated(kind, encoding, payload)?;
    command.validate()?;
    Ok(command)
}

/// [`decode_command`] for a full key such as `stoch/dog1/cmd/gait`.
pub fn decode_command_at(
    key: &str,
    encoding: Option<&str>,
    payload: &[u8],
) -> Result<Command, CommandError> {
    let parsed = parse_key(key).map_err(CommandError::NotACommand)?;
    match parsed.kind {
        KeyKind::Command(kind) => decode_command(kind, encoding, payload),
        _ => Err(CommandError::NotACommand(KeyError::NotACommand {
            key: crate::error::cut(key, 128),
        })),
    }
}

fn decode_unvalidated(
    kind: CommandKind,
    encoding: Option<&str>,
    payload: &[u8],
) -> Result<Command, CommandError> {
    let fail = |error| CommandError::Payload { kind, error };
    if payload.len() > MAX_PAYLOAD_BYTES {
        return Err(fail(PayloadError::TooLarge { len: payload.len() }));
    }
    let enc = parse_encoding(encoding);
    enc.check(Schema::Command(kind)).map_err(fail)?;
    match enc.marking {
        Marking::Postcard => from_postcard(kind, payload),
        m => from_json(
            kind,
            payload,
            matches!(m, Marking::Text | Marking::Unmarked),
        ),
    }
}

fn from_postcard(kind: CommandKind, payload: &[u8]) -> Result<Command, CommandError> {
    fn pc<'a, T: Deserialize<'a>>(kind: CommandKind, p: &'a [u8]) -> Result<T, CommandError> {
        postcard::from_bytes(p).map_err(|e| CommandError::Payload {
            kind,
            error: PayloadError::postcard(p, e),
        })
    }
    // Names are read as their index so that an unknown index is an UnknownName error.
    let index = |what| -> Result<usize, CommandError> {
        let i: u32 = pc(kind, payload)?;
        let (count, allowed) = match what {
            "gait" => (Gait::ALL.len(), Gait::names()),
            _ => (Mode::ALL.len(), Mode::names()),
        };
        match usize::try_from(i) {
            Ok(i) if i < count => Ok(i),
            _ => Err(CommandError::UnknownName {
                kind,
                error: UnknownName {
                    what,
                    given: format!("#{i}"),
                    allowed,
                },
            }),
        }
    };
    Ok(match kind {
        CommandKind::Gait => Command::Gait(Gait::ALL[index("gait")?]),
        CommandKind::Mode => Command::Mode(Mode::ALL[index("mode")?]),
        CommandKind::Heartbeat => Command::Heartbeat(pc(kind, payload)?),
        CommandKind::TakeControl => Command::TakeControl(pc::<String>(kind, payload)?),
        CommandKind::Velocity => {
            Command::Velocity(pc::<VelocityCommand>(kind, payload)?.without_negative_zero())
        }
        _ => number(kind, pc(kind, payload)?),
    })
}

/// Only the documented object form: serde would also take `["laptop", 17]`, which no client
/// should come to rely on.
fn heartbeat_from_json(payload: &[u8]) -> Result<Heartbeat, serde_json::Error> {
    let value: serde_json::Value = serde_json::from_slice(payload)?;
    if !value.is_object() {
        return Err(serde::de::Error::custom(
            r#"a heartbeat is a JSON object {"operator": "<id>", "seq": <integer>}"#,
        ));
    }
    serde_json::from_value(value)
}

/// Only the documented object form, for the same reason as heartbeats; both keys are required
/// and unknown keys refused (`deny_unknown_fields`).
fn velocity_from_json(payload: &[u8]) -> Result<VelocityCommand, serde_json::Error> {
    let value: serde_json::Value = serde_json::from_slice(payload)?;
    if !value.is_object() {
        return Err(serde::de::Error::custom(
            r#"a velocity is a JSON object {"forward_m_s": <number>, "yaw_rate_rad_s": <number>}"#,
        ));
    }
    serde_json::from_value::<VelocityCommand>(value).map(VelocityCommand::without_negative_zero)
}

/// A numeric setpoint command; `-0` becomes `0` so that it is never echoed as `-0.0`.
fn number(kind: CommandKind, v: f64) -> Command {
    let v = if v == 0.0 { 0.0 } else { v };
    match kind {
        CommandKind::Frequency => Command::Frequency(v),
        CommandKind::Amplitude => Command::Amplitude(v),
        CommandKind::Turn => Command::Turn(v),
        _ => Command::Height(v),
    }
}

fn from_json(kind: CommandKind, payload: &[u8], bare: bool) -> Result<Command, CommandError> {
    let fail = |e: &serde_json::Error| CommandError::Payload {
        kind,
        error: PayloadError::json(payload, e),
    };
    // A bare token (no quotes, spaces or brackets), accepted from text/plain and unmarked payloads.
    let word = std::str::from_utf8(payload)
        .ok()
        .map(str::trim)
        .filter(|w| bare && !w.is_empty() && w.len() <= 64)
        .filter(|w| {
            w.chars()
                .all(|c| c.is_ascii_alphanumeric() || "-_.+".contains(c))
        });
    let name = || -> Result<String, CommandError> {
        match (serde_json::from_slice::<String>(payload), word) {
            (Ok(s), _) => Ok(crate::error::cut(&s, 64)),
            (Err(_), Some(w)) => Ok(w.to_string()),
            (Err(e), None) => Err(fail(&e)),
        }
    };
    let unknown = |error| CommandError::UnknownName { kind, error };
    Ok(match kind {
        CommandKind::Gait => Command::Gait(name()?.parse().map_err(unknown)?),
        CommandKind::Mode => Command::Mode(name()?.parse().map_err(unknown)?),
        CommandKind::Heartbeat => {
            Command::Heartbeat(heartbeat_from_json(payload).map_err(|e| fail(&e))?)
        }
        CommandKind::TakeControl => Command::TakeControl(name()?),
        CommandKind::Velocity => {
            Command::Velocity(velocity_from_json(payload).map_err(|e| fail(&e))?)
        }
        _ => {
            let v = match (serde_json::from_slice::<f64>(payload), word) {
                (Ok(v), _) => v,
                (Err(e), Some(w)) => w.parse().map_err(|_| fail(&e))?,
                (Err(e), None) => return Err(fail(&e)),
            };
            number(kind, v)
        }
    })
}
