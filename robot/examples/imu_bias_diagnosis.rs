//! Where the IMU's pitch bias while trotting comes from: one run of the real loop on the physics
//! plant, then the same servo targets replayed on a second plant, step by step (1 ms), where the
//! plant's own specific force, attitude and rate can be averaged at every step and not only at the
//! loop's 50 Hz samples.
//!
//! `cargo run --release -p stoch-robot --example imu_bias_diagnosis -- [GAIT] [FREQUENCY_HZ]
//! [SECONDS]`
//!
//! Prints, over the measured window (after 3 s of walking): the true mean pitch, the tilt of the
//! mean of gravity alone in body axes (what an unbiased accelerometer mean would give), the mean
//! specific force the plant reports at every 1 ms step and at the loop's samples, the loop's
//! accelerometer mean and its attitude filter's mean pitch; the same filter run on the plant's
//! samples at the ticks and on each tick's mean of every step; and the specific force by step
//! within the tick. A fourth argument sets the plant's accelerometer low-pass, Hz (44).

use stoch_hardware::sim::Plant;
use stoch_protocol::{Gait, Setpoints};
use stoch_robot::config::RobotConfig;
use stoch_robot::sim_report::SimRun;

fn arg<T: std::str::FromStr>(index: usize, default: T) -> T {
    std::env::args()
        .nth(index)
        .and_then(|s| s.parse().ok())
        .unwrap_or(default)
}

/// Pitch (positive nose down) of a body-frame specific force, as the attitude filter's first
/// sample reads it.
fn tilt_pitch_deg(f: [f64; 3]) -> f64 {
    (-f[0]).atan2(f[1].hypot(f[2])).to_degrees()
}

/// Rotates world `v` into the body by the unit quaternion `q` (w, x, y, z): `q⁻¹ v q`.
fn to_body(q: [f64; 4], v: [f64; 3]) -> [f64; 3] {
    let [w, x, y, z] = q;
    let (x, y, z) = (-x, -y, -z);
    // t = 2 q×v; v' = v + w t + q×t
    let t = [
        2.0 * (y * v[2] - z * v[1]),
        2.0 * (z * v[0] - x * v[2]),
        2.0 * (x * v[1] - y * v[0]),
    ];
    [
        v[0] + w * t[0] + (y * t[2] - z * t[1]),
        v[1] + w * t[1] + (z * t[0] - x * t[2]),
        v[2] + w * t[2] + (x * t[1] - y * t[0]),
    ]
}

#[derive(Default)]
struct Mean {
    sum: [f64; 3],
    n: f64,
}

impl Mean {
    fn add(&mut self, v: [f64; 3]) {
        for (s, x) in self.sum.iter_mut().zip(v) {
            *s += x;
        }
        self.n += 1.0;
    }
    fn get(&self) -> [f64; 3] {
        self.sum.map(|s| s / self.n.max(1.0))
    }
}

fn show(name: &str, v: [f64; 3]) {
    let norm = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    println!(
        "{name:<44} ({:+.3}, {:+.3}, {:+.3}) |{norm:.3}| pitch {:+.2} deg",
        v[0],
        v[1],
        v[2],
        tilt_pitch_deg(v)
    );
}

