//! The viewer model and its URDF: the same geometry and conventions as the controller.

use stoch_protocol::model::Link;
use stoch_protocol::Leg;
use stoch_robot::config::RobotConfig;
use stoch_robot::core::params::ControlParams;
use stoch_robot::core::LegJoints;
use stoch_robot::describe::{model, urdf, urdf_limits};

#[test]
fn the_viewer_chain_composes_to_the_controllers_forward_kinematics() {
    let config = RobotConfig::default();
    let params = ControlParams::resolve(&config.control).unwrap();
    let m = model(&config);
    let (hip, knee) = (params.limits.hip, params.limits.knee);
    let steps = 12;
    for leg in Leg::ALL {
        for i in 0..=steps {
            for k in 0..=steps {
                let q_h =
                    hip.min_rad + (hip.max_rad - hip.min_rad) * f64::from(i) / f64::from(steps);
                let q_s =
                    knee.min_rad + (knee.max_rad - knee.min_rad) * f64::from(k) / f64::from(steps);
                let composed = m.leg_chain(leg, q_h, q_s).trunk_to_foot().translation_m;
                let fk = params.kinematics.forward(LegJoints::new(q_h, q_s));
                let expected = m.sagittal_in_trunk_m(leg, fk.x_m, fk.y_m);
                for axis in 0..3 {
                    assert!(
                        (composed[axis] - expected[axis]).abs() < 1e-12,
                        "{leg:?} q_h {q_h} q_s {q_s}: {composed:?} vs {expected:?}"
                    );
                }
            }
        }
    }
}

#[test]
fn the_standing_pose_puts_the_feet_at_the_nominal_height_below_the_hips() {
    let config = RobotConfig::default();
    let params = ControlParams::resolve(&config.control).unwrap();
    let m = model(&config);
    let stand = params.stand_pose;
    for leg in Leg::ALL {
        let foot = m
            .leg_chain(leg, stand.hip_rad, stand.knee_rad)
            .trunk_to_foot()
            .translation_m;
        assert!((foot[2] + config.control.geometry.nominal_height_m).abs() < 1e-9);
        assert!(
            (foot[0] - m.hip_offset_m(leg)[0] - config.control.geometry.stand_foot_x_m).abs()
                < 1e-9
        );
    }
}

#[test]
fn urdf_limits_are_the_controllers_joint_box() {
    let config = RobotConfig::default();
    let params = ControlParams::resolve(&config.control).unwrap();
    let lim = urdf_limits(&params);
    let range = config.control.limits.hip_range_deg.to_radians();
    assert!((lim.hip[0] - (params.stand_pose.hip_rad - range)).abs() < 1e-12);
    assert!((lim.hip[1] - (params.stand_pose.hip_rad + range)).abs() < 1e-12);
    // Every flexion the joint box and the knee-back branch allow is inside the URDF's range,
    // and both ends are reached.
    let (hip, knee) = (params.limits.hip, params.limits.knee);
    assert!(lim.knee_flexion[0] >= 0.0);
    assert!((lim.knee_flexion[1] - (knee.max_rad - hip.min_rad)).abs() < 1e-12);
    assert!((lim.knee_flexion[0] - (knee.min_rad - hip.max_rad).max(0.0)).abs() < 1e-12);
}

#[test]
fn the_shipped_urdf_is_the_default_configurations() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../deploy/urdf/stoch.urdf");
    let shipped = std::fs::read_to_string(path).unwrap();
    let generated = urdf(&RobotConfig::default()).unwrap();
    assert!(
        shipped == generated,
        "deploy/urdf/stoch.urdf is out of date; regenerate it with \
         `cargo run -p stoch-robot -- describe --urdf --out deploy/urdf/stoch.urdf`"
    );
    for leg in Leg::ALL {
        for link in Link::ALL {
            assert!(generated.contains(&format!("<link name=\"{}\"", link.frame(leg))));
        }
    }
}
