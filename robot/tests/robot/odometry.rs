//! The odometry on synthetic legs with known answers: a trunk carried by a trot whose stance
//! feet stay put on the ground, so the encoders (through IK) see exactly what a rigid robot on
//! a non-slipping floor would.

use crate::common::{controller, DT_S};
use std::f64::consts::{PI, TAU};
use stoch_protocol::Gait;
use stoch_robot::core::kinematics::LegKinematics;
use stoch_robot::core::odometry::{
    ImuSample, Odometry, OdometryInput, PhaseWindow, StanceWindows, STOCH_HIP_SPACING_M,
};
use stoch_robot::core::{FootPosition, LEG_COUNT};

const SIDE_Y_M: [f64; LEG_COUNT] = [0.12, -0.12, 0.12, -0.12];
const HEIGHT_M: f64 = 0.2;
/// The synthetic trot: period, duty, and FL FR HL HR phase leads (cycles).
const PERIOD_S: f64 = 0.5;
const DUTY: f64 = 0.6;
const OFFSETS: [f64; LEG_COUNT] = [0.0, 0.5, 0.5, 0.0];

fn kinematics() -> LegKinematics {
    controller().params().kinematics
}

fn odometry() -> Odometry {
    Odometry::new(kinematics(), STOCH_HIP_SPACING_M)
}

/// A trot carrying the trunk at `speed_m_s` forward while turning at `yaw_rate_rad_s`: a stance
/// foot sweeps back at the speed its side of the trunk moves over the ground (slower on the
/// inner side), a swing foot comes forward ten times as fast (it must not count).
struct SyntheticTrot {
    speed_m_s: f64,
    yaw_rate_rad_s: f64,
}

impl SyntheticTrot {
    fn stance(&self, t_s: f64) -> [bool; LEG_COUNT] {
        std::array::from_fn(|leg| self.cycle(t_s, leg) < DUTY)
    }

    fn cycle(&self, t_s: f64, leg: usize) -> f64 {
        (t_s / PERIOD_S + OFFSETS[leg]).rem_euclid(1.0)
    }

    fn foot(&self, t_s: f64, leg: usize) -> FootPosition {
        let side_speed = self.speed_m_s - self.yaw_rate_rad_s * SIDE_Y_M[leg];
        let stance_s = DUTY * PERIOD_S;
        let half_sweep_m = 0.5 * side_speed * stance_s;
        let c = self.cycle(t_s, leg);
        let x_m = if c < DUTY {
            half_sweep_m - side_speed * c * PERIOD_S
        } else {
            -half_sweep_m + 2.0 * half_sweep_m * (c - DUTY) / (1.0 - DUTY)
        };
        let lift_m = if c < DUTY {
            0.0
        } else {
            0.03 * (PI * (c - DUTY) / (1.0 - DUTY)).sin()
        };
        FootPosition::new(x_m, -HEIGHT_M + lift_m)
    }

    fn input(&self, t_s: f64, imu: Option<ImuSample>) -> OdometryInput {
        let kin = kinematics();
        OdometryInput {
            joints: std::array::from_fn(|leg| Some(kin.inverse(self.foot(t_s, leg)).joints)),
            stance: self.stance(t_s),
            imu,
            dt_s: DT_S,
            slip_scale: 1.0,
        }
    }

    fn gyro(&self) -> Option<ImuSample> {
        Some(ImuSample {
            gyro_rad_s: [0.0, 0.0, self.yaw_rate_rad_s],
            ..ImuSample::default()
        })
    }
}

/// Sets the feet at t = 0 (a zero time step), then runs `ticks` ticks.
fn run(
    trot: &SyntheticTrot,
    ticks: usize,
    imu: impl Fn(&SyntheticTrot) -> Option<ImuSample>,
) -> Odometry {
    let mut odo = odometry();
    let mut first = trot.input(0.0, imu(trot));
    first.dt_s = 0.0;
    odo.step(&first);
    for tick in 1..=ticks {
        odo.step(&trot.input(tick as f64 * DT_S, imu(trot)));
    }
    odo
}

