//! One velocity-drive run of the trot on the physics plant, traced: every half second the
//! setpoints velocity drive handed out (frequency, amplitude, turn) and the yaw rate and forward
//! speed the odometry measured (what the PI tracks) against the ground truth, with the run's
//! means over the report's window (3 s of settling, then 8 s). It shows whether a miss in the
//! report's velocity matrix is the map, the odometry or the PI (SIMULATION.md, section Velocity
//! commands).
//!
//! `cargo run --release -p stoch-robot --example velocity_trace -- FORWARD_M_S YAW_RATE_RAD_S
//! [CONFIG]`, CONFIG a robot config file (every key optional).

use stoch_protocol::{Gait, Setpoints};
use stoch_robot::config::RobotConfig;
use stoch_robot::core::velocity::VelocityTarget;
use stoch_robot::sim_report::velocity::{MEASURE_S, SETTLE_S};
use stoch_robot::sim_report::SimRun;

/// Samples per printed line: half a second at 50 Hz.
const LINE_TICKS: usize = 25;

fn number(text: Option<String>, what: &str) -> anyhow::Result<f64> {
    let text = text.ok_or_else(|| anyhow::anyhow!("{what} is missing"))?;
    text.parse()
        .map_err(|e| anyhow::anyhow!("{what} {text}: {e}"))
}

fn main() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    let forward_m_s = number(args.next(), "FORWARD_M_S")?;
    let yaw_rate_rad_s = number(args.next(), "YAW_RATE_RAD_S")?;
    let config = match args.next() {
        Some(path) => RobotConfig::load(std::path::Path::new(&path))?,
        None => RobotConfig::default(),
    };
    let mut sim = SimRun::new(&config)?;
    sim.setpoints(Setpoints {
        gait: Gait::Trot,
        ..config.setpoints
    });
    sim.velocity(Some(VelocityTarget {
        forward_m_s,
        yaw_rate_rad_s,
    }));
    anyhow::ensure!(sim.start_walking(), "the robot did not reach walk mode");
    let start_s = sim.time_s();
    println!("  t s |  f Hz  amp   turn | odo yaw  true yaw | odo fwd  true fwd");
    let mut line = Line::default();
    let mut window = Line::default();
    while sim.time_s() - start_s < SETTLE_S + MEASURE_S {
        let Some(s) = sim.tick() else { break };
        let heading = s.truth.yaw_rad;
        let v = s.truth.velocity_m_s;
        let sample = [
            s.record.status.applied.frequency_hz,
            s.record.status.applied.amplitude,
            s.record.status.applied.turn,
            s.record.odometry.yaw_rate_rad_s,
            s.truth.yaw_rate_rad_s,
            s.record.odometry.velocity_m_s[0],
            v[0] * libm::cos(heading) + v[1] * libm::sin(heading),
        ];
        line.add(sample);
        if s.time_s - start_s >= SETTLE_S {
            window.add(sample);
        }
        if line.n == LINE_TICKS {
            println!("{:5.1} | {}", s.time_s - start_s, line.mean_text());
            line = Line::default();
        }
    }
    println!("window| {}", window.mean_text());
    Ok(())
}

/// Sums of the traced values over some ticks.
#[derive(Default)]
struct Line {
    sum: [f64; 7],
    n: usize,
}

impl Line {
    fn add(&mut self, sample: [f64; 7]) {
        for (sum, value) in self.sum.iter_mut().zip(sample) {
            *sum += value;
        }
        self.n += 1;
    }

    fn mean_text(&self) -> String {
        let m = self.sum.map(|v| v / self.n.max(1) as f64);
        format!(
            "{:5.2} {:5.2} {:+6.3} | {:+7.3} {:+8.3} | {:+7.3} {:+8.3}",
            m[0], m[1], m[2], m[3], m[4], m[5], m[6]
        )
    }
}
