//! `bench cost`: resident memory of a running robot process, and the stripped size of the
//! binary for the host and (if it was cross-built) for aarch64.

use super::operator::{free_port, session, wait_for_robots, BenchOperator};
use super::procs::{cpu_seconds, scratch_dir, status_kib, write_zenoh_config, RobotProcess};
use super::report::{Figure, Section};
use serde_json::json;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};
use stoch_protocol::Keys;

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
    let host = std::env::current_exe().ok();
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
        ("host", host.clone(), "strip"),
        ("aarch64", aarch64, "aarch64-linux-gnu-strip"),
    ];
    for (name, path, tool) in targets {
        let built = path.as_ref().filter(|p| p.is_file());
        let unstripped = built
            .and_then(|p| std::fs::metadata(p).ok())
            .map(|m| m.len());
        let stripped = built.map(|p| stripped_size(p, tool, dir));
        let value = match &stripped {
            Some(Ok(size)) => Some(mib(*size)),
            Some(Err(e)) => {
                s.note(format!("{name} binary not stripped: {e}"));
                None
            }
            None => {
                let where_ = path
                    .as_ref()
                    .map_or("?".into(), |p| p.display().to_string());
                s.note(format!("{name} binary not built ({where_} does not exist)"));
                None
            }
        };
        s.figure(Figure::new(
            &format!("{name}_stripped_mib"),
            &format!("{name} binary, stripped"),
            value,
            "MiB",
        ));
        s.figure(Figure::new(
            &format!("{name}_unstripped_mib"),
            &format!("{name} binary as built"),
            unstripped.map(mib),
            "MiB",
        ));
        s.detail(
            &format!("{name}_binary"),
            json!({"path": path, "profile": profile}),
        );
    }
    if profile != "release" {
        s.note(format!(
            "this is a {profile} build; sizes are for `release` only when run from target/release"
        ));
    }
}

pub fn run(o: &CostOptions) -> Section {
    let mut s = Section::new(
        "cost",
        format!(
            "cost: robot process walking at {} Hz for {:.0} s; binary sizes",
            o.rate_hz, o.seconds
        ),
    );
    if let Err(e) = robot_figures(&mut s, o) {
        s.error = Some(e);
    }
    match scratch_dir() {
        Ok(dir) => binary_figures(&mut s, &dir),
        Err(e) => s.note(e),
    }
    s
}

fn robot_figures(s: &mut Section, o: &CostOptions) -> Result<(), String> {
    let dir = scratch_dir()?;
    let port = free_port()?;
    let config = write_zenoh_config(
        &dir,
        "cost",
        &format!(
        "listen = [\"tcp/127.0.0.1:{port}\"]\nmulticast_scouting = false\ngossip_scouting = false"),
    )?;
    let id = "bench-cost";
    let mut robot = RobotProcess::spawn(&config, id, o.rate_hz, &[])?;
    let client = session("peer", &[], &[format!("tcp/127.0.0.1:{port}")])?;
    let keys = Keys::new(id).map_err(|e| e.to_string())?;
    wait_for_robots(
        &client,
        std::slice::from_ref(&keys),
        Duration::from_secs(20),
    )
    .map_err(|e| robot.check_alive().err().unwrap_or(e))?;
    let operator = BenchOperator::start(client.clone(), vec![keys])?;
    let pid = robot.pid().to_string();
    let (cpu0, t0) = (cpu_seconds(&pid), Instant::now());
    let mut alive = Ok(());
    super::wait_with_progress("cost", Duration::from_secs_f64(o.seconds), || {
        alive = robot.check_alive();
        alive.is_ok()
    });
    alive?;
    let cpu = cpu0
        .zip(cpu_seconds(&pid))
        .map(|(a, b)| 100.0 * (b - a) / t0.elapsed().as_secs_f64());
    let rss = status_kib(&pid, "VmRSS");
    let hwm = status_kib(&pid, "VmHWM");
    drop(operator);
    robot.stop();
    let kib = |k: Option<u64>| k.map(|k| k as f64 / 1024.0);
    s.figure(Figure::new(
        "robot_rss_mib",
        "robot resident memory (VmRSS)",
        kib(rss),
        "MiB",
    ));
    s.figure(Figure::new(
        "robot_peak_rss_mib",
        "robot peak resident memory (VmHWM)",
        kib(hwm),
        "MiB",
    ));
    s.figure(Figure::new(
        "robot_cpu_pct",
        "robot CPU, walking, one subscriber-less operator",
        cpu,
        "%",
    ));
    s.note("the robot locks its memory (mlockall) when permitted, so VmRSS includes every mapped page it touched");
    Ok(())
}
