//! The recording file: versioned, checksummed, and carrying the configuration the robot ran,
//! so `stoch-robot replay` can rebuild the same controller anywhere.
//!
//! ```text
//! bytes 0..8    "STOCHREC"
//!       8..10   format version, u16 little-endian (FORMAT_VERSION)
//!       10..14  body length n, u32 little-endian
//!       14..14+n body: postcard of Recording (header, keyframe, frames)
//!       then    CRC-32 (IEEE) of every byte before it, u32 little-endian
//! ```
//!
//! Postcard writes every f64 as its 8 IEEE bytes, so values come back bit for bit.

use super::frame::{LoopSnapshot, TickFrame, TickResult};
use serde::{Deserialize, Serialize};
use std::sync::OnceLock;

pub const MAGIC: &[u8; 8] = b"STOCHREC";
/// 2: the keyframe carries the odometry and velocity drive's state (version 1 did not).
/// 3: the attitude feedback's memory carries its filtered rates and ramp time, and its
/// configuration the rate filter and the ramp.
/// 4: the controller's state carries the turn law in force, the velocity drive's its walking
/// time, and a velocity map its forward-scale column and turn law.
/// 5: the odometry's state carries the path length's chord under way.
pub const FORMAT_VERSION: u16 = 5;
/// The file name extension.
pub const EXTENSION: &str = "stochrec";
/// The Zenoh encoding of a recording's bytes.
pub const ENCODING: &str = "application/x-stoch-recording";
const PREFIX_LEN: usize = 14;
const CRC_LEN: usize = 4;

/// Who recorded, when, why, and with which configuration.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Header {
    pub robot_id: String,
    /// The stoch-robot version that recorded.
    pub software_version: String,
    /// The CPU architecture it ran on (`aarch64`, `x86_64`, ...).
    pub arch: String,
    /// What made it write the file: `estop`, `fault`, `shutdown`, `request`, `sim-record`.
    pub reason: String,
    pub written_unix_ms: u64,
    pub rate_hz: f64,
    /// The effective robot configuration (TOML), from which replay rebuilds the controller.
    pub config_toml: String,
    /// The [`layout`] of the build that wrote it: a build whose frames differ refuses the file.
    pub layout: u32,
    /// Times since start-up the recorder thread fell behind and lost frames (what came before
    /// such a gap is not in the file).
    pub gaps: u64,
}

/// A replayable stretch of ticks.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Recording {
    pub header: Header,
    /// The loop's state before the first frame.
    pub keyframe: LoopSnapshot,
    /// Consecutive ticks, the first one right after the keyframe.
    pub frames: Vec<TickFrame>,
}

/// Why a file cannot be read as a recording.
#[derive(Debug, PartialEq, thiserror::Error)]
pub enum RecordingError {
    #[error("the file is {len} bytes long, too short to be a recording (at least 18 bytes)")]
    TooShort { len: usize },
    #[error("the file does not start with STOCHREC: it is not a stoch-robot recording")]
    NotARecording,
    #[error(
        "the recording is in format version {found}; this stoch-robot reads version \
         {FORMAT_VERSION}: replay it with the stoch-robot release that wrote it"
    )]
    UnsupportedVersion { found: u16 },
    #[error(
        "the recording is truncated or has bytes appended: its header announces {expected} \
         bytes, the file has {found}; copy it again from the robot"
    )]
    WrongLength { expected: usize, found: usize },
    #[error(
        "the recording is corrupt: its checksum is {stored:#010x} but its bytes give \
         {computed:#010x}; copy it again from the robot"
    )]
    Checksum { stored: u32, computed: u32 },
    #[error("the recording's body cannot be decoded ({0}): the file is damaged")]
    Body(String),
    #[error(
        "the recording is intact, but stoch-robot {software_version} ({arch}) wrote its frames \
         in another layout than this build's; replay it with that version of stoch-robot"
    )]
    LayoutMismatch {
        software_version: String,
        arch: String,
    },
    #[error("the recording is inconsistent: {0}")]
    Inconsistent(String),
    #[error("cannot encode the recording: {0}")]
    Encode(String),
}

fn u16_at(bytes: &[u8], at: usize) -> u16 {
    u16::from_le_bytes([bytes[at], bytes[at + 1]])
}

fn u32_at(bytes: &[u8], at: usize) -> u32 {
    u32::from_le_bytes([bytes[at], bytes[at + 1], bytes[at + 2], bytes[at + 3]])
}

