//! The `calibrate` command's driver: open the hardware, run the procedure with progress on
//! stderr, write the result.

use super::{calibrate, calibration_toml, update_config_file, Progress};
use crate::config::RobotConfig;
use crate::core::Controller;
use crate::launch::open_configured_hardware;
use crate::runtime::clock::{Clock, ManualClock, MonotonicClock};
use std::path::{Path, PathBuf};
use stoch_hardware::HardwareKind;
use stoch_protocol::Joint;

fn show(progress: Progress) {
    let line = |joint: usize, what: String| {
        eprintln!("[{}/8] {:<8} {what}", joint + 1, Joint::label_of(joint))
    };
    match progress {
        Progress::Standing => {
            eprintln!("moving every joint to the standing pose (keep the robot lifted)")
        }
        Progress::Approaching { joint, speed_deg_s } => line(
            joint,
            format!("approaching its limit switch at {speed_deg_s}°/s"),
        ),
        Progress::BackingOff { joint } => line(joint, "switch closed; backing off".into()),
        Progress::Found { joint, offset_rad } => {
            line(joint, format!("encoder offset {offset_rad:+.4} rad"))
        }
        Progress::Returning { joint } => line(joint, "returning to the standing pose".into()),
    }
}

/// Runs the procedure; on the simulated bus the clock is simulated too, so it finishes at once.
pub fn run(
    config: &RobotConfig,
    kind: HardwareKind,
    out: Option<&Path>,
    update: Option<&PathBuf>,
) -> anyhow::Result<()> {
    config.validate().map_err(|e| anyhow::anyhow!("{e}"))?;
    let controller =
        Controller::new(&config.control).map_err(|e| anyhow::anyhow!("configuration: {e}"))?;
    let mut hardware = open_configured_hardware(config, kind)?;
    let mut real_clock = MonotonicClock;
    let mut sim_clock = ManualClock::new(0);
    let clock: &mut dyn Clock = if kind == HardwareKind::Sim {
        &mut sim_clock
    } else {
        &mut real_clock
    };
    let directions = config.hardware.encoders.direction.map(i8::from);
    let result = calibrate(
        hardware.as_mut(),
        clock,
        controller.params(),
        &directions,
        &config.calibration,
        config.rate_hz,
        &mut show,
    );
    // Whatever happened, leave the servos limp.
    if let Err(e) = hardware.relax() {
        tracing::warn!("relaxing the servos after calibration failed: {e}");
    }
    let result = result?;
    let text = calibration_toml(&result, &directions);
    match out {
        Some(path) => {
            std::fs::write(path, &text)
                .map_err(|e| anyhow::anyhow!("cannot write {}: {e}", path.display()))?;
            eprintln!("wrote the calibration to {}", path.display());
        }
        None => print!("{text}"),
    }
    if let Some(path) = update {
        update_config_file(path, &result)?;
        eprintln!("updated hardware.encoders.offset_rad in {}", path.display());
    }
    Ok(())
}
