//! Codecs: postcard (primary) and JSON, for every payload type, and one decoder for any key.
//!
//! Decoding is safe on hostile input: payloads over [`MAX_PAYLOAD_BYTES`] are rejected before
//! parsing; postcard reads lengths from the input but fails as soon as the bytes run out, and
//! serde caps what it preallocates for a claimed length by the bytes actually left, so memory use
//! is bounded by the payload size. Postcard decoding ignores trailing bytes, which lets a later
//! v1 revision append fields to the end of a message without breaking older readers.

use serde::de::DeserializeOwned;
use serde::Serialize;

use crate::command::{decode_command, Command};
use crate::error::{DecodeError, EncodeError, PayloadError};
use crate::keys::{parse_key, TelemetryKind};
use crate::schema::{parse_encoding, Format, Schema};
use crate::status::{Event, Info, Status};
use crate::telemetry::{
    BodyFrame, CpgFrame, ImuFrame, JointsFrame, LimitsFrame, LoopHealth, OdometryFrame,
};
use crate::MAX_PAYLOAD_BYTES;

/// A payload type with one fixed schema: every telemetry frame, status, events and info.
/// (Commands carry one value per key; see [`Command::encode`] and [`decode_command`].)
pub trait WireMessage: Serialize + DeserializeOwned {
    const SCHEMA: Schema;

    /// The encoding string to publish with, e.g. `application/x-postcard;stoch/v1/status`.
    fn encoding(format: Format) -> &'static str {
        Self::SCHEMA.encoding(format)
    }

    /// Encodes; fails only if the result would be over [`MAX_PAYLOAD_BYTES`].
    fn encode(&self, format: Format) -> Result<Vec<u8>, EncodeError> {
        let schema = Self::SCHEMA.suffix();
        let bytes = match format {
            Format::Postcard => postcard::to_allocvec(self)
                .map_err(|error| EncodeError::Postcard { schema, error })?,
            Format::Json => serde_json::to_vec(self).map_err(|e| EncodeError::Json {
                schema,
                error: e.to_string(),
            })?,
        };
        if bytes.len() > MAX_PAYLOAD_BYTES {
            return Err(EncodeError::TooLarge {
                schema,
                len: bytes.len(),
            });
        }
        Ok(bytes)
    }

    /// Postcard into a caller's buffer, without allocating; returns the length written.
    fn encode_postcard_into(&self, buf: &mut [u8]) -> Result<usize, EncodeError> {
        let schema = Self::SCHEMA.suffix();
        postcard::to_slice(self, buf)
            .map(|written| written.len())
            .map_err(|error| EncodeError::Postcard { schema, error })
    }

    /// Decodes a payload of this type; `encoding` chooses the codec as in [`parse_encoding`].
    fn decode(encoding: Option<&str>, payload: &[u8]) -> Result<Self, DecodeError> {
        decode_payload(Self::SCHEMA, encoding, payload).map_err(|error| DecodeError::Payload {
            schema: Self::SCHEMA.suffix(),
            error,
        })
    }
}

macro_rules! wire_message {
    ($($ty:ty => $schema:expr),* $(,)?) => {
        $(impl WireMessage for $ty { const SCHEMA: Schema = $schema; })*
    };
}

wire_message! {
    JointsFrame => Schema::Telemetry(TelemetryKind::Joints),
    CpgFrame => Schema::Telemetry(TelemetryKind::Cpg),
    ImuFrame => Schema::Telemetry(TelemetryKind::Imu),
    LimitsFrame => Schema::Telemetry(TelemetryKind::Limits),
    LoopHealth => Schema::Telemetry(TelemetryKind::Loop),
    BodyFrame => Schema::Telemetry(TelemetryKind::Body),
    OdometryFrame => Schema::Telemetry(TelemetryKind::Odometry),
    Status => Schema::Status,
    Event => Schema::Events,
    Info => Schema::Info,
}

fn decode_payload<T: DeserializeOwned>(
    schema: Schema,
    encoding: Option<&str>,
    payload: &[u8],
) -> Result<T, PayloadError> {
    if payload.len() > MAX_PAYLOAD_BYTES {
        return Err(PayloadError::TooLarge { len: payload.len() });
    }
    let enc = parse_encoding(encoding);
    enc.check(schema)?;
    match enc.marking.format() {
        Format::Postcard => {
            postcard::from_bytes(payload).map_err(|e| PayloadError::postcard(payload, e))
        }
        Format::Json => {
            serde_json::from_slice(payload).map_err(|e| PayloadError::json(payload, &e))
        }
    }
}

/// Any decoded payload.
#[derive(Clone, Debug, PartialEq)]
pub enum Message {
    /// Already validated.
    Command(Command),
    Joints(JointsFrame),
    Cpg(CpgFrame),
    Imu(ImuFrame),
    Limits(LimitsFrame),
    Loop(LoopHealth),
    Body(BodyFrame),
    Odometry(OdometryFrame),
    Status(Status),
    Event(Event),
    Info(Info),
}

