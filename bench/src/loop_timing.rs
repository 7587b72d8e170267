//! `bench loop`: the real control loop on the simulated bus, walking, in a dedicated thread at
//! real-time priority where permitted, with `cyclictest` at the same rate at the same moment.

use super::cyclictest::{self, CyclictestResult, CyclictestRun};
use super::report::{Figure, Section};
use serde_json::json;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Arc;
use std::time::Duration;
use stoch_hardware::SimHardware;
use stoch_protocol::status::RobotMode;
use stoch_protocol::Mode;
use stoch_robot::config::RobotConfig;
use stoch_robot::core::servo::PwmTiming;
use stoch_robot::core::velocity::VelocityTarget;
use stoch_robot::core::Controller;
use stoch_robot::runtime::clock::{monotonic_now_ns, Clock};
use stoch_robot::runtime::control_loop::{channels, ControlLoop, LoopStats};
use stoch_robot::runtime::health::Histogram;
use stoch_robot::runtime::mailbox::DesiredState;
use stoch_robot::runtime::mode_requests::ModeRequests;
use stoch_robot::runtime::realtime::{self, RealtimeReport};
use stoch_robot::runtime::scheduler::{self, RunSummary};
use stoch_robot::runtime::MonotonicClock;
use stoch_robot::safety::OperatorToken;

#[derive(Clone, Copy, Debug)]
pub struct LoopOptions {
    pub seconds: f64,
    pub rate_hz: f64,
    pub priority: i32,
    /// Run cyclictest after the loop instead of beside it.
    pub sequential: bool,
    pub require_cyclictest: bool,
    /// Walk in velocity drive (a 0.3 m/s `cmd/velocity`) with the attitude feedback on, to
    /// set the closed loop's cost beside the open loop's.
    pub closed_loop: bool,
}

/// The real clock, also recording each wake-up's lateness from the deadline it slept to, as
/// cyclictest does (`clock_nanosleep` to an absolute time, then `clock_gettime`). The
/// scheduler's own statistics measure from the deadline after skipping missed ticks, so they
/// never show more than a period; this shows the whole delay.
#[derive(Default)]
struct RecordingClock {
    inner: MonotonicClock,
    lateness: Histogram,
}

impl Clock for RecordingClock {
    fn now_ns(&self) -> u64 {
        self.inner.now_ns()
    }

    fn sleep_until_ns(&mut self, deadline_ns: u64) {
        self.inner.sleep_until_ns(deadline_ns);
        self.lateness
            .record_ns(monotonic_now_ns().saturating_sub(deadline_ns));
    }
}

struct LoopRun {
    /// Lateness from the deadline slept to (like cyclictest).
    lateness: Histogram,
    stats: LoopStats,
    summary: RunSummary,
    realtime: RealtimeReport,
    walking_ticks: u64,
}

