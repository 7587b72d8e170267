//! Range checks for every configuration value, each naming its key.

use super::{ConfigError, ControlConfig, ServoConfig};
use stoch_protocol::setpoint::range::HEIGHT_M;
use stoch_protocol::Gait;

type Check = Result<(), ConfigError>;

pub(super) fn in_range(key: &str, value: f64, lo: f64, hi: f64, unit: &str) -> Check {
    if value.is_finite() && value >= lo && value <= hi {
        Ok(())
    } else {
        Err(ConfigError::invalid(
            key,
            value,
            &format!("a number from {lo} to {hi} {unit}"),
        ))
    }
}

fn positive(key: &str, value: f64, unit: &str) -> Check {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(ConfigError::invalid(
            key,
            value,
            &format!("a positive number of {unit}"),
        ))
    }
}

fn all_finite(key: &str, values: &[f64]) -> Check {
    match values.iter().find(|v| !v.is_finite()) {
        Some(bad) => Err(ConfigError::invalid(key, bad, "finite numbers")),
        None => Ok(()),
    }
}

pub(super) fn control(config: &ControlConfig, prefix: &str) -> Check {
    let key = |name: &str| format!("{prefix}{name}");
    let g = &config.gains;
    positive(&key("gains.coupling_k_per_s"), g.coupling_k_per_s, "1/s")?;
    positive(&key("gains.omega_gain_per_s"), g.omega_gain_per_s, "1/s")?;
    positive(&key("gains.offset_gain_per_s"), g.offset_gain_per_s, "1/s")?;
    positive(
        &key("gains.foot_filter_gain_per_s"),
        g.foot_filter_gain_per_s,
        "1/s",
    )?;
    positive(&key("gains.turn_gain_per_s"), g.turn_gain_per_s, "1/s")?;

    let geo = &config.geometry;
    in_range(&key("geometry.thigh_m"), geo.thigh_m, 0.01, 1.0, "m")?;
    in_range(&key("geometry.shank_m"), geo.shank_m, 0.01, 1.0, "m")?;
    let margin_max = 0.25 * geo.thigh_m.min(geo.shank_m);
    in_range(
        &key("geometry.reach_margin_m"),
        geo.reach_margin_m,
        0.0,
        margin_max,
        "m (a quarter of the shorter link)",
    )?;
    in_range(
        &key("geometry.nominal_height_m"),
        geo.nominal_height_m,
        *HEIGHT_M.start(),
        *HEIGHT_M.end(),
        "m",
    )?;
    in_range(
        &key("geometry.stand_foot_x_m"),
        geo.stand_foot_x_m,
        -0.1,
        0.1,
        "m",
    )?;

    let lim = &config.limits;
    in_range(
        &key("limits.hip_range_deg"),
        lim.hip_range_deg,
        1.0,
        90.0,
        "degrees",
    )?;
    in_range(
        &key("limits.knee_range_deg"),
        lim.knee_range_deg,
        1.0,
        120.0,
        "degrees",
    )?;
    in_range(
        &key("limits.servo_max_speed_deg_s"),
        lim.servo_max_speed_deg_s,
        1.0,
        2000.0,
        "degrees per second",
    )?;
    if lim.servo_max_lead_deg != 0.0 {
        in_range(
            &key("limits.servo_max_lead_deg"),
            lim.servo_max_lead_deg,
            1.0,
            90.0,
            "degrees (or 0 for off)",
        )?;
    }
    in_range(
        &key("limits.speed_headroom"),
        lim.speed_headroom,
        0.5,
        1.0,
        "(a fraction)",
    )?;

    in_range(
        &key("pwm.oscillator_hz"),
        config.pwm.oscillator_hz,
        20e6,
        30e6,
        "Hz",
    )?;
    in_range(
        &key("pwm.frequency_hz"),
        config.pwm.frequency_hz,
        40.0,
        400.0,
        "Hz",
    )?;

    for (name, servo) in stoch_protocol::Joint::ALL
        .map(|j| j.config_key())
        .iter()
        .zip(config.servos.in_channel_order())
    {
        servo_config(&key(&format!("servos.{name}")), servo)?;
    }
    for gait in Gait::ALL {
        gait_config(&key(&format!("gaits.{gait}")), config, gait)?;
    }
    config.attitude.validate(&key("attitude."))?;
    config.odometry.validate(&key("odometry."))?;
    config.velocity.validate(&key("velocity."))
}

fn servo_config(key: &str, servo: &ServoConfig) -> Check {
    let field = |name: &str| format!("{key}.{name}");
    in_range(&field("min_us"), servo.min_us, 400.0, 2600.0, "µs")?;
    in_range(
        &field("max_us"),
        servo.max_us,
        servo.min_us,
        2600.0,
        "µs (at least min_us)",
    )?;
    in_range(
        &field("neutral_us"),
        servo.neutral_us,
        servo.min_us,
        servo.max_us,
        "µs (between min_us and max_us)",
    )?;
    in_range(
        &field("us_per_deg"),
        servo.us_per_deg,
        0.5,
        50.0,
        "µs per degree",
    )?;
    if servo.direction != 1 && servo.direction != -1 {
        return Err(ConfigError::invalid(
            field("direction"),
            servo.direction,
            "1 or -1",
        ));
    }
    if let Some(angle) = servo.joint_at_neutral_deg {
        in_range(
            &field("joint_at_neutral_deg"),
            angle,
            -180.0,
            180.0,
            "degrees",
        )?;
    }
    Ok(())
}

fn gait_config(key: &str, config: &ControlConfig, gait: Gait) -> Check {
    let field = |name: &str| format!("{key}.{name}");
    let gc = config.gaits.get(gait);
    all_finite(&field("offsets_cycles"), &gc.offsets_cycles)?;
    all_finite(&field("weights_x"), &gc.weights_x)?;
    all_finite(&field("weights_y"), &gc.weights_y)?;
    let [lo, hi] = gc.frequency_band_hz;
    in_range(&field("frequency_band_hz[0]"), lo, 0.0, 3.0, "Hz")?;
    in_range(
        &field("frequency_band_hz[1]"),
        hi,
        lo,
        3.0,
        "Hz (at least the lower bound)",
    )?;
    // Every path must stay within reach of the hip: a weight typo of a factor ten is caught here.
    let reach = config.geometry.thigh_m + config.geometry.shank_m;
    within_reach(&field("weights_y"), &gc.weights_x, &gc.weights_y, reach)?;
    for (leg, paths) in stoch_protocol::Leg::ALL
        .map(stoch_protocol::Leg::name)
        .iter()
        .zip(gc.legs.in_leg_order())
    {
        if let Some(p) = paths {
            all_finite(&field(&format!("legs.{leg}.weights_x")), &p.weights_x)?;
            all_finite(&field(&format!("legs.{leg}.weights_y")), &p.weights_y)?;
            let key = field(&format!("legs.{leg}.weights_y"));
            within_reach(&key, &p.weights_x, &p.weights_y, reach)?;
        }
    }
    Ok(())
}

/// A path whose weights add up to more than twice the leg length leaves the hip's reach.
fn within_reach(key: &str, x: &[f64], y: &[f64], reach_m: f64) -> Result<(), ConfigError> {
    let extent: f64 = x.iter().chain(y).map(|w| w.abs()).sum();
    if extent > 2.0 * reach_m {
        return Err(ConfigError::invalid(
            key.to_string(),
            format!("{y:?}"),
            &format!(
                "weights whose path stays within twice the leg length ({reach_m} m) of the hip"
            ),
        ));
    }
    Ok(())
}