#[test]
fn a_trunk_carried_forward_on_planted_feet_reads_that_speed() {
    let trot = SyntheticTrot {
        speed_m_s: 0.3,
        yaw_rate_rad_s: 0.0,
    };
    let mut odo = run(&trot, 0, SyntheticTrot::gyro);
    for tick in 1..=250 {
        let e = *odo.step(&trot.input(tick as f64 * DT_S, trot.gyro()));
        assert!(e.stance.iter().any(|s| *s), "tick {tick}: no leg counted");
        assert!((e.velocity_m_s[0] - 0.3).abs() < 1e-9, "tick {tick}: {e:?}");
        assert!(e.velocity_m_s[1].abs() < 1e-9, "tick {tick}: {e:?}");
    }
    let e = odo.estimate();
    assert!((e.position_m[0] - 1.5).abs() < 1e-9, "{e:?}");
    assert!(e.position_m[1].abs() < 1e-9, "{e:?}");
    assert!((e.distance_m - 1.5).abs() < 1e-9, "{e:?}");
    assert_eq!(e.yaw_rad, 0.0);
}

#[test]
fn a_pure_yaw_rate_integrates_to_the_heading() {
    // Standing on four still feet and turned at 0.4 rad/s (held by the IMU's reading only):
    // 10 s make 4 rad, which wraps to 4 − 2π; the feet say the trunk stays where it is.
    let still = SyntheticTrot {
        speed_m_s: 0.0,
        yaw_rate_rad_s: 0.0,
    };
    let imu = Some(ImuSample {
        gyro_rad_s: [0.0, 0.0, 0.4],
        ..ImuSample::default()
    });
    let mut odo = odometry();
    for tick in 1..=500 {
        let mut input = still.input(tick as f64 * DT_S, imu);
        input.stance = [true; LEG_COUNT];
        odo.step(&input);
    }
    let e = odo.estimate();
    assert!((odo.yaw_unwrapped_rad() - 4.0).abs() < 1e-9);
    assert!((e.yaw_rad - (4.0 - TAU)).abs() < 1e-9, "{e:?}");
    assert!((e.yaw_rate_rad_s - 0.4).abs() < 1e-12);
    assert!(
        e.position_m[0].abs() < 1e-9 && e.position_m[1].abs() < 1e-9,
        "{e:?}"
    );
}

#[test]
fn a_pitched_and_rolled_trunk_is_projected_onto_the_ground() {
    // The gyro's pitch and yaw rate on a trunk rolled by φ turn into the heading rate
    // (ω_y sin φ + ω_z cos φ) / cos θ.
    let (roll, pitch) = (0.1f64, 0.2f64);
    let imu = ImuSample {
        gyro_rad_s: [
            0.0,
            0.3 * roll.sin() * pitch.cos(),
            0.3 * roll.cos() * pitch.cos(),
        ],
        roll_rad: roll,
        pitch_rad: pitch,
    };
    let mut odo = odometry();
    let planted = SyntheticTrot {
        speed_m_s: 0.0,
        yaw_rate_rad_s: 0.0,
    };
    let mut input = planted.input(0.0, Some(imu));
    input.stance = [false; LEG_COUNT];
    odo.step(&input);
    odo.step(&input);
    assert!((odo.estimate().yaw_rate_rad_s - 0.3).abs() < 1e-12);

    // Nose down by θ and moving level at u: in the body frame the feet go back at u cos θ and
    // down at u sin θ (z up); projected, that is u forward again, not u cos θ.
    let u = 0.25;
    let imu = ImuSample {
        pitch_rad: pitch,
        ..ImuSample::default()
    };
    let kin = kinematics();
    let mut odo = odometry();
    for tick in 0..=10 {
        let t = tick as f64 * DT_S;
        let foot = FootPosition::new(0.03 - u * pitch.cos() * t, -HEIGHT_M - u * pitch.sin() * t);
        let joints = kin.inverse(foot).joints;
        odo.step(&OdometryInput {
            joints: [Some(joints); LEG_COUNT],
            stance: [true; LEG_COUNT],
            imu: Some(imu),
            dt_s: DT_S,
            slip_scale: 1.0,
        });
    }
    let e = odo.estimate();
    assert!((e.velocity_m_s[0] - u).abs() < 1e-9, "{e:?}");
    assert!((e.position_m[0] - u * 10.0 * DT_S).abs() < 1e-9, "{e:?}");
}

