//! Telemetry to Foxglove's 3D types: the frame tree (`FrameTransforms`) and the drawn robot
//! (`SceneUpdate`), the same for the live bridge and for `record`.
//!
//! Every `telemetry/joints` frame gives one `FrameTransforms`: `world→trunk` (the physics
//! plant's ground truth `telemetry/body` when the robot sends it, otherwise the IMU's attitude at
//! the commanded standing height), then each leg's chain from the measured joints
//! ([`RobotModel::leg_chain`]), and a second chain from the commanded joints (frames
//! `<leg>_thigh_cmd`, `<leg>_shank_cmd`, `<leg>_foot_cmd` under `<leg>_hip`), so a viewer sees
//! the servos' lag. Every [`SCENE_EVERY_TICKS`]-th joints frame also gives a `SceneUpdate`: the
//! trunk box, the links, the feet (green on the ground, orange in the air, grey when contacts are
//! not known: only the simulation knows them), the commanded foot, the foot target path of the
//! current gait over its last cycle, and the trunk's track on the ground (ground truth only).
//!
//! Messages are stamped on the robot's clock moved to the Unix epoch by one fixed offset (taken
//! at the first frame, and again if the robot's clock jumps back): frames of one tick share one
//! timestamp on every channel, and the spacing of the robot's ticks is kept.

use std::collections::VecDeque;

use foxglove::schemas::{FrameTransforms, SceneUpdate};
use stoch_protocol::model::Quaternion as Rotation;
use stoch_protocol::model::{Link, RobotModel, Transform};
use stoch_protocol::{BodyFrame, CpgFrame, ImuFrame, JointsFrame, Leg, Message};

use super::draw;

/// A scene update every this many joints frames (10 Hz at the default 50 Hz).
pub const SCENE_EVERY_TICKS: u64 = 5;
/// The trunk's track keeps one point per this many body frames, and this many points.
const TRACK_EVERY_TICKS: u64 = 10;
const TRACK_POINTS: usize = 3000;
/// The longest foot path kept, in frames (2 s at 50 Hz: a cycle down to 0.5 Hz).
const PATH_POINTS: usize = 100;
/// Ground truth older than this (robot clock) is no longer used for the trunk's pose.
const BODY_STALE_NS: u64 = 200_000_000;

/// The commanded chain's frame names, `[thigh, shank, foot]` per leg.
pub fn commanded_frames(leg: Leg) -> [String; 3] {
    [Link::Thigh, Link::Shank, Link::Foot].map(|l| format!("{}_cmd", l.frame(leg)))
}

/// What one message turned into.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SceneOutput {
    /// The message's time on the Unix epoch, ns (see the module's note).
    pub stamp_unix_ns: u64,
    pub transforms: Option<FrameTransforms>,
    pub scene: Option<SceneUpdate>,
}

/// Turns a stream of telemetry into transforms and scene updates.
pub struct SceneBuilder {
    model: RobotModel,
    rate_hz: f64,
    offset_ns: Option<i128>,
    last_stamp_ns: u64,
    height_m: f64,
    body: Option<BodyFrame>,
    imu: Option<ImuFrame>,
    cpg: Option<CpgFrame>,
    frequency_hz: f64,
    paths: [VecDeque<[f64; 3]>; 4],
    track: VecDeque<[f64; 3]>,
}

impl SceneBuilder {
    /// `rate_hz` is the robot's loop rate (from its `info`), for the length of the foot path.
    pub fn new(model: RobotModel, rate_hz: f64) -> SceneBuilder {
        SceneBuilder {
            model,
            rate_hz: if rate_hz.is_finite() && rate_hz > 0.0 {
                rate_hz
            } else {
                50.0
            },
            offset_ns: None,
            last_stamp_ns: 0,
            height_m: model.nominal_height_m,
            body: None,
            imu: None,
            cpg: None,
            frequency_hz: 0.0,
            paths: Default::default(),
            track: VecDeque::new(),
        }
    }

    pub fn model(&self) -> &RobotModel {
        &self.model
    }

