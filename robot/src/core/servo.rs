//! Joint angle → servo pulse width → PCA9685 counts (docs/control-law.md, section Servo map;
//! docs/hardware.md).
//!
//! Each servo has its own linear map (neutral pulse, direction, µs per degree) because horns
//! are mounted by hand and right-side servos are mirrored. The PCA9685's oscillator varies by
//! several percent between boards, so the count conversion uses a calibrated oscillator
//! frequency rather than the nominal 25 MHz.

/// PCA9685 counter resolution: one PWM period is 4096 counts.
pub const PCA9685_COUNTS_PER_PERIOD: f64 = 4096.0;

/// The linear map of one servo.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ServoMap {
    /// Pulse width at which the joint sits at `joint_at_neutral_rad`.
    pub neutral_us: f64,
    /// +1 or −1: whether a longer pulse turns the joint positively.
    pub direction: f64,
    pub us_per_rad: f64,
    pub joint_at_neutral_rad: f64,
    /// The servo's accepted pulse range; commands never leave it.
    pub min_us: f64,
    pub max_us: f64,
}

impl ServoMap {
    /// The pulse for a joint angle, clamped into the servo's range.
    pub fn pulse_us(&self, joint_rad: f64) -> f64 {
        let pulse = self.neutral_us
            + self.direction * self.us_per_rad * (joint_rad - self.joint_at_neutral_rad);
        if pulse.is_finite() {
            pulse.clamp(self.min_us, self.max_us)
        } else {
            self.neutral_us
        }
    }

    /// The joint angle a pulse commands (the inverse map, for telemetry and tests).
    pub fn joint_rad(&self, pulse_us: f64) -> f64 {
        self.joint_at_neutral_rad
            + (pulse_us - self.neutral_us) / (self.direction * self.us_per_rad)
    }
}

/// PWM timing derived from the calibrated oscillator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PwmTiming {
    pub prescale: u8,
    /// The frame rate the chip actually produces with that prescale, Hz.
    pub actual_frequency_hz: f64,
    pub counts_per_us: f64,
}

impl PwmTiming {
    /// The datasheet's prescale = round(osc / (4096 · f)) − 1, limited to the chip's 3..=255.
    pub fn new(oscillator_hz: f64, frequency_hz: f64) -> Self {
        let ideal = (oscillator_hz / (PCA9685_COUNTS_PER_PERIOD * frequency_hz)).round() - 1.0;
        let prescale = ideal.clamp(3.0, 255.0) as u8;
        let actual_frequency_hz =
            oscillator_hz / (PCA9685_COUNTS_PER_PERIOD * (f64::from(prescale) + 1.0));
        PwmTiming {
            prescale,
            actual_frequency_hz,
            counts_per_us: PCA9685_COUNTS_PER_PERIOD * actual_frequency_hz / 1e6,
        }
    }

    /// The OFF count (with ON at 0) that produces `pulse_us`.
    pub fn counts(&self, pulse_us: f64) -> u16 {
        (pulse_us * self.counts_per_us)
            .round()
            .clamp(0.0, PCA9685_COUNTS_PER_PERIOD - 1.0) as u16
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nominal_oscillator_gives_prescale_121() {
        let timing = PwmTiming::new(25e6, 50.0);
        assert_eq!(timing.prescale, 121);
        assert!((timing.actual_frequency_hz - 50.03).abs() < 0.01);
        assert_eq!(timing.counts(1500.0), 307);
    }

    #[test]
    fn pulse_map_round_trips_and_clamps() {
        let map = ServoMap {
            neutral_us: 1500.0,
            direction: -1.0,
            us_per_rad: 1600.0 / 270f64.to_radians(),
            joint_at_neutral_rad: -0.5857,
            min_us: 700.0,
            max_us: 2300.0,
        };
        let pulse = map.pulse_us(-0.2);
        assert!((map.joint_rad(pulse) + 0.2).abs() < 1e-12);
        assert_eq!(map.pulse_us(100.0), 700.0);
        assert_eq!(map.pulse_us(f64::NAN), 1500.0);
    }
}
