//! Joint limits and the servo speed limit, applied to every commanded joint
//! (docs/control-law.md, section Joint limits; docs/safety.md).
//!
//! Order matters: the IK target is clamped into the joint box, a box-clamped target that would
//! cross onto the other IK branch is folded back onto the branch boundary, and then each joint
//! moves from its previous command by at most the servo speed × dt. Both the box clamp and the
//! per-joint rate clamp are monotone maps, so a previous command and a target that are both on
//! the knee-back branch and in the box give a result that is too.
//!
//! The lead limit ([`JointLimits::hold_to_lead`]; 10° by default, 0 turns it off) is applied
//! by the loop, which has the encoders: it keeps each command within a bound of its joint's
//! measured angle, and the full pipeline runs again on the result.

use super::geometry::LegJoints;

/// A closed interval of joint angle, radians.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointRange {
    pub min_rad: f64,
    pub max_rad: f64,
}

impl JointRange {
    /// `centre ± half_width`.
    pub fn about(centre_rad: f64, half_width_rad: f64) -> Self {
        JointRange {
            min_rad: centre_rad - half_width_rad,
            max_rad: centre_rad + half_width_rad,
        }
    }

    pub fn contains(&self, angle_rad: f64) -> bool {
        angle_rad >= self.min_rad && angle_rad <= self.max_rad
    }

    pub fn clamp(&self, angle_rad: f64) -> f64 {
        angle_rad.clamp(self.min_rad, self.max_rad)
    }
}

/// The safety envelope of one leg.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointLimits {
    pub hip: JointRange,
    pub knee: JointRange,
    pub max_speed_rad_s: f64,
    /// How far a command may lead its joint's measured angle; 0 is off. A servo asked to make
    /// up more than one tick of travel runs at full voltage through the whole tick, and a joint
    /// that a landing has back-driven then overshoots the no-load speed (SIMULATION.md, Joint
    /// speeds).
    pub max_lead_rad: f64,
}

/// A limited command and which limits acted.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LimitedJoints {
    pub joints: LegJoints,
    /// The target was outside the joint box (or across the branch) and was clamped.
    pub joint_limited: bool,
    /// A joint would have moved faster than the servo limit and was slowed.
    pub rate_limited: bool,
}

impl JointLimits {
    /// Clamps `target` into the box on the knee-back branch, without a speed limit.
    pub fn clamp_to_box(&self, target: LegJoints) -> (LegJoints, bool) {
        let mut joints = LegJoints::new(
            self.hip.clamp(target.hip_rad),
            self.knee.clamp(target.knee_rad),
        );
        if joints.knee_rad < joints.hip_rad {
            // Fold onto Φ = 0 at the nearest common angle both joints may take.
            let lo = self.hip.min_rad.max(self.knee.min_rad);
            let hi = self.hip.max_rad.min(self.knee.max_rad);
            let common = (0.5 * (joints.hip_rad + joints.knee_rad)).clamp(lo, hi);
            joints = LegJoints::new(common, common);
        }
        let limited = joints != target;
        (joints, limited)
    }

    /// [`JointLimits::apply`], then, given the `measured` angles, the lead limit, with the
    /// pipeline run again on what it held back, so that the box, the branch and the servo speed
    /// hold on the result whatever was measured. Held back counts as rate limited.
    pub fn apply_with_lead(
        &self,
        target: LegJoints,
        previous: LegJoints,
        measured: Option<LegJoints>,
        dt_s: f64,
    ) -> LimitedJoints {
        let out = self.apply(target, previous, dt_s);
        let Some(measured) = measured else {
            return out;
        };
        let held = self.hold_to_lead(out.joints, previous, measured);
        if held == out.joints {
            return out;
        }
        let again = self.apply(held, previous, dt_s);
        LimitedJoints {
            joints: again.joints,
            joint_limited: out.joint_limited || again.joint_limited,
            rate_limited: true,
        }
    }

