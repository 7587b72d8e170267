//! A position servo as a torque source: proportional drive, back-EMF damping, the torque-speed
//! line, and limp when its PWM output is off (SIMULATION.md, section Servos).

/// One servo's drive.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ServoDrive {
    pub stall_torque_n_m: f64,
    pub no_load_speed_rad_s: f64,
    /// Torque per radian of position error in the linear band: stall / proportional band.
    pub kp_n_m_per_rad: f64,
    /// The motor's back-EMF seen at the output, stall / no-load speed: the slope of the
    /// torque-speed line, so the linear drive and the saturated drive are one motor.
    pub kd_n_m_s_per_rad: f64,
    /// Gearbox drag when unpowered.
    pub limp_damping_n_m_s_per_rad: f64,
}

/// What the servo does this step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ServoOutput {
    pub torque_n_m: f64,
    /// The drive hit the torque-speed line (it would have given more).
    pub saturated: bool,
}

impl ServoDrive {
    pub fn new(
        stall_torque_n_m: f64,
        no_load_speed_deg_s: f64,
        proportional_band_deg: f64,
        limp_damping_n_m_s_per_rad: f64,
    ) -> Self {
        let no_load_speed_rad_s = no_load_speed_deg_s.to_radians();
        ServoDrive {
            stall_torque_n_m,
            no_load_speed_rad_s,
            kp_n_m_per_rad: stall_torque_n_m / proportional_band_deg.to_radians(),
            kd_n_m_s_per_rad: stall_torque_n_m / no_load_speed_rad_s,
            limp_damping_n_m_s_per_rad,
        }
    }

    /// Torque on the joint at angle `angle_rad` moving at `speed_rad_s`, towards `target_rad`
    /// (`None`: the output is off, the servo is limp).
    ///
    /// The limits are a DC motor's at full voltage: driving with the motion, at most
    /// `stall · (1 − ω/ω₀)`, which is 0 at the no-load speed; braking against it, at most stall.
    pub fn output(&self, target_rad: Option<f64>, angle_rad: f64, speed_rad_s: f64) -> ServoOutput {
        let Some(target) = target_rad else {
            return ServoOutput {
                torque_n_m: -self.limp_damping_n_m_s_per_rad * speed_rad_s,
                saturated: false,
            };
        };
        let wanted =
            self.kp_n_m_per_rad * (target - angle_rad) - self.kd_n_m_s_per_rad * speed_rad_s;
        let ratio = speed_rad_s / self.no_load_speed_rad_s;
        let upper = self.stall_torque_n_m * (1.0 - ratio).min(1.0);
        let lower = -self.stall_torque_n_m * (1.0 + ratio).min(1.0);
        let torque = wanted.max(lower).min(upper);
        ServoOutput {
            torque_n_m: if torque.is_finite() { torque } else { 0.0 },
            saturated: wanted > upper || wanted < lower,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hip() -> ServoDrive {
        ServoDrive::new(2.84, 461.0, 4.0, 0.02)
    }

    #[test]
    fn the_torque_speed_line_bounds_the_drive() {
        let servo = hip();
        let w0 = servo.no_load_speed_rad_s;
        let stalled = servo.output(Some(1.0), 0.0, 0.0);
        assert_eq!(stalled.torque_n_m, 2.84);
        assert!(stalled.saturated);
        let half = servo.output(Some(1.0), 0.0, 0.5 * w0);
        assert!((half.torque_n_m - 1.42).abs() < 1e-12);
        assert!(servo.output(Some(1.0), 0.0, w0).torque_n_m.abs() < 1e-12);
        // Braking against the motion is bounded by stall.
        assert_eq!(servo.output(Some(-1.0), 0.0, 0.5 * w0).torque_n_m, -2.84);
    }

    #[test]
    fn linear_band_and_limp() {
        let servo = hip();
        let small = servo.output(Some(0.01), 0.0, 0.0);
        assert!((small.torque_n_m - servo.kp_n_m_per_rad * 0.01).abs() < 1e-12);
        assert!(!small.saturated);
        let limp = servo.output(None, 0.3, 2.0);
        assert!((limp.torque_n_m + 0.04).abs() < 1e-12);
    }
}
