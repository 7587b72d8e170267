//! Payload schemas and encoding strings.
//!
//! Every payload is published with a Zenoh encoding string that names the codec, the protocol
//! version and the schema, e.g. `application/x-postcard;stoch/v1/telemetry/joints` (postcard,
//! on `stoch/<id>/telemetry/joints`) or `application/json;stoch/v1/telemetry/joints` (its JSON
//! mirror on `stoch/<id>/json/telemetry/joints`). The schema part is the key suffix without the
//! `json/` prefix.
//!
//! Zenoh does not know `application/x-postcard`, so it carries it inside the schema of its default
//! encoding and subscribers see `zenoh/bytes;application/x-postcard;stoch/v1/...`;
//! [`parse_encoding`] reads both forms.

use std::fmt;

use crate::error::PayloadError;
use crate::keys::{CommandKind, TelemetryKind};
use crate::PROTOCOL_VERSION;

/// MIME-like prefix of postcard payloads.
pub const POSTCARD_MIME: &str = "application/x-postcard";
/// MIME prefix of JSON payloads.
pub const JSON_MIME: &str = "application/json";

/// The two codecs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Format {
    /// Compact binary, the primary encoding (<https://postcard.jamesmunns.com/wire-format>).
    Postcard,
    /// JSON, for Python, the zenoh tools and humans.
    Json,
}

/// Every payload schema; one per key suffix that carries a payload.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Schema {
    Command(CommandKind),
    Telemetry(TelemetryKind),
    Status,
    Events,
    Info,
}

// One table so suffixes and encoding strings cannot drift apart. The `v1` literal is checked
// against PROTOCOL_VERSION by a test.
macro_rules! schema_table {
    ($($pat:pat => $suffix:literal),* $(,)?) => {
        impl Schema {
            /// Key suffix after `stoch/<id>/`, e.g. `"telemetry/joints"`.
            pub const fn suffix(self) -> &'static str {
                match self { $($pat => $suffix),* }
            }
            /// Schema name with protocol version, e.g. `"stoch/v1/telemetry/joints"`.
            pub const fn name(self) -> &'static str {
                match self { $($pat => concat!("stoch/v1/", $suffix)),* }
            }
            /// e.g. `"application/x-postcard;stoch/v1/telemetry/joints"`.
            pub const fn postcard_encoding(self) -> &'static str {
                match self { $($pat => concat!("application/x-postcard;stoch/v1/", $suffix)),* }
            }
            /// e.g. `"application/json;stoch/v1/telemetry/joints"`.
            pub const fn json_encoding(self) -> &'static str {
                match self { $($pat => concat!("application/json;stoch/v1/", $suffix)),* }
            }
        }
    };
}

schema_table! {
    Schema::Command(CommandKind::Gait) => "cmd/gait",
    Schema::Command(CommandKind::Frequency) => "cmd/frequency",
    Schema::Command(CommandKind::Amplitude) => "cmd/amplitude",
    Schema::Command(CommandKind::Turn) => "cmd/turn",
    Schema::Command(CommandKind::Height) => "cmd/height",
    Schema::Command(CommandKind::Mode) => "cmd/mode",
    Schema::Command(CommandKind::Heartbeat) => "cmd/heartbeat",
    Schema::Command(CommandKind::TakeControl) => "cmd/take-control",
    Schema::Command(CommandKind::Velocity) => "cmd/velocity",
    Schema::Telemetry(TelemetryKind::Joints) => "telemetry/joints",
    Schema::Telemetry(TelemetryKind::Cpg) => "telemetry/cpg",
    Schema::Telemetry(TelemetryKind::Imu) => "telemetry/imu",
    Schema::Telemetry(TelemetryKind::Limits) => "telemetry/limits",
    Schema::Telemetry(TelemetryKind::Loop) => "telemetry/loop",
    Schema::Telemetry(TelemetryKind::Body) => "telemetry/body",
    Schema::Telemetry(TelemetryKind::Odometry) => "telemetry/odometry",
    Schema::Status => "status",
    Schema::Events => "events",
    Schema::Info => "info",
}

