//! Joint-space ramps for stand and sit: every joint moves linearly and all arrive together,
//! so no joint ever moves faster than the ramp speed.

use crate::core::{LegJoints, LEG_COUNT};

/// A whole-body pose, FL, FR, HL, HR.
pub type Pose = [LegJoints; LEG_COUNT];

#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PoseRamp {
    from: Pose,
    to: Pose,
    duration_s: f64,
    elapsed_s: f64,
}

fn largest_move_rad(from: &Pose, to: &Pose) -> f64 {
    from.iter()
        .zip(to)
        .map(|(a, b)| {
            (a.hip_rad - b.hip_rad)
                .abs()
                .max((a.knee_rad - b.knee_rad).abs())
        })
        .fold(0.0, f64::max)
}

fn lerp(a: f64, b: f64, s: f64) -> f64 {
    a + (b - a) * s
}

impl PoseRamp {
    /// A ramp from `from` to `to` whose fastest joint moves at `speed_rad_s`.
    pub fn new(from: Pose, to: Pose, speed_rad_s: f64) -> Self {
        PoseRamp {
            from,
            to,
            duration_s: largest_move_rad(&from, &to) / speed_rad_s.max(1e-6),
            elapsed_s: 0.0,
        }
    }

    pub fn target(&self) -> &Pose {
        &self.to
    }

    pub fn is_done(&self) -> bool {
        self.elapsed_s >= self.duration_s
    }

    /// The pose after `dt_s` more of the ramp.
    pub fn step(&mut self, dt_s: f64) -> Pose {
        self.elapsed_s += dt_s.max(0.0);
        self.pose()
    }

    /// The current pose.
    pub fn pose(&self) -> Pose {
        if self.is_done() {
            return self.to;
        }
        let s = self.elapsed_s / self.duration_s;
        std::array::from_fn(|leg| {
            let (a, b) = (self.from[leg], self.to[leg]);
            LegJoints::new(
                lerp(a.hip_rad, b.hip_rad, s),
                lerp(a.knee_rad, b.knee_rad, s),
            )
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn all_joints_arrive_together_at_the_ramp_speed() {
        let from = [LegJoints::new(0.0, 0.0); 4];
        let to = [LegJoints::new(-1.0, 0.5); 4];
        let mut ramp = PoseRamp::new(from, to, 2.0);
        let mid = ramp.step(0.25);
        assert!((mid[0].hip_rad + 0.5).abs() < 1e-12 && (mid[0].knee_rad - 0.25).abs() < 1e-12);
        assert!(!ramp.is_done());
        assert_eq!(ramp.step(0.3), to);
        assert!(ramp.is_done());
    }
}
