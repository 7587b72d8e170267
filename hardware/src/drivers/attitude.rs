//! Roll, pitch and yaw from accel, gyro and (optionally) magnetometer, with the `ahrs` crate's
//! Madgwick filter.
//!
//! The filter's quaternion rotates body vectors into the world frame (x magnetic north, y west,
//! z up), so its Euler angles are the body's attitude directly. Madgwick converges slowly from the
//! identity (β = 0.1 rad/s takes seconds to swing 90°), so the first sample, and the first after the
//! IMU came back, sets the attitude directly from gravity and the magnetic field.

use ahrs::{Ahrs, Madgwick};
use nalgebra::{UnitQuaternion, Vector3};

/// Roll, pitch and yaw in radians (rotations about x, then y, then z, applied in that order).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Attitude {
    pub roll_rad: f64,
    pub pitch_rad: f64,
    pub yaw_rad: f64,
}

/// The fusion filter.
pub struct AttitudeFilter {
    madgwick: Madgwick<f64>,
    initialised: bool,
}

impl AttitudeFilter {
    /// A filter with gain `beta` (rad/s); `beta` = 0 integrates the gyro only.
    pub fn new(beta: f64) -> Self {
        AttitudeFilter {
            madgwick: Madgwick::new(0.02, beta),
            initialised: false,
        }
    }

    /// Forget the attitude: the next update starts again from gravity and the field.
    pub fn reset(&mut self) {
        self.initialised = false;
    }

    /// Advances the filter by `dt_s`. Returns `None` when the sample cannot give an attitude
    /// (zero acceleration, as in free fall or a dead sensor); the previous attitude is kept.
    pub fn update(
        &mut self,
        dt_s: f64,
        gyro_rad_s: [f64; 3],
        accel_mps2: [f64; 3],
        mag_ut: Option<[f64; 3]>,
    ) -> Option<Attitude> {
        let accel = Vector3::from(accel_mps2);
        let mag = mag_ut.map(Vector3::from);
        if !self.initialised {
            *self.madgwick.quat_mut() = initial_attitude(&accel, mag.as_ref())?;
            self.initialised = true;
            return Some(self.attitude());
        }
        if dt_s.is_finite() && dt_s > 0.0 {
            *self.madgwick.sample_period_mut() = dt_s;
        }
        let gyro = Vector3::from(gyro_rad_s);
        let result = match mag {
            Some(mag) => self.madgwick.update(&gyro, &accel, &mag).map(|_| ()),
            None => self.madgwick.update_imu(&gyro, &accel).map(|_| ()),
        };
        result.ok().map(|()| self.attitude())
    }

    /// The current attitude estimate.
    pub fn attitude(&self) -> Attitude {
        let (roll_rad, pitch_rad, yaw_rad) = self.madgwick.quat().euler_angles();
        Attitude {
            roll_rad,
            pitch_rad,
            yaw_rad,
        }
    }
}

/// Tilt from gravity, heading from the tilt-compensated field (yaw 0 without a field).
fn initial_attitude(
    accel: &Vector3<f64>,
    mag: Option<&Vector3<f64>>,
) -> Option<UnitQuaternion<f64>> {
    if accel.norm() < 1e-6 || !accel.iter().all(|a| a.is_finite()) {
        return None;
    }
    let roll = accel.y.atan2(accel.z);
    let pitch = (-accel.x).atan2(accel.y.hypot(accel.z));
    let tilt = UnitQuaternion::from_euler_angles(roll, pitch, 0.0);
    let yaw = match mag {
        Some(mag) if mag.norm() > 1e-6 => {
            let level = tilt * mag;
            (-level.y).atan2(level.x)
        }
        _ => 0.0,
    };
    Some(UnitQuaternion::from_euler_angles(roll, pitch, yaw))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn body_vectors(attitude: UnitQuaternion<f64>) -> ([f64; 3], [f64; 3]) {
        let gravity = attitude.inverse_transform_vector(&Vector3::new(0.0, 0.0, 9.81));
        let field = attitude.inverse_transform_vector(&Vector3::new(20.0, 0.0, -40.0));
        (gravity.into(), field.into())
    }

    #[test]
    fn first_sample_gives_the_attitude_directly() {
        let truth = UnitQuaternion::from_euler_angles(0.2, -0.1, 0.7);
        let (accel, mag) = body_vectors(truth);
        let mut filter = AttitudeFilter::new(0.1);
        let attitude = filter
            .update(0.02, [0.0; 3], accel, Some(mag))
            .expect("valid sample");
        assert!((attitude.roll_rad - 0.2).abs() < 1e-9, "{attitude:?}");
        assert!((attitude.pitch_rad + 0.1).abs() < 1e-9, "{attitude:?}");
        assert!((attitude.yaw_rad - 0.7).abs() < 1e-9, "{attitude:?}");
    }

    #[test]
    fn filter_tracks_a_tilt_change_and_rejects_zero_gravity() {
        let mut filter = AttitudeFilter::new(0.1);
        let (level, mag) = body_vectors(UnitQuaternion::identity());
        filter.update(0.02, [0.0; 3], level, Some(mag));
        let (tilted, mag) = body_vectors(UnitQuaternion::from_euler_angles(0.3, 0.0, 0.0));
        let mut last = Attitude::default();
        for _ in 0..1000 {
            last = filter
                .update(0.02, [0.0; 3], tilted, Some(mag))
                .unwrap_or(last);
        }
        // Madgwick's normalised step leaves a limit cycle of about 2·β·dt around the truth.
        assert!((last.roll_rad - 0.3).abs() < 0.01, "{last:?}");
        assert!(filter.update(0.02, [0.0; 3], [0.0; 3], None).is_none());
    }
}
