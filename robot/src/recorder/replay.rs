//! `stoch-robot replay`: rebuild the loop from a recording's configuration and keyframe, feed
//! it the recorded inputs tick by tick (sensor readings and device errors through a replay
//! hardware, the mailbox as it was, the same times), and compare every output bit for bit.

use super::format::Recording;
use super::frame::{report_from_mask, TickFrame, TickResult};
use crate::config::RobotConfig;
use crate::core::Controller;
use crate::runtime::control_loop::{channels, ControlLoop, TickTiming};
use std::sync::atomic::Ordering;
use std::sync::{Arc, Mutex};
use stoch_hardware::{HardwareKind, HwError, ReadReport, RobotHardware, SensorReadings};
use stoch_protocol::body::Joint;

/// The first output that did not reproduce.
#[derive(Clone, Debug, PartialEq)]
pub struct Difference {
    pub tick: u64,
    /// e.g. `commanded_rad[3] (FR knee)`.
    pub field: String,
    pub recorded: String,
    pub replayed: String,
}

impl std::fmt::Display for Difference {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "tick {}: {} differs: recorded {}, replayed {}",
            self.tick, self.field, self.recorded, self.replayed
        )
    }
}

/// What a replay found.
#[derive(Clone, Debug, PartialEq)]
pub struct ReplayReport {
    /// Ticks replayed (all of them when every output reproduced).
    pub ticks: usize,
    pub first_tick: u64,
    pub last_tick: u64,
    /// None: every output of every tick reproduced bit for bit.
    pub difference: Option<Difference>,
}

/// What the replay hardware hands the loop this tick.
#[derive(Default)]
struct Inputs {
    readings: SensorReadings,
    read_errors: u16,
    write_failures_left: u8,
}

/// A `RobotHardware` that plays back recorded readings, device errors and write failures.
struct ReplayHardware {
    inputs: Arc<Mutex<Inputs>>,
}

impl ReplayHardware {
    fn with<T>(&self, f: impl FnOnce(&mut Inputs) -> T) -> T {
        let mut guard = self.inputs.lock().unwrap_or_else(|e| e.into_inner());
        f(&mut guard)
    }

    fn servo_transaction(&mut self) -> Result<(), HwError> {
        self.with(|i| {
            if i.write_failures_left == 0 {
                return Ok(());
            }
            i.write_failures_left -= 1;
            Err(HwError::InvalidSetting {
                what: "a servo write that failed when recorded",
            })
        })
    }
}

impl RobotHardware for ReplayHardware {
    fn read_sensors(&mut self, _dt_s: f64, out: &mut SensorReadings) -> ReadReport {
        self.with(|i| {
            *out = i.readings;
            report_from_mask(i.read_errors)
        })
    }

    fn write_servo_counts(&mut self, _counts: &[u16; 8]) -> Result<(), HwError> {
        self.servo_transaction()
    }

    fn relax(&mut self) -> Result<(), HwError> {
        self.servo_transaction()
    }

    fn kind(&self) -> HardwareKind {
        HardwareKind::Sim
    }
}

/// The configuration a recording was made with, parsed and checked.
pub fn recorded_config(recording: &Recording) -> anyhow::Result<RobotConfig> {
    let config: RobotConfig = toml::from_str(&recording.header.config_toml).map_err(|e| {
        anyhow::anyhow!("the recording's configuration does not parse with this stoch-robot: {e}")
    })?;
    config.validate().map_err(|e| {
        anyhow::anyhow!("the recording's configuration is not valid for this stoch-robot: {e}")
    })?;
    Ok(config)
}

/// Re-runs the loop over the recording and compares every tick's outputs.
pub fn replay(recording: &Recording) -> anyhow::Result<ReplayReport> {
    let config = recorded_config(recording)?;
    let controller = Controller::new(&config.control)
        .map_err(|e| anyhow::anyhow!("the recording's control configuration: {e}"))?;
    let first = recording
        .frames
        .first()
        .ok_or_else(|| anyhow::anyhow!("the recording holds no tick"))?;
    let inputs = Arc::new(Mutex::new(Inputs::default()));
    let hardware = ReplayHardware {
        inputs: inputs.clone(),
    };
    let (loop_side, mut ends) = channels(first.input.desired);
    let mut control = ControlLoop::new(
        controller,
        &config.safety,
        config.rate_hz,
        Box::new(hardware),
        loop_side,
    )
    .with_hip_spacing_m(crate::launch::hip_spacing_m(&config));
    control.restore(&recording.keyframe);
    let (tap, mut replayed) = super::tap(config.rate_hz);
    control.set_recorder(tap);

    let mut report = ReplayReport {
        ticks: 0,
        first_tick: first.tick,
        last_tick: first.tick,
        difference: None,
    };
    for frame in &recording.frames {
        {
            let mut i = inputs.lock().unwrap_or_else(|e| e.into_inner());
            i.readings = frame.input.readings;
            i.read_errors = frame.input.read_errors;
            i.write_failures_left = frame.input.servo_write_failures;
        }
        ends.mailbox.publish(frame.input.desired);
        ends.shutdown.store(frame.input.shutdown, Ordering::SeqCst);
        control.tick(TickTiming {
            now_ns: frame.input.now_ns,
            dt_s: frame.input.dt_s,
        });
        while ends.records.pop().is_ok() {}
        while ends.events.pop().is_ok() {}
        while replayed.keyframes.pop().is_ok() {}
        let Ok(again) = replayed.frames.pop() else {
            anyhow::bail!("the replayed loop recorded nothing at tick {}", frame.tick);
        };
        report.ticks += 1;
        report.last_tick = frame.tick;
        if let Some(difference) = first_difference(frame, &again) {
            report.difference = Some(difference);
            break;
        }
    }
    Ok(report)
}

