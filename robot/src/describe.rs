//! `stoch-robot describe --urdf`: the robot as URDF, for users who bring their own tools (rviz,
//! Foxglove's URDF layer, MoveIt, simulators).
//!
//! It is generated from the configuration the controller runs with, through the same viewer
//! model the Foxglove bridge uses ([`stoch_protocol::model::RobotModel`]): the same frames
//! (`trunk`, `<leg>_hip`, `<leg>_thigh`, `<leg>_shank`, `<leg>_foot`) and lengths. The file for
//! the default configuration is `deploy/urdf/stoch.urdf`; a test keeps it in sync.
//!
//! URDF chains are serial, so the knee joint is the shank's angle *relative to the thigh*, the
//! flexion `Φ = q_s − q_h`, while the knee servo drives the shank's absolute angle `q_s` through
//! the parallelogram. Its limits are the ones the controller's joint box and knee-back branch
//! allow: `Φ` from `max(0, q_s,min − q_h,max)` to `q_s,max − q_h,min`. The hip joint's limits are
//! the controller's hip range about the standing pose, as they are.

use std::fmt::Write;

use stoch_protocol::model::{Link, RobotModel};
use stoch_protocol::Leg;

use crate::config::RobotConfig;
use crate::core::config::ConfigError;
use crate::core::params::ControlParams;

/// The viewer model of a configuration: link lengths from `[control.geometry]`, trunk and hips
/// from `[hardware.sim.physics]`.
pub fn model(config: &RobotConfig) -> RobotModel {
    let g = &config.control.geometry;
    let p = &config.hardware.sim.physics;
    RobotModel {
        trunk_size_m: p.trunk_size_m,
        hip_spacing_m: p.hip_spacing_m,
        com_below_hip_m: p.com_below_hip_m,
        thigh_m: g.thigh_m,
        shank_m: g.shank_m,
        foot_radius_m: p.foot_radius_m,
        nominal_height_m: g.nominal_height_m,
    }
}

/// A joint's range in the URDF, radians.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UrdfLimits {
    pub hip: [f64; 2],
    pub knee_flexion: [f64; 2],
    pub velocity_rad_s: f64,
}

/// The URDF joint limits the controller's limits imply (see the module's note on the knee).
pub fn urdf_limits(params: &ControlParams) -> UrdfLimits {
    let (hip, knee) = (params.limits.hip, params.limits.knee);
    UrdfLimits {
        hip: [hip.min_rad, hip.max_rad],
        knee_flexion: [
            (knee.min_rad - hip.max_rad).max(0.0),
            knee.max_rad - hip.min_rad,
        ],
        velocity_rad_s: params.limits.max_speed_rad_s,
    }
}

