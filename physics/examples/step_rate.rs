//! How fast the physics plant steps on one core: `cargo run --release -p stoch-physics
//! --example step_rate [SECONDS]` stands the robot (servos commanded to the standing pose) for
//! SECONDS of simulated time (default 20) in 1 ms steps and prints the rate against real time.

use stoch_hardware::config::HardwareConfig;
use stoch_hardware::sim::Plant;
use stoch_physics::{LegLengths, PhysicsPlant};

fn main() {
    let seconds: f64 = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(20.0);
    let config = HardwareConfig::default();
    let legs = LegLengths {
        thigh_m: 0.12,
        shank_m: 0.12,
    };
    let mut plant = PhysicsPlant::new(&config.sim, legs);
    let targets = config.sim.initial_joint_rad.map(Some);
    let steps = (seconds * 1000.0).round() as usize;
    let started = std::time::Instant::now();
    for step in 0..steps {
        // A 1 Hz sway of the hips keeps the contacts and the solver busy.
        let sway = 0.2 * (step as f64 * 1e-3 * std::f64::consts::TAU).sin();
        let mut commanded = targets;
        for joint in (0..8).step_by(2) {
            commanded[joint] = targets[joint].map(|q| q + sway);
        }
        plant.step(0.001, &commanded);
    }
    let wall_s = started.elapsed().as_secs_f64();
    let height_m = plant.ground_truth().map_or(0.0, |t| t.position_m[2]);
    println!(
        "{steps} steps of 1 ms in {wall_s:.3} s: {:.1} us per step, {:.1}x real time (hips at {height_m:.3} m)",
        wall_s / steps as f64 * 1e6,
        seconds / wall_s
    );
}
