//! Decoding commands from the wire: the sample's sender attachment, the payload in postcard or
//! JSON (with the bare words and numbers that `text/plain` allows), then validation.
//!
//! Kept apart from the types in `command.rs` because this is the part that reads untrusted
//! bytes: everything here must refuse malformed input with a [`CommandError`], never panic, and
//! not allocate much beyond the payload (the cargo-fuzz target reaches the payload decoders
//! through `codec::fuzz_decode`).

use serde::Deserialize;

use super::{Command, CommandError, Heartbeat};
use crate::error::PayloadError;
use crate::keys::{parse_key, validate_operator_id, CommandKind, KeyError, KeyKind};
use crate::schema::{parse_encoding, Marking, Schema};
use crate::setpoint::{Gait, Mode, UnknownName};
use crate::velocity::VelocityCommand;
use crate::MAX_PAYLOAD_BYTES;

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