/// Where a trunk starting at the origin heading +x is after `t_s` on a circle of radius v/ω.
fn on_circle(speed_m_s: f64, yaw_rate_rad_s: f64, t_s: f64) -> [f64; 2] {
    let r = speed_m_s / yaw_rate_rad_s;
    let a = yaw_rate_rad_s * t_s;
    [r * a.sin(), r * (1.0 - a.cos())]
}

/// Within a few millimetres: the legs have no abduction, so a planted foot cannot follow a
/// turning trunk sideways, and the estimate's lateral part (−ω p_x, the stance feet's mean x)
/// sways by ±ω × half a stride within each stance; it averages out over a stance.
#[test]
fn position_integrates_around_a_circle() {
    let trot = SyntheticTrot {
        speed_m_s: 0.2,
        yaw_rate_rad_s: 0.5,
    };
    // A quarter, a half and a whole turn (2π / 0.5 rad/s = 12.566 s).
    for (ticks, label) in [(157, "quarter"), (314, "half"), (628, "whole")] {
        let odo = run(&trot, ticks, SyntheticTrot::gyro);
        let t = ticks as f64 * DT_S;
        let want = on_circle(0.2, 0.5, t);
        let got = odo.estimate().position_m;
        let error_m = (got[0] - want[0]).hypot(got[1] - want[1]);
        assert!(
            error_m < 3e-3,
            "{label} turn: at {got:?}, expected {want:?}"
        );
        assert!((odo.yaw_unwrapped_rad() - 0.5 * t).abs() < 1e-9);
        let distance_m = odo.estimate().distance_m;
        assert!(
            (distance_m / (0.2 * t) - 1.0).abs() < 1e-3,
            "{distance_m} m"
        );
    }
}

#[test]
fn without_the_imu_the_feet_give_the_turn() {
    // The inner (left) feet sweep back slower than the outer ones: that difference over the
    // hip spacing is the yaw rate, and the circle closes as with the gyro.
    let trot = SyntheticTrot {
        speed_m_s: 0.2,
        yaw_rate_rad_s: 0.5,
    };
    let odo = run(&trot, 314, |_| None);
    let t = 314.0 * DT_S;
    assert!((odo.yaw_unwrapped_rad() - 0.5 * t).abs() < 1e-6);
    let want = on_circle(0.2, 0.5, t);
    let got = odo.estimate().position_m;
    assert!(
        (got[0] - want[0]).hypot(got[1] - want[1]) < 3e-3,
        "{got:?} {want:?}"
    );
}

#[test]
fn with_no_leg_down_the_velocity_decays_and_a_bad_encoder_is_left_out() {
    let trot = SyntheticTrot {
        speed_m_s: 0.3,
        yaw_rate_rad_s: 0.0,
    };
    let mut odo = run(&trot, 20, SyntheticTrot::gyro);
    // A flight: nothing in stance for 0.2 s (one time constant).
    for tick in 21..=30 {
        let mut input = trot.input(tick as f64 * DT_S, trot.gyro());
        input.stance = [false; LEG_COUNT];
        let e = *odo.step(&input);
        assert_eq!(e.stance, [false; LEG_COUNT]);
    }
    let v = odo.estimate().velocity_m_s[0];
    assert!((v - 0.3 * (-1.0f64).exp()).abs() < 1e-9, "{v}");

    // A non-finite gyro is left out (the feet give the rate) and never reaches the estimate.
    let mut input = trot.input(31.0 * DT_S, trot.gyro());
    input.imu = Some(ImuSample {
        gyro_rad_s: [0.0, f64::NAN, 0.0],
        ..ImuSample::default()
    });
    let e = *odo.step(&input);
    assert!(e
        .position_m
        .iter()
        .chain(&e.velocity_m_s)
        .all(|v| v.is_finite()));
    assert!(
        e.yaw_rad.is_finite() && e.yaw_rate_rad_s.is_finite(),
        "{e:?}"
    );

    // Back on the ground with FL's encoders reading garbage and marked invalid: the others
    // still give the speed, and FL is not counted.
    let mut odo = odometry();
    for tick in 0..=50 {
        let mut input = trot.input(tick as f64 * DT_S, trot.gyro());
        input.joints[0] = None;
        let e = *odo.step(&input);
        if tick > 0 && e.stance.iter().any(|s| *s) {
            assert!(!e.stance[0]);
            assert!((e.velocity_m_s[0] - 0.3).abs() < 1e-9, "tick {tick}: {e:?}");
        }
    }
}

