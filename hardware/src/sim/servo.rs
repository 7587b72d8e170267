//! A hobby servo and the joint it drives: pulse width to target angle, first-order lag, a hard
//! slew limit (461°/s by default) and a hard mechanical range.

use crate::config::{SimServoConfig, SwitchSide};

/// Pulses outside this window are not servo pulses (a real servo ignores them): it goes limp.
const VALID_PULSE_US: core::ops::RangeInclusive<f64> = 500.0..=2500.0;

/// One servo's state.
#[derive(Clone, Debug)]
pub struct ServoModel {
    config: SimServoConfig,
    angle_rad: f64,
    velocity_rad_s: f64,
    stuck_at_rad: Option<f64>,
}

impl ServoModel {
    pub fn new(config: SimServoConfig, initial_rad: f64) -> Self {
        let mut servo = ServoModel {
            config,
            angle_rad: 0.0,
            velocity_rad_s: 0.0,
            stuck_at_rad: None,
        };
        servo.angle_rad = servo.within_range(initial_rad);
        servo
    }

    /// Clamps to the mechanical range (without `f64::clamp`, which panics on a reversed range
    /// from an unvalidated config).
    fn within_range(&self, angle_rad: f64) -> f64 {
        angle_rad.max(self.config.min_rad).min(self.config.max_rad)
    }

    pub fn angle_rad(&self) -> f64 {
        self.angle_rad
    }

    pub fn velocity_rad_s(&self) -> f64 {
        self.velocity_rad_s
    }

    pub fn max_speed_rad_s(&self) -> f64 {
        self.config.max_speed_deg_s.to_radians()
    }

    /// Moves the joint at once (test set-up); ignored while stuck.
    pub fn set_angle_rad(&mut self, angle_rad: f64) {
        if self.stuck_at_rad.is_none() {
            self.angle_rad = self.within_range(angle_rad);
            self.velocity_rad_s = 0.0;
        }
    }

    /// Jams the joint at `angle_rad` (`None` frees it).
    pub fn set_stuck(&mut self, angle_rad: Option<f64>) {
        self.stuck_at_rad = angle_rad;
        if let Some(angle) = angle_rad {
            self.angle_rad = angle;
            self.velocity_rad_s = 0.0;
        }
    }

    /// The joint angle this pulse commands, or `None` if the servo ignores it.
    pub fn target_for_pulse_us(&self, pulse_us: f64) -> Option<f64> {
        target_for_pulse_us(&self.config, pulse_us)
    }

    /// Advances by `dt_s` under `pulse_us` (`None`: limp, the joint holds where it is).
    pub fn step(&mut self, dt_s: f64, pulse_us: Option<f64>) {
        let target = pulse_us.and_then(|p| self.target_for_pulse_us(p));
        self.step_toward(dt_s, target);
    }

    /// Advances by `dt_s` towards a decoded target (`None`: limp, the joint holds where it is).
    pub fn step_toward(&mut self, dt_s: f64, target_rad: Option<f64>) {
        let (Some(target), None) = (target_rad, self.stuck_at_rad) else {
            self.velocity_rad_s = 0.0;
            return;
        };
        let lag = 1.0 - (-dt_s / self.config.time_constant_s).exp();
        let max_step = self.max_speed_rad_s() * dt_s;
        let step = ((target - self.angle_rad) * lag)
            .max(-max_step)
            .min(max_step);
        self.angle_rad = self.within_range(self.angle_rad + step);
        self.velocity_rad_s = if dt_s > 0.0 { step / dt_s } else { 0.0 };
    }

    /// Whether this joint's limit switch is closed.
    pub fn switch_pressed(&self) -> bool {
        switch_pressed_at(&self.config, self.angle_rad)
    }
}

/// The joint angle a pulse commands a servo of `config` to (clamped to its mechanical range), or
/// `None` if the servo ignores the pulse. Shared by every plant: it is the servo's electronics.
pub fn target_for_pulse_us(config: &SimServoConfig, pulse_us: f64) -> Option<f64> {
    if !VALID_PULSE_US.contains(&pulse_us) {
        return None;
    }
    let servo_deg = (pulse_us - config.neutral_us) / config.us_per_deg;
    let angle = config.offset_rad + config.direction.sign() * servo_deg.to_radians();
    Some(angle.max(config.min_rad).min(config.max_rad))
}

/// Whether the limit switch of a joint of `config` is closed at `angle_rad`.
pub fn switch_pressed_at(config: &SimServoConfig, angle_rad: f64) -> bool {
    match config.switch_side {
        SwitchSide::Above => angle_rad >= config.switch_rad,
        SwitchSide::Below => angle_rad <= config.switch_rad,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reaches_the_commanded_angle_without_exceeding_the_slew_limit() {
        let config = SimServoConfig::hip();
        let mut servo = ServoModel::new(config.clone(), config.offset_rad);
        let pulse = 1500.0 + 40.0 * config.us_per_deg; // +40°
        let target = servo.target_for_pulse_us(pulse).expect("valid pulse");
        let dt = 0.001;
        let mut previous = servo.angle_rad();
        for _ in 0..500 {
            servo.step(dt, Some(pulse));
            let speed = (servo.angle_rad() - previous).abs() / dt;
            assert!(speed <= servo.max_speed_rad_s() + 1e-9, "{speed} rad/s");
            previous = servo.angle_rad();
        }
        assert!((servo.angle_rad() - target).abs() < 1e-4);
        // 40° at 461°/s takes at least 87 ms: after 50 ms it cannot be there yet.
        let mut servo = ServoModel::new(config.clone(), config.offset_rad);
        (0..50).for_each(|_| servo.step(dt, Some(pulse)));
        assert!(servo.angle_rad() - config.offset_rad <= 461f64.to_radians() * 0.05 + 1e-9);
    }

    #[test]
    fn limp_and_stuck_servos_hold_and_range_is_enforced() {
        let config = SimServoConfig::knee();
        let mut servo = ServoModel::new(config.clone(), 0.1);
        servo.step(0.02, None);
        assert_eq!(servo.angle_rad(), 0.1);
        servo.step(0.02, Some(100.0));
        assert_eq!(servo.angle_rad(), 0.1, "not a servo pulse");
        servo.set_stuck(Some(0.3));
        servo.step(0.02, Some(1500.0));
        assert_eq!(servo.angle_rad(), 0.3);
        servo.set_stuck(None);
        (0..1000).for_each(|_| servo.step(0.001, Some(2500.0)));
        assert!((servo.angle_rad() - config.max_rad).abs() < 1e-9);
        assert!(
            servo.switch_pressed(),
            "the knee switch sits near the top stop"
        );
    }
}