impl Schema {
    /// All 19 schemas: 9 commands, 7 telemetry, status, events, info.
    pub fn all() -> impl Iterator<Item = Schema> {
        let commands = CommandKind::ALL.into_iter().map(Schema::Command);
        let telemetry = TelemetryKind::ALL.into_iter().map(Schema::Telemetry);
        commands
            .chain(telemetry)
            .chain([Schema::Status, Schema::Events, Schema::Info])
    }

    /// The encoding string to publish with.
    pub const fn encoding(self, format: Format) -> &'static str {
        match format {
            Format::Postcard => self.postcard_encoding(),
            Format::Json => self.json_encoding(),
        }
    }
}

impl fmt::Display for Schema {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.suffix())
    }
}

/// How a sample's encoding string was understood.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Marking {
    /// `application/x-postcard`, `application/postcard`, `application/octet-stream`, or
    /// `zenoh/bytes` followed by a `stoch/v<n>/...` schema.
    Postcard,
    /// `application/json`, `text/json`, `text/json5`.
    Json,
    /// `text/plain`, `zenoh/string`: parsed as JSON, and commands also take a bare word or number.
    Text,
    /// No encoding, plain `zenoh/bytes`, or one this crate does not know: parsed like `Text`.
    Unmarked,
}

impl Marking {
    /// The codec used: postcard only when the encoding says so, JSON otherwise.
    pub const fn format(self) -> Format {
        match self {
            Marking::Postcard => Format::Postcard,
            _ => Format::Json,
        }
    }
}

/// An encoding string taken apart by [`parse_encoding`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ParsedEncoding<'a> {
    pub marking: Marking,
    /// The `stoch/v<n>/<suffix>` part, if any.
    pub schema: Option<&'a str>,
}

impl ParsedEncoding<'_> {
    /// Checks the declared schema, if any, against the one the key implies: the version must be
    /// [`PROTOCOL_VERSION`] and the suffix must match. A missing schema is accepted.
    pub fn check(&self, expected: Schema) -> Result<(), PayloadError> {
        let Some(found) = self.schema else {
            return Ok(());
        };
        let shown = || crate::error::cut(found, 80);
        let rest = found.strip_prefix("stoch/v").unwrap_or_default();
        let (version, suffix) = rest.split_once('/').unwrap_or((rest, ""));
        match version.parse::<u32>() {
            Err(_) => Err(PayloadError::WrongSchema {
                found: shown(),
                expected: expected.name(),
            }),
            Ok(v) if v != PROTOCOL_VERSION => Err(PayloadError::WrongVersion {
                found: shown(),
                version: v,
            }),
            Ok(_) if suffix.trim() != expected.suffix() => Err(PayloadError::WrongSchema {
                found: shown(),
                expected: expected.name(),
            }),
            Ok(_) => Ok(()),
        }
    }
}

/// Reads a Zenoh encoding string (as `Encoding::to_string()` renders it), permissively: the MIME
/// prefix is compared case-insensitively, `zenoh/bytes;` wrappers are looked through, parameters
/// such as `charset=utf-8` are ignored, and unknown encodings count as unmarked.
pub fn parse_encoding(encoding: Option<&str>) -> ParsedEncoding<'_> {
    let mut rest = encoding.unwrap_or_default().trim();
    let mut wrapped = false;
    loop {
        let (head, tail) = rest.split_once(';').unwrap_or((rest, ""));
        let head = head.trim();
        let is = |mime: &str| head.eq_ignore_ascii_case(mime);
        let marking = if head.is_empty() {
            Marking::Unmarked
        } else if is(POSTCARD_MIME) || is("application/postcard") || is("application/octet-stream")
        {
            Marking::Postcard
        } else if is(JSON_MIME) || is("text/json") || is("text/json5") {
            Marking::Json
        } else if is("text/plain") || is("zenoh/string") {
            Marking::Text
        } else if is("zenoh/bytes") && !wrapped {
            wrapped = true;
            rest = tail.trim();
            continue;
        } else if head.starts_with("stoch/") {
            // Bytes carrying only our schema: binary, so postcard.
            return ParsedEncoding {
                marking: Marking::Postcard,
                schema: Some(head),
            };
        } else {
            Marking::Unmarked
        };
        let schema = tail
            .split(';')
            .map(str::trim)
            .find(|part| part.starts_with("stoch/"));
        return ParsedEncoding { marking, schema };
    }
}
