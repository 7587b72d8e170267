//! The homing procedure, generic over the hardware and the clock.

use super::settings::CalibrationSettings;
use crate::core::geometry::wrap_to_pi;
use crate::core::params::ControlParams;
use crate::runtime::clock::Clock;
use stoch_hardware::drivers::encoders::counts_to_rad;
use stoch_hardware::{HwError, RobotHardware, SensorReadings, JOINT_COUNT};
use stoch_protocol::Joint;

/// What the procedure is doing, for progress display.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Progress {
    Standing,
    Approaching { joint: usize, speed_deg_s: f64 },
    BackingOff { joint: usize },
    Found { joint: usize, offset_rad: f64 },
    Returning { joint: usize },
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CalibrationResult {
    /// The encoder offsets to configure, `hardware.encoders.offset_rad`.
    pub offset_rad: [f64; JOINT_COUNT],
    /// The raw encoder angle at each switch.
    pub switch_raw_rad: [f64; JOINT_COUNT],
}

#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum CalibrationError {
    #[error("joint {joint} ({}): its limit switch did not close within {travelled_deg:.1}° of travel; check the switch wiring and `calibration.switch_joint_deg[{joint}]`", Joint::label_of(*joint))]
    SwitchNotFound { joint: usize, travelled_deg: f64 },
    #[error("joint {joint} ({}): the encoder gave no valid reading at the switch; check the encoder chain", Joint::label_of(*joint))]
    EncoderInvalid { joint: usize },
    #[error("the servo board failed: {0}")]
    Hardware(#[from] HwError),
}

struct Session<'a> {
    hw: &'a mut dyn RobotHardware,
    clock: &'a mut dyn Clock,
    params: &'a ControlParams,
    period_ns: u64,
    deadline_ns: u64,
    commanded: [f64; JOINT_COUNT],
    readings: SensorReadings,
}

impl Session<'_> {
    fn dt_s(&self) -> f64 {
        self.period_ns as f64 * 1e-9
    }

    /// One tick: command, let the world move, read back.
    fn tick(&mut self) -> Result<(), CalibrationError> {
        self.clock.sleep_until_ns(self.deadline_ns);
        self.deadline_ns += self.period_ns;
        let p = self.params;
        let counts: [u16; JOINT_COUNT] =
            std::array::from_fn(|j| p.servo_counts(j, self.commanded[j]));
        self.hw.write_servo_counts(&counts)?;
        self.hw.advance_simulation(self.dt_s());
        self.hw.read_sensors(self.dt_s(), &mut self.readings);
        Ok(())
    }

    fn pressed(&self, joint: usize) -> bool {
        let limit = self.readings.limits[joint];
        limit.valid && limit.pressed
    }

    /// Moves one joint towards `target_rad` at `speed_rad_s`; stops early when `until` holds.
    fn move_joint(
        &mut self,
        joint: usize,
        target_rad: f64,
        speed_rad_s: f64,
        until: impl Fn(&Self) -> bool,
    ) -> Result<bool, CalibrationError> {
        let step = speed_rad_s * self.dt_s();
        loop {
            if until(self) {
                return Ok(true);
            }
            let remaining = target_rad - self.commanded[joint];
            if remaining.abs() <= 1e-12 {
                // Let the servo catch up for a moment before giving up.
                for _ in 0..10 {
                    self.tick()?;
                    if until(self) {
                        return Ok(true);
                    }
                }
                return Ok(false);
            }
            self.commanded[joint] += remaining.clamp(-step, step);
            self.tick()?;
        }
    }

    fn move_all(
        &mut self,
        target: [f64; JOINT_COUNT],
        speed_rad_s: f64,
    ) -> Result<(), CalibrationError> {
        let step = speed_rad_s * self.dt_s();
        while self
            .commanded
            .iter()
            .zip(&target)
            .any(|(c, t)| (c - t).abs() > 1e-12)
        {
            for (c, t) in self.commanded.iter_mut().zip(&target) {
                *c += (t - *c).clamp(-step, step);
            }
            self.tick()?;
        }
        Ok(())
    }
}

/// Homes every joint on its switch and returns the encoder offsets.
pub fn calibrate(
    hw: &mut dyn RobotHardware,
    clock: &mut dyn Clock,
    params: &ControlParams,
    directions: &[i8; JOINT_COUNT],
    settings: &CalibrationSettings,
    rate_hz: f64,
    progress: &mut dyn FnMut(Progress),
) -> Result<CalibrationResult, CalibrationError> {
    let period_ns = (1e9 / rate_hz).round() as u64;
    let stand: [f64; JOINT_COUNT] = std::array::from_fn(|j| params.stand_pose.as_array()[j % 2]);
    let mut session = Session {
        hw,
        clock,
        params,
        period_ns,
        deadline_ns: 0,
        commanded: stand,
        readings: SensorReadings::default(),
    };
    session.deadline_ns = session.clock.now_ns();
    session
        .hw
        .read_sensors(session.dt_s(), &mut session.readings);
    if session.readings.joints.iter().all(|j| j.valid) {
        session.commanded = std::array::from_fn(|j| session.readings.joints[j].angle_rad);
    }
    progress(Progress::Standing);
    let approach = settings.approach_speed_deg_s.to_radians();
    session.move_all(stand, approach)?;

    let mut result = CalibrationResult {
        offset_rad: [0.0; JOINT_COUNT],
        switch_raw_rad: [0.0; JOINT_COUNT],
    };
    for joint in 0..JOINT_COUNT {
        let switch_rad = settings.switch_joint_deg[joint].to_radians();
        let toward = (switch_rad - stand[joint]).signum();
        let past_switch = switch_rad + toward * settings.overshoot_deg.to_radians();
        let back_off = settings.back_off_deg.to_radians();

        progress(Progress::Approaching {
            joint,
            speed_deg_s: settings.approach_speed_deg_s,
        });
        if !session.move_joint(joint, past_switch, approach, |s| s.pressed(joint))? {
            let travelled_deg = (past_switch - stand[joint]).abs().to_degrees();
            return Err(CalibrationError::SwitchNotFound {
                joint,
                travelled_deg,
            });
        }
        progress(Progress::BackingOff { joint });
        let retreat = session.commanded[joint] - toward * back_off;
        session.move_joint(joint, retreat, approach, |_| false)?;
        session.move_joint(joint, retreat - toward * back_off, approach, |s| {
            !s.pressed(joint)
        })?;
        progress(Progress::Approaching {
            joint,
            speed_deg_s: settings.final_speed_deg_s,
        });
        if !session.move_joint(
            joint,
            past_switch,
            settings.final_speed_deg_s.to_radians(),
            |s| s.pressed(joint),
        )? {
            return Err(CalibrationError::SwitchNotFound {
                joint,
                travelled_deg: settings.overshoot_deg + settings.back_off_deg,
            });
        }
        let reading = session.readings.joints[joint];
        if !reading.valid {
            return Err(CalibrationError::EncoderInvalid { joint });
        }
        let raw = counts_to_rad(reading.raw_counts);
        let offset_rad = wrap_to_pi(raw - f64::from(directions[joint]) * switch_rad);
        result.switch_raw_rad[joint] = raw;
        result.offset_rad[joint] = offset_rad;
        progress(Progress::Found { joint, offset_rad });
        progress(Progress::Returning { joint });
        session.move_all(stand, approach)?;
    }
    Ok(result)
}
