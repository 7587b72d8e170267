//! The Foxglove view: the model from the robot's `info`, the transforms against the
//! controller's forward kinematics, the scene, the recorder's 3D channels, and teleop parsing.
//! (The live bridge over the WebSocket, against a walking robot, is checked from Python in CI:
//! `.ci/foxglove_check.py`.)

use foxglove::schemas::{FrameTransforms, SceneUpdate};
use foxglove::Decode;
use stoch_operator::foxglove::scene::{commanded_frames, SCENE_EVERY_TICKS};
use stoch_operator::foxglove::teleop::{commands_from_client, twist_commands, COMMAND_TOPIC};
use stoch_operator::foxglove::{
    model_from_config_toml, SceneBuilder, SCENE_TOPIC, TRANSFORMS_TOPIC,
};
use stoch_operator::link::Incoming;
use stoch_operator::record::McapRecorder;
use stoch_protocol::model::{Link, RobotModel};
use stoch_protocol::{BodyFrame, Command, ImuFrame, JointSample, JointsFrame, Leg, Message, Mode};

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

/// A joints frame whose measured and commanded angles differ, leg by leg.
fn joints(tick: u64) -> JointsFrame {
    let mut frame = JointsFrame {
        tick,
        stamp_ns: 1_000_000 + tick * 20_000_000,
        ..JointsFrame::default()
    };
    for (j, s) in frame.joints.iter_mut().enumerate() {
        let base = if j % 2 == 0 { -0.6 } else { 0.6 };
        let t = tick as f64 * 0.05 + j as f64;
        *s = JointSample {
            measured_rad: base + 0.3 * t.sin(),
            commanded_rad: base + 0.3 * (t + 0.2).sin(),
            ..JointSample::default()
        };
    }
    frame
}

/// parent→child edges of one message, composed from `parent` down to `child`.
fn compose(tf: &FrameTransforms, parent: &str, child: &str) -> [f64; 3] {
    let mut chain = Vec::new();
    let mut frame = child.to_string();
    while frame != parent {
        let t = tf
            .transforms
            .iter()
            .find(|t| t.child_frame_id == frame)
            .unwrap_or_else(|| panic!("no transform to {frame}"));
        chain.push(t.clone());
        frame = t.parent_frame_id.clone();
    }
    let mut p = [0.0; 3];
    for t in chain {
        let (tr, r) = (t.translation.unwrap(), t.rotation.unwrap());
        let q = stoch_protocol::model::Quaternion {
            x: r.x,
            y: r.y,
            z: r.z,
            w: r.w,
        };
        let rotated = q.rotate(p);
        p = [rotated[0] + tr.x, rotated[1] + tr.y, rotated[2] + tr.z];
    }
    p
}

fn fk(m: &RobotModel, leg: Leg, hip: f64, knee: f64) -> [f64; 3] {
    let x = m.thigh_m * hip.sin() + m.shank_m * knee.sin();
    let y = -m.thigh_m * hip.cos() - m.shank_m * knee.cos();
    m.sagittal_in_trunk_m(leg, x, y)
}

fn assert_close(a: [f64; 3], b: [f64; 3], what: &str) {
    for i in 0..3 {
        assert!((a[i] - b[i]).abs() < 1e-9, "{what}: {a:?} vs {b:?}");
    }
}

#[test]
fn feet_composed_from_the_transforms_are_the_forward_kinematics_of_both_chains() {
    let m = model();
    let mut builder = SceneBuilder::new(m, 50.0);
    for tick in 0..40 {
        let frame = joints(tick);
        let out = builder
            .on_message(&Message::Joints(frame), 1_700_000_000_000_000_000)
            .expect("a joints frame gives transforms");
        let tf = out.transforms.expect("transforms");
        assert_eq!(tf.transforms.len(), 1 + 4 * 4 + 4 * 3);
        assert_eq!(out.scene.is_some(), tick.is_multiple_of(SCENE_EVERY_TICKS));
        for leg in Leg::ALL {
            let [h, k] = leg.joints().map(|j| frame.joints[j.index()]);
            let measured = compose(&tf, "trunk", Link::Foot.frame(leg));
            assert_close(
                measured,
                fk(&m, leg, h.measured_rad, k.measured_rad),
                "measured",
            );
            let commanded = compose(&tf, "trunk", &commanded_frames(leg)[2]);
            assert_close(
                commanded,
                fk(&m, leg, h.commanded_rad, k.commanded_rad),
                "commanded",
            );
        }
    }
}