    /// This tick's command `joints` (after `previous`), each joint held within
    /// [`JointLimits::max_lead_rad`] of `measured` as far as slowing it can: the hold never moves
    /// a command back past `previous` nor on past `joints`. An encoder that reads far from where
    /// its joint was sent (a wrong offset or direction, a slipped magnet) then stops that joint's
    /// command instead of chasing it: a window that followed the reading would carry the command
    /// away by the error every tick, and the servo with it, to the end of the joint's range.
    /// Off (`joints` as they are) when the limit is 0.
    pub fn hold_to_lead(
        &self,
        joints: LegJoints,
        previous: LegJoints,
        measured: LegJoints,
    ) -> LegJoints {
        if self.max_lead_rad <= 0.0 {
            return joints;
        }
        let lead = self.max_lead_rad;
        let hold = |c: f64, p: f64, m: f64| c.clamp(m - lead, m + lead).clamp(c.min(p), c.max(p));
        LegJoints::new(
            hold(joints.hip_rad, previous.hip_rad, measured.hip_rad),
            hold(joints.knee_rad, previous.knee_rad, measured.knee_rad),
        )
    }

    /// The full limit pipeline: box, branch, then speed relative to `previous` over `dt_s`.
    pub fn apply(&self, target: LegJoints, previous: LegJoints, dt_s: f64) -> LimitedJoints {
        let (boxed, joint_limited) = self.clamp_to_box(target);
        let max_step_rad = self.max_speed_rad_s * dt_s.max(0.0);
        let (hip_rad, hip_slowed) = step_towards(previous.hip_rad, boxed.hip_rad, max_step_rad);
        let (knee_rad, knee_slowed) = step_towards(previous.knee_rad, boxed.knee_rad, max_step_rad);
        LimitedJoints {
            joints: LegJoints::new(hip_rad, knee_rad),
            joint_limited,
            rate_limited: hip_slowed || knee_slowed,
        }
    }
}

/// Moves from `from` towards `to` by at most `max_step`; reports whether it was cut short.
fn step_towards(from: f64, to: f64, max_step: f64) -> (f64, bool) {
    let step = to - from;
    if step.abs() <= max_step {
        (to, false)
    } else {
        (from + max_step.copysign(step), true)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn limits() -> JointLimits {
        JointLimits {
            hip: JointRange::about(-0.5857, 45f64.to_radians()),
            knee: JointRange::about(0.5857, 70f64.to_radians()),
            max_speed_rad_s: 461f64.to_radians(),
            max_lead_rad: 0.0,
        }
    }

    #[test]
    fn the_lead_limit_holds_each_joint_near_its_measured_angle_and_is_off_at_zero() {
        let measured = LegJoints::new(-0.5, 0.5);
        let previous = LegJoints::new(-0.45, 0.45);
        let far = LegJoints::new(0.0, 0.4);
        assert_eq!(limits().hold_to_lead(far, previous, measured), far);
        let lead = JointLimits {
            max_lead_rad: 0.1,
            ..limits()
        };
        let held = lead.hold_to_lead(far, previous, measured);
        assert!((held.hip_rad - (-0.4)).abs() < 1e-12);
        assert!(
            (held.knee_rad - 0.4).abs() < 1e-12,
            "within the lead: unchanged"
        );
    }

    #[test]
    fn the_lead_limit_stops_a_joint_whose_encoder_reads_far_off_rather_than_chasing_it() {
        let lead = JointLimits {
            max_lead_rad: 0.1,
            ..limits()
        };
        // The encoder reads 0.3 rad above where the joint was sent; the command goes down.
        let previous = LegJoints::new(-0.5, 0.5);
        let next = LegJoints::new(-0.55, 0.45);
        let reading = LegJoints::new(-0.2, 0.8);
        let held = lead.hold_to_lead(next, previous, reading);
        assert_eq!(
            held, previous,
            "held where it was, not carried up by the reading"
        );
        // Going up towards the reading, it is not held back at all.
        let up = LegJoints::new(-0.45, 0.55);
        assert_eq!(lead.hold_to_lead(up, previous, reading), up);
    }

    #[test]
    fn box_clamp_never_crosses_the_branch() {
        let (joints, limited) = limits().clamp_to_box(LegJoints::new(1.0, -1.0));
        assert!(limited);
        assert!(joints.flexion_rad() >= 0.0);
        assert!(limits().hip.contains(joints.hip_rad) && limits().knee.contains(joints.knee_rad));
    }

    #[test]
    fn speed_is_capped_per_joint() {
        let out = limits().apply(LegJoints::new(0.0, 0.6), LegJoints::new(-0.5, 0.5), 0.02);
        assert!(out.rate_limited);
        assert!((out.joints.hip_rad - (-0.5 + 461f64.to_radians() * 0.02)).abs() < 1e-12);
        assert!((out.joints.knee_rad - 0.6).abs() < 1e-12);
    }
}
