//! Where the measured joint speeds go past the servo's no-load speed: one walking run on the
//! physics plant, printing every tick at which a joint moves faster than the limit, with the
//! commanded speed of that joint, its torque and the feet's true contacts.
//!
//! `cargo run --release -p stoch-robot --example joint_speed_diagnosis -- GAIT FREQUENCY_HZ [SECONDS]`

use stoch_protocol::{Gait, Setpoints};
use stoch_robot::config::RobotConfig;
use stoch_robot::sim_report::SimRun;

fn main() -> anyhow::Result<()> {
    let gait: Gait = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "trot".into())
        .parse()
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    let frequency_hz: f64 = std::env::args()
        .nth(2)
        .and_then(|s| s.parse().ok())
        .unwrap_or(2.5);
    let seconds: f64 = std::env::args()
        .nth(3)
        .and_then(|s| s.parse().ok())
        .unwrap_or(20.0);
    let config = RobotConfig::default();
    let limit_rad_s = config.hardware.sim.physics.no_load_speed_deg_s.to_radians();
    let mut sim = SimRun::new(&config)?;
    sim.setpoints(Setpoints {
        gait,
        frequency_hz,
        ..config.setpoints
    });
    if !sim.start_walking() {
        anyhow::bail!("the robot did not reach walk");
    }
    let mut previous: Option<[Option<f64>; 8]> = None;
    let mut over = 0;
    let mut ticks = 0;
    let dt_s = sim.dt_s();
    sim.run_for(seconds, |s| {
        ticks += 1;
        for j in 0..8 {
            let w = s.joint_speed_rad_s[j];
            if w.abs() > limit_rad_s {
                over += 1;
                let commanded = match (previous.and_then(|p| p[j]), s.commanded_rad[j]) {
                    (Some(a), Some(b)) => ((b - a) / dt_s).to_degrees(),
                    _ => f64::NAN,
                };
                println!(
                    "t {:7.3} joint {j} speed {:7.1} deg/s commanded {:7.1} torque {:6.2} contacts {:?}",
                    s.time_s,
                    w.to_degrees(),
                    commanded,
                    s.truth.torque_n_m[j],
                    s.truth.contacts
                );
            }
        }
        previous = Some(s.commanded_rad);
    });
    println!(
        "{over} joint-ticks over {:.0} deg/s in {ticks} ticks",
        limit_rad_s.to_degrees()
    );
    Ok(())
}
