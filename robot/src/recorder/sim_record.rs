//! `stoch-robot record-sim`: the real loop on the simulated bus for a scripted nine seconds
//! with no network and simulated time (walk, gait, frequency and turn changes, an IMU loss
//! that raises a fault and clears, then an e-stop), written as a recording. It is how CI
//! records on the Pi's architecture under qemu and replays on the host.

use super::format::{encode, Recording};
use super::writer::{Recorder, RecorderSettings};
use crate::config::RobotConfig;
use crate::core::servo::PwmTiming;
use crate::core::Controller;
use crate::runtime::control_loop::{channels, ControlLoop, TickTiming};
use crate::runtime::mailbox::DesiredState;
use crate::safety::OperatorToken;
use std::path::Path;
use stoch_hardware::sim::{Fault, SimBus};
use stoch_hardware::SimHardware;
use stoch_protocol::status::RobotMode;
use stoch_protocol::{Gait, Mode};

/// One scripted moment, seconds from the start.
#[derive(Clone, Copy, Debug)]
enum Step {
    Mode(Mode),
    Gait(Gait),
    FrequencyHz(f64),
    Turn(f64),
    Inject(Fault),
    Clear(Fault),
}

const SCRIPT: [(f64, Step); 9] = [
    (0.0, Step::Mode(Mode::Walk)),
    (2.0, Step::Gait(Gait::Bound)),
    (3.0, Step::FrequencyHz(1.5)),
    (4.0, Step::Turn(0.5)),
    (5.0, Step::Gait(Gait::Walk)),
    (5.5, Step::Turn(-0.5)),
    (6.0, Step::Inject(Fault::ImuLoss)),
    (7.0, Step::Clear(Fault::ImuLoss)),
    (8.0, Step::Mode(Mode::Estop)),
];
const DURATION_S: f64 = 9.0;
/// The operator's heartbeat period, s.
const HEARTBEAT_S: f64 = 0.1;

fn apply(step: Step, desired: &mut DesiredState, bus: &SimBus) {
    match step {
        Step::Mode(mode) => desired.mode_requests.push(mode),
        Step::Gait(gait) => desired.setpoints.gait = gait,
        Step::FrequencyHz(hz) => desired.setpoints.frequency_hz = hz,
        Step::Turn(turn) => desired.setpoints.turn = turn,
        Step::Inject(fault) => bus.lock().inject(fault),
        Step::Clear(fault) => bus.lock().clear(fault),
    }
    if matches!(step, Step::Gait(_) | Step::FrequencyHz(_) | Step::Turn(_)) {
        desired.command_seq += 1;
    }
}

/// Runs the script and returns its recording.
pub fn record(config: &RobotConfig) -> anyhow::Result<Recording> {
    config.validate().map_err(|e| anyhow::anyhow!("{e}"))?;
    let prescale = PwmTiming::new(
        config.control.pwm.oscillator_hz,
        config.control.pwm.frequency_hz,
    )
    .prescale;
    let hardware = SimHardware::new(&config.hardware, prescale)
        .map_err(|e| anyhow::anyhow!("the simulated robot does not start: {e}"))?;
    let bus = hardware.bus().clone();
    let controller =
        Controller::new(&config.control).map_err(|e| anyhow::anyhow!("configuration: {e}"))?;
    let mut desired = DesiredState {
        setpoints: config.setpoints,
        operator_token: OperatorToken::Present,
        ..DesiredState::default()
    };
    let (loop_side, mut ends) = channels(desired);
    let mut control = ControlLoop::new(
        controller,
        &config.safety,
        config.rate_hz,
        Box::new(hardware),
        loop_side,
    )
    .with_hip_spacing_m(crate::launch::hip_spacing_m(config));
    let (tap, feed) = super::tap(config.rate_hz);
    control.set_recorder(tap);
    let settings = RecorderSettings {
        dir: None,
        robot_id: config.robot_id.clone(),
        config_toml: toml::to_string(config)?,
        rate_hz: config.rate_hz,
    };
    let mut recorder = Recorder::new(settings, feed);

    let period_ns = (1e9 / config.rate_hz).round() as u64;
    let ticks = super::ticks_in(DURATION_S, config.rate_hz);
    let heartbeat_every = super::ticks_in(HEARTBEAT_S, config.rate_hz);
    let mut script = SCRIPT.iter().peekable();
    let mut now_ns = 1_000_000_000_u64;
    for tick in 0..ticks {
        let t_s = tick as f64 / config.rate_hz;
        while let Some((_, step)) = script.next_if(|(at_s, _)| *at_s <= t_s) {
            apply(*step, &mut desired, &bus);
        }
        if tick % heartbeat_every == 0 {
            desired.heartbeats += 1;
        }
        ends.mailbox.publish(desired);
        now_ns += period_ns;
        control.tick(TickTiming {
            now_ns,
            dt_s: period_ns as f64 * 1e-9,
        });
        while ends.records.pop().is_ok() {}
        while ends.events.pop().is_ok() {}
        recorder.drain();
    }
    recorder
        .recording("sim-record")
        .ok_or_else(|| anyhow::anyhow!("the simulated run recorded nothing"))
}

/// What the scripted run did: a recording that never walked, faulted or e-stopped would prove
/// little about replay, so `record-sim` refuses to write one.
pub fn check_scenario(recording: &Recording) -> anyhow::Result<String> {
    let frames = &recording.frames;
    let walking = frames
        .iter()
        .filter(|f| f.result.mode == RobotMode::Walk)
        .count();
    let faulted = frames.iter().any(|f| !f.result.faults.is_empty());
    let estopped = frames.last().is_some_and(|f| f.result.estop_latched);
    if walking == 0 || !faulted || !estopped {
        anyhow::bail!(
            "the scripted run did not go as scripted (ticks walking {walking}, a fault \
             {faulted}, e-stopped at the end {estopped}); check the [safety] settings"
        );
    }
    Ok(format!(
        "{walking} ticks walking, a fault raised and cleared, e-stopped at the end"
    ))
}

/// `stoch-robot record-sim --out FILE`.
pub fn run(config: &RobotConfig, out: &Path) -> anyhow::Result<()> {
    let recording = record(config)?;
    let summary = check_scenario(&recording)?;
    let bytes = encode(&recording)?;
    std::fs::write(out, &bytes)
        .map_err(|e| anyhow::anyhow!("cannot write {}: {e}", out.display()))?;
    println!(
        "recorded {} ticks of a simulated walk on {} ({summary}; {} bytes) to {}",
        recording.frames.len(),
        recording.header.arch,
        bytes.len(),
        out.display()
    );
    Ok(())
}
