//! The robot's model as the robot itself describes it: the geometry is read out of the
//! configuration it sends in `info` (`config_toml`), so the viewer draws the robot that is
//! running, with its link lengths, not a copy compiled into the operator.

use std::time::Duration;

use anyhow::{anyhow, Result};
use serde::Deserialize;
use stoch_protocol::model::RobotModel;
use stoch_protocol::{Info, Keys, WireMessage};
use zenoh::Session;

/// The parts of the robot's configuration file the model needs; the rest is ignored.
#[derive(Deserialize)]
struct ConfigView {
    control: ControlView,
    hardware: HardwareView,
}

#[derive(Deserialize)]
struct ControlView {
    geometry: GeometryView,
}

#[derive(Deserialize)]
struct GeometryView {
    thigh_m: f64,
    shank_m: f64,
    nominal_height_m: f64,
}

#[derive(Deserialize)]
struct HardwareView {
    sim: SimView,
}

#[derive(Deserialize)]
struct SimView {
    physics: PhysicsView,
}

#[derive(Deserialize)]
struct PhysicsView {
    trunk_size_m: [f64; 3],
    hip_spacing_m: [f64; 2],
    com_below_hip_m: f64,
    foot_radius_m: f64,
}

/// The model from the configuration text of an `info` reply.
pub fn model_from_config_toml(text: &str) -> Result<RobotModel> {
    let view: ConfigView = toml::from_str(text).map_err(|e| {
        anyhow!(
            "the robot's configuration (from its info) has no usable geometry: {}",
            e.message()
        )
    })?;
    let g = view.control.geometry;
    let p = view.hardware.sim.physics;
    let model = RobotModel {
        trunk_size_m: p.trunk_size_m,
        hip_spacing_m: p.hip_spacing_m,
        com_below_hip_m: p.com_below_hip_m,
        thigh_m: g.thigh_m,
        shank_m: g.shank_m,
        foot_radius_m: p.foot_radius_m,
        nominal_height_m: g.nominal_height_m,
    };
    let lengths = [model.thigh_m, model.shank_m, model.nominal_height_m];
    let all = lengths
        .iter()
        .chain(&model.trunk_size_m)
        .chain(&model.hip_spacing_m)
        .chain([&model.com_below_hip_m, &model.foot_radius_m]);
    if all.into_iter().any(|v| !v.is_finite() || *v < 0.0) {
        return Err(anyhow!(
            "the robot's configuration (from its info) has a negative or non-finite length"
        ));
    }
    Ok(model)
}

/// Asks the robot for its `info` (with the configuration) and decodes it.
pub async fn fetch_info(session: &Session, keys: &Keys, timeout: Duration) -> Result<Info> {
    let key = keys.info();
    let replies = session
        .get(&key)
        .timeout(timeout)
        .await
        .map_err(|e| anyhow!("could not ask {key}: {e}"))?;
    let reply = tokio::time::timeout(timeout, replies.recv_async())
        .await
        .map_err(|_| {
            anyhow!(
                "robot {} did not answer {key} within {} s",
                keys.robot_id(),
                timeout.as_secs_f64()
            )
        })?
        .map_err(|_| anyhow!("robot {} did not answer {key}", keys.robot_id()))?;
    let sample = reply.result().map_err(|e| {
        anyhow!(
            "robot {} answered {key} with an error: {e:?}",
            keys.robot_id()
        )
    })?;
    let encoding = sample.encoding().to_string();
    Info::decode(Some(&encoding), &sample.payload().to_bytes())
        .map_err(|e| anyhow!("the info of robot {} did not decode: {e}", keys.robot_id()))
}
