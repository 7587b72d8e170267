//! The trot's turning envelope on the physics plant, with plain setpoints (no velocity drive):
//! for each turn, the true forward speed (along the heading), yaw rate and radius over a 6 s
//! window after 3 s of settling, at amplitude 1. It shows which (forward, yaw) pairs the trot can
//! walk at all (SIMULATION.md, section Velocity commands).
//!
//! `cargo run --release -p stoch-robot --example turn_envelope -- LAW FREQUENCY_HZ [TURN...]`,
//! LAW `default` or `backward` (`[control.turning] inner_side_backward`).

use stoch_protocol::{Gait, Setpoints};
use stoch_robot::config::RobotConfig;
use stoch_robot::sim_report::SimRun;

const DEFAULT_TURNS: [f64; 9] = [0.3, 0.35, 0.4, 0.45, 0.5, 0.6, 0.7, 0.8, 1.0];

fn main() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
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
        let [forward_m_s, yaw_rad_s] = measure(inner_side_backward, frequency_hz, turn)?;
        let law = if inner_side_backward {
            "backward"
        } else {
            "default"
        };
        // No radius without a yaw rate to speak of.
        let radius = if yaw_rad_s.abs() > 1e-3 {
            format!("{:.2} m", (forward_m_s / yaw_rad_s).abs())
        } else {
            "none".to_string()
        };
        println!(
            "{law} law, {frequency_hz} Hz, turn {turn:+.3}: forward {forward_m_s:+.3} m/s, \
             yaw {yaw_rad_s:+.3} rad/s, radius {radius}"
        );
    }
    Ok(())
}

/// Mean true forward speed along the heading and yaw rate of one walk.
fn measure(inner_side_backward: bool, frequency_hz: f64, turn: f64) -> anyhow::Result<[f64; 2]> {
    let mut config = RobotConfig::default();
    config.control.turning.inner_side_backward = inner_side_backward;
    let mut sim = SimRun::new(&config)?;
    sim.setpoints(Setpoints {
        gait: Gait::Trot,
        frequency_hz,
        amplitude: 1.0,
        turn,
        ..config.setpoints
    });
    if !sim.start_walking() {
        anyhow::bail!("the robot did not reach walk");
    }
    sim.run_for(3.0, |_| {});
    let (mut forward, mut yaw, mut ticks) = (0.0, 0.0, 0.0);
    sim.run_for(6.0, |s| {
        let t = &s.truth;
        forward += t.velocity_m_s[0] * t.yaw_rad.cos() + t.velocity_m_s[1] * t.yaw_rad.sin();
        yaw += t.yaw_rate_rad_s;
        ticks += 1.0;
    });
    Ok([forward / ticks, yaw / ticks])
}