#[test]
fn stance_is_the_back_sweep_of_each_gait_path() {
    let params = controller().params().clone();
    let windows = StanceWindows::new(&params.gaits);
    let trot = windows.window(Gait::Trot, 0);
    // The flat stance of the default trot path: the first 58 % of the cycle (gait.rs).
    let duty = trot.length_rad / TAU;
    assert!((0.55..0.62).contains(&duty), "trot duty {duty}");
    assert!(
        trot.start_rad < 0.05 * TAU,
        "trot stance starts at {}",
        trot.start_rad
    );
    // Bound's high-duty path stands longer.
    let bound = windows.window(Gait::Bound, 0).length_rad / TAU;
    assert!(bound > duty + 0.05, "bound duty {bound}");
    // At the trot's offsets, FL and HR are down together and FR and HL are up.
    let phases = [1.0, 1.0 + PI, 1.0 + PI, 1.0];
    assert_eq!(
        windows.stance(Gait::Trot, phases),
        [true, false, false, true]
    );
    let window = PhaseWindow {
        start_rad: TAU - 0.5,
        length_rad: 1.0,
    };
    assert!(window.contains(0.2) && window.contains(TAU - 0.2) && !window.contains(0.6));
}

#[test]
fn the_slip_scale_multiplies_the_leg_velocity_and_the_distance() {
    let trot = SyntheticTrot {
        speed_m_s: 0.3,
        yaw_rate_rad_s: 0.0,
    };
    let mut odo = run(&trot, 0, SyntheticTrot::gyro);
    for tick in 1..=250 {
        let mut input = trot.input(tick as f64 * DT_S, trot.gyro());
        input.slip_scale = 0.6;
        odo.step(&input);
    }
    let e = odo.estimate();
    assert!((e.velocity_m_s[0] - 0.18).abs() < 1e-9, "{e:?}");
    assert!((e.position_m[0] - 0.9).abs() < 1e-9, "{e:?}");
    assert!((e.distance_m - 0.9).abs() < 1e-9, "{e:?}");
    // A scale that is not a positive number counts as none.
    for bad in [0.0, -1.0, f64::NAN] {
        let mut odo = run(&trot, 0, SyntheticTrot::gyro);
        let mut input = trot.input(DT_S, trot.gyro());
        input.slip_scale = bad;
        let e = *odo.step(&input);
        assert!((e.velocity_m_s[0] - 0.3).abs() < 1e-9, "scale {bad}: {e:?}");
    }
}