/// A value's bytes, so that inputs compare bit for bit (NaN equal to itself, -0 not to 0).
fn bits<T: serde::Serialize>(value: &T) -> Vec<u8> {
    postcard::to_stdvec(value).unwrap_or_default()
}

fn float(v: f64) -> String {
    format!("{v:?} (bits {:#018x})", v.to_bits())
}

fn floats_differ(a: &[f64], b: &[f64]) -> Option<usize> {
    a.iter()
        .zip(b)
        .position(|(x, y)| x.to_bits() != y.to_bits())
}

/// Compares an optional per-joint array; names the joint that differs.
fn joints_field<T: PartialEq + Copy + std::fmt::Debug>(
    name: &str,
    recorded: Option<[T; 8]>,
    replayed: Option<[T; 8]>,
    differ: impl Fn(&[T; 8], &[T; 8]) -> Option<usize>,
    show: impl Fn(T) -> String,
) -> Option<(String, String, String)> {
    match (recorded, replayed) {
        (Some(a), Some(b)) => differ(&a, &b).map(|j| {
            (
                format!("{name}[{j}] ({})", Joint::label_of(j)),
                show(a[j]),
                show(b[j]),
            )
        }),
        (None, None) => None,
        (a, b) => {
            let state = |v: Option<[T; 8]>| {
                if v.is_some() {
                    "set"
                } else {
                    "none (outputs off)"
                }
            };
            Some((name.to_string(), state(a).into(), state(b).into()))
        }
    }
}

fn result_difference(a: &TickResult, b: &TickResult) -> Option<(String, String, String)> {
    let plain = |name: &str, x: String, y: String| (x != y).then(|| (name.to_string(), x, y));
    plain("mode", format!("{:?}", a.mode), format!("{:?}", b.mode))
        .or_else(|| {
            plain(
                "estop_latched",
                a.estop_latched.to_string(),
                b.estop_latched.to_string(),
            )
        })
        .or_else(|| {
            plain(
                "watchdog",
                format!("{:?}", a.watchdog),
                format!("{:?}", b.watchdog),
            )
        })
        .or_else(|| {
            plain(
                "faults",
                format!("{:?}", a.faults),
                format!("{:?}", b.faults),
            )
        })
        .or_else(|| {
            let differ = |x: &[f64; 8], y: &[f64; 8]| floats_differ(x, y);
            joints_field("target_rad", a.target_rad, b.target_rad, differ, float)
        })
        .or_else(|| {
            let differ = |x: &[f64; 8], y: &[f64; 8]| floats_differ(x, y);
            joints_field(
                "commanded_rad",
                a.commanded_rad,
                b.commanded_rad,
                differ,
                float,
            )
        })
        .or_else(|| {
            let differ = |x: &[u16; 8], y: &[u16; 8]| x.iter().zip(y).position(|(p, q)| p != q);
            joints_field("counts", a.counts, b.counts, differ, |c| c.to_string())
        })
        .or_else(|| {
            let differ = |x: &[bool; 8], y: &[bool; 8]| x.iter().zip(y).position(|(p, q)| p != q);
            joints_field("limited", Some(a.limited), Some(b.limited), differ, |c| {
                c.to_string()
            })
        })
        .or_else(|| plain("events", a.events.to_string(), b.events.to_string()))
        .or_else(|| plain("running", a.running.to_string(), b.running.to_string()))
}

/// The first field of `replayed` that is not bit-identical to `recorded`.
pub fn first_difference(recorded: &TickFrame, replayed: &TickFrame) -> Option<Difference> {
    let found = if recorded.tick != replayed.tick {
        Some((
            "tick".into(),
            recorded.tick.to_string(),
            replayed.tick.to_string(),
        ))
    } else if bits(&recorded.input) != bits(&replayed.input) {
        // The replay fed these inputs itself: a difference here is a replay fault.
        Some((
            "input (as the replayed loop saw it)".into(),
            format!("{:?}", recorded.input),
            format!("{:?}", replayed.input),
        ))
    } else {
        result_difference(&recorded.result, &replayed.result)
    };
    found.map(|(field, recorded_value, replayed_value)| Difference {
        tick: recorded.tick,
        field,
        recorded: recorded_value,
        replayed: replayed_value,
    })
}
