//! `stoch-robot` and `stoch-operator` as child processes: standard output read line by line
//! with arrival times, standard error kept in a file (printed if the test panics), and the
//! process killed (SIGKILL) when dropped.

mod operator;
mod robot;

pub use operator::OperatorProc;
pub use robot::{RobotNet, RobotProc, RobotSpec};

use std::io::{BufRead, BufReader, Read, Seek};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::mpsc::{self, Receiver};
use std::time::{Duration, Instant};

use tempfile::NamedTempFile;

/// One line of a child's standard output, and when the test read it.
#[derive(Clone, Debug)]
pub struct Line {
    pub at: Instant,
    pub text: String,
}

/// A child process of the test.
pub struct Proc {
    name: String,
    child: Child,
    lines: Receiver<Line>,
    stderr: NamedTempFile,
    /// Files the process reads (configurations), removed when it is dropped.
    _files: Vec<NamedTempFile>,
}

/// A process that ended: its exit status and everything it printed.
#[derive(Debug)]
pub struct Finished {
    pub status: ExitStatus,
    pub stdout: String,
    pub stderr: String,
}

impl Proc {
    /// Starts `command` (its standard input closed) and reads its output.
    pub fn spawn(name: &str, mut command: Command, files: Vec<NamedTempFile>) -> Proc {
        let stderr = NamedTempFile::new().expect("a temporary file for standard error");
        let err_file = stderr.reopen().expect("the standard error file reopens");
        let mut child = command
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::from(err_file))
            .spawn()
            .unwrap_or_else(|e| panic!("{name} starts ({command:?}): {e}"));
        let stdout = child.stdout.take().expect("piped standard output");
        let (tx, lines) = mpsc::channel();
        std::thread::spawn(move || {
            for text in BufReader::new(stdout).lines().map_while(Result::ok) {
                let line = Line {
                    at: Instant::now(),
                    text,
                };
                if tx.send(line).is_err() {
                    return;
                }
            }
        });
        Proc {
            name: name.to_string(),
            child,
            lines,
            stderr,
            _files: files,
        }
    }

    pub fn name(&self) -> &str {
        &self.name
    }

    pub fn pid(&self) -> i32 {
        i32::try_from(self.child.id()).expect("a pid fits in i32")
    }

    /// Sends `signal` (e.g. `libc::SIGTERM`).
    pub fn signal(&self, signal: i32) {
        // SAFETY: kill(2) with the pid of our own child, not yet reaped (we hold the Child).
        let rc = unsafe { libc::kill(self.pid(), signal) };
        assert_eq!(rc, 0, "signal {signal} to {}", self.name);
    }

    /// `kill -9`, then reaps it.
    pub fn kill9(&mut self) -> ExitStatus {
        self.signal(libc::SIGKILL);
        self.child.wait().expect("the killed process is reaped")
    }

    /// SIGSTOP: the process freezes (its sockets stay open).
    pub fn freeze(&self) {
        self.signal(libc::SIGSTOP);
    }

    /// SIGCONT.
    pub fn thaw(&self) {
        self.signal(libc::SIGCONT);
    }

    /// True while it has not exited.
    pub fn running(&mut self) -> bool {
        matches!(self.child.try_wait(), Ok(None))
    }

    /// The next line of standard output before `deadline`, if any.
    pub fn next_line(&self, deadline: Instant) -> Option<Line> {
        let left = deadline.saturating_duration_since(Instant::now());
        self.lines.recv_timeout(left).ok()
    }

    /// The first line within `timeout` that satisfies `wanted`; panics, with the standard
    /// error, if none does.
    pub fn line(&self, timeout: Duration, what: &str, wanted: impl Fn(&Line) -> bool) -> Line {
        let deadline = Instant::now() + timeout;
        let mut last = None;
        while let Some(line) = self.next_line(deadline) {
            if wanted(&line) {
                return line;
            }
            last = Some(line.text);
        }
        panic!(
            "{} printed no line {what} within {timeout:?}; last line {last:?}; stderr:\n{}",
            self.name,
            self.stderr_text()
        );
    }

    /// Waits up to `timeout` for it to exit; panics if it does not.
    pub fn wait_exit(&mut self, timeout: Duration) -> ExitStatus {
        let deadline = Instant::now() + timeout;
        loop {
            if let Some(status) = self.child.try_wait().expect("try_wait") {
                return status;
            }
            assert!(
                Instant::now() < deadline,
                "{} did not exit within {timeout:?}; stderr:\n{}",
                self.name,
                self.stderr_text()
            );
            std::thread::sleep(Duration::from_millis(20));
        }
    }

    /// Waits for it to exit and collects what it printed.
    pub fn finish(mut self, timeout: Duration) -> Finished {
        let status = self.wait_exit(timeout);
        let deadline = Instant::now() + Duration::from_secs(2);
        let mut stdout = String::new();
        while let Some(line) = self.next_line(deadline) {
            stdout.push_str(&line.text);
            stdout.push('\n');
        }
        Finished {
            status,
            stdout,
            stderr: self.stderr_text(),
        }
    }

    /// Everything written to standard error so far (the last 8 KiB).
    pub fn stderr_text(&self) -> String {
        let mut text = String::new();
        if let Ok(mut file) = self.stderr.reopen() {
            let _ = file.rewind();
            let _ = file.read_to_string(&mut text);
        }
        let cut = text.len().saturating_sub(8192);
        let start = (cut..text.len())
            .find(|&i| text.is_char_boundary(i))
            .unwrap_or(0);
        text[start..].to_string()
    }
}

impl Drop for Proc {
    fn drop(&mut self) {
        if self.running() {
            // SAFETY: as in `signal`; a stopped process is killed too.
            unsafe { libc::kill(self.pid(), libc::SIGKILL) };
            let _ = self.child.wait();
        }
        if std::thread::panicking() {
            eprintln!("--- {} stderr ---\n{}", self.name, self.stderr_text());
        }
    }
}

/// A temporary file holding `text`, named `*.<ext>`.
pub fn temp_file(ext: &str, text: &str) -> NamedTempFile {
    use std::io::Write;
    let mut file = tempfile::Builder::new()
        .prefix("stoch-tests-")
        .suffix(&format!(".{ext}"))
        .tempfile()
        .expect("a temporary file");
    file.write_all(text.as_bytes())
        .and_then(|()| file.flush())
        .expect("the temporary file is written");
    file
}
