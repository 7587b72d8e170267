//! The recorder thread: drains the loop's frames into the minute-long history, writes a file
//! after an e-stop or a new fault (one second later, so the file shows what followed), at
//! shutdown, and when the operator asks for the recording (`stoch/<id>/recorder`). It owns all
//! the encoding and file I/O, so the loop never waits for a disk or allocates for a file.

use super::format::{encode, Header, Recording, EXTENSION};
use super::history::History;
use super::{ticks_in, RecorderFeed};
use crate::safety::FaultSet;
use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::time::{Duration, SystemTime, UNIX_EPOCH};

/// Seconds recorded after a trigger before the file is written.
const POST_ROLL_S: f64 = 1.0;
/// Least time between two automatic files, s: a fault that comes and goes does not write a file
/// each time (the next file covers it: the window is a minute).
const MIN_GAP_S: f64 = 10.0;
/// Automatic files per run at most, so a flapping fault cannot fill the disk.
const MAX_AUTOMATIC_FILES: usize = 100;
/// Files of one robot kept in the folder: the oldest go first, so the SD card of a robot that
/// keeps faulting for months does not fill (about 1.5 MB each at 50 Hz).
const MAX_KEPT_FILES: usize = 50;
/// How often the thread drains the loop's rings when nothing else wakes it.
const DRAIN_EVERY: Duration = Duration::from_millis(50);

/// Where and what the recorder writes.
#[derive(Clone, Debug)]
pub struct RecorderSettings {
    /// None: keep the minute in memory and answer fetches, but write no file (tests, the demo).
    pub dir: Option<PathBuf>,
    pub robot_id: String,
    /// The effective configuration, as TOML.
    pub config_toml: String,
    pub rate_hz: f64,
}

/// A reply to a fetch: the recording's bytes, or a sentence saying why there are none.
pub type Respond = Box<dyn FnOnce(Result<Vec<u8>, String>) + Send>;

/// What the rest of the robot asks the recorder thread.
pub enum Request {
    /// Write the recording (when a folder is set) and answer with its bytes.
    Fetch(Respond),
    /// Take the last frames, write a file with this reason if any (and a folder is set), and end.
    Finish(Option<&'static str>),
}

/// The running recorder thread.
pub struct RecorderHandle {
    requests: mpsc::Sender<Request>,
    thread: Option<std::thread::JoinHandle<()>>,
}

/// The default folder: `$XDG_STATE_HOME/stoch/recordings`, else
/// `~/.local/state/stoch/recordings`, else `./recordings`.
pub fn default_dir() -> PathBuf {
    let env = |name: &str| std::env::var_os(name).filter(|v| !v.is_empty());
    if let Some(state) = env("XDG_STATE_HOME") {
        return PathBuf::from(state).join("stoch/recordings");
    }
    if let Some(home) = env("HOME") {
        return PathBuf::from(home).join(".local/state/stoch/recordings");
    }
    PathBuf::from("recordings")
}

/// Starts the recorder thread on the loop's `feed`.
pub fn spawn(settings: RecorderSettings, feed: RecorderFeed) -> std::io::Result<RecorderHandle> {
    let (requests, inbox) = mpsc::channel();
    let mut recorder = Recorder::new(settings, feed);
    let thread = std::thread::Builder::new()
        .name("stoch-recorder".into())
        .spawn(move || recorder.run(&inbox))?;
    Ok(RecorderHandle {
        requests,
        thread: Some(thread),
    })
}

impl RecorderHandle {
    /// A sender for the recorder queryable.
    pub fn requester(&self) -> mpsc::Sender<Request> {
        self.requests.clone()
    }

    /// Ends the thread after it has written a last file with `reason` (if a folder is set).
    pub fn finish(mut self, reason: Option<&'static str>) {
        self.stop(reason);
    }

