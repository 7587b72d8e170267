//! `bench cost`: resident memory of a running robot process, and the stripped size of the
//! `stoch-robot` binary for the host and (if it was cross-built) for aarch64.

use super::operator::{free_port, BenchOperator};
use super::procs::{cpu_seconds, scratch_dir, spawn_reachable, status_kib, write_zenoh_config};
use super::report::{utc_of, Figure, Section};
use serde_json::json;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

#[derive(Clone, Copy, Debug)]
pub struct CostOptions {
    pub seconds: f64,
    pub rate_hz: f64,
}

/// Strips a copy of `binary` with `strip_tool` and returns the copy's size.
fn stripped_size(binary: &Path, strip_tool: &str, dir: &Path) -> Result<u64, String> {
    let copy = dir.join(format!(
        "{}.stripped",
        binary
            .file_name()
            .and_then(|n| n.to_str())
            .unwrap_or("binary")
    ));
    std::fs::copy(binary, &copy).map_err(|e| format!("cannot copy {}: {e}", binary.display()))?;
    let out = std::process::Command::new(strip_tool)
        .arg(&copy)
        .output()
        .map_err(|e| format!("cannot run {strip_tool}: {e}"))?;
    if !out.status.success() {
        return Err(format!(
            "{strip_tool} failed on {}: {}",
            binary.display(),
            String::from_utf8_lossy(&out.stderr).trim()
        ));
    }
    let size = std::fs::metadata(&copy).map(|m| m.len());
    let _ = std::fs::remove_file(&copy);
    size.map_err(|e| format!("cannot read the stripped size: {e}"))
}

fn mib(bytes: u64) -> f64 {
    bytes as f64 / (1024.0 * 1024.0)
}

fn binary_figures(s: &mut Section, dir: &Path) {
    // The robot's binary, not this one: the robot is what is installed on the Pi.
    let host = match super::robot_binary() {
        Ok(path) => Some(path),
        Err(e) => {
            s.note(e);
            None
        }
    };
    let profile = host
        .as_ref()
        .and_then(|p| p.parent())
        .and_then(|p| p.file_name())
        .and_then(|n| n.to_str())
        .unwrap_or("release")
        .to_string();
    let aarch64: Option<PathBuf> = super::target_dir().map(|t| {
        t.join("aarch64-unknown-linux-gnu")
            .join(&profile)
            .join("stoch-robot")
    });
    let targets = [
        ("host", host, "strip"),
        ("aarch64", aarch64, "aarch64-linux-gnu-strip"),
    ];
    for (name, path, tool) in targets {
        let built = path.as_ref().filter(|p| p.is_file());
        let meta = built.and_then(|p| std::fs::metadata(p).ok());
        let unstripped = meta.as_ref().map(|m| m.len());
        let modified = meta.and_then(|m| m.modified().ok()).map(utc_of);
        let value = match built.map(|p| stripped_size(p, tool, dir)) {
            Some(Ok(size)) => Some(mib(size)),
            Some(Err(e)) => {
                s.note(format!("{name} binary not stripped: {e}"));
                None
            }
            None => {
                let at = path
                    .as_ref()
                    .map_or("?".into(), |p| p.display().to_string());
                s.note(format!("{name} binary not built ({at} does not exist)"));
                None
            }
        };
        let label = format!("{name} binary, stripped");
        s.figure(Figure::new(
            &format!("{name}_stripped_mib"),
            &label,
            value,
            "MiB",
        ));
        let label = format!("{name} binary as built ({profile} profile)");
        let key = format!("{name}_unstripped_mib");
        s.figure(Figure::new(&key, &label, unstripped.map(mib), "MiB"));
        if let (Some(when), true) = (&modified, name != "host") {
            s.note(format!(
                "the {name} binary was built at {when}; it may predate this commit"
            ));
        }
        s.detail(
            &format!("{name}_binary"),
            json!({"path": path, "profile": profile, "modified": modified}),
        );
    }
    if profile != "release" {
        s.note(format!(
            "this is a {profile} build; run from target/release for release sizes"
        ));
    }
}

pub fn run(o: &CostOptions) -> Section {
    let title = format!(
        "cost: a robot process walking at {} Hz for {:.0} s (with and without mlockall); binary sizes",
        o.rate_hz, o.seconds
    );
    let mut s = Section::new("cost", title);
    let no_realtime = ["--no-realtime".to_string()];
    for (label, extra) in [("", &[][..]), ("unlocked_", &no_realtime[..])] {
        if let Err(e) = robot_figures(&mut s, o, label, extra) {
            s.error = Some(e);
        }
    }
    match scratch_dir() {
        Ok(dir) => binary_figures(&mut s, &dir),
        Err(e) => s.note(e),
    }
    s.note("with mlockall (the default where permitted) every mapped page is resident, so VmRSS is larger");
    s
}

fn robot_figures(
    s: &mut Section,
    o: &CostOptions,
    label: &str,
    extra: &[String],
) -> Result<(), String> {
    let dir = scratch_dir()?;
    let port = free_port()?;
    let zenoh = format!(
        "listen = [\"tcp/127.0.0.1:{port}\"]\nmulticast_scouting = false\ngossip_scouting = false"
    );
    let config = write_zenoh_config(&dir, "cost", &zenoh)?;
    let id = "bench-cost";
    let (mut robot, client, keys) = spawn_reachable(&config, id, o.rate_hz, extra, port)?;
    let operator = BenchOperator::start(client.clone(), vec![keys])?;
    let pid = robot.pid().to_string();
    let (cpu0, t0) = (cpu_seconds(&pid), Instant::now());
    let mut alive = Ok(());
    super::wait_with_progress("cost", Duration::from_secs_f64(o.seconds), || {
        alive = robot.check_alive();
        alive.is_ok()
    });
    alive?;
    let window = t0.elapsed().as_secs_f64();
    let cpu = cpu0
        .zip(cpu_seconds(&pid))
        .map(|(a, b)| 100.0 * (b - a) / window);
    let kib = |field| status_kib(&pid, field).map(|k| k as f64 / 1024.0);
    let (rss, hwm) = (kib("VmRSS"), kib("VmHWM"));
    drop(operator);
    robot.stop();
    let what = if label.is_empty() {
        "robot (mlockall)"
    } else {
        "robot --no-realtime"
    };
    let figures = [
        ("rss_mib", "resident memory (VmRSS)", rss, "MiB"),
        ("peak_rss_mib", "peak resident memory (VmHWM)", hwm, "MiB"),
        ("cpu_pct", "CPU, walking (% of one core)", cpu, "%"),
    ];
    for (key, text, value, unit) in figures {
        let key = format!("robot_{label}{key}");
        s.figure(Figure::new(&key, &format!("{what} {text}"), value, unit));
    }
    Ok(())
}