    /// The robot's `stamp_ns` on the Unix epoch; `receive_unix_ns` fixes the offset the first
    /// time (and whenever the robot's clock goes back, as after a restart).
    pub fn stamp_unix_ns(&mut self, stamp_ns: u64, receive_unix_ns: u64) -> u64 {
        if self.offset_ns.is_none() || stamp_ns < self.last_stamp_ns {
            self.offset_ns = Some(i128::from(receive_unix_ns) - i128::from(stamp_ns));
        }
        self.last_stamp_ns = stamp_ns;
        let unix = i128::from(stamp_ns) + self.offset_ns.unwrap_or(0);
        u64::try_from(unix.max(0)).unwrap_or(u64::MAX)
    }

    /// Takes one message; returns what it produced (only `telemetry/joints` produces anything).
    pub fn on_message(&mut self, message: &Message, receive_unix_ns: u64) -> Option<SceneOutput> {
        match message {
            Message::Body(b) => {
                if b.tick.is_multiple_of(TRACK_EVERY_TICKS) {
                    push_capped(
                        &mut self.track,
                        [b.position_m[0], b.position_m[1], 0.0],
                        TRACK_POINTS,
                    );
                }
                self.body = Some(*b);
            }
            Message::Imu(i) => self.imu = Some(*i),
            Message::Cpg(c) => self.on_cpg(c),
            Message::Status(s) => {
                self.height_m = s.height_m;
                self.frequency_hz = s.frequency_hz;
            }
            Message::Joints(j) => return Some(self.on_joints(j, receive_unix_ns)),
            _ => {}
        }
        None
    }

    fn on_cpg(&mut self, cpg: &CpgFrame) {
        let cycle_frames = if self.frequency_hz > 0.0 {
            (self.rate_hz / self.frequency_hz).ceil() as usize + 1
        } else {
            2
        };
        for leg in Leg::ALL {
            let i = leg.index();
            let p = [cpg.foot_target_x_m[i], 0.0, cpg.foot_target_y_m[i]];
            push_capped(&mut self.paths[i], p, cycle_frames.clamp(2, PATH_POINTS));
        }
        self.cpg = Some(*cpg);
    }

    fn on_joints(&mut self, joints: &JointsFrame, receive_unix_ns: u64) -> SceneOutput {
        let t = self.stamp_unix_ns(joints.stamp_ns, receive_unix_ns);
        let scene = joints
            .tick
            .is_multiple_of(SCENE_EVERY_TICKS)
            .then(|| self.scene(joints, t));
        SceneOutput {
            stamp_unix_ns: t,
            transforms: Some(self.transforms(joints, t)),
            scene,
        }
    }

    /// `world→trunk`: ground truth when fresh, else the IMU's attitude at the standing height.
    pub fn world_to_trunk(&self, stamp_ns: u64) -> Transform {
        if let Some(b) = self.fresh_body(stamp_ns) {
            return Transform {
                translation_m: b.position_m,
                rotation: Rotation::from_roll_pitch_yaw(b.roll_rad, b.pitch_rad, b.yaw_rad),
            };
        }
        let rotation = match self.imu {
            Some(i) if i.valid => Rotation::from_roll_pitch_yaw(i.roll_rad, i.pitch_rad, i.yaw_rad),
            _ => Rotation::IDENTITY,
        };
        Transform {
            translation_m: [0.0, 0.0, self.height_m],
            rotation,
        }
    }

    fn fresh_body(&self, stamp_ns: u64) -> Option<&BodyFrame> {
        self.body
            .as_ref()
            .filter(|b| stamp_ns.abs_diff(b.stamp_ns) <= BODY_STALE_NS)
    }

    fn transforms(&self, joints: &JointsFrame, t: u64) -> FrameTransforms {
        let mut out = Vec::with_capacity(1 + 4 * 7);
        out.push(draw::frame_transform(
            t,
            "world",
            "trunk",
            self.world_to_trunk(joints.stamp_ns),
        ));
        for leg in Leg::ALL {
            let [hip, knee] = leg.joints().map(|j| joints.joints[j.index()]);
            let measured = self
                .model
                .leg_chain(leg, hip.measured_rad, knee.measured_rad);
            let mut parent = "trunk";
            for (link, transform) in measured.links {
                out.push(draw::frame_transform(t, parent, link.frame(leg), transform));
                parent = link.frame(leg);
            }
            let commanded = self
                .model
                .leg_chain(leg, hip.commanded_rad, knee.commanded_rad);
            let mut parent = Link::Hip.frame(leg).to_string();
            for ((_, transform), name) in commanded.links[1..].iter().zip(commanded_frames(leg)) {
                out.push(draw::frame_transform(t, &parent, &name, *transform));
                parent = name;
            }
        }
        FrameTransforms { transforms: out }
    }