#[test]
fn the_slip_table_interpolates_in_frequency_by_the_amplitude_sign_and_in_turn() {
    use stoch_robot::core::config::{OdometryConfig, SlipScaleConfig};
    use stoch_robot::core::slip::SlipScale;
    let config = OdometryConfig {
        slip_scale: [(
            Gait::Trot,
            SlipScaleConfig {
                source: String::new(),
                frequency_hz: vec![1.0, 2.0],
                forward_scale: vec![0.8, 0.6],
                backward_scale: vec![1.0, 0.9],
                turn: vec![0.0, 0.5, 1.0],
                turn_scale: vec![1.0, 0.8, 0.9],
            },
        )]
        .into(),
        attitude_slip_scale: Default::default(),
    };
    config.validate("control.odometry.").expect("a valid table");
    let slip = SlipScale::new(&config, false);
    let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
    assert!(close(slip.scale(Gait::Trot, 1.5, 1.0, 0.0), 0.7));
    assert!(close(slip.scale(Gait::Trot, 1.5, 0.5, 0.0), 0.7));
    assert!(close(slip.scale(Gait::Trot, 1.5, -1.0, 0.0), 0.95));
    assert!(
        close(slip.scale(Gait::Trot, 0.5, 1.0, 0.0), 0.8),
        "end value below"
    );
    assert!(
        close(slip.scale(Gait::Trot, 3.0, -1.0, 0.0), 0.9),
        "end value above"
    );
    assert!(close(slip.scale(Gait::Trot, f64::NAN, 1.0, 0.0), 0.8));
    assert!(
        close(slip.scale(Gait::Bound, 2.0, 1.0, 0.5), 1.0),
        "no table: no correction"
    );
    // Turning multiplies the frequency's scale, linear in |turn|, either way.
    assert!(close(slip.scale(Gait::Trot, 1.5, 1.0, 0.25), 0.7 * 0.9));
    assert!(close(slip.scale(Gait::Trot, 1.5, 1.0, -0.25), 0.7 * 0.9));
    assert!(close(slip.scale(Gait::Trot, 1.5, -1.0, 0.75), 0.95 * 0.85));
    assert!(close(slip.scale(Gait::Trot, 2.0, 1.0, f64::NAN), 0.6));
    // Without a turn column, turning changes nothing.
    let mut straight_only = config.clone();
    for table in straight_only.slip_scale.values_mut() {
        table.turn.clear();
        table.turn_scale.clear();
    }
    straight_only
        .validate("control.odometry.")
        .expect("valid without a turn column");
    let slip = SlipScale::new(&straight_only, false);
    assert!(close(slip.scale(Gait::Trot, 1.5, 1.0, 0.75), 0.7));
}

#[test]
fn a_bad_slip_table_is_refused_with_its_key() {
    use stoch_robot::core::config::{default_trot_slip_scale, OdometryConfig};
    let bad = |edit: fn(&mut stoch_robot::core::config::SlipScaleConfig), key: &str| {
        let mut table = default_trot_slip_scale();
        edit(&mut table);
        let config = OdometryConfig {
            slip_scale: [(Gait::Trot, table.clone())].into(),
            attitude_slip_scale: Default::default(),
        };
        let error = config
            .validate("control.odometry.")
            .expect_err("refused")
            .to_string();
        assert!(error.contains(key), "{error}");
        // The same table as the attitude feedback's is refused under its own key.
        let config = OdometryConfig {
            slip_scale: Default::default(),
            attitude_slip_scale: [(Gait::Trot, table)].into(),
        };
        let attitude_key = key.replace(".slip_scale.", ".attitude_slip_scale.");
        let error = config
            .validate("control.odometry.")
            .expect_err("refused")
            .to_string();
        assert!(error.contains(&attitude_key), "{error}");
    };
    let key = "control.odometry.slip_scale.trot.";
    bad(
        |t| t.forward_scale.push(1.0),
        &format!("{key}forward_scale"),
    );
    bad(
        |t| t.backward_scale[0] = 0.0,
        &format!("{key}backward_scale"),
    );
    bad(|t| t.frequency_hz.swap(0, 1), &format!("{key}frequency_hz"));
    bad(
        |t| t.frequency_hz[0] = f64::NAN,
        &format!("{key}frequency_hz"),
    );
    bad(
        |t| {
            t.frequency_hz.clear();
            t.forward_scale.clear();
            t.backward_scale.clear();
        },
        &format!("{key}frequency_hz"),
    );
    bad(|t| t.turn_scale.push(1.0), &format!("{key}turn_scale"));
    bad(|t| t.turn[1] = 1.5, &format!("{key}turn"));
    bad(|t| t.turn.swap(0, 1), &format!("{key}turn"));
    bad(
        |t| t.turn_scale[0] = f64::INFINITY,
        &format!("{key}turn_scale"),
    );
}