fn main() -> anyhow::Result<()> {
    let gait = match arg(1, "trot".to_string()).as_str() {
        "walk" => Gait::Walk,
        "bound" => Gait::Bound,
        _ => Gait::Trot,
    };
    let frequency_hz: f64 = arg(2, 2.0);
    let seconds: f64 = arg(3, 20.0);
    let mut config = RobotConfig::default();
    // A fourth argument sets the simulated MPU's low-pass (the plant's `accel_filter_hz`).
    config.hardware.sim.physics.accel_filter_hz = arg(4, 44.0);
    let mut sim = SimRun::new(&config)?;
    sim.setpoints(Setpoints {
        gait,
        frequency_hz,
        amplitude: 1.0,
        ..Setpoints::default()
    });
    // Every tick's targets from the plant's first step, to replay them.
    let mut targets = Vec::new();
    let mut samples = Vec::new();
    let mut walking_from = None;
    sim.mode(stoch_protocol::Mode::Walk);
    let settle_ticks = (3.0 / sim.dt_s()) as usize;
    let window_ticks = (seconds / sim.dt_s()) as usize;
    while let Some(s) = sim.tick() {
        targets.push(s.commanded_rad);
        samples.push(s);
        if walking_from.is_none() && sim.robot_mode() == stoch_protocol::status::RobotMode::Walk {
            walking_from = Some(samples.len());
        }
        if let Some(start) = walking_from {
            if samples.len() >= start + settle_ticks + window_ticks {
                break;
            }
        }
        if samples.len() > 100_000 {
            anyhow::bail!("walk not reached");
        }
    }
    let start = walking_from.unwrap_or(0) + settle_ticks;
    let window = &samples[start..];

    let mut loop_accel = Mean::default();
    let mut loop_gyro = Mean::default();
    let (mut truth_pitch, mut est_pitch, mut truth_roll, mut est_roll) = (0.0, 0.0, 0.0, 0.0);
    for s in window {
        loop_accel.add(s.record.imu.accel_m_s2);
        loop_gyro.add(s.record.imu.gyro_rad_s);
        truth_pitch += s.truth.pitch_rad.to_degrees();
        est_pitch += s.record.imu.pitch_rad.to_degrees();
        truth_roll += s.truth.roll_rad.to_degrees();
        est_roll += s.record.imu.roll_rad.to_degrees();
    }
    let n = window.len() as f64;
    println!(
        "{} ticks; pitch truth {:+.2} / IMU {:+.2} deg; roll truth {:+.2} / IMU {:+.2} deg",
        window.len(),
        truth_pitch / n,
        est_pitch / n,
        truth_roll / n,
        est_roll / n
    );
    show("loop's accelerometer mean (50 Hz)", loop_accel.get());
    // Madgwick's normalised gradient step corrects by β whatever the error's size, so it settles
    // nearer the median of the samples' tilt than their mean.
    let mut tilts: Vec<f64> = window
        .iter()
        .map(|s| tilt_pitch_deg(s.record.imu.accel_m_s2))
        .collect();
    tilts.sort_by(f64::total_cmp);
    let mean_tilt = tilts.iter().sum::<f64>() / tilts.len().max(1) as f64;
    println!(
        "loop's accelerometer tilt per sample: mean {mean_tilt:+.2} deg, median {:+.2} deg",
        tilts.get(tilts.len() / 2).copied().unwrap_or(0.0)
    );
    // An IMU r from the centre of mass would add a mean centripetal ω×(ω×r) of about |ω|²·r.
    let rate_ms = window
        .iter()
        .map(|s| s.record.imu.gyro_rad_s.iter().map(|w| w * w).sum::<f64>())
        .sum::<f64>()
        / n;
    println!("loop's gyro: mean |ω|² {rate_ms:.3} rad²/s²");
    let w = loop_gyro.get();
    println!(
        "loop's gyro mean (50 Hz) ({:+.4}, {:+.4}, {:+.4}) rad/s",
        w[0], w[1], w[2]
    );

    // The replay.
    let legs = stoch_robot::launch::leg_lengths(&config);
    let mut plant = stoch_physics::PhysicsPlant::new(&config.hardware.sim, legs);
    let g = config.hardware.sim.imu.gravity_mps2;
    let steps = (sim.dt_s() / 0.001).round() as usize;
    let step_s = sim.dt_s() / steps as f64;
    let (mut f_all, mut f_tick, mut grav_all, mut grav_tick) = (
        Mean::default(),
        Mean::default(),
        Mean::default(),
        Mean::default(),
    );
    let mut max_dev: f64 = 0.0;
    let mut clipped = 0;
    // The specific force by step within the tick (filtered, and the raw input recovered from the
    // one-pole filter's update), to see what is locked to the loop's 50 Hz.
    let mut by_step: Vec<(Mean, Mean)> = (0..steps).map(|_| Default::default()).collect();
    let tau_s = 1.0 / (std::f64::consts::TAU * config.hardware.sim.physics.accel_filter_hz);
    let alpha = step_s / (step_s + tau_s);
    let mut previous = [0.0; 3];
    // The loop's attitude filter (no magnetometer, no noise) on the samples at the ticks, and on
    // the tick's mean of every step (what reading the MPU's FIFO and averaging it would give).
    let beta = config.hardware.imu.filter_beta;
    let mut at_ticks = stoch_hardware::drivers::AttitudeFilter::new(beta);
    let mut averaged = stoch_hardware::drivers::AttitudeFilter::new(beta);
    let (mut pitch_at_ticks, mut pitch_averaged) = (0.0, 0.0);
    for (k, target) in targets.iter().enumerate() {
        let (mut f_sum, mut w_sum) = ([0.0; 3], [0.0; 3]);
        for slot in by_step.iter_mut() {
            plant.step(step_s, target);
            let body = plant.body().expect("the physics plant has a body");
            for j in 0..3 {
                f_sum[j] += body.specific_force_body_m_s2[j] / steps as f64;
                w_sum[j] += body.rate_body_rad_s[j] / steps as f64;
            }
            let f = plant
                .body()
                .expect("the physics plant has a body")
                .specific_force_body_m_s2;
            let raw: [f64; 3] = std::array::from_fn(|j| previous[j] + (f[j] - previous[j]) / alpha);
            previous = f;
            if k >= start {
                slot.0.add(f);
                slot.1.add(raw);
                let body = plant.body().expect("the physics plant has a body");
                f_all.add(body.specific_force_body_m_s2);
                grav_all.add(to_body(body.attitude_wxyz, [0.0, 0.0, g]));
            }
        }
        let body = plant.body().expect("the physics plant has a body");
        let a = at_ticks.update(
            sim.dt_s(),
            body.rate_body_rad_s,
            body.specific_force_body_m_s2,
            None,
        );
        let b = averaged.update(sim.dt_s(), w_sum, f_sum, None);
        if k >= start {
            pitch_at_ticks += a.map_or(0.0, |a| a.pitch_rad.to_degrees()) / n;
            pitch_averaged += b.map_or(0.0, |b| b.pitch_rad.to_degrees()) / n;
            f_tick.add(body.specific_force_body_m_s2);
            // The MPU's ±2 g range clips what is beyond it.
            if body
                .specific_force_body_m_s2
                .iter()
                .any(|f| f.abs() > 2.0 * g)
            {
                clipped += 1;
            }
            grav_tick.add(to_body(body.attitude_wxyz, [0.0, 0.0, g]));
            let truth = plant.ground_truth().expect("truth");
            max_dev = max_dev.max((truth.pitch_rad - samples[k].truth.pitch_rad).abs());
        }
    }
    println!(
        "replay: largest pitch difference from the loop's run {:.2e} rad",
        max_dev
    );
    show("gravity alone in body axes, every 1 ms", grav_all.get());
    show("gravity alone in body axes, at the ticks", grav_tick.get());
    show("plant's specific force, every 1 ms", f_all.get());
    show("plant's specific force, at the ticks", f_tick.get());
    println!(
        "attitude filter's mean pitch: on the samples at the ticks {pitch_at_ticks:+.2} deg, \
         on each tick's mean of every step {pitch_averaged:+.2} deg"
    );
    println!("samples at the ticks beyond the MPU's ±2 g: {clipped}");
    println!("by 1 ms step within the tick (the loop samples after the last): filtered | raw");
    for (i, (f, raw)) in by_step.iter().enumerate() {
        let (f, raw) = (f.get(), raw.get());
        println!(
            "  {:2}  ({:+7.3}, {:+7.3}, {:+7.3}) | ({:+8.3}, {:+8.3}, {:+8.3})",
            i + 1,
            f[0],
            f[1],
            f[2],
            raw[0],
            raw[1],
            raw[2]
        );
    }
    Ok(())
}
