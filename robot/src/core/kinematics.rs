//! Inverse and forward kinematics of one leg, with the corrections to the paper's IK
//! (docs/control-law.md, section IK and FK).
//!
//! The co-axial five-bar leg acts as a serial two-link chain because the knee servo drives the
//! shank's absolute angle. We always use the knee-back branch (Φ ≥ 0) and never switch branch:
//! a target outside the reachable annulus is projected radially onto it and flagged, so IK is
//! total (never NaN) on finite input.

use super::geometry::{FootPosition, LegJoints};

/// Link lengths and the reach margin that define the reachable annulus.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LegKinematics {
    pub thigh_m: f64,
    pub shank_m: f64,
    /// Distance kept from the fully stretched and fully folded singularities.
    pub reach_margin_m: f64,
}

/// The result of IK: the joints and whether the target had to be projected.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IkSolution {
    pub joints: LegJoints,
    /// The target was outside the reachable annulus (or at the hip) and was projected onto it.
    pub reach_clamped: bool,
}

impl LegKinematics {
    /// Outer radius of the reachable annulus, m.
    pub fn max_reach_m(&self) -> f64 {
        self.thigh_m + self.shank_m - self.reach_margin_m
    }

    /// Inner radius of the reachable annulus, m.
    pub fn min_reach_m(&self) -> f64 {
        (self.thigh_m - self.shank_m).abs() + self.reach_margin_m
    }

    /// Forward kinematics: x = l1 sin q_h + l2 sin q_s, y = −l1 cos q_h − l2 cos q_s.
    pub fn forward(&self, joints: LegJoints) -> FootPosition {
        FootPosition {
            x_m: self.thigh_m * libm::sin(joints.hip_rad)
                + self.shank_m * libm::sin(joints.knee_rad),
            y_m: -self.thigh_m * libm::cos(joints.hip_rad)
                - self.shank_m * libm::cos(joints.knee_rad),
        }
    }

    /// Inverse kinematics on the knee-back branch, projecting unreachable targets.
    pub fn inverse(&self, target: FootPosition) -> IkSolution {
        let (foot, reach_clamped) = self.project_onto_annulus(target);
        let (l1, l2) = (self.thigh_m, self.shank_m);
        let r_sq = foot.x_m * foot.x_m + foot.y_m * foot.y_m;
        let cos_flexion = ((r_sq - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)).clamp(-1.0, 1.0);
        let flexion = libm::acos(cos_flexion);
        let theta = libm::atan2(foot.x_m, -foot.y_m);
        let beta = libm::atan2(l2 * libm::sin(flexion), l1 + l2 * libm::cos(flexion));
        let hip_rad = theta - beta;
        IkSolution {
            joints: LegJoints {
                hip_rad,
                knee_rad: hip_rad + flexion,
            },
            reach_clamped,
        }
    }

    /// Radial projection onto the annulus. A target at (or within 1 nm of) the hip axis has no
    /// direction and goes straight down to the inner radius; a non-finite one goes straight down
    /// to mid-reach.
    pub fn project_onto_annulus(&self, target: FootPosition) -> (FootPosition, bool) {
        let (r_min, r_max) = (self.min_reach_m(), self.max_reach_m());
        if !(target.x_m.is_finite() && target.y_m.is_finite()) {
            return (FootPosition::new(0.0, -0.5 * (r_min + r_max)), true);
        }
        let r = libm::hypot(target.x_m, target.y_m);
        if r < 1e-9 {
            return (FootPosition::new(0.0, -r_min.max(1e-9)), true);
        }
        if r >= r_min && r <= r_max {
            return (target, false);
        }
        let scale = r.clamp(r_min, r_max) / r;
        (
            FootPosition::new(target.x_m * scale, target.y_m * scale),
            true,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn stoch() -> LegKinematics {
        LegKinematics {
            thigh_m: 0.12,
            shank_m: 0.12,
            reach_margin_m: 0.0,
        }
    }

    #[test]
    fn standing_pose_matches_design() {
        let ik = stoch().inverse(FootPosition::new(0.0, -0.20));
        assert!(!ik.reach_clamped);
        assert!((ik.joints.hip_rad.to_degrees() + 33.557).abs() < 0.01);
        assert!((ik.joints.knee_rad.to_degrees() - 33.557).abs() < 0.01);
        assert!((ik.joints.flexion_rad().to_degrees() - 67.11).abs() < 0.01);
    }

    #[test]
    fn non_finite_target_is_projected_not_nan() {
        let ik = stoch().inverse(FootPosition::new(f64::NAN, f64::INFINITY));
        assert!(ik.reach_clamped);
        assert!(ik.joints.hip_rad.is_finite() && ik.joints.knee_rad.is_finite());
    }
}