    fn stop(&mut self, reason: Option<&'static str>) {
        if let Some(thread) = self.thread.take() {
            let _ = self.requests.send(Request::Finish(reason));
            if thread.join().is_err() {
                tracing::error!("the flight recorder thread panicked");
            }
        }
    }
}

impl Drop for RecorderHandle {
    fn drop(&mut self) {
        self.stop(None);
    }
}

/// When the next automatic file is due.
#[derive(Default)]
struct Triggers {
    estop_latched: bool,
    faults: FaultSet,
    pending: Option<(&'static str, u64)>,
    last_written_tick: Option<u64>,
    written: usize,
}

/// The thread's state.
pub struct Recorder {
    settings: RecorderSettings,
    feed: RecorderFeed,
    history: History,
    triggers: Triggers,
    post_roll_ticks: u64,
    min_gap_ticks: u64,
}

impl Recorder {
    pub fn new(settings: RecorderSettings, feed: RecorderFeed) -> Self {
        let rate_hz = settings.rate_hz;
        Recorder {
            history: History::new(rate_hz),
            feed,
            triggers: Triggers::default(),
            post_roll_ticks: ticks_in(POST_ROLL_S, rate_hz) as u64,
            min_gap_ticks: ticks_in(MIN_GAP_S, rate_hz) as u64,
            settings,
        }
    }

    fn run(&mut self, inbox: &mpsc::Receiver<Request>) {
        loop {
            let request = inbox.recv_timeout(DRAIN_EVERY);
            self.poll();
            match request {
                Ok(Request::Fetch(respond)) => respond(self.fetch()),
                Ok(Request::Finish(reason)) => {
                    if let Some(reason) = reason.or(self.triggers.pending.map(|p| p.0)) {
                        self.write(reason);
                    }
                    return;
                }
                Err(mpsc::RecvTimeoutError::Timeout) => {}
                Err(mpsc::RecvTimeoutError::Disconnected) => return,
            }
        }
    }

    /// Drains the loop's rings and writes the file a trigger made due; returns its path.
    pub fn poll(&mut self) -> Option<PathBuf> {
        self.drain();
        self.write_if_due()
    }

    /// Takes the loop's new frames and notes e-stops and new faults.
    pub fn drain(&mut self) {
        let (post_roll, min_gap) = (self.post_roll_ticks, self.min_gap_ticks);
        let triggers = &mut self.triggers;
        self.history.drain(&mut self.feed, |frame| {
            let r = &frame.result;
            let reason = if r.estop_latched && !triggers.estop_latched {
                Some("estop")
            } else if r.faults.iter().any(|f| !triggers.faults.contains(f)) {
                Some("fault")
            } else {
                None
            };
            triggers.estop_latched = r.estop_latched;
            triggers.faults = r.faults;
            if let (Some(reason), None) = (reason, triggers.pending) {
                let earliest = triggers.last_written_tick.map_or(0, |t| t + min_gap);
                triggers.pending = Some((reason, (frame.tick + post_roll).max(earliest)));
            }
        });
    }

    fn write_if_due(&mut self) -> Option<PathBuf> {
        let (reason, due_tick) = self.triggers.pending?;
        if self.history.latest().is_none_or(|f| f.tick < due_tick) {
            return None;
        }
        self.triggers.pending = None;
        if self.triggers.written >= MAX_AUTOMATIC_FILES {
            tracing::warn!(
                "flight recorder: {MAX_AUTOMATIC_FILES} files written already in this run; not \
                 writing one for this {reason} (fetch it with stoch-operator fetch-recording)"
            );
            return None;
        }
        self.triggers.written += 1;
        self.write(reason)
    }

    /// The recording of what the history holds now.
    pub fn recording(&self, reason: &str) -> Option<Recording> {
        let stretch = self.history.stretch()?;
        Some(Recording {
            header: Header {
                robot_id: self.settings.robot_id.clone(),
                software_version: env!("CARGO_PKG_VERSION").into(),
                arch: std::env::consts::ARCH.into(),
                reason: reason.into(),
                written_unix_ms: unix_ms(),
                rate_hz: self.settings.rate_hz,
                config_toml: self.settings.config_toml.clone(),
                layout: super::format::layout(),
                gaps: self.history.gaps,
            },
            keyframe: stretch.keyframe,
            frames: stretch.frames,
        })
    }