#[cfg(feature = "demo")]
#[test]
fn the_model_from_info_is_the_robots_and_its_chain_is_the_controllers_kinematics() {
    use stoch_robot::config::RobotConfig;
    use stoch_robot::core::params::ControlParams;
    use stoch_robot::core::LegJoints;
    let config = RobotConfig::default();
    let from_info = model_from_config_toml(&toml::to_string(&config).unwrap()).unwrap();
    assert_eq!(from_info, stoch_robot::describe::model(&config));
    let kin = ControlParams::resolve(&config.control).unwrap().kinematics;
    let mut builder = SceneBuilder::new(from_info, 50.0);
    let frame = joints(3);
    let tf = builder
        .on_message(&Message::Joints(frame), 0)
        .unwrap()
        .transforms
        .unwrap();
    for leg in Leg::ALL {
        let [h, k] = leg.joints().map(|j| frame.joints[j.index()].measured_rad);
        let foot = kin.forward(LegJoints::new(h, k));
        let expected = from_info.sagittal_in_trunk_m(leg, foot.x_m, foot.y_m);
        assert_close(
            compose(&tf, "trunk", Link::Foot.frame(leg)),
            expected,
            "robot FK",
        );
    }
}

#[test]
fn a_config_without_geometry_is_refused_with_a_sentence() {
    let err = model_from_config_toml("").unwrap_err().to_string();
    assert!(err.contains("no usable geometry"), "{err}");
}

#[test]
fn the_trunk_sits_on_ground_truth_when_fresh_and_on_the_imu_otherwise() {
    let mut builder = SceneBuilder::new(model(), 50.0);
    let frame = joints(1);
    let imu = ImuFrame {
        roll_rad: 0.1,
        pitch_rad: -0.05,
        valid: true,
        ..ImuFrame::default()
    };
    builder.on_message(&Message::Imu(imu), 0);
    let t = builder.world_to_trunk(frame.stamp_ns);
    assert_eq!(t.translation_m, [0.0, 0.0, 0.2]);
    let q = stoch_protocol::model::Quaternion::from_roll_pitch_yaw(0.1, -0.05, 0.0);
    assert_eq!(t.rotation, q);

    let body = BodyFrame {
        tick: 1,
        stamp_ns: frame.stamp_ns,
        position_m: [0.3, -0.1, 0.19],
        yaw_rad: 0.5,
        contacts: [true, false, true, false],
        ..BodyFrame::default()
    };
    builder.on_message(&Message::Body(body), 0);
    let t = builder.world_to_trunk(frame.stamp_ns);
    assert_eq!(t.translation_m, body.position_m);
    // Ground truth a second old is stale: back to the IMU.
    assert_eq!(
        builder
            .world_to_trunk(frame.stamp_ns + 1_000_000_000)
            .translation_m,
        [0.0, 0.0, 0.2]
    );

    let scene = builder
        .on_message(&Message::Joints(joints(0)), 0)
        .unwrap()
        .scene
        .unwrap();
    let ids: Vec<&str> = scene.entities.iter().map(|e| e.id.as_str()).collect();
    for id in ["trunk", "fl_thigh", "fl_shank", "fl_commanded", "fl_path"] {
        assert!(ids.contains(&id), "{id} in {ids:?}");
    }
    let shank = |leg: &str| {
        scene
            .entities
            .iter()
            .find(|e| e.id == format!("{leg}_shank"))
            .unwrap()
    };
    let green = shank("fl").spheres[0].color.unwrap();
    let orange = shank("fr").spheres[0].color.unwrap();
    assert!(
        green.g > green.r && orange.r > orange.g,
        "contacts: {green:?} {orange:?}"
    );
}

#[test]
fn stamps_keep_the_robots_tick_spacing_on_the_unix_epoch() {
    let mut builder = SceneBuilder::new(model(), 50.0);
    let a = builder.stamp_unix_ns(1_000, 5_000_000);
    // Received late, stamped on the robot's clock.
    let b = builder.stamp_unix_ns(21_000, 9_000_000);
    assert_eq!((a, b - a), (5_000_000, 20_000));
    // The robot restarted: a new offset.
    assert_eq!(builder.stamp_unix_ns(10, 50_000_000), 50_000_000);
}

