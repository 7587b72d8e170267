//! The physics plant through the real controller, loop, drivers and simulated bus
//! (`stoch_robot::sim_report::SimRun`): standing, relaxing, walking, turning, determinism; the
//! terrains and the pushes.

mod imu;
mod mirror;
mod push;
mod stand;
mod terrain;
mod walk;

use stoch_protocol::status::RobotMode;
use stoch_protocol::{Gait, Mode, Setpoints};
use stoch_robot::config::RobotConfig;
use stoch_robot::sim_report::{SimRun, TickSample};

pub fn run() -> SimRun {
    run_on(&RobotConfig::default())
}

/// The physics robot `config` describes, not yet standing.
pub fn run_on(config: &RobotConfig) -> SimRun {
    SimRun::new(config).expect("the physics robot starts")
}

/// Stands up and waits `settle_s`.
pub fn standing(settle_s: f64) -> SimRun {
    let mut sim = run();
    sim.mode(Mode::Stand);
    assert!(sim.run_for(1.0, |_| {}));
    assert_eq!(sim.robot_mode(), RobotMode::Stand);
    assert!(sim.run_for(settle_s, |_| {}));
    sim
}

/// Walks `gait` at `frequency_hz`, `amplitude`, `turn` for `seconds` after 2 s of settling;
/// returns the samples of the measured part.
pub fn walk(
    gait: Gait,
    frequency_hz: f64,
    amplitude: f64,
    turn: f64,
    seconds: f64,
) -> Vec<TickSample> {
    let setpoints = Setpoints {
        gait,
        frequency_hz,
        amplitude,
        turn,
        ..Setpoints::default()
    };
    walk_on(&RobotConfig::default(), setpoints, seconds)
}

/// [`walk`] on the robot `config` describes, with these setpoints.
pub fn walk_on(config: &RobotConfig, setpoints: Setpoints, seconds: f64) -> Vec<TickSample> {
    let mut sim = run_on(config);
    sim.setpoints(setpoints);
    assert!(sim.start_walking(), "walk mode reached");
    assert!(sim.run_for(2.0, |_| {}));
    let mut samples = Vec::new();
    assert!(sim.run_for(seconds, |s| samples.push(*s)));
    samples
}