    fn fetch(&mut self) -> Result<Vec<u8>, String> {
        let recording = self.recording("request").ok_or_else(|| {
            "the flight recorder holds no complete second yet; ask again in a second".to_string()
        })?;
        let bytes = encode(&recording).map_err(|e| e.to_string())?;
        self.save(&recording, &bytes);
        Ok(bytes)
    }

    /// Writes a file now (when a folder is set); returns its path.
    pub fn write(&mut self, reason: &str) -> Option<PathBuf> {
        self.triggers.last_written_tick = self.history.latest().map(|f| f.tick);
        self.settings.dir.as_ref()?;
        let Some(recording) = self.recording(reason) else {
            tracing::warn!("flight recorder: nothing recorded yet, no file for this {reason}");
            return None;
        };
        match encode(&recording) {
            Ok(bytes) => self.save(&recording, &bytes),
            Err(e) => {
                tracing::error!("flight recorder: {e}");
                None
            }
        }
    }

    fn save(&self, recording: &Recording, bytes: &[u8]) -> Option<PathBuf> {
        let dir = self.settings.dir.as_ref()?;
        let name = format!(
            "{}-{}-{}.{EXTENSION}",
            recording.header.robot_id,
            utc_stamp(recording.header.written_unix_ms),
            recording.header.reason
        );
        let path = dir.join(name);
        match write_atomically(dir, &path, bytes) {
            Ok(()) => {
                let frames = recording.frames.len();
                tracing::info!(
                    "flight recorder: {} ({frames} ticks, {:.1} s) written to {}",
                    recording.header.reason,
                    frames as f64 / self.settings.rate_hz,
                    path.display()
                );
                prune(dir, &recording.header.robot_id);
                Some(path)
            }
            Err(e) => {
                tracing::warn!(
                    "flight recorder: cannot write {} ({e}); check that the folder is writable \
                     or give another with --recorder-dir",
                    path.display()
                );
                None
            }
        }
    }
}

/// Writes beside the target and renames, so a reader never sees half a file.
fn write_atomically(dir: &Path, path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    std::fs::create_dir_all(dir)?;
    let partial = path.with_extension("partial");
    std::fs::write(&partial, bytes)?;
    std::fs::rename(&partial, path)
}

/// Deletes all but the newest [`MAX_KEPT_FILES`] recordings of `robot_id` in `dir` (names sort
/// by time).
fn prune(dir: &Path, robot_id: &str) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let prefix = format!("{robot_id}-");
    let mut files: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == EXTENSION))
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .and_then(|n| n.strip_prefix(&prefix))
                .is_some_and(is_stamped_name)
        })
        .collect();
    files.sort();
    let excess = files.len().saturating_sub(MAX_KEPT_FILES);
    for old in &files[..excess] {
        if let Err(e) = std::fs::remove_file(old) {
            tracing::warn!("flight recorder: cannot remove {} ({e})", old.display());
        }
    }
}

/// True for what follows `<robot>-` in our names: `20261215T091503.250Z-<reason>.stochrec`
/// (so robot `stoch` does not prune robot `stoch-2`'s files).
fn is_stamped_name(rest: &str) -> bool {
    let b = rest.as_bytes();
    b.len() > 21
        && b[..8].iter().all(u8::is_ascii_digit)
        && b[8] == b'T'
        && b[9..15].iter().all(u8::is_ascii_digit)
        && b[15] == b'.'
        && b[19] == b'Z'
        && b[20] == b'-'
}

fn unix_ms() -> u64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| d.as_millis() as u64)
}

/// `20261215T091503.250Z` (UTC), for file names that sort by time.
pub fn utc_stamp(unix_ms: u64) -> String {
    let secs = unix_ms / 1000;
    let (days, rem) = (secs / 86_400, secs % 86_400);
    // Civil date from days since 1970-01-01 (H. Hinnant's algorithm).
    let z = days as i64 + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!(
        "{year:04}{month:02}{day:02}T{:02}{:02}{:02}.{:03}Z",
        rem / 3600,
        rem / 60 % 60,
        rem % 60,
        unix_ms % 1000
    )
}
