//! The odometry on the physics plant, through the real loop ([`SimRun`]): what the robot
//! publishes on `telemetry/odometry` against the plant's ground truth, which the estimate
//! never sees (it reads only the encoders and the IMU through the simulated bus).

use stoch_protocol::angle::wrap_to_pi;
use stoch_protocol::{Gait, Setpoints};
use stoch_robot::config::RobotConfig;
use stoch_robot::sim_report::odometry_run::truth_distance_m;
use stoch_robot::sim_report::{SimRun, TickSample};

/// The estimate's error over a stretch of walking, in the truth's frame at its start.
#[derive(Debug)]
struct Drift {
    /// Path length of the trunk (ground truth) in the odometry's 5 cm chords, m.
    distance_m: f64,
    /// |truth displacement − estimated displacement|, m.
    position_error_m: f64,
    /// Heading change, ground truth, rad (unwrapped).
    truth_yaw_rad: f64,
    /// Estimated minus true heading change, rad.
    yaw_error_rad: f64,
    /// The largest position error along the way, m.
    max_position_error_m: f64,
    /// |estimated displacement| / |true displacement|.
    scale: f64,
    /// Angle from the true displacement to the estimated one, rad.
    direction_error_rad: f64,
    /// Mean forward speed, estimated and true, m/s.
    speed_m_s: [f64; 2],
}

impl Drift {
    fn of(samples: &[TickSample]) -> Drift {
        let (first, last) = (samples[0], samples[samples.len() - 1]);
        let unwrap = |yaw: fn(&TickSample) -> f64| -> f64 {
            samples
                .windows(2)
                .map(|w| wrap_to_pi(yaw(&w[1]) - yaw(&w[0])))
                .sum()
        };
        let truth_yaw_rad = unwrap(|s| s.truth.yaw_rad);
        let odo_yaw_rad = unwrap(|s| s.record.odometry.yaw_rad);
        let distance_m = truth_distance_m(samples);
        // Both displacements in the truth's frame at the start of the stretch.
        let truth = [
            last.truth.position_m[0] - first.truth.position_m[0],
            last.truth.position_m[1] - first.truth.position_m[1],
        ];
        let (a, b) = (first.record.odometry, last.record.odometry);
        let d = [
            b.position_m[0] - a.position_m[0],
            b.position_m[1] - a.position_m[1],
        ];
        let (sin, cos) = wrap_to_pi(first.truth.yaw_rad - a.yaw_rad).sin_cos();
        let odo = [d[0] * cos - d[1] * sin, d[0] * sin + d[1] * cos];
        let seconds = last.time_s - first.time_s;
        let max_position_error_m = samples
            .iter()
            .map(|s| {
                let o = s.record.odometry.position_m;
                let d = [o[0] - a.position_m[0], o[1] - a.position_m[1]];
                let odo = [d[0] * cos - d[1] * sin, d[0] * sin + d[1] * cos];
                let t = s.truth.position_m;
                let truth = [
                    t[0] - first.truth.position_m[0],
                    t[1] - first.truth.position_m[1],
                ];
                (truth[0] - odo[0]).hypot(truth[1] - odo[1])
            })
            .fold(0.0, f64::max);
        Drift {
            distance_m,
            position_error_m: (truth[0] - odo[0]).hypot(truth[1] - odo[1]),
            truth_yaw_rad,
            yaw_error_rad: odo_yaw_rad - truth_yaw_rad,
            max_position_error_m,
            scale: odo[0].hypot(odo[1]) / truth[0].hypot(truth[1]),
            direction_error_rad: wrap_to_pi(odo[1].atan2(odo[0]) - truth[1].atan2(truth[0])),
            speed_m_s: [
                (b.distance_m - a.distance_m) / seconds,
                distance_m / seconds,
            ],
        }
    }

    fn percent_of_distance(&self) -> f64 {
        100.0 * self.position_error_m / self.distance_m
    }

    fn summary(&self) -> String {
        format!(
            "position error {:.3} m = {:.1} % of {:.2} m (at most {:.3} m; scale {:.2}, direction \
             {:+.3} rad), \
             yaw error {:+.3} rad of {:+.3} rad, mean speed estimated {:.3} true {:.3} m/s",
            self.position_error_m,
            self.percent_of_distance(),
            self.distance_m,
            self.max_position_error_m,
            self.scale,
            self.direction_error_rad,
            self.yaw_error_rad,
            self.truth_yaw_rad,
            self.speed_m_s[0],
            self.speed_m_s[1],
        )
    }
}

/// Walks a trot on the physics plant with `turn`, settles 1 s, then returns `seconds` of ticks.
fn trot(turn: f64, seconds: f64) -> Vec<TickSample> {
    let mut sim = SimRun::new(&RobotConfig::default()).expect("the physics robot starts");
    sim.setpoints(Setpoints {
        gait: Gait::Trot,
        frequency_hz: 2.0,
        amplitude: 1.0,
        turn,
        ..Setpoints::default()
    });
    assert!(sim.start_walking(), "walk mode reached");
    assert!(sim.run_for(1.0, |_| {}));
    let mut samples = Vec::new();
    assert!(sim.run_for(seconds, |s| samples.push(*s)));
    samples
}

/// The heading (gyro), the direction of travel (leg kinematics) and, with the slip scale of
/// `[control.odometry]`, the distance follow the truth. Without the scale the no-slip estimate
/// over-read 1.5 times (SIMULATION.md, section Odometry); the bounds allow a short run's start.
#[test]
fn odometry_follows_the_ground_truth_of_a_straight_and_a_turning_trot() {
    let straight = Drift::of(&trot(0.0, 3.0));
    eprintln!("straight: {}", straight.summary());
    assert!(
        straight.distance_m > 0.5,
        "the trot hardly moved: {straight:?}"
    );
    assert!(straight.direction_error_rad.abs() < 0.1, "{straight:?}");
    assert!(straight.yaw_error_rad.abs() < 0.05, "{straight:?}");
    assert!((0.9..1.1).contains(&straight.scale), "{straight:?}");

    let left = Drift::of(&trot(1.0, 3.0));
    eprintln!("full left: {}", left.summary());
    assert!(
        left.truth_yaw_rad > 1.2,
        "full left hardly turned: {left:?}"
    );
    assert!(left.yaw_error_rad.abs() < 0.15, "{left:?}");
    assert!(left.direction_error_rad.abs() < 0.5, "{left:?}");
    assert!((0.8..1.2).contains(&left.scale), "{left:?}");
}

/// The drift over longer runs, printed: `cargo test --release -p stoch-robot --test robot
/// odometry_drift -- --ignored --nocapture`.
#[test]
#[ignore = "20 s of simulated trot per run; run it by name"]
fn odometry_drift_over_twenty_seconds() {
    for turn in [0.0, 0.5, 1.0, -1.0] {
        let drift = Drift::of(&trot(turn, 20.0));
        eprintln!("turn {turn:+.1}: {}", drift.summary());
        assert!(drift.yaw_error_rad.abs() < 0.3, "turn {turn}: {drift:?}");
    }
}
