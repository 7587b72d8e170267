//! The robot's shape for viewers (the Foxglove bridge, the recorder's 3D channels and the URDF
//! export): the frame tree, and the transform of every link from the joint angles.
//!
//! It is built from the same configuration the controller and the physics plant use (link
//! lengths from `[control.geometry]`, the trunk box and hip positions from
//! `[hardware.sim.physics]`), so the picture cannot disagree with the kinematics: composing the
//! transforms of one leg gives exactly the controller's forward kinematics,
//! `x = l1 sin q_h + l2 sin q_s`, `z = −l1 cos q_h − l2 cos q_s` (docs/control-law.md).
//!
//! Frames (ROS conventions, x forward, y left, z up):
//! - `world`: the floor, x forward at start.
//! - `trunk`: origin midway between the four hip axes, the trunk box centred `com_below_hip_m`
//!   below it.
//! - `<leg>_hip`: on the leg's hip axis, parallel to `trunk` (a fixed transform).
//! - `<leg>_thigh`: turned by the hip angle `q_h` about −y (a positive angle swings the foot
//!   forward); the thigh lies along its −z.
//! - `<leg>_shank`: at the knee, `thigh_m` down the thigh, turned by the knee flexion
//!   `q_s − q_h` (the knee servo drives the shank's absolute angle `q_s` through the
//!   parallelogram, so relative to the thigh the shank turns by the difference).
//! - `<leg>_foot`: `shank_m` down the shank: the point the controller's IK places.

use crate::body::{Leg, LEG_COUNT};

/// A rotation as a unit quaternion (x, y, z, w), the order Foxglove and ROS use.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Quaternion {
    pub x: f64,
    pub y: f64,
    pub z: f64,
    pub w: f64,
}

impl Quaternion {
    pub const IDENTITY: Quaternion = Quaternion {
        x: 0.0,
        y: 0.0,
        z: 0.0,
        w: 1.0,
    };

    /// A turn of `angle_rad` about −y: the joint axis of every hip and knee.
    pub fn about_joint_axis(angle_rad: f64) -> Quaternion {
        let (s, c) = (0.5 * angle_rad).sin_cos();
        Quaternion {
            x: 0.0,
            y: -s,
            z: 0.0,
            w: c,
        }
    }

    /// From roll, pitch and yaw applied as yaw about z, then pitch about y, then roll about x
    /// (Z-Y-X, the convention of `telemetry/imu` and `telemetry/body`).
    pub fn from_roll_pitch_yaw(roll_rad: f64, pitch_rad: f64, yaw_rad: f64) -> Quaternion {
        let (sr, cr) = (0.5 * roll_rad).sin_cos();
        let (sp, cp) = (0.5 * pitch_rad).sin_cos();
        let (sy, cy) = (0.5 * yaw_rad).sin_cos();
        Quaternion {
            x: sr * cp * cy - cr * sp * sy,
            y: cr * sp * cy + sr * cp * sy,
            z: cr * cp * sy - sr * sp * cy,
            w: cr * cp * cy + sr * sp * sy,
        }
    }

    /// Rotates a vector.
    pub fn rotate(self, v: [f64; 3]) -> [f64; 3] {
        let u = [self.x, self.y, self.z];
        let t = scale(cross(u, v), 2.0);
        add(add(v, scale(t, self.w)), cross(u, t))
    }
}

impl std::ops::Mul for Quaternion {
    type Output = Quaternion;

    /// `self * other`: `other` applied first.
    fn mul(self, o: Quaternion) -> Quaternion {
        Quaternion {
            x: self.w * o.x + self.x * o.w + self.y * o.z - self.z * o.y,
            y: self.w * o.y - self.x * o.z + self.y * o.w + self.z * o.x,
            z: self.w * o.z + self.x * o.y - self.y * o.x + self.z * o.w,
            w: self.w * o.w - self.x * o.x - self.y * o.y - self.z * o.z,
        }
    }
}

/// A rigid transform: the child frame's origin and orientation in its parent frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform {
    pub translation_m: [f64; 3],
    pub rotation: Quaternion,
}

impl Transform {
    pub const IDENTITY: Transform = Transform {
        translation_m: [0.0; 3],
        rotation: Quaternion::IDENTITY,
    };

    /// `parent→self` composed with `self→child`: `parent→child`.
    pub fn then(self, child: Transform) -> Transform {
        Transform {
            translation_m: self.apply(child.translation_m),
            rotation: self.rotation * child.rotation,
        }
    }

    /// A point given in the child frame, in the parent frame.
    pub fn apply(self, point_m: [f64; 3]) -> [f64; 3] {
        add(self.rotation.rotate(point_m), self.translation_m)
    }
}

/// The links of one leg, in chain order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Link {
    Hip,
    Thigh,
    Shank,
    Foot,
}

impl Link {
    pub const ALL: [Link; 4] = [Link::Hip, Link::Thigh, Link::Shank, Link::Foot];

    /// The frame name, e.g. `"fl_thigh"`.
    pub const fn frame(self, leg: Leg) -> &'static str {
        const NAMES: [[&str; 4]; LEG_COUNT] = [
            ["fl_hip", "fl_thigh", "fl_shank", "fl_foot"],
            ["fr_hip", "fr_thigh", "fr_shank", "fr_foot"],
            ["hl_hip", "hl_thigh", "hl_shank", "hl_foot"],
            ["hr_hip", "hr_thigh", "hr_shank", "hr_foot"],
        ];
        NAMES[leg.index()][self as usize]
    }
}