/// The URDF document for `config`.
pub fn urdf(config: &RobotConfig) -> Result<String, ConfigError> {
    let params = ControlParams::resolve(&config.control)?;
    let m = model(config);
    let lim = urdf_limits(&params);
    let p = &config.hardware.sim.physics;
    let mut out = String::new();
    let w = &mut out;
    // Writing into a String cannot fail.
    let _ = writeln!(w, r#"<?xml version="1.0"?>"#);
    let _ = writeln!(
        w,
        "<!-- Generated from the robot's configuration by stoch-robot's describe subcommand (urdf \
         flag; a comment may not hold two hyphens in a row). The knee joints are the flexion \
         (shank relative to thigh); the knee servo drives the shank's absolute angle. -->"
    );
    let _ = writeln!(w, r#"<robot name="{}">"#, config.robot_id);
    let [l, wd, h] = m.trunk_size_m;
    let _ = writeln!(w, r#"  <link name="trunk">"#);
    visual_box(w, [0.0, 0.0, -m.com_below_hip_m], [l, wd, h]);
    inertial(
        w,
        [0.0, 0.0, -m.com_below_hip_m],
        p.trunk_mass_kg,
        box_inertia(p.trunk_mass_kg, [l, wd, h]),
    );
    let _ = writeln!(w, "  </link>");
    for leg in Leg::ALL {
        leg_urdf(
            w,
            &m,
            leg,
            &lim,
            [p.thigh_mass_kg, p.shank_mass_kg],
            [p.hip_stall_torque_n_m, p.knee_stall_torque_n_m],
        );
    }
    let _ = writeln!(w, "</robot>");
    Ok(out)
}

fn leg_urdf(
    w: &mut String,
    m: &RobotModel,
    leg: Leg,
    lim: &UrdfLimits,
    mass_kg: [f64; 2],
    effort_n_m: [f64; 2],
) {
    let name = |link: Link| link.frame(leg);
    let _ = writeln!(w, r#"  <link name="{}"/>"#, name(Link::Hip));
    let hip = m.hip_offset_m(leg);
    fixed(
        w,
        &format!("{}_mount", leg.name()),
        "trunk",
        name(Link::Hip),
        hip,
    );
    for (link, length_m, mass, diameter_m) in [
        (Link::Thigh, m.thigh_m, mass_kg[0], 0.016),
        (Link::Shank, m.shank_m, mass_kg[1], 0.012),
    ] {
        let _ = writeln!(w, r#"  <link name="{}">"#, name(link));
        let centre = [0.0, 0.0, -0.5 * length_m];
        let _ = writeln!(
            w,
            r#"    <visual><origin xyz="{}"/><geometry><cylinder radius="{}" length="{length_m}"/></geometry></visual>"#,
            xyz(centre),
            0.5 * diameter_m
        );
        let across = mass * length_m * length_m / 12.0;
        inertial(w, centre, mass, [across, across, 1e-6]);
        if link == Link::Shank {
            let r = m.foot_radius_m;
            let _ = writeln!(
                w,
                r#"    <collision><origin xyz="{}"/><geometry><sphere radius="{r}"/></geometry></collision>"#,
                xyz([0.0, 0.0, -(m.shank_m - r)])
            );
        }
        let _ = writeln!(w, "  </link>");
    }
    let _ = writeln!(w, r#"  <link name="{}"/>"#, name(Link::Foot));
    revolute(
        w,
        &format!("{}_hip_joint", leg.name()),
        name(Link::Hip),
        name(Link::Thigh),
        [0.0; 3],
        lim.hip,
        effort_n_m[0],
        lim.velocity_rad_s,
    );
    revolute(
        w,
        &format!("{}_knee_joint", leg.name()),
        name(Link::Thigh),
        name(Link::Shank),
        [0.0, 0.0, -m.thigh_m],
        lim.knee_flexion,
        effort_n_m[1],
        lim.velocity_rad_s,
    );
    fixed(
        w,
        &format!("{}_foot_point", leg.name()),
        name(Link::Shank),
        name(Link::Foot),
        [0.0, 0.0, -m.shank_m],
    );
}

fn xyz(v: [f64; 3]) -> String {
    format!("{} {} {}", v[0], v[1], v[2])
}

fn visual_box(w: &mut String, centre: [f64; 3], size: [f64; 3]) {
    let _ = writeln!(
        w,
        r#"    <visual><origin xyz="{}"/><geometry><box size="{}"/></geometry></visual>"#,
        xyz(centre),
        xyz(size)
    );
}

fn box_inertia(m: f64, [l, w, h]: [f64; 3]) -> [f64; 3] {
    [
        m * (w * w + h * h) / 12.0,
        m * (l * l + h * h) / 12.0,
        m * (l * l + w * w) / 12.0,
    ]
}

fn inertial(w: &mut String, centre: [f64; 3], mass_kg: f64, [ixx, iyy, izz]: [f64; 3]) {
    let _ = writeln!(
        w,
        r#"    <inertial><origin xyz="{}"/><mass value="{mass_kg}"/><inertia ixx="{ixx}" ixy="0" ixz="0" iyy="{iyy}" iyz="0" izz="{izz}"/></inertial>"#,
        xyz(centre)
    );
}

fn fixed(w: &mut String, name: &str, parent: &str, child: &str, origin: [f64; 3]) {
    let _ = writeln!(
        w,
        r#"  <joint name="{name}" type="fixed"><parent link="{parent}"/><child link="{child}"/><origin xyz="{}"/></joint>"#,
        xyz(origin)
    );
}

#[allow(clippy::too_many_arguments)]
fn revolute(
    w: &mut String,
    name: &str,
    parent: &str,
    child: &str,
    origin: [f64; 3],
    [lower, upper]: [f64; 2],
    effort_n_m: f64,
    velocity_rad_s: f64,
) {
    let _ = writeln!(
        w,
        r#"  <joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/><origin xyz="{}"/><axis xyz="0 -1 0"/><limit lower="{lower}" upper="{upper}" effort="{effort_n_m}" velocity="{velocity_rad_s}"/></joint>"#,
        xyz(origin)
    );
}

/// `describe`'s flags.
#[derive(clap::Args, Debug)]
pub struct DescribeArgs {
    /// Print the robot as URDF (the only description so far; required).
    #[arg(long, required = true)]
    pub urdf: bool,
    /// Write to this file instead of standard output.
    #[arg(long, value_name = "FILE")]
    pub out: Option<std::path::PathBuf>,
}

/// Runs `describe`.
pub fn run(config: &RobotConfig, args: &DescribeArgs) -> anyhow::Result<()> {
    let text = urdf(config).map_err(|e| anyhow::anyhow!("configuration: {e}"))?;
    match &args.out {
        Some(path) => std::fs::write(path, text)
            .map_err(|e| anyhow::anyhow!("could not write {}: {e}", path.display())),
        None => {
            print!("{text}");
            Ok(())
        }
    }
}