#[test]
fn with_the_attitude_feedback_on_its_own_slip_tables_replace_the_open_loop_ones() {
    use stoch_robot::core::config::{OdometryConfig, SlipScaleConfig};
    use stoch_robot::core::slip::SlipScale;
    let table = |scale: f64| SlipScaleConfig {
        source: String::new(),
        frequency_hz: vec![2.0],
        forward_scale: vec![scale],
        backward_scale: vec![scale],
        turn: vec![],
        turn_scale: vec![],
    };
    let config = OdometryConfig {
        slip_scale: [(Gait::Trot, table(0.6)), (Gait::Walk, table(0.8))].into(),
        attitude_slip_scale: [(Gait::Trot, table(0.5))].into(),
    };
    config.validate("control.odometry.").expect("valid");
    let open_loop = SlipScale::new(&config, false);
    let feedback = SlipScale::new(&config, true);
    assert_eq!(open_loop.scale(Gait::Trot, 2.0, 1.0, 0.0), 0.6);
    assert_eq!(feedback.scale(Gait::Trot, 2.0, 1.0, 0.0), 0.5);
    // A gait with no feedback table keeps its open-loop one, and is the one advised about.
    assert_eq!(feedback.scale(Gait::Walk, 2.0, 1.0, 0.0), 0.8);
    assert_eq!(config.open_loop_only_gaits(), vec![Gait::Walk]);
    // The shipped defaults carry both tables for the trot.
    let defaults = OdometryConfig::default();
    assert!(defaults.open_loop_only_gaits().is_empty());
    let shipped = SlipScale::new(&defaults, true);
    let at_2_hz = stoch_robot::core::config::default_trot_attitude_slip_scale().forward_scale[2];
    assert!((shipped.scale(Gait::Trot, 2.0, 1.0, 0.0) - at_2_hz).abs() < 1e-12);
}

/// The path's length is counted in chords, so a trunk that surges back and forth and sways
/// sideways within each stride reads the distance it made good: 3 cm of surge (its speed goes
/// backwards for part of each stride) and 1 cm of sway at 2 Hz, on 0.3 m/s over 20 s. Summing
/// each tick's speed would read 6.85 m of the 6 m; the chords read within 1 %, and a straight
/// path exactly.
#[test]
fn the_distance_counts_chords_so_the_sway_within_a_stride_does_not_add_to_it() {
    use stoch_robot::core::odometry::PathLength;
    let at = |t: f64| {
        [
            0.3 * t + 0.03 * (2.0 * TAU * t).sin(),
            0.01 * (2.0 * TAU * t + 1.0).sin(),
        ]
    };
    let (mut swaying, mut straight) = (PathLength::starting_at(at(0.0)), PathLength::default());
    let (mut sway_m, mut straight_m, mut ticks_m) = (0.0, 0.0, 0.0);
    for tick in 1..=1000 {
        let t = tick as f64 * DT_S;
        let (p, q) = (at(t), at(t - DT_S));
        ticks_m += (p[0] - q[0]).hypot(p[1] - q[1]);
        sway_m = swaying.advance(p);
        straight_m = straight.advance([0.3 * t, 0.0]);
    }
    assert!(ticks_m > 6.8, "the case tests something: {ticks_m} m");
    // It never falls, though the chord under way shortens in every surge back.
    let mut path = PathLength::default();
    let mut last_m = 0.0;
    for tick in 1..=200 {
        let now_m = path.advance(at(tick as f64 * DT_S));
        assert!(now_m >= last_m, "tick {tick}: {now_m} after {last_m}");
        last_m = now_m;
    }
    // A non-finite position is skipped, and the chords go on from where they were.
    let before_m = path.advance([f64::NAN, 0.0]);
    assert_eq!(
        (before_m, path.advance([f64::INFINITY, 1.0])),
        (last_m, last_m)
    );
    assert!(path.advance(at(200.0 * DT_S + 1.0)) > last_m);
    assert!((sway_m / 6.0 - 1.0).abs() < 0.01, "{sway_m} m");
    assert!((straight_m - 6.0).abs() < 1e-9, "{straight_m} m");
}
