//! The simulated IMU's specific force against known answers: gravity in the trunk's own axes when
//! it stands still pitched, and, while trotting, a mean over every 1 ms step that points along the
//! mean "up" (the trunk's mean acceleration is zero over a steady walk).

use super::*;
use stoch_hardware::sim::Plant;
use stoch_physics::PhysicsPlant;

/// Gravity's reaction (what an accelerometer reads at rest) in body axes, for ZYX roll and pitch:
/// `g·(−sin θ, sin φ cos θ, cos φ cos θ)`.
fn at_rest_m_s2(g: f64, roll_rad: f64, pitch_rad: f64) -> [f64; 3] {
    [
        -g * pitch_rad.sin(),
        g * roll_rad.sin() * pitch_rad.cos(),
        g * roll_rad.cos() * pitch_rad.cos(),
    ]
}

/// Pitch (positive nose down) that a body-frame specific force reads, as the attitude filter's
/// first sample takes it.
fn tilt_pitch_rad(f: [f64; 3]) -> f64 {
    (-f[0]).atan2(f[1].hypot(f[2]))
}

fn mean(sum: [f64; 3], n: usize) -> [f64; 3] {
    sum.map(|s| s / n.max(1) as f64)
}

fn add(sum: &mut [f64; 3], v: [f64; 3]) {
    for (s, x) in sum.iter_mut().zip(v) {
        *s += x;
    }
}

#[test]
fn a_pitched_trunk_at_rest_reads_gravity_in_its_own_axes() {
    let config = RobotConfig::default();
    let legs = stoch_robot::launch::leg_lengths(&config);
    let mut plant = PhysicsPlant::new(&config.hardware.sim, legs);
    // Hind legs bent further than the front ones: the rear sits lower, the trunk nose up.
    let stand = config.hardware.sim.initial_joint_rad;
    let targets: [Option<f64>; 8] = core::array::from_fn(|j| {
        let hind = j >= 4;
        Some(if hind { stand[j] * 1.6 } else { stand[j] })
    });
    let g = config.hardware.sim.imu.gravity_mps2;
    let (mut sum, mut n) = ([0.0; 3], 0);
    let mut truth = GroundTruthAngles::default();
    for step in 0..3000 {
        plant.step(0.001, &targets);
        if step >= 2500 {
            let body = plant.body().expect("the physics plant has a body");
            let t = plant
                .ground_truth()
                .expect("the physics plant has a ground truth");
            add(&mut sum, body.specific_force_body_m_s2);
            truth.add(t.roll_rad, t.pitch_rad);
            n += 1;
        }
    }
    let measured = mean(sum, n);
    let (roll, pitch) = truth.mean(n);
    let expected = at_rest_m_s2(g, roll, pitch);
    eprintln!(
        "at rest: pitch {:.2} deg, roll {:.2} deg; specific force {measured:.4?}, expected \
         {expected:.4?}",
        pitch.to_degrees(),
        roll.to_degrees()
    );
    // Large enough that a transposed rotation or a wrong sign (−x for +x) would fail.
    assert!(
        pitch < -3f64.to_radians(),
        "the trunk is not nose up: {pitch} rad"
    );
    for axis in 0..3 {
        assert!(
            (measured[axis] - expected[axis]).abs() < 0.02,
            "axis {axis}: {} m/s² against {} m/s²",
            measured[axis],
            expected[axis]
        );
    }
}

#[derive(Default)]
struct GroundTruthAngles {
    roll_rad: f64,
    pitch_rad: f64,
}

impl GroundTruthAngles {
    fn add(&mut self, roll_rad: f64, pitch_rad: f64) {
        self.roll_rad += roll_rad;
        self.pitch_rad += pitch_rad;
    }
    fn mean(&self, n: usize) -> (f64, f64) {
        let n = n.max(1) as f64;
        (self.roll_rad / n, self.pitch_rad / n)
    }
}

#[test]
fn a_trots_specific_force_averaged_every_step_points_along_the_mean_up() {
    let config = RobotConfig::default();
    let mut sim = run();
    sim.setpoints(Setpoints {
        gait: Gait::Trot,
        frequency_hz: 2.0,
        amplitude: 1.0,
        ..Setpoints::default()
    });
    // Every tick's servo targets from the first, to replay them on a second plant where every
    // 1 ms step can be read (the loop reads the IMU once per 20 ms tick, as the mean of the
    // MPU FIFO's samples since the last read).
    let mut ticks: Vec<TickSample> = Vec::new();
    sim.mode(Mode::Walk);
    while sim.robot_mode() != RobotMode::Walk {
        assert!(ticks.len() < 500, "walk mode reached");
        ticks.push(sim.tick().expect("the loop runs"));
    }
    let start = ticks.len() + 100;
    assert!(sim.run_for(6.0, |s| ticks.push(*s)));

    let legs = stoch_robot::launch::leg_lengths(&config);
    let mut plant = PhysicsPlant::new(&config.hardware.sim, legs);
    let g = config.hardware.sim.imu.gravity_mps2;
    let (mut every_step, mut gravity, mut at_ticks, mut n) = ([0.0; 3], [0.0; 3], [0.0; 3], 0);
    for (k, tick) in ticks.iter().enumerate() {
        for _ in 0..20 {
            plant.step(0.001, &tick.commanded_rad);
            if k >= start {
                let body = plant.body().expect("the physics plant has a body");
                let t = plant
                    .ground_truth()
                    .expect("the physics plant has a ground truth");
                add(&mut every_step, body.specific_force_body_m_s2);
                add(&mut gravity, at_rest_m_s2(g, t.roll_rad, t.pitch_rad));
                n += 1;
            }
        }
        // The replay is the loop's run, bit for bit.
        assert_eq!(
            plant.ground_truth().map(|t| t.pitch_rad),
            Some(tick.truth.pitch_rad)
        );
        if k >= start {
            let body = plant.body().expect("the physics plant has a body");
            add(&mut at_ticks, body.specific_force_body_m_s2);
        }
    }
    // The trot is still speeding up a little: the window's mean acceleration (world frame; the
    // trunk walks straight, so its yaw is near zero) is added to gravity's reaction.
    let window_s = n as f64 * 0.001;
    let (first, last) = (ticks[start - 1].truth, ticks[ticks.len() - 1].truth);
    let mean_accel: [f64; 3] =
        core::array::from_fn(|i| (last.velocity_m_s[i] - first.velocity_m_s[i]) / window_s);
    let mut expected = mean(gravity, n);
    add(&mut expected, mean_accel);
    let (every_step, gravity) = (mean(every_step, n), expected);
    let at_ticks = mean(at_ticks, ticks.len() - start);
    eprintln!(
        "trot 2 Hz: mean specific force every 1 ms {every_step:.3?} (tilt {:.2} deg), gravity \
         and the mean acceleration {gravity:.3?} ({:.2} deg), at the loop's samples {at_ticks:.3?} ({:.2} deg)",
        tilt_pitch_rad(every_step).to_degrees(),
        tilt_pitch_rad(gravity).to_degrees(),
        tilt_pitch_rad(at_ticks).to_degrees()
    );
    let error_rad = tilt_pitch_rad(every_step) - tilt_pitch_rad(gravity);
    assert!(
        error_rad.abs() < 0.5f64.to_radians(),
        "the step-averaged specific force tilts {error_rad} rad from gravity's"
    );
    for axis in 0..3 {
        assert!(
            (every_step[axis] - gravity[axis]).abs() < 0.1,
            "axis {axis}: {every_step:?} against {gravity:?}"
        );
    }
}
