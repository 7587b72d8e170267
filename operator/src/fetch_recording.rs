//! `stoch-operator fetch-recording`: asks the robot's flight recorder (`stoch/<id>/recorder`)
//! for its last minute and writes the bytes to a file, which `stoch-robot replay FILE` checks.
//! The robot keeps a copy in its own recorder folder too.

use std::path::{Path, PathBuf};
use std::time::Duration;

use anyhow::{anyhow, Context, Result};
use stoch_protocol::Keys;

use crate::link::find_robot;
use crate::session::SessionOptions;

/// What a recording file starts with (the robot's `recorder::format::MAGIC`).
const MAGIC: &[u8] = b"STOCHREC";

/// Options of `fetch-recording`.
#[derive(Debug, Clone)]
pub struct FetchOptions {
    pub session: SessionOptions,
    pub robot: Option<String>,
    /// Where to write; default `<robot>-<UTC time>.stochrec` in the current folder.
    pub out: Option<PathBuf>,
    /// How long to wait for the robot, and then for its answer.
    pub timeout: Duration,
}

/// Fetches the recording and writes it; returns the path and the size in bytes.
pub async fn fetch_recording(options: &FetchOptions) -> Result<(PathBuf, usize)> {
    let session = options.session.open().await?;
    let result = fetch_on(&session, options).await;
    let _ = session.close().await;
    result
}

async fn fetch_on(session: &zenoh::Session, options: &FetchOptions) -> Result<(PathBuf, usize)> {
    let settle = Duration::from_millis(300);
    let robot = find_robot(session, options.robot.as_deref(), options.timeout, settle).await?;
    let keys = Keys::new(&robot)?;
    let bytes = ask(session, &keys, options.timeout).await?;
    let path = options
        .out
        .clone()
        .unwrap_or_else(|| default_name(&robot, time::OffsetDateTime::now_utc()));
    write_atomically(&path, &bytes)?;
    Ok((path, bytes.len()))
}

/// One query on `stoch/<id>/recorder`; the reply must look like a recording.
async fn ask(session: &zenoh::Session, keys: &Keys, timeout: Duration) -> Result<Vec<u8>> {
    let robot = keys.robot_id();
    let replies = session
        .get(keys.recorder())
        .timeout(timeout)
        .await
        .map_err(|e| anyhow!("cannot ask robot {robot} for its recording: {e}"))?;
    let reply = tokio::time::timeout(timeout + Duration::from_secs(1), replies.recv_async())
        .await
        .ok()
        .and_then(Result::ok)
        .ok_or_else(|| {
            anyhow!(
                "robot {robot} did not answer on {} within {:.1} s; a robot without a flight \
                 recorder (an older stoch-robot) cannot",
                keys.recorder(),
                timeout.as_secs_f64()
            )
        })?;
    let sample = reply.result().map_err(|e| {
        let reason = e.payload().try_to_string().map(|s| s.into_owned());
        anyhow!(
            "robot {robot} has no recording to give: {}",
            reason.unwrap_or_else(|_| "its answer was not text".into())
        )
    })?;
    let bytes = sample.payload().to_bytes().into_owned();
    if !bytes.starts_with(MAGIC) {
        return Err(anyhow!(
            "robot {robot} answered {} bytes that are not a recording",
            bytes.len()
        ));
    }
    Ok(bytes)
}

/// `<robot>-20261215T091503Z.stochrec`.
pub fn default_name(robot: &str, now: time::OffsetDateTime) -> PathBuf {
    PathBuf::from(format!(
        "{robot}-{:04}{:02}{:02}T{:02}{:02}{:02}Z.stochrec",
        now.year(),
        u8::from(now.month()),
        now.day(),
        now.hour(),
        now.minute(),
        now.second()
    ))
}

/// Writes beside the target and renames, so an interrupted fetch leaves no half file.
fn write_atomically(path: &Path, bytes: &[u8]) -> Result<()> {
    let partial = path.with_extension("partial");
    std::fs::write(&partial, bytes)
        .with_context(|| format!("cannot write {}", partial.display()))?;
    std::fs::rename(&partial, path)
        .with_context(|| format!("cannot rename {} to {}", partial.display(), path.display()))
}
