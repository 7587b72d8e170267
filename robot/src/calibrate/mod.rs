//! `stoch-robot calibrate`: finds each encoder's offset by homing its joint on its limit switch.
//!
//! With the robot lifted, every joint first goes to the standing pose; then, one joint at a
//! time, it approaches its switch quickly, backs off, approaches again slowly, and records the
//! raw encoder angle at the moment the switch closes. The switch's joint angle is known from
//! the leg's drawings, so `offset = encoder − direction · joint`. The joint then returns to the
//! standing pose. The same code runs on the simulated bus, where it recovers the simulated
//! encoders' mounting offsets.

pub mod command;
mod procedure;
mod settings;
mod write;

pub use procedure::{calibrate, CalibrationError, CalibrationResult, Progress};
pub use settings::CalibrationSettings;
pub use write::update_config_file;

/// The `[hardware.encoders]` section with the offsets found, as TOML to merge into the config.
pub fn calibration_toml(result: &CalibrationResult, directions: &[i8; 8]) -> String {
    let list = |values: Vec<String>| values.join(", ");
    let offsets = list(
        result
            .offset_rad
            .iter()
            .map(|v| format!("{v:.6}"))
            .collect(),
    );
    let dirs = list(directions.iter().map(|d| d.to_string()).collect());
    let mut text =
        String::from("# Encoder offsets found by `stoch-robot calibrate` at the limit switches.\n");
    text.push_str("# Joints: ");
    text.push_str(&stoch_protocol::Joint::ALL.map(|j| j.label()).join(", "));
    text.push_str(&format!(
        "\n[hardware.encoders]\noffset_rad = [{offsets}]\ndirection = [{dirs}]\n"
    ));
    text
}
