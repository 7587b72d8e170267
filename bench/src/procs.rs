//! Robot processes for the benchmarks (the `stoch-robot` binary, found by
//! [`crate::robot_binary`]), and what `/proc` says about them: CPU time and resident memory.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};

/// A robot process we started; SIGTERM and wait on drop.
pub struct RobotProcess {
    pub robot_id: String,
    child: Child,
    log: PathBuf,
}

/// A scratch directory for configs and logs, under the system temp dir.
pub fn scratch_dir() -> Result<PathBuf, String> {
    let dir = std::env::temp_dir().join(format!("stoch-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    Ok(dir)
}

/// Writes a robot configuration file whose only section is `[zenoh]`.
pub fn write_zenoh_config(dir: &Path, name: &str, zenoh_toml: &str) -> Result<PathBuf, String> {
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, format!("[zenoh]\n{zenoh_toml}\n"))
        .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    Ok(path)
}

impl RobotProcess {
    /// Starts `stoch-robot --config <config> --sim --robot-id <id> --rate <hz> [extra...]`.
    pub fn spawn(
        config: &Path,
        robot_id: &str,
        rate_hz: f64,
        extra: &[String],
    ) -> Result<Self, String> {
        let exe = crate::robot_binary()?;
        let log = config.with_file_name(format!("{robot_id}.log"));
        let log_file = std::fs::File::create(&log)
            .map_err(|e| format!("cannot create {}: {e}", log.display()))?;
        let child = Command::new(&exe)
            .arg("--config")
            .arg(config)
            .args([
                "--sim",
                "--robot-id",
                robot_id,
                "--rate",
                &rate_hz.to_string(),
            ])
            .args(extra)
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(log_file)
            .spawn()
            .map_err(|e| format!("cannot start robot {robot_id} ({}): {e}", exe.display()))?;
        Ok(RobotProcess {
            robot_id: robot_id.into(),
            child,
            log,
        })
    }

    pub fn pid(&self) -> u32 {
        self.child.id()
    }

    /// An error if the process has exited, with the end of its log.
    pub fn check_alive(&mut self) -> Result<(), String> {
        match self.child.try_wait() {
            Ok(None) => Ok(()),
            Ok(Some(status)) => {
                let log = std::fs::read_to_string(&self.log).unwrap_or_default();
                let tail: Vec<&str> = log.lines().rev().take(5).collect();
                Err(format!(
                    "robot {} exited early ({status}); its log ends: {}",
                    self.robot_id,
                    tail.into_iter().rev().collect::<Vec<_>>().join(" | ")
                ))
            }
            Err(e) => Err(format!("cannot check robot {}: {e}", self.robot_id)),
        }
    }

    /// Sends SIGTERM: the robot sits, relaxes and exits.
    pub fn terminate(&mut self) {
        if let (Ok(None), Ok(pid)) = (self.child.try_wait(), i32::try_from(self.child.id())) {
            // SAFETY: kill on the pid of a child we started and have not reaped yet.
            unsafe { libc::kill(pid, libc::SIGTERM) };
        }
    }

    /// SIGTERM and waits up to 10 s for the robot to sit and exit, then SIGKILL.
    pub fn stop(&mut self) {
        self.terminate();
        let deadline = std::time::Instant::now() + std::time::Duration::from_secs(10);
        while std::time::Instant::now() < deadline {
            if let Ok(Some(_)) = self.child.try_wait() {
                return;
            }
            std::thread::sleep(std::time::Duration::from_millis(20));
        }
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Starts one robot listening on 127.0.0.1:`port` and returns it with a peer session that has
/// seen its liveliness token; a robot that died while starting is reported as such.
pub fn spawn_reachable(
    config: &Path,
    id: &str,
    rate_hz: f64,
    args: &[String],
    port: u16,
) -> Result<(RobotProcess, zenoh::Session, stoch_protocol::Keys), String> {
    let mut robot = RobotProcess::spawn(config, id, rate_hz, args)?;
    let client = super::operator::session("peer", &[], &[format!("tcp/127.0.0.1:{port}")])?;
    let keys = stoch_protocol::Keys::new(id).map_err(|e| e.to_string())?;
    super::operator::wait_for_robots(
        &client,
        std::slice::from_ref(&keys),
        std::time::Duration::from_secs(20),
    )
    .map_err(|e| robot.check_alive().err().unwrap_or(e))?;
    Ok((robot, client, keys))
}

impl Drop for RobotProcess {
    fn drop(&mut self) {
        if let Ok(None) = self.child.try_wait() {
            self.stop();
        }
    }
}

/// utime + stime of a process, seconds (`/proc/<pid>/stat`, fields 14 and 15).
pub fn cpu_seconds(pid: &str) -> Option<f64> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    // The command name may hold spaces; fields after the closing parenthesis are plain.
    let after = stat.rsplit_once(')')?.1;
    let fields: Vec<&str> = after.split_whitespace().collect();
    let utime: f64 = fields.get(11)?.parse().ok()?;
    let stime: f64 = fields.get(12)?.parse().ok()?;
    // SAFETY: sysconf takes a constant and returns a number.
    let ticks = unsafe { libc::sysconf(libc::_SC_CLK_TCK) };
    (ticks > 0).then(|| (utime + stime) / ticks as f64)
}

/// A `/proc/<pid>/status` field in KiB (`VmRSS`, `VmHWM`).
pub fn status_kib(pid: &str, field: &str) -> Option<u64> {
    let text = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    let line = text
        .lines()
        .find(|l| l.starts_with(field) && l[field.len()..].starts_with(':'))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_our_own_cpu_and_memory() {
        assert!(cpu_seconds("self").is_some_and(|s| s >= 0.0));
        assert!(status_kib("self", "VmRSS").is_some_and(|k| k > 0));
        assert_eq!(status_kib("self", "NoSuchField"), None);
    }
}