/// The file's bytes.
pub fn encode(recording: &Recording) -> Result<Vec<u8>, RecordingError> {
    check(recording)?;
    let body = postcard::to_stdvec(recording).map_err(|e| RecordingError::Encode(e.to_string()))?;
    let len = u32::try_from(body.len())
        .map_err(|_| RecordingError::Encode("the body is larger than 4 GiB".into()))?;
    let mut out = Vec::with_capacity(PREFIX_LEN + body.len() + CRC_LEN);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    out.extend_from_slice(&len.to_le_bytes());
    out.extend_from_slice(&body);
    let crc = crc32fast::hash(&out);
    out.extend_from_slice(&crc.to_le_bytes());
    Ok(out)
}

/// Reads a file's bytes; any damage is an error, never a panic.
pub fn decode(bytes: &[u8]) -> Result<Recording, RecordingError> {
    if bytes.len() < PREFIX_LEN + CRC_LEN {
        return Err(RecordingError::TooShort { len: bytes.len() });
    }
    if &bytes[..MAGIC.len()] != MAGIC {
        return Err(RecordingError::NotARecording);
    }
    let version = u16_at(bytes, 8);
    if version != FORMAT_VERSION {
        return Err(RecordingError::UnsupportedVersion { found: version });
    }
    let body_len = u32_at(bytes, 10) as usize;
    let expected = PREFIX_LEN.saturating_add(body_len).saturating_add(CRC_LEN);
    if bytes.len() != expected {
        return Err(RecordingError::WrongLength {
            expected,
            found: bytes.len(),
        });
    }
    let crc_at = bytes.len() - CRC_LEN;
    let stored = u32_at(bytes, crc_at);
    let computed = crc32fast::hash(&bytes[..crc_at]);
    if stored != computed {
        return Err(RecordingError::Checksum { stored, computed });
    }
    let body = |e: postcard::Error| RecordingError::Body(e.to_string());
    // Postcard writes a struct as its fields one after the other: the header, then the rest.
    let (header, rest) =
        postcard::take_from_bytes::<Header>(&bytes[PREFIX_LEN..crc_at]).map_err(body)?;
    if header.layout != layout() {
        return Err(RecordingError::LayoutMismatch {
            software_version: header.software_version,
            arch: header.arch,
        });
    }
    let (keyframe, frames) =
        postcard::from_bytes::<(LoopSnapshot, Vec<TickFrame>)>(rest).map_err(body)?;
    let recording = Recording {
        header,
        keyframe,
        frames,
    };
    check(&recording)?;
    Ok(recording)
}

/// A fingerprint of a frame's layout: its field names, nesting and array lengths (not its
/// values), so that a file from a build whose frames differ is refused, not misread.
pub fn layout() -> u32 {
    static LAYOUT: OnceLock<u32> = OnceLock::new();
    *LAYOUT.get_or_init(|| {
        let sample = TickFrame {
            result: TickResult {
                target_rad: Some(Default::default()),
                commanded_rad: Some(Default::default()),
                counts: Some(Default::default()),
                ..TickResult::default()
            },
            ..TickFrame::default()
        };
        let mut shape = String::new();
        describe(
            &serde_json::to_value(sample).unwrap_or_default(),
            &mut shape,
        );
        crc32fast::hash(shape.as_bytes())
    })
}

fn describe(value: &serde_json::Value, out: &mut String) {
    use serde_json::Value;
    match value {
        Value::Object(fields) => {
            out.push('{');
            for (name, field) in fields {
                out.push_str(name);
                out.push(':');
                describe(field, out);
                out.push(',');
            }
            out.push('}');
        }
        Value::Array(items) => {
            out.push_str(&format!("[{};", items.len()));
            if let Some(first) = items.first() {
                describe(first, out);
            }
            out.push(']');
        }
        Value::Null => out.push('0'),
        Value::Bool(_) => out.push('b'),
        Value::Number(_) => out.push('n'),
        Value::String(_) => out.push('s'),
    }
}

/// Frames present, consecutive, and right after the keyframe.
fn check(recording: &Recording) -> Result<(), RecordingError> {
    let first = recording
        .frames
        .first()
        .ok_or_else(|| RecordingError::Inconsistent("it holds no tick".into()))?;
    if Some(first.tick) != recording.keyframe.tick.checked_add(1) {
        return Err(RecordingError::Inconsistent(format!(
            "its keyframe is at tick {} but its first frame is tick {}",
            recording.keyframe.tick, first.tick
        )));
    }
    for pair in recording.frames.windows(2) {
        if Some(pair[1].tick) != pair[0].tick.checked_add(1) {
            return Err(RecordingError::Inconsistent(format!(
                "tick {} is followed by tick {}",
                pair[0].tick, pair[1].tick
            )));
        }
    }
    Ok(())
}
