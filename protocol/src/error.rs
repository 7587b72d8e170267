//! Decode and encode errors. Every error prints as one sentence that names the key, shows the
//! offending value (cut short, so hostile input cannot make log lines huge) and says what is
//! allowed.

use std::fmt::Write as _;

use crate::command::CommandError;
use crate::keys::KeyError;
use crate::MAX_PAYLOAD_BYTES;

/// Something wrong with the payload bytes or their encoding string, before any range check.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PayloadError {
    #[error("a payload of {len} bytes is over the {MAX_PAYLOAD_BYTES}-byte limit")]
    TooLarge { len: usize },
    #[error("{len} bytes [{preview}] are not valid postcard ({error})")]
    Postcard {
        len: usize,
        /// Hex of the first bytes.
        preview: String,
        error: postcard::Error,
    },
    #[error("{preview} is not valid JSON here ({error})")]
    Json {
        /// The start of the text, quoted.
        preview: String,
        error: String,
    },
    #[error(
        "the encoding names schema {found:?}, which is protocol v{version}; this build speaks v{}",
        crate::PROTOCOL_VERSION
    )]
    WrongVersion { found: String, version: u32 },
    #[error("the encoding names schema {found:?}; this key takes {expected:?}")]
    WrongSchema {
        found: String,
        expected: &'static str,
    },
}

impl PayloadError {
    pub(crate) fn postcard(payload: &[u8], error: postcard::Error) -> PayloadError {
        let mut preview = String::new();
        for (i, b) in payload.iter().take(16).enumerate() {
            let sep = if i == 0 { "" } else { " " };
            let _ = write!(preview, "{sep}{b:02x}");
        }
        if payload.len() > 16 {
            preview.push_str(" ...");
        }
        PayloadError::Postcard {
            len: payload.len(),
            preview,
            error,
        }
    }

    pub(crate) fn json(payload: &[u8], error: &serde_json::Error) -> PayloadError {
        PayloadError::Json {
            preview: text_preview(payload),
            error: error.to_string(),
        }
    }
}

/// Why [`crate::decode`] failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum DecodeError {
    #[error(transparent)]
    Key(#[from] KeyError),
    #[error("{key}: liveliness tokens carry no payload")]
    NoPayload { key: String },
    #[error("{schema}: {error}")]
    Payload {
        /// The key suffix, e.g. `telemetry/joints`.
        schema: &'static str,
        error: PayloadError,
    },
    #[error(transparent)]
    Command(#[from] CommandError),
}

/// Why encoding failed: only for a message over the size cap, which receivers would reject.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum EncodeError {
    #[error(
        "{schema}: the encoded message is {len} bytes, over the {MAX_PAYLOAD_BYTES}-byte limit"
    )]
    TooLarge { schema: &'static str, len: usize },
    #[error("{schema}: could not encode as postcard ({error})")]
    Postcard {
        schema: &'static str,
        error: postcard::Error,
    },
    #[error("{schema}: could not encode as JSON ({error})")]
    Json { schema: &'static str, error: String },
}

/// `s` cut to at most `max` characters, with `...` when cut.
pub(crate) fn cut(s: &str, max: usize) -> String {
    match s.char_indices().nth(max) {
        None => s.to_string(),
        Some((at, _)) => format!("{}...", &s[..at]),
    }
}

/// The start of a payload as quoted text, for error messages.
pub(crate) fn text_preview(payload: &[u8]) -> String {
    let head = &payload[..payload.len().min(64)];
    let text = String::from_utf8_lossy(head);
    let mut shown = format!("{:?}", cut(text.trim(), 48));
    if payload.len() > 64 && !shown.ends_with("...\"") {
        shown.insert_str(shown.len() - 1, "...");
    }
    shown
}
