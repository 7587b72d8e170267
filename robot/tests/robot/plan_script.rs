use stoch_robot::core::{ControlConfig, Controller};
use stoch_robot::plan::{self, PlanOptions, PlanScript};

const EXAMPLE: &str = include_str!("../../../examples/trot-walk-turn.toml");

fn csv_of(script: &str, options: PlanOptions) -> Vec<u8> {
    let script = PlanScript::from_toml(script).expect("valid script");
    let mut controller = Controller::new(&ControlConfig::default()).expect("valid");
    let mut out = Vec::new();
    plan::write_csv(&mut controller, &script, options, &mut out).expect("writes");
    out
}

fn script_error(text: &str) -> String {
    PlanScript::from_toml(text)
        .expect_err("rejected")
        .to_string()
}

const DEFAULT: PlanOptions = PlanOptions {
    seconds: None,
    rate_hz: 50.0,
};

#[test]
fn the_same_script_gives_identical_csv_bytes() {
    let a = csv_of(EXAMPLE, DEFAULT);
    let b = csv_of(EXAMPLE, DEFAULT);
    assert_eq!(a, b);
    assert!(a.len() > 100_000);
}

#[test]
fn the_csv_has_the_documented_columns_and_one_row_per_tick() {
    let text = String::from_utf8(csv_of(
        "[[step]]\nat_s = 0.0\ngait = \"walk\"\nfrequency_hz = 1.0\n",
        DEFAULT,
    ))
    .expect("utf-8");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    for column in ["t_s", "tick", "gait", "omega_rad_s"] {
        assert!(header.contains(&column), "missing {column}");
    }
    for leg in ["fl", "fr", "hl", "hr"] {
        for field in [
            "phase_rad",
            "offset_rad",
            "xd_m",
            "yd_m",
            "x_m",
            "y_m",
            "hip_rad",
            "knee_rad",
            "hip_us",
            "knee_us",
            "reach_clamped",
            "speed_scaled",
        ] {
            let column = format!("{leg}_{field}");
            assert!(header.contains(&column.as_str()), "missing {column}");
        }
    }
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(
        rows.len(),
        251,
        "5 s after the last step at 50 Hz, plus t = 0"
    );
    let col = |name: &str| header.iter().position(|c| *c == name).expect("column");
    assert_eq!(rows[0][col("t_s")], "0");
    assert_eq!(
        rows[0][col("gait")],
        "walk",
        "walking the first step's gait from t = 0"
    );
    let omega: f64 = rows[0][col("omega_rad_s")].parse().expect("number");
    assert!(
        (omega - std::f64::consts::TAU).abs() < 1e-12,
        "already at 1 Hz at t = 0"
    );
    assert_eq!(rows[50][col("t_s")], "1");
}

#[test]
fn steps_take_effect_at_their_time() {
    let script = "[[step]]\nat_s = 0\n[[step]]\nat_s = 0.5\nfrequency_hz = 1.0\n";
    let text = String::from_utf8(csv_of(
        script,
        PlanOptions {
            seconds: Some(1.0),
            rate_hz: 100.0,
        },
    ))
    .expect("utf-8");
    let rows: Vec<&str> = text.lines().skip(1).collect();
    assert_eq!(rows.len(), 101);
    let freq = |row: &str| row.split(',').nth(3).expect("frequency").to_string();
    assert_eq!(freq(rows[49]), "2");
    assert_eq!(freq(rows[50]), "1");
}

#[test]
fn a_bad_script_names_the_step_and_the_field() {
    let message = script_error("[[step]]\nat_s = 0\n[[step]]\nat_s = 1\nfrequency_hz = 7.5\n");
    assert!(
        message.contains("step 2")
            && message.contains("frequency_hz")
            && message.contains("7.5")
            && message.contains("3"),
        "{message}"
    );

    let message = script_error("[[step]]\nat_s = 0\ngait = \"canter\"\n");
    assert!(
        message.contains("step 1") && message.contains("gait") && message.contains("canter"),
        "{message}"
    );

    let message = script_error("[[step]]\nat_s = 0\nspeed = 1\n");
    assert!(
        message.contains("step 1") && message.contains("speed"),
        "{message}"
    );

    let message = script_error("[[step]]\nat_s = 2\n[[step]]\nat_s = 1\n");
    assert!(
        message.contains("step 2") && message.contains("at_s"),
        "{message}"
    );

    let message = script_error("[[step]]\ngait = \"trot\"\n");
    assert!(
        message.contains("step 1") && message.contains("at_s"),
        "{message}"
    );

    assert!(script_error("").contains("no steps"));
    assert!(script_error("[[step]]\nat_s = 0\nheight_m = nan\n").contains("height_m"));
}
