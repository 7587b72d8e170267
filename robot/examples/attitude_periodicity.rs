//! How much of the trunk's roll and pitch repeats with the gait phase: trot at 2 Hz for 20 s
//! (after 3 s) on the physics plant, each tick's true roll and pitch binned by FL's CPG phase.
//! Prints, per axis, the RMS about the mean, the RMS of the phase-binned means (the part a
//! feed-forward over the gait phase could cancel), the RMS of what is left, and that rest's
//! autocorrelation at a few lags in ticks (SIMULATION.md, section Attitude feedback).
//!
//! `cargo run --release -p stoch-robot --example attitude_periodicity -- [CONFIG]`, where CONFIG
//! is a robot config file, e.g. `[control.attitude]` `enabled = true` and
//! `[hardware.sim.physics.terrain]` `kind = "rough"`.

use stoch_protocol::Setpoints;
use stoch_robot::config::RobotConfig;
use stoch_robot::sim_report::runs::RunSpec;
use stoch_robot::sim_report::SimRun;

const BINS: usize = 50;
const LAGS_TICKS: [usize; 6] = [1, 2, 5, 10, 25, 50];

fn main() -> anyhow::Result<()> {
    let config = match std::env::args().nth(1) {
        Some(path) => RobotConfig::load(std::path::Path::new(&path))?,
        None => RobotConfig::default(),
    };
    let mut sim = SimRun::new(&config)?;
    // The report's reference run: trot at 2 Hz, full stride, straight, 3 s settle, 20 s window.
    let base = RunSpec::BASE;
    sim.setpoints(Setpoints {
        gait: base.gait,
        frequency_hz: base.frequency_hz,
        amplitude: base.amplitude,
        turn: base.turn,
        ..config.setpoints
    });
    if !sim.start_walking() {
        anyhow::bail!("the robot did not reach walk");
    }
    sim.run_for(base.settle_s, |_| {});
    let mut samples: Vec<(usize, [f64; 2])> = Vec::new();
    sim.run_for(base.measure_s, |s| {
        let turns = s.record.cpg.phase_rad[0] / std::f64::consts::TAU;
        let bin = ((turns * BINS as f64) as usize).min(BINS - 1);
        let angles = [
            s.truth.roll_rad.to_degrees(),
            s.truth.pitch_rad.to_degrees(),
        ];
        samples.push((bin, angles));
    });
    for (axis, name) in ["roll", "pitch"].iter().enumerate() {
        let values: Vec<(usize, f64)> = samples.iter().map(|(b, a)| (*b, a[axis])).collect();
        report(name, &values);
    }
    Ok(())
}

/// One axis: the split into phase-locked and rest, and the rest's autocorrelation.
fn report(name: &str, values: &[(usize, f64)]) {
    let n = values.len().max(1) as f64;
    let mean = values.iter().map(|(_, v)| v).sum::<f64>() / n;
    let mut sums = [0.0; BINS];
    let mut counts = [0usize; BINS];
    for (bin, v) in values {
        sums[*bin] += v - mean;
        counts[*bin] += 1;
    }
    let bin_mean: [f64; BINS] = std::array::from_fn(|b| sums[b] / (counts[b].max(1) as f64));
    let rest: Vec<f64> = values
        .iter()
        .map(|(b, v)| v - mean - bin_mean[*b])
        .collect();
    let total = values.iter().map(|(_, v)| (v - mean).powi(2)).sum::<f64>() / n;
    let rest_var = rest.iter().map(|r| r * r).sum::<f64>() / n;
    let locked = (total - rest_var).max(0.0);
    print!(
        "{name}: mean {mean:.2} deg, RMS about it {:.2}, phase-locked {:.2}, rest {:.2}; \
         rest's autocorrelation at lags of",
        total.sqrt(),
        locked.sqrt(),
        rest_var.sqrt()
    );
    for lag in LAGS_TICKS {
        let pairs = rest.len().saturating_sub(lag).max(1) as f64;
        let c = rest.windows(lag + 1).map(|w| w[0] * w[lag]).sum::<f64>() / pairs;
        print!(" {lag} ticks: {:.2}", c / rest_var.max(f64::MIN_POSITIVE));
    }
    println!();
}