    fn scene(&self, joints: &JointsFrame, t: u64) -> SceneUpdate {
        let m = &self.model;
        let mut trunk = draw::entity(t, "trunk", "trunk");
        let trunk_colour = draw::rgba(0.35, 0.45, 0.6, 0.9);
        trunk.cubes.push(draw::cube(
            [0.0, 0.0, -m.com_below_hip_m],
            m.trunk_size_m,
            trunk_colour,
        ));
        let mut entities = vec![trunk];
        let contacts = self.fresh_body(joints.stamp_ns).map(|b| b.contacts);
        let link_colour = draw::rgba(0.85, 0.85, 0.85, 1.0);
        for leg in Leg::ALL {
            let i = leg.index();
            let mut thigh = draw::entity(t, Link::Thigh.frame(leg), Link::Thigh.frame(leg));
            thigh
                .cylinders
                .push(draw::rod(m.thigh_m, 0.016, link_colour));
            let mut shank = draw::entity(t, Link::Shank.frame(leg), Link::Shank.frame(leg));
            shank
                .cylinders
                .push(draw::rod(m.shank_m, 0.012, link_colour));
            let foot_colour = match contacts.map(|c| c[i]) {
                Some(true) => draw::rgba(0.2, 0.8, 0.3, 1.0),
                Some(false) => draw::rgba(1.0, 0.55, 0.1, 1.0),
                None => draw::rgba(0.6, 0.6, 0.6, 1.0),
            };
            let ball = [0.0, 0.0, -(m.shank_m - m.foot_radius_m)];
            shank
                .spheres
                .push(draw::sphere(ball, 2.0 * m.foot_radius_m, foot_colour));
            entities.extend([thigh, shank, self.commanded_leg(leg, joints, t)]);
            let mut path = draw::entity(t, Link::Hip.frame(leg), &format!("{}_path", leg.name()));
            let points: Vec<[f64; 3]> = self.paths[i].iter().copied().collect();
            path.lines.push(draw::line_strip(
                &points,
                2.0,
                draw::rgba(0.3, 0.7, 1.0, 1.0),
            ));
            entities.push(path);
        }
        if !self.track.is_empty() {
            let mut track = draw::entity(t, "world", "track");
            let points: Vec<[f64; 3]> = self.track.iter().copied().collect();
            track.lines.push(draw::line_strip(
                &points,
                2.0,
                draw::rgba(1.0, 0.9, 0.2, 1.0),
            ));
            entities.push(track);
        }
        SceneUpdate {
            deletions: Vec::new(),
            entities,
        }
    }

    /// The commanded leg as a thin line hip → knee → foot, and the foot the controller asked for
    /// (`telemetry/cpg`, what IK got) as a red dot, in the hip frame.
    fn commanded_leg(
        &self,
        leg: Leg,
        joints: &JointsFrame,
        t: u64,
    ) -> foxglove::schemas::SceneEntity {
        let m = &self.model;
        let [hip, knee] = leg.joints().map(|j| joints.joints[j.index()].commanded_rad);
        let knee_m = [m.thigh_m * hip.sin(), 0.0, -m.thigh_m * hip.cos()];
        let foot_m = [
            knee_m[0] + m.shank_m * knee.sin(),
            0.0,
            knee_m[2] - m.shank_m * knee.cos(),
        ];
        let mut e = draw::entity(
            t,
            Link::Hip.frame(leg),
            &format!("{}_commanded", leg.name()),
        );
        e.lines.push(draw::line_strip(
            &[[0.0; 3], knee_m, foot_m],
            1.5,
            draw::rgba(1.0, 0.3, 0.3, 0.7),
        ));
        if let Some(c) = &self.cpg {
            let i = leg.index();
            e.spheres.push(draw::sphere(
                [c.foot_x_m[i], 0.0, c.foot_y_m[i]],
                0.012,
                draw::rgba(1.0, 0.2, 0.2, 1.0),
            ));
        }
        e
    }
}

fn push_capped<T>(queue: &mut VecDeque<T>, item: T, cap: usize) {
    queue.push_back(item);
    while queue.len() > cap {
        queue.pop_front();
    }
}
