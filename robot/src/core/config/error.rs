//! Configuration errors that name the key and the problem, and the TOML entry point.

use serde::de::DeserializeOwned;
use std::fmt;

/// A configuration problem: which key, and what is wrong with it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ConfigError {
    /// Dotted path of the offending key, e.g. `gains.coupling_k_per_s`; empty for syntax errors.
    pub key: String,
    /// A sentence saying what is wrong and what is allowed.
    pub message: String,
}

impl ConfigError {
    /// A value that parsed but is not allowed.
    pub fn invalid(key: impl Into<String>, value: impl fmt::Display, allowed: &str) -> Self {
        ConfigError {
            key: key.into(),
            message: format!("{value} is not allowed; expected {allowed}"),
        }
    }
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.key.is_empty() {
            f.write_str(&self.message)
        } else {
            write!(f, "`{}`: {}", self.key, self.message)
        }
    }
}

impl std::error::Error for ConfigError {}

/// Parses TOML into `T`, reporting the dotted path of the key that failed and its line.
pub fn parse_toml<T: DeserializeOwned>(text: &str) -> Result<T, ConfigError> {
    let deserializer = toml::Deserializer::parse(text).map_err(|e| ConfigError {
        key: String::new(),
        message: format!("{} {}", line_of(text, &e), e.message()),
    })?;
    serde_path_to_error::deserialize(deserializer).map_err(|e| {
        let key = e.path().to_string();
        let inner = e.into_inner();
        ConfigError {
            key: if key == "." { String::new() } else { key },
            message: format!("{} {}", line_of(text, &inner), inner.message()),
        }
    })
}

fn line_of(text: &str, error: &toml::de::Error) -> String {
    match error.span() {
        Some(span) => {
            let before = &text.as_bytes()[..span.start.min(text.len())];
            let line = before.iter().filter(|&&b| b == b'\n').count() + 1;
            format!("(line {line})")
        }
        None => String::from("(in the file)"),
    }
}