impl Message {
    /// The robot-clock stamp it carries (ns), if it has one: commands and `info` do not.
    pub fn stamp_ns(&self) -> Option<u64> {
        Some(match self {
            Message::Joints(m) => m.stamp_ns,
            Message::Cpg(m) => m.stamp_ns,
            Message::Imu(m) => m.stamp_ns,
            Message::Limits(m) => m.stamp_ns,
            Message::Loop(m) => m.stamp_ns,
            Message::Body(m) => m.stamp_ns,
            Message::Odometry(m) => m.stamp_ns,
            Message::Status(m) => m.stamp_ns,
            Message::Event(m) => m.stamp_ns,
            Message::Command(_) | Message::Info(_) => return None,
        })
    }

    pub fn schema(&self) -> Schema {
        match self {
            Message::Command(c) => c.schema(),
            Message::Joints(_) => JointsFrame::SCHEMA,
            Message::Cpg(_) => CpgFrame::SCHEMA,
            Message::Imu(_) => ImuFrame::SCHEMA,
            Message::Limits(_) => LimitsFrame::SCHEMA,
            Message::Loop(_) => LoopHealth::SCHEMA,
            Message::Body(_) => BodyFrame::SCHEMA,
            Message::Odometry(_) => OdometryFrame::SCHEMA,
            Message::Status(_) => Status::SCHEMA,
            Message::Event(_) => Event::SCHEMA,
            Message::Info(_) => Info::SCHEMA,
        }
    }

    pub fn encode(&self, format: Format) -> Result<Vec<u8>, EncodeError> {
        match self {
            Message::Command(c) => c.encode(format),
            Message::Joints(m) => m.encode(format),
            Message::Cpg(m) => m.encode(format),
            Message::Imu(m) => m.encode(format),
            Message::Limits(m) => m.encode(format),
            Message::Loop(m) => m.encode(format),
            Message::Body(m) => m.encode(format),
            Message::Odometry(m) => m.encode(format),
            Message::Status(m) => m.encode(format),
            Message::Event(m) => m.encode(format),
            Message::Info(m) => m.encode(format),
        }
    }
}

/// Decodes the payload of a schema (commands are validated too).
pub fn decode_schema(
    schema: Schema,
    encoding: Option<&str>,
    payload: &[u8],
) -> Result<Message, DecodeError> {
    fn d<T: WireMessage>(
        enc: Option<&str>,
        p: &[u8],
        f: fn(T) -> Message,
    ) -> Result<Message, DecodeError> {
        T::decode(enc, p).map(f)
    }
    let (e, p) = (encoding, payload);
    match schema {
        Schema::Command(kind) => Ok(Message::Command(decode_command(kind, e, p)?)),
        Schema::Telemetry(TelemetryKind::Joints) => d(e, p, Message::Joints),
        Schema::Telemetry(TelemetryKind::Cpg) => d(e, p, Message::Cpg),
        Schema::Telemetry(TelemetryKind::Imu) => d(e, p, Message::Imu),
        Schema::Telemetry(TelemetryKind::Limits) => d(e, p, Message::Limits),
        Schema::Telemetry(TelemetryKind::Loop) => d(e, p, Message::Loop),
        Schema::Telemetry(TelemetryKind::Body) => d(e, p, Message::Body),
        Schema::Telemetry(TelemetryKind::Odometry) => d(e, p, Message::Odometry),
        Schema::Status => d(e, p, Message::Status),
        Schema::Events => d(e, p, Message::Event),
        Schema::Info => d(e, p, Message::Info),
    }
}

/// The one decoder: any Stoch key (primary or `json/` mirror), the sample's encoding string (or
/// `None`), and the payload bytes. The key picks the schema; the encoding picks the codec.
pub fn decode(key: &str, encoding: Option<&str>, payload: &[u8]) -> Result<Message, DecodeError> {
    match parse_key(key)?.kind.schema() {
        Some(schema) => decode_schema(schema, encoding, payload),
        None => Err(DecodeError::NoPayload {
            key: crate::error::cut(key, 128),
        }),
    }
}

/// Entry point of the `decode` cargo-fuzz target (and of a proptest): splits `data` into a key
/// selector, an encoding selector and a payload, and runs every decoder on it. Must never panic.
#[doc(hidden)]
pub fn fuzz_decode(data: &[u8]) {
    const ENCODINGS: [Option<&str>; 6] = [
        None,
        Some("application/x-postcard;stoch/v1/status"),
        Some("application/json"),
        Some("text/plain"),
        Some("zenoh/bytes;application/x-postcard"),
        Some("application/octet-stream"),
    ];
    let [k, e, payload @ ..] = data else {
        let _ = decode(&String::from_utf8_lossy(data), None, data);
        return;
    };
    let schemas: Vec<Schema> = Schema::all().collect();
    let schema = schemas[usize::from(*k) % schemas.len()];
    let encoding = ENCODINGS[usize::from(*e) % ENCODINGS.len()];
    let _ = decode_schema(schema, encoding, payload);
    let _ = decode_schema(schema, Some(schema.postcard_encoding()), payload);
    let _ = decode_schema(schema, Some(schema.json_encoding()), payload);
    // Free-form key and encoding strings, split at the first NUL.
    let text = String::from_utf8_lossy(payload);
    let (key, rest) = text.split_once('\0').unwrap_or((&text, ""));
    let (enc, body) = rest.split_once('\0').unwrap_or((rest, ""));
    let _ = crate::keys::parse_key(key);
    let _ = parse_encoding(Some(enc)).check(schema);
    let _ = decode(key, Some(enc), body.as_bytes());
}