#[test]
fn the_recorder_writes_protobuf_transforms_and_scene_next_to_the_json() {
    let out = std::env::temp_dir().join(format!("fg-{}.mcap", std::process::id()));
    let recorder = McapRecorder::create(&out, "fgtest").unwrap();
    let mut recorder = recorder
        .with_scene(SceneBuilder::new(model(), 50.0))
        .unwrap();
    let frames = 20u64;
    for tick in 0..frames {
        let incoming = Incoming {
            robot: "fgtest".into(),
            key: "stoch/fgtest/telemetry/joints".into(),
            suffix: "telemetry/joints".into(),
            message: Message::Joints(joints(tick)),
        };
        recorder
            .write(&incoming, 1_700_000_000_000_000_000 + tick)
            .unwrap();
    }
    let summary = recorder.finish().unwrap();
    assert_eq!(summary.counts[TRANSFORMS_TOPIC], frames);
    assert_eq!(summary.counts[SCENE_TOPIC], frames / SCENE_EVERY_TICKS);
    let bytes = std::fs::read(&out).unwrap();
    std::fs::remove_file(&out).ok();
    let file = mcap::Summary::read(&bytes).unwrap().unwrap();
    for (topic, name) in [
        (TRANSFORMS_TOPIC, "foxglove.FrameTransforms"),
        (SCENE_TOPIC, "foxglove.SceneUpdate"),
    ] {
        let channel = file
            .channels
            .values()
            .find(|c| c.topic == topic)
            .expect(topic);
        let schema = channel.schema.as_ref().unwrap();
        assert_eq!(
            (schema.name.as_str(), schema.encoding.as_str()),
            (name, "protobuf")
        );
        assert_eq!(channel.message_encoding, "protobuf");
    }
    let mut stamps = Vec::new();
    for message in mcap::MessageStream::new(&bytes).unwrap() {
        let message = message.unwrap();
        match message.channel.topic.as_str() {
            TRANSFORMS_TOPIC => {
                let tf = FrameTransforms::decode(&message.data[..]).unwrap();
                assert_eq!(tf.transforms.len(), 29);
                stamps.push(message.log_time);
            }
            SCENE_TOPIC => {
                SceneUpdate::decode(&message.data[..]).unwrap();
            }
            _ => {}
        }
    }
    // One transform per joints frame, 20 ms apart on the robot's clock.
    assert_eq!(stamps.len() as u64, frames);
    assert!(stamps.windows(2).all(|w| w[1] - w[0] == 20_000_000));
}

#[test]
fn teleop_twists_and_raw_commands_become_validated_commands() {
    assert_eq!(
        twist_commands(0.5, -2.0),
        vec![
            Command::Amplitude(0.5),
            Command::Turn(-1.0),
            Command::Mode(Mode::Walk)
        ]
    );
    assert_eq!(twist_commands(0.0, 0.0), vec![Command::Mode(Mode::Stand)]);
    assert_eq!(
        twist_commands(f64::NAN, 0.0),
        vec![Command::Mode(Mode::Stand)]
    );
    let twist =
        br#"{"linear": {"x": 1.0, "y": 0, "z": 0}, "angular": {"x": 0, "y": 0, "z": 0.25}}"#;
    let got = commands_from_client("/cmd_vel", "geometry_msgs/msg/Twist", twist).unwrap();
    assert_eq!(got[..2], [Command::Amplitude(1.0), Command::Turn(0.25)]);
    let raw = br#"{"key": "gait", "value": "bound"}"#;
    assert_eq!(
        commands_from_client(COMMAND_TOPIC, "", raw).unwrap(),
        vec![Command::Gait(stoch_protocol::Gait::Bound)]
    );
    // The protocol's own range check, with its sentence.
    let err = commands_from_client(COMMAND_TOPIC, "", br#"{"key": "frequency", "value": 5.0}"#)
        .unwrap_err();
    assert!(err.contains("out of range"), "{err}");
    assert!(
        commands_from_client(COMMAND_TOPIC, "", br#"{"key": "heartbeat", "value": 1}"#).is_err()
    );
    assert!(commands_from_client("/other", "std_msgs/String", b"{}").is_err());
    assert!(commands_from_client("/cmd_vel", "geometry_msgs/Twist", b"not json").is_err());
}
