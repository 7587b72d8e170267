//! Stoch wire protocol v1 (the reference is `protocol/PROTOCOL.md`).
//!
//! This crate depends on neither zenoh nor tokio so that any tool can use it (the optional
//! `zenoh` feature adds [`zenoh_qos`], the QoS table in zenoh's types). It has:
//!
//! - [`keys`]: key-expression builders ([`Keys`]), a parser ([`parse_key`]) and id validation;
//! - message types: [`Command`], [`Heartbeat`] and [`VelocityCommand`]; the per-tick, allocation-free telemetry frames
//!   [`JointsFrame`], [`CpgFrame`], [`ImuFrame`], [`LimitsFrame`], [`LoopHealth`]; and
//!   [`Status`], [`Event`], [`Info`];
//! - codecs: postcard (primary) and JSON, chosen by the Zenoh encoding string
//!   ([`Schema::postcard_encoding`], [`Schema::json_encoding`], [`parse_encoding`]);
//! - one decoder for any key, [`decode`], and one for commands, [`decode_command`], which also
//!   validates ranges ([`Command::validate`]) and returns typed errors that print as sentences.
//!
//! ```
//! use stoch_protocol::{decode_command, Command, CommandKind, Format, Keys};
//!
//! let keys = Keys::new("dog1")?;
//! assert_eq!(keys.cmd(CommandKind::Frequency), "stoch/dog1/cmd/frequency");
//!
//! // The robot's side: a JSON command from the zenoh tools.
//! let cmd = decode_command(CommandKind::Frequency, Some("application/json"), b"2")?;
//! assert_eq!(cmd, Command::Frequency(2.0));
//! let err = decode_command(CommandKind::Frequency, None, b"5.0").unwrap_err();
//! assert_eq!(err.to_string(), "cmd/frequency: 5.0 Hz is out of range; allowed 0.0 to 3.0 Hz");
//!
//! // The operator's side: postcard with its encoding string.
//! let cmd = Command::Gait(stoch_protocol::Gait::Bound);
//! let (bytes, encoding) = (cmd.encode(Format::Postcard)?, cmd.encoding(Format::Postcard));
//! assert_eq!(encoding, "application/x-postcard;stoch/v1/cmd/gait");
//! assert_eq!(decode_command(CommandKind::Gait, Some(encoding), &bytes)?, cmd);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! Decoding never panics and never allocates more than a small multiple of the payload, which
//! is capped at [`MAX_PAYLOAD_BYTES`]. A cargo-fuzz target checks this; with a nightly toolchain
//! and `cargo install cargo-fuzz`, run it from `protocol/` with `cargo +nightly fuzz run decode`.

pub mod angle;
pub mod body;
pub mod codec;
pub mod command;
pub mod error;
pub mod event;
pub mod keys;
pub mod model;
pub mod qos;
pub mod schema;
pub mod setpoint;
pub mod status;
pub mod telemetry;
pub mod velocity;
#[cfg(feature = "zenoh")]
pub mod zenoh_qos;

/// The protocol version, named in every encoding string (`stoch/v1/...`).
pub const PROTOCOL_VERSION: u32 = 1;

/// Payloads larger than this are rejected before decoding, and not produced by the encoders.
pub const MAX_PAYLOAD_BYTES: usize = 64 * 1024;

/// The largest message a Stoch session lets zenoh reassemble from a peer: a small multiple of
/// [`MAX_PAYLOAD_BYTES`]. Zenoh reassembles a fragmented message before any payload check or
/// access rule applies, and its default limit is 1 GiB, so without this a read-only or
/// anonymous peer could make a robot with 1 GB of memory allocate hundreds of MB.
pub const MAX_ZENOH_MESSAGE_BYTES: usize = 4 * MAX_PAYLOAD_BYTES;

/// The zenoh configuration key that holds that limit.
pub const ZENOH_MAX_MESSAGE_KEY: &str = "transport/link/rx/max_message_size";

pub use body::{JOINT_COUNT, LEG_COUNT};
pub use codec::{decode, decode_schema, Message, WireMessage};
pub use command::{
    decode_command, decode_command_at, decode_sender, range_of, sender_attachment, Command,
    CommandError, Heartbeat,
};
pub use error::{DecodeError, EncodeError, PayloadError};
pub use keys::{
    parse_key, validate_operator_id, validate_robot_id, CommandKind, IdError, IdKind, IdProblem,
    KeyError, KeyKind, Keys, ParsedKey, TelemetryKind, ALL_ALIVE, DEFAULT_ROBOT_ID,
};
pub use qos::Qos;
pub use schema::{parse_encoding, Format, Marking, ParsedEncoding, Schema};
pub use setpoint::{range, Gait, Mode, Setpoints, UnknownName};
pub use status::{
    ControlCause, Event, EventDetail, EventKind, Fault, Info, ModeCause, OperatorChange,
    OperatorState, RejectReason, RobotMode, Status, Watchdog, MAX_OPERATORS_IN_STATUS,
};
pub use telemetry::{
    BodyFrame, CpgFrame, ImuFrame, Joint, JointSample, JointsFrame, Leg, LimitsFrame, LoopHealth,
    OdometryFrame,
};
pub use velocity::{DriveMode, VelocityCommand, VelocityField};

/// The protocol reference, `protocol/PROTOCOL.md` (its Rust example is a doctest).
#[doc = include_str!("../PROTOCOL.md")]
pub mod reference {}
