//! The trot's turning envelope on the physics plant, with plain setpoints (no velocity drive):
//! for each turn, the true forward speed (along the heading), yaw rate and radius over a 6 s
//! window after 3 s of settling, at amplitude 1. It shows which (forward, yaw) pairs the trot can
//! walk at all (SIMULATION.md, section Velocity commands).
//!
//! `cargo run --release -p stoch-robot --example turn_envelope -- [--config FILE] LAW FREQUENCY_HZ
//! [TURN...]`, LAW `default` or `backward` (`[control.turning] inner_side_backward`); FILE is a
//! robot config (every key optional) the runs start from.

use stoch_robot::config::RobotConfig;
use stoch_robot::sim_report::runs::{self, RunKind, RunSpec};

const DEFAULT_TURNS: [f64; 9] = [0.3, 0.35, 0.4, 0.45, 0.5, 0.6, 0.7, 0.8, 1.0];
/// The measured window after the report's 3 s of settling, s.
const WINDOW_S: f64 = 6.0;

fn main() -> anyhow::Result<()> {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let mut config = RobotConfig::default();
    if let Some(at) = args.iter().position(|a| a == "--config") {
        let Some(path) = args.get(at + 1).cloned() else {
            anyhow::bail!("--config needs a file");
        };
        config = RobotConfig::load(std::path::Path::new(&path))?;
        args.drain(at..=at + 1);
    }
    let mut args = args.into_iter();
    let inner_side_backward = match args.next().as_deref() {
        Some("backward") => true,
        Some("default") | None => false,
        Some(other) => anyhow::bail!("LAW is `default` or `backward`, not `{other}`"),
    };
    let frequency_hz: f64 = match args.next() {
        Some(text) => text
            .parse()
            .map_err(|e| anyhow::anyhow!("FREQUENCY_HZ {text}: {e}"))?,
        None => 2.0,
    };
    let mut turns = Vec::new();
    for text in args {
        turns.push(
            text.parse::<f64>()
                .map_err(|e| anyhow::anyhow!("TURN {text}: {e}"))?,
        );
    }
    if turns.is_empty() {
        turns.extend(DEFAULT_TURNS);
    }
    for turn in turns {
        let [forward_m_s, yaw_rad_s, radius_m] =
            measure(&config, inner_side_backward, frequency_hz, turn)?;
        let law = if inner_side_backward {
            "backward"
        } else {
            "default"
        };
        println!(
            "{law} law, {frequency_hz} Hz, turn {turn:+.3}: forward {forward_m_s:+.3} m/s, \
             yaw {yaw_rad_s:+.3} rad/s, radius {radius_m:.2} m"
        );
    }
    Ok(())
}

/// The report's own turn run (`runs::execute`, `RunKind::Turn`: 3 s settle, then a 6 s window):
/// forward speed along the heading, yaw rate from the heading's change, and turning radius
/// (infinite under the report's 0.05 rad/s).
fn measure(
    config: &RobotConfig,
    inner_side_backward: bool,
    frequency_hz: f64,
    turn: f64,
) -> anyhow::Result<[f64; 3]> {
    let mut config = config.clone();
    config.control.turning.inner_side_backward = inner_side_backward;
    let spec = RunSpec {
        kind: RunKind::Turn,
        frequency_hz,
        turn,
        measure_s: WINDOW_S,
        ..RunSpec::BASE
    };
    let m = runs::execute(&config, &spec)?.metrics;
    Ok([
        m.forward_speed_m_s,
        m.yaw_rate_rad_s,
        m.turning_radius_m.unwrap_or(f64::NAN),
    ])
}