/// Runs the loop for `ticks` ticks; a helper thread plays the network side (heartbeats at
/// 10 Hz, draining telemetry), woken by the loop after every tick as the publisher is.
fn run_loop(rate_hz: f64, ticks: u64, priority: i32, closed_loop: bool) -> Result<LoopRun, String> {
    let mut config = RobotConfig {
        rate_hz,
        ..RobotConfig::default()
    };
    config.control.attitude.enabled = closed_loop;
    let prescale = PwmTiming::new(
        config.control.pwm.oscillator_hz,
        config.control.pwm.frequency_hz,
    )
    .prescale;
    let hardware = SimHardware::new(&config.hardware, prescale)
        .map_err(|e| format!("the simulated robot did not start: {e}"))?;
    let controller = Controller::new(&config.control).map_err(|e| format!("configuration: {e}"))?;
    let mut desired = DesiredState {
        setpoints: config.setpoints,
        mode_requests: {
            let mut requests = ModeRequests::default();
            requests.push(Mode::Walk);
            requests
        },
        heartbeats: 1,
        operator_token: OperatorToken::Present,
        // A turning command, so the drive's turn solve runs every tick (a straight one skips it).
        velocity: closed_loop.then_some(VelocityTarget {
            forward_m_s: 0.2,
            yaw_rate_rad_s: 0.25,
        }),
        ..DesiredState::default()
    };
    let (loop_side, mut ends) = channels(desired);
    let mut control = ControlLoop::new(
        controller,
        &config.safety,
        rate_hz,
        Box::new(hardware),
        loop_side,
    );
    let done = Arc::new(AtomicBool::new(false));
    let walking = Arc::new(AtomicU64::new(0));
    let (helper_done, helper_walking) = (done.clone(), walking.clone());
    let helper = std::thread::Builder::new()
        .name("bench-network".into())
        .spawn(move || {
            let mut last_beat = std::time::Instant::now();
            while !helper_done.load(Ordering::Relaxed) {
                std::thread::park_timeout(Duration::from_millis(50));
                while let Ok(record) = ends.records.pop() {
                    if record.status.mode == RobotMode::Walk {
                        helper_walking.fetch_add(1, Ordering::Relaxed);
                    }
                }
                while ends.events.pop().is_ok() {}
                if last_beat.elapsed() >= Duration::from_millis(100) {
                    desired.heartbeats += 1;
                    ends.mailbox.publish(desired);
                    last_beat = std::time::Instant::now();
                }
            }
        })
        .map_err(|e| format!("cannot start the helper thread: {e}"))?;
    control.set_wake(helper.thread().clone());
    let looped = std::thread::Builder::new()
        .name("stoch-control".into())
        .spawn(move || {
            let realtime = realtime::try_enable(priority);
            let mut clock = RecordingClock::default();
            let summary = scheduler::run(&mut control, &mut clock, Some(ticks));
            (control.stats.clone(), summary, realtime, clock.lateness)
        })
        .map_err(|e| format!("cannot start the control thread: {e}"))?;
    let total = Duration::from_secs_f64(ticks as f64 / rate_hz);
    super::wait_with_progress("loop", total, || !looped.is_finished());
    let joined = looped.join();
    done.store(true, Ordering::Relaxed);
    helper.thread().unpark();
    let _ = helper.join();
    let (stats, summary, realtime, lateness) = joined.map_err(|_| "the control thread panicked")?;
    Ok(LoopRun {
        lateness,
        stats,
        summary,
        realtime,
        walking_ticks: walking.load(Ordering::Relaxed),
    })
}

/// Runs the benchmark and reports it.
pub fn run(options: &LoopOptions) -> Section {
    let rate = options.rate_hz;
    let ticks = (options.seconds * rate).round().max(1.0) as u64;
    let interval_us = (1e6 / rate).round() as u64;
    let ct_run = CyclictestRun {
        interval_us,
        loops: ticks,
        priority: options.priority,
        // Wide enough that whole missed periods stay in the histogram (cyclictest prints a line
        // per µs: 200 000 lines at 50 Hz, fine).
        histogram_max_us: (10 * interval_us).clamp(1000, 1_000_000),
    };
    let have_ct = cyclictest::available();
    let mut ct_child = None;
    let mut ct_error = None;
    if have_ct && !options.sequential {
        match cyclictest::spawn(&ct_run) {
            Ok(child) => ct_child = Some(child),
            Err(e) => ct_error = Some(e),
        }
    }
    let ours = match run_loop(rate, ticks, options.priority, options.closed_loop) {
        Ok(r) => r,
        Err(e) => return Section::failed("loop", e),
    };
    let mut ct: Option<CyclictestResult> = None;
    if have_ct && options.sequential && ct_error.is_none() {
        eprintln!("bench loop: cyclictest for {:.0} s", options.seconds);
        ct_child = cyclictest::spawn(&ct_run)
            .map_err(|e| ct_error = Some(e))
            .ok();
    }
    if let Some(child) = ct_child {
        match cyclictest::finish(child) {
            Ok(r) => ct = Some(r),
            Err(e) => ct_error = Some(e),
        }
    }
    let mut s = report(options, ticks, &ours, ct.as_ref());
    if !have_ct {
        let message = "cyclictest is not installed (Debian: `apt-get install rt-tests`), so the ratio to it was not measured";
        s.note(message);
        if options.require_cyclictest {
            s.error = Some(message.into());
        }
    } else if let Some(e) = ct_error {
        s.note(format!("cyclictest failed: {e}"));
        if options.require_cyclictest {
            s.error = Some(e);
        }
    }
    s
}

