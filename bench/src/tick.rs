//! `bench tick`: the four-leg control tick (`Controller::step`) against the same tick written
//! in Python with numpy (`bench/numpy_tick.py`, the control law of docs/control-law.md), timed in
//! the same run.
//!
//! Both start from the same steady trot at 2 Hz and run the same ticks; the script also
//! prints its servo pulses after a fixed number of ticks, and we compare them with ours so
//! the ratio is between two programs that compute the same thing.

use super::report::{Figure, Section};
use super::stats::median;
use serde_json::{json, Value};
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::Instant;
use stoch_protocol::Setpoints;
use stoch_robot::core::{ControlConfig, Controller};

/// Ticks after which the pulses of both implementations are compared.
pub const CHECK_TICKS: usize = 500;
const DT_S: f64 = 0.02;
/// The figure quoted for the Stoch group's own Python controller: about 17 µs a tick on a
/// desktop core (BENCHMARKS.md, section 5).
const QUOTED_STOCH_PYTHON_NS: f64 = 17_000.0;

#[derive(Clone, Debug)]
pub struct TickOptions {
    pub batches: usize,
    pub ticks_per_batch: usize,
    pub python_batches: usize,
    pub python_ticks_per_batch: usize,
    /// The interpreter (a venv's python with numpy); found automatically when `None`.
    pub python: Option<PathBuf>,
}

/// Median time per tick over `batches` batches of `n` ticks, ns.
fn rust_tick_ns(batches: usize, n: usize) -> Result<Vec<f64>, String> {
    let mut controller = Controller::new(&ControlConfig::default()).map_err(|e| e.to_string())?;
    let setpoints = Setpoints::default();
    controller.start_walking(&setpoints);
    for _ in 0..n {
        black_box(controller.step(black_box(&setpoints), DT_S));
    }
    Ok((0..batches)
        .map(|_| {
            let start = Instant::now();
            for _ in 0..n {
                black_box(controller.step(black_box(&setpoints), DT_S));
            }
            start.elapsed().as_nanos() as f64 / n as f64
        })
        .collect())
}

fn rust_pulses_after(ticks: usize) -> Result<[f64; 8], String> {
    let mut controller = Controller::new(&ControlConfig::default()).map_err(|e| e.to_string())?;
    let setpoints = Setpoints::default();
    controller.start_walking(&setpoints);
    for _ in 0..ticks {
        controller.step(&setpoints, DT_S);
    }
    Ok(controller.output().pulses_us())
}

/// `--python`, then `$STOCH_BENCH_PYTHON`, then the CI venv `target/venv-bench`, then `python3`.
pub fn find_python(explicit: Option<&Path>, root: &Path) -> PathBuf {
    if let Some(p) = explicit {
        return p.to_path_buf();
    }
    if let Some(p) = std::env::var_os("STOCH_BENCH_PYTHON") {
        return PathBuf::from(p);
    }
    let venv = root.join("target/venv-bench/bin/python");
    if venv.is_file() {
        return venv;
    }
    PathBuf::from("python3")
}

fn run_python(python: &Path, script: &Path, o: &TickOptions) -> Result<Value, String> {
    let out = std::process::Command::new(python)
        .arg(script)
        .args(["--batches", &o.python_batches.to_string()])
        .args(["--ticks-per-batch", &o.python_ticks_per_batch.to_string()])
        .args(["--check-ticks", &CHECK_TICKS.to_string()])
        .output()
        .map_err(|e| format!("cannot run {} {}: {e}", python.display(), script.display()))?;
    let stdout = String::from_utf8_lossy(&out.stdout);
    let parsed: Result<Value, _> = serde_json::from_str(stdout.trim());
    match parsed {
        Ok(v) if v.get("error").is_some() => Err(format!(
            "{} says: {}",
            script.display(),
            v["error"].as_str().unwrap_or("unknown error")
        )),
        Ok(v) if out.status.success() => Ok(v),
        _ => Err(format!(
            "{} {} failed ({}): {}",
            python.display(),
            script.display(),
            out.status,
            String::from_utf8_lossy(&out.stderr).trim()
        )),
    }
}

pub fn run(o: &TickOptions) -> Section {
    let mut s = Section::new(
        "tick",
        "control tick: Rust Controller::step vs Python/numpy, same run".into(),
    );
    let ours = match rust_tick_ns(o.batches, o.ticks_per_batch) {
        Ok(v) => v,
        Err(e) => return Section::failed("tick", e),
    };
    let ours_ns = median(&ours);
    s.figure(
        Figure::new(
            "rust_tick_us",
            "Rust tick, median of batches",
            ours_ns.map(|n| n / 1000.0),
            "us",
        )
        .at_most(2.0),
    );
    let root = super::workspace_root();
    let script = root.join("bench/numpy_tick.py");
    let python = find_python(o.python.as_deref(), &root);
    eprintln!(
        "bench tick: timing {} {}",
        python.display(),
        script.display()
    );
    let py = run_python(&python, &script, o);
    let py_ns = py.as_ref().ok().and_then(|v| v["median_tick_ns"].as_f64());
    s.figure(Figure::new(
        "python_tick_us",
        "Python/numpy tick, median of batches",
        py_ns.map(|n| n / 1000.0),
        "us",
    ));
    let ratio = ours_ns.zip(py_ns).map(|(r, p)| p / r);
    s.figure(Figure::new("ratio", "Python / Rust (times cheaper)", ratio, "x").at_least(100.0));
    let quoted = ours_ns.map(|r| QUOTED_STOCH_PYTHON_NS / r);
    s.figure(Figure::new(
        "ratio_to_quoted_17us",
        "17 us (the quoted figure for Stoch's Python) / Rust",
        quoted,
        "x",
    ));
    match &py {
        Ok(v) => {
            let theirs: Vec<f64> = v["pulses_us_after_check"]
                .as_array()
                .map(|a| a.iter().filter_map(Value::as_f64).collect())
                .unwrap_or_default();
            let diff = rust_pulses_after(CHECK_TICKS)
                .ok()
                .filter(|_| theirs.len() == 8)
                .map(|ours| {
                    ours.iter()
                        .zip(&theirs)
                        .map(|(a, b)| (a - b).abs())
                        .fold(0.0, f64::max)
                });
            s.figure(
                Figure::new(
                    "pulse_difference_us",
                    &format!("max pulse difference after {CHECK_TICKS} ticks"),
                    diff,
                    "us",
                )
                .at_most(0.001),
            );
            s.detail(
                "python",
                json!({"interpreter": python, "version": v["python"], "numpy": v["numpy"],
                "batches": v["batches"], "ticks_per_batch": v["ticks_per_batch"]}),
            );
        }
        Err(e) => s.note(format!(
            "the Python tick was not timed, so the ratio is unknown: {e}"
        )),
    }
    s.detail(
        "rust",
        json!({"batches": o.batches, "ticks_per_batch": o.ticks_per_batch,
        "batch_ns_per_tick": ours}),
    );
    s.note("the ratio to the quoted 17 us is not measured here (their code and machine); it is shown for honesty");
    s.note("both: steady trot at 2 Hz, dt 20 ms, 4 legs: CPG, basis, foot filter, IK, limits, servo map");
    s
}
