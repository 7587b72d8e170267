use stoch_protocol::Gait;
use stoch_robot::config::RobotConfig;
use stoch_robot::core::servo::PwmTiming;
use stoch_robot::core::{ControlConfig, Controller};

fn error_of(text: &str) -> String {
    match RobotConfig::from_toml(text) {
        Ok(_) => panic!("accepted a bad file:\n{text}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn an_empty_file_gives_the_design_defaults() {
    let config = RobotConfig::from_toml("").expect("empty is valid");
    assert_eq!(config, RobotConfig::default());
    let g = &config.control.gains;
    assert_eq!(
        (
            g.coupling_k_per_s,
            g.omega_gain_per_s,
            g.offset_gain_per_s,
            g.foot_filter_gain_per_s,
            g.turn_gain_per_s
        ),
        (2.0, 1.25, 1.25, 10.0, 3.0)
    );
    assert_eq!(config.rate_hz, 50.0);
}

#[test]
fn the_defaults_survive_a_round_trip_through_toml() {
    let text = toml::to_string(&RobotConfig::default()).expect("serialises");
    assert_eq!(
        RobotConfig::from_toml(&text).expect("parses"),
        RobotConfig::default()
    );
}

#[test]
fn an_out_of_range_value_names_the_key_the_value_and_the_range() {
    let message = error_of("[control.gains]\ncoupling_k_per_s = -2.0\n");
    assert!(
        message.contains("control.gains.coupling_k_per_s"),
        "{message}"
    );
    assert!(message.contains("-2"), "{message}");
    assert!(message.contains("positive"), "{message}");

    let message = error_of("rate_hz = 5000\n");
    assert!(
        message.contains("rate_hz") && message.contains("5000") && message.contains("10 to 1000"),
        "{message}"
    );

    let message = error_of("[control.servos.fr_knee]\nneutral_us = 1500\nus_per_deg = 5.5\ndirection = 2\nmin_us = 1000\nmax_us = 2000\n");
    assert!(
        message.contains("control.servos.fr_knee.direction") && message.contains("1 or -1"),
        "{message}"
    );
}

#[test]
fn a_wrong_type_or_unknown_key_is_named() {
    let message = error_of("[control.limits]\nhip_range_deg = \"wide\"\n");
    assert!(
        message.contains("control.limits.hip_range_deg"),
        "{message}"
    );
    assert!(message.contains("line 2"), "{message}");

    let message = error_of("[control.gains]\ncoupling = 2.0\n");
    assert!(
        message.contains("coupling") && message.contains("unknown field"),
        "{message}"
    );

    let message = error_of("[control.gaits.galop]\noffsets_cycles = [0, 0, 0, 0]\n");
    assert!(message.contains("galop"), "{message}");

    let message = error_of("rate_hz = \n");
    assert!(message.contains("line 1"), "{message}");
}

#[test]
fn a_partial_gait_override_keeps_that_gaits_other_defaults() {
    let config = RobotConfig::from_toml("[control.gaits.walk]\nfrequency_band_hz = [0.4, 1.2]\n")
        .expect("valid");
    let walk = config.control.gaits.get(Gait::Walk);
    assert_eq!(walk.frequency_band_hz, [0.4, 1.2]);
    assert_eq!(
        walk.offsets_cycles,
        [0.0, 0.5, 0.25, 0.75],
        "walk keeps its own offsets, not trot's"
    );
    let mt1 = config.control.gaits.get(Gait::ModifiedTrot1);
    assert_eq!(mt1.weights_y[0], -0.1847);
}

#[test]
fn a_path_out_of_the_legs_reach_is_refused_shared_or_per_leg() {
    let shared = "[control.gaits.trot]\nweights_y = [-2.0, 0.0, 0.0, 0.0, 0.0, 0.0]\n";
    let message = error_of(shared);
    assert!(
        message.contains("control.gaits.trot.weights_y")
            && message.contains("twice the leg length"),
        "{message}"
    );
    // A factor-ten typo in one leg's own path (bound's front legs have one by default).
    let per_leg = "[control.gaits.bound.legs.fl]\nweights_x = [0.0, 0.2, 0.0, 0.0, 0.0, 0.0]\nweights_y = [-2.1, 0.0, 0.0, 0.0, 0.0, 0.0]\n";
    let message = error_of(per_leg);
    assert!(
        message.contains("control.gaits.bound.legs.fl.weights_y")
            && message.contains("twice the leg length"),
        "{message}"
    );
}

#[test]
fn per_leg_weights_reach_the_controller() {
    let text = "[control.gaits.trot.legs.hr]\nweights_x = [0.01, 0.03, 0.0, 0.0, 0.0, 0.0]\nweights_y = [-0.19, 0.0, -0.01, 0.0, 0.0, 0.0]\n";
    let config = RobotConfig::from_toml(text).expect("valid");
    let c = Controller::new(&config.control).expect("valid");
    let trot = c.params().gaits.get(Gait::Trot);
    assert_eq!(trot.weights[3].x[0], 0.01);
    assert_eq!(trot.weights[0].x[1], 0.0638);
}

#[test]
fn calibration_moves_the_counts() {
    let nominal = PwmTiming::new(25e6, 50.0);
    let fast = PwmTiming::new(26.5e6, 50.0);
    assert_eq!(nominal.prescale, 121);
    assert_eq!(fast.prescale, 128);
    // The same 1.5 ms pulse needs a different count on a board with a fast oscillator.
    assert!((f64::from(fast.counts(1500.0)) - 1500.0 * fast.counts_per_us).abs() <= 0.5);
    let mut config = ControlConfig::default();
    config.pwm.oscillator_hz = 26.5e6;
    let c = Controller::new(&config).expect("valid");
    assert_eq!(c.params().pwm, fast);
}

#[test]
fn the_standing_pose_maps_to_neutral_pulses() {
    let c = Controller::new(&ControlConfig::default()).expect("valid");
    let stand = c.params().stand_pose;
    for (channel, servo) in c.params().servos.iter().enumerate() {
        let joint = if channel % 2 == 0 {
            stand.hip_rad
        } else {
            stand.knee_rad
        };
        assert!((servo.pulse_us(joint) - 1500.0).abs() < 1e-9);
    }
    assert_eq!(c.params().pwm.counts(1500.0), 307);
}

#[test]
fn the_printed_default_configuration_is_the_default() {
    let parsed = RobotConfig::from_toml(stoch_robot::config::DEFAULT_CONFIG_TOML)
        .expect("the shipped default parses");
    assert_eq!(parsed, RobotConfig::default());
    assert!(
        stoch_robot::config::DEFAULT_CONFIG_TOML
            .lines()
            .filter(|l| l.starts_with('#'))
            .count()
            > 20,
        "it is commented"
    );
}

#[test]
fn robot_sections_are_validated_with_their_keys() {
    let message = error_of("robot_id = \"Stoch!\"\n");
    assert!(message.contains("robot_id"), "{message}");
    let message = error_of("[safety]\nstand_after_s = -1\n");
    assert!(
        message.contains("safety.stand_after_s") && message.contains("-1"),
        "{message}"
    );
    let message = error_of("[zenoh]\nlisten = [\"carrier-pigeon\"]\n");
    assert!(
        message.contains("zenoh.listen") && message.contains("carrier-pigeon"),
        "{message}"
    );
    let message = error_of("[setpoints]\nfrequency_hz = 9\n");
    assert!(
        message.contains("setpoints.frequency_hz") && message.contains("9"),
        "{message}"
    );
    // The configuration key, not the wire key of the matching command.
    assert!(!message.contains("cmd/"), "{message}");
    let message = error_of("[setpoints]\nheight_m = 0.5\n");
    assert!(message.contains("setpoints.height_m"), "{message}");
    let message = error_of("[hardware.servo_board]\noscillator_hz = 25e6\n");
    assert!(
        message.contains("hardware.servo_board") && message.contains("oscillator_hz"),
        "{message}"
    );
}

#[test]
fn a_partial_servo_table_keeps_that_channels_other_defaults() {
    let config = RobotConfig::from_toml("[control.servos.fr_hip]\nneutral_us = 1520.0\n")
        .expect("every servo key is optional");
    let defaults = RobotConfig::default().control.servos;
    let fr_hip = &config.control.servos.fr_hip;
    assert_eq!(fr_hip.neutral_us, 1520.0);
    assert_eq!(
        fr_hip.direction, defaults.fr_hip.direction,
        "a right servo stays mirrored"
    );
    assert_eq!(fr_hip.us_per_deg, defaults.fr_hip.us_per_deg);
    assert_eq!(fr_hip.max_us, defaults.fr_hip.max_us);
    assert_eq!(config.control.servos.fl_knee, defaults.fl_knee);
    let message = error_of("[control.servos.fr_hip]\nneutral_ms = 1.5\n");
    assert!(
        message.contains("neutral_ms"),
        "an unknown key is still named: {message}"
    );
}

#[test]
fn an_endless_configuration_file_is_refused_without_reading_it_all() {
    let message = RobotConfig::load(std::path::Path::new("/dev/zero"))
        .expect_err("refused")
        .to_string();
    assert!(
        message.contains("/dev/zero") && message.contains("larger than"),
        "{message}"
    );
}

#[test]
fn the_attitude_section_is_off_by_default_and_its_errors_name_the_key() {
    let config = RobotConfig::from_toml("[control.attitude]\nenabled = true\n").expect("valid");
    assert!(config.control.attitude.enabled);
    let message = error_of("[control.attitude]\nmax_correction_m = 0.5\n");
    assert!(
        message.contains("control.attitude.max_correction_m") && message.contains("0.5"),
        "{message}"
    );
    let message = error_of("[control.attitude]\npitch_gain = -1\n");
    assert!(
        message.contains("control.attitude.pitch_gain") && message.contains("0 to 1"),
        "{message}"
    );
    let message = error_of("[control.attitude]\nroll_rate_gain_s = inf\n");
    assert!(
        message.contains("control.attitude.roll_rate_gain_s"),
        "{message}"
    );
    let message = error_of("[control.attitude]\npitch_integral_gain_per_s = 60\n");
    assert!(
        message.contains("control.attitude.pitch_integral_gain_per_s") && message.contains("60"),
        "{message}"
    );
    let message = error_of("[control.attitude]\nswing_scale = 5\n");
    assert!(
        message.contains("control.attitude.swing_scale") && message.contains("0 to 4"),
        "{message}"
    );
    let message = error_of("[control.attitude]\nkp = 3\n");
    assert!(message.contains("kp"), "{message}");
}

#[test]
fn attitude_feedback_with_open_loop_slip_tables_is_advised_against_at_start_up() {
    let defaults = RobotConfig::default();
    assert_eq!(defaults.control.advisory("control."), None, "the defaults");
    let feedback = RobotConfig::from_toml("[control.attitude]\nenabled = true\n").expect("valid");
    assert_eq!(
        feedback.control.advisory("control."),
        None,
        "the shipped trot has a table measured with the feedback"
    );
    let mut open_loop_tables_only = feedback.control.clone();
    open_loop_tables_only.odometry.attitude_slip_scale.clear();
    let advice = open_loop_tables_only
        .advisory("control.")
        .expect("the feedback with only the open-loop trot table");
    assert!(advice.contains("control.attitude.enabled"), "{advice}");
    assert!(
        advice.contains("control.odometry.attitude_slip_scale"),
        "{advice}"
    );
    assert!(advice.contains("trot"), "{advice}");
    let mut no_tables = open_loop_tables_only.clone();
    no_tables.odometry.slip_scale.clear();
    assert_eq!(no_tables.advisory("control."), None, "nothing to mislead");
}

#[test]
fn a_robots_own_slip_table_is_not_paired_with_the_shipped_feedback_table() {
    let own = "[control.attitude]\nenabled = true\n\
               [control.odometry.slip_scale.trot]\n\
               frequency_hz = [2.0]\nforward_scale = [0.7]\nbackward_scale = [0.8]\n";
    let config = RobotConfig::from_toml(own).expect("valid");
    let odometry = &config.control.odometry;
    assert!(odometry.attitude_slip_scale.is_empty(), "{odometry:?}");
    let advice = config
        .control
        .advisory("control.")
        .expect("the robot's own open-loop table with the feedback on");
    assert!(advice.contains("trot"), "{advice}");
    // Both written: both kept, nothing to advise.
    let both = format!(
        "{own}[control.odometry.attitude_slip_scale.trot]\n\
         frequency_hz = [2.0]\nforward_scale = [0.6]\nbackward_scale = [0.6]\n"
    );
    let config = RobotConfig::from_toml(&both).expect("valid");
    assert_eq!(config.control.odometry.attitude_slip_scale.len(), 1);
    assert_eq!(config.control.advisory("control."), None);
    // No open-loop tables at all: none with the feedback either, and nothing to advise.
    let none = "[control.attitude]\nenabled = true\n[control.odometry]\nslip_scale = {}\n";
    let config = RobotConfig::from_toml(none).expect("valid");
    assert!(config.control.odometry.slip_scale.is_empty());
    assert!(config.control.odometry.attitude_slip_scale.is_empty());
    assert_eq!(config.control.advisory("control."), None);
    // Only the feedback's written: the shipped open-loop ones stay.
    let feedback_only = "[control.odometry]\nattitude_slip_scale = {}\n";
    let config = RobotConfig::from_toml(feedback_only).expect("valid");
    assert_eq!(config.control.odometry.slip_scale.len(), 1);
    assert!(config.control.odometry.attitude_slip_scale.is_empty());
    // An unknown key in the section is still refused with its name.
    let error = error_of("[control.odometry]\nslip_scales = {}\n");
    assert!(error.contains("slip_scales"), "{error}");
}

#[test]
fn the_lead_limit_is_ten_degrees_by_default_zero_turns_it_off_and_bad_values_name_the_key() {
    let lead_rad = |text: &str| {
        let config = RobotConfig::from_toml(text).expect("valid");
        Controller::new(&config.control)
            .expect("valid")
            .params()
            .limits
            .max_lead_rad
    };
    assert!((lead_rad("") - 10f64.to_radians()).abs() < 1e-12);
    assert_eq!(
        lead_rad("[control.limits]\nservo_max_lead_deg = 0.0\n"),
        0.0
    );
    for bad in ["0.5", "91.0", "-1.0", "nan"] {
        let message = error_of(&format!("[control.limits]\nservo_max_lead_deg = {bad}\n"));
        assert!(
            message.contains("control.limits.servo_max_lead_deg") && message.contains("0 for off"),
            "{bad}: {message}"
        );
    }
}