fn report(o: &LoopOptions, ticks: u64, r: &LoopRun, ct: Option<&CyclictestResult>) -> Section {
    let rt = match r.realtime.fifo_priority {
        Some(p) => format!("SCHED_FIFO {p}"),
        None => "normal priority (SCHED_FIFO not permitted)".into(),
    };
    let locked = if r.realtime.memory_locked {
        "memory locked"
    } else {
        "memory not locked"
    };
    let when = if o.sequential { "after" } else { "beside" };
    let drive = if o.closed_loop {
        "velocity drive and attitude feedback"
    } else {
        "setpoints, attitude feedback off"
    };
    let mut s = Section::new(
        "loop",
        format!(
            "loop timing: {} Hz for {:.0} s ({ticks} ticks, {drive}), {rt}, {locked}; cyclictest {when} it",
            o.rate_hz, o.seconds
        ),
    );
    let late = &r.lateness;
    let q = |p: f64| (late.count() > 0).then(|| late.quantile_us(p));
    let lateness = [
        ("lateness_p50_us", "wake-up lateness p50", q(0.5)),
        ("lateness_p99_us", "wake-up lateness p99", q(0.99)),
        ("lateness_p999_us", "wake-up lateness p99.9", q(0.999)),
        (
            "lateness_max_us",
            "wake-up lateness max",
            Some(late.max_us()),
        ),
    ];
    for (key, label, value) in lateness {
        s.figure(Figure::new(key, label, value, "us"));
    }
    let own = &r.stats.lateness_total;
    s.detail(
        "scheduler_lateness_after_skipping_us",
        json!({"p50": own.quantile_us(0.5), "p99": own.quantile_us(0.99),
               "p999": own.quantile_us(0.999), "max": own.max_us()}),
    );
    let comp = &r.stats.compute_total;
    let cq = |p: f64| (comp.count() > 0).then(|| comp.quantile_us(p));
    s.figure(Figure::new(
        "compute_p50_us",
        "compute per tick p50",
        cq(0.5),
        "us",
    ));
    s.figure(Figure::new(
        "compute_p99_us",
        "compute per tick p99",
        cq(0.99),
        "us",
    ));
    s.figure(Figure::new(
        "compute_max_us",
        "compute per tick max",
        Some(comp.max_us()),
        "us",
    ));
    s.figure(Figure::new(
        "missed_ticks",
        "missed ticks",
        Some(r.summary.missed_ticks as f64),
        "",
    ));
    s.figure(Figure::new(
        "overruns",
        "overruns",
        Some(r.summary.overruns as f64),
        "",
    ));
    let ctq = |p: f64| ct.and_then(|c| c.quantile_us(p));
    s.figure(Figure::new(
        "cyclictest_p50_us",
        "cyclictest lateness p50",
        ctq(0.5),
        "us",
    ));
    s.figure(Figure::new(
        "cyclictest_p99_us",
        "cyclictest lateness p99",
        ctq(0.99),
        "us",
    ));
    s.figure(Figure::new(
        "cyclictest_p999_us",
        "cyclictest lateness p99.9",
        ctq(0.999),
        "us",
    ));
    s.figure(Figure::new(
        "cyclictest_max_us",
        "cyclictest lateness max",
        ct.map(|c| c.max_us),
        "us",
    ));
    let ratio = match (q(0.99), ctq(0.99)) {
        (Some(a), Some(b)) if b > 0.0 => Some(a / b),
        _ => None,
    };
    s.figure(Figure::new("p99_ratio", "p99 ratio ours / cyclictest", ratio, "").at_most(1.5));
    s.detail(
        "settings",
        json!({"rate_hz": o.rate_hz, "seconds": o.seconds, "ticks": ticks,
               "priority": o.priority, "cyclictest_sequential": o.sequential}),
    );
    s.detail(
        "realtime",
        json!({"fifo_priority": r.realtime.fifo_priority, "memory_locked": r.realtime.memory_locked}),
    );
    s.detail("walking_ticks", json!(r.walking_ticks));
    if let Some(c) = ct {
        s.detail(
            "cyclictest",
            json!({"samples": c.total, "overflows": c.overflows,
                                      "min_us": c.min_us, "avg_us": c.avg_us}),
        );
    }
    s.note(format!(
        "the robot was in walk mode (trot, 2 Hz) for {} of {} ticks (the network side is a helper thread: heartbeats, draining telemetry)",
        r.walking_ticks, r.summary.ticks
    ));
    s.note("lateness is from the deadline each wake-up slept to, as cyclictest measures it (the loop's own telemetry measures after skipping missed deadlines)");
    s.note("percentiles: upper edge of the bucket holding rank ceil(q*n), for both; buckets are 1 us wide (ours: 64 us above 2 ms)");
    s
}