/// The robot's shape: what a viewer needs to draw it and place every link.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RobotModel {
    /// Trunk box: length, width, height, m.
    pub trunk_size_m: [f64; 3],
    /// Hip axes: front to hind, and left to right, m.
    pub hip_spacing_m: [f64; 2],
    /// The trunk box's centre (the centre of mass) below the hip axes, m.
    pub com_below_hip_m: f64,
    /// Hip to knee, m.
    pub thigh_m: f64,
    /// Knee to foot point, m.
    pub shank_m: f64,
    /// The ball foot's radius; its lowest point is the foot point when the shank is vertical.
    pub foot_radius_m: f64,
    /// The hip height the robot stands at by default, m.
    pub nominal_height_m: f64,
}

/// The four transforms of one leg, each from the previous link's frame (the first from `trunk`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LegChain {
    pub links: [(Link, Transform); 4],
}

impl LegChain {
    /// `trunk→<leg>_foot`.
    pub fn trunk_to_foot(&self) -> Transform {
        self.links
            .iter()
            .fold(Transform::IDENTITY, |acc, (_, t)| acc.then(*t))
    }
}

impl RobotModel {
    /// The hip axis of `leg` in the trunk frame, m.
    pub fn hip_offset_m(&self, leg: Leg) -> [f64; 3] {
        let [dx, dy] = self.hip_spacing_m;
        let x = if matches!(leg, Leg::Fl | Leg::Fr) {
            0.5
        } else {
            -0.5
        } * dx;
        let y = if leg.is_left() { 0.5 } else { -0.5 } * dy;
        [x, y, 0.0]
    }

    /// The transforms of one leg from its hip angle and the shank's absolute angle (the
    /// controller's `q_h` and `q_s`, as in `telemetry/joints`).
    pub fn leg_chain(&self, leg: Leg, hip_rad: f64, knee_rad: f64) -> LegChain {
        LegChain {
            links: [
                (
                    Link::Hip,
                    Transform {
                        translation_m: self.hip_offset_m(leg),
                        rotation: Quaternion::IDENTITY,
                    },
                ),
                (
                    Link::Thigh,
                    Transform {
                        translation_m: [0.0; 3],
                        rotation: Quaternion::about_joint_axis(hip_rad),
                    },
                ),
                (
                    Link::Shank,
                    Transform {
                        translation_m: [0.0, 0.0, -self.thigh_m],
                        rotation: Quaternion::about_joint_axis(knee_rad - hip_rad),
                    },
                ),
                (
                    Link::Foot,
                    Transform {
                        translation_m: [0.0, 0.0, -self.shank_m],
                        rotation: Quaternion::IDENTITY,
                    },
                ),
            ],
        }
    }

    /// A point of the leg's sagittal plane (the controller's foot frame: origin on the hip axis,
    /// x forward, y up) in the trunk frame.
    pub fn sagittal_in_trunk_m(&self, leg: Leg, x_m: f64, y_m: f64) -> [f64; 3] {
        add(self.hip_offset_m(leg), [x_m, 0.0, y_m])
    }
}

fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

fn scale(a: [f64; 3], k: f64) -> [f64; 3] {
    [a[0] * k, a[1] * k, a[2] * k]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn model() -> RobotModel {
        RobotModel {
            trunk_size_m: [0.4, 0.2, 0.08],
            hip_spacing_m: [0.25, 0.24],
            com_below_hip_m: 0.035,
            thigh_m: 0.12,
            shank_m: 0.12,
            foot_radius_m: 0.01,
            nominal_height_m: 0.2,
        }
    }

    fn close(a: [f64; 3], b: [f64; 3]) -> bool {
        (0..3).all(|i| (a[i] - b[i]).abs() < 1e-12)
    }

    #[test]
    fn chain_composes_to_the_planar_forward_kinematics() {
        let m = model();
        for (hip, knee) in [(0.0, 0.0), (-0.5857, 0.5857), (0.3, 1.2), (-1.0, -0.2)] {
            for leg in Leg::ALL {
                let foot = m.leg_chain(leg, hip, knee).trunk_to_foot().translation_m;
                let x = m.thigh_m * f64::sin(hip) + m.shank_m * f64::sin(knee);
                let y = -m.thigh_m * f64::cos(hip) - m.shank_m * f64::cos(knee);
                assert!(close(foot, m.sagittal_in_trunk_m(leg, x, y)), "{leg:?}");
            }
        }
    }

    #[test]
    fn roll_pitch_yaw_turns_as_z_y_x() {
        let q = Quaternion::from_roll_pitch_yaw(0.0, 0.0, std::f64::consts::FRAC_PI_2);
        assert!(close(q.rotate([1.0, 0.0, 0.0]), [0.0, 1.0, 0.0]));
        // Pitch positive turns the nose (x) down under ZYX about +y.
        let q = Quaternion::from_roll_pitch_yaw(0.0, 0.3, 0.0);
        assert!(close(
            q.rotate([1.0, 0.0, 0.0]),
            [0.3f64.cos(), 0.0, -0.3f64.sin()]
        ));
        let (r, p, y) = (0.1, -0.2, 0.7);
        let composed = Quaternion::from_roll_pitch_yaw(0.0, 0.0, y)
            * Quaternion::from_roll_pitch_yaw(0.0, p, 0.0)
            * Quaternion::from_roll_pitch_yaw(r, 0.0, 0.0);
        let v = [0.3, -0.4, 0.5];
        assert!(close(
            composed.rotate(v),
            Quaternion::from_roll_pitch_yaw(r, p, y).rotate(v)
        ));
    }

    #[test]
    fn frame_names_follow_the_leg_order() {
        for leg in Leg::ALL {
            for link in Link::ALL {
                assert!(link.frame(leg).starts_with(leg.name()));
            }
        }
        assert_eq!(Link::Shank.frame(Leg::Hr), "hr_shank");
    }
}
