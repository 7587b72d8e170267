//! One walking run, tick by tick, as CSV on standard output: what the controller commanded, what
//! the servos reached and where the feet and the trunk went. For finding out *why* a gait is
//! slow or falls (SIMULATION.md, section Diagnosis):
//!
//! `cargo run --release -p stoch-physics --example trace -- GAIT FREQUENCY_HZ [AMPLITUDE] [TURN] [SECONDS] [CONFIG]`
//!
//! Per leg: the CPG phase, the contact, the commanded and measured joint angles (deg), the foot
//! in its hip's frame from the commanded and from the measured angles (FK, m), and the foot
//! ball's lowest point above the floor (m, from the trunk pose and the measured angles).

use stoch_protocol::{Gait, Setpoints};
use stoch_robot::config::RobotConfig;
use stoch_robot::sim_report::{SimRun, TickSample};

fn arg<T: std::str::FromStr>(index: usize, default: T) -> T {
    std::env::args()
        .nth(index)
        .and_then(|s| s.parse().ok())
        .unwrap_or(default)
}

/// Rotates a trunk-frame vector into the world by z-y-x Euler angles.
fn to_world(v: [f64; 3], roll: f64, pitch: f64, yaw: f64) -> [f64; 3] {
    let (sr, cr) = roll.sin_cos();
    let (sp, cp) = pitch.sin_cos();
    let (sy, cy) = yaw.sin_cos();
    let [x, y, z] = v;
    let (y1, z1) = (cr * y - sr * z, sr * y + cr * z);
    let (x2, z2) = (cp * x + sp * z1, -sp * x + cp * z1);
    [cy * x2 - sy * y1, sy * x2 + cy * y1, z2]
}

fn main() -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
    let gait: Gait = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(Gait::Trot);
    let frequency_hz: f64 = arg(2, 2.0);
    let amplitude: f64 = arg(3, 1.0);
    let turn: f64 = arg(4, 0.0);
    let seconds: f64 = arg(5, 6.0);
    let config = match std::env::args().nth(6) {
        Some(path) => RobotConfig::load(std::path::Path::new(&path))?,
        None => RobotConfig::default(),
    };
    let geometry = &config.control.geometry;
    let (l1, l2) = (geometry.thigh_m, geometry.shank_m);
    let physics = &config.hardware.sim.physics;
    let [dx, dy] = physics.hip_spacing_m;
    let radius = physics.foot_radius_m;
    let mut sim = SimRun::new(&config)?;
    sim.setpoints(Setpoints {
        gait,
        frequency_hz,
        amplitude,
        turn,
        ..config.setpoints
    });
    if !sim.start_walking() {
        return Err("the robot did not reach walk mode".into());
    }
    let legs = ["fl", "fr", "hl", "hr"];
    let mut header = "t_s,x_m,y_m,z_m,vx_m_s,roll_deg,pitch_deg,yaw_deg".to_owned();
    for leg in legs {
        for column in [
            "phase_deg",
            "contact",
            "hip_cmd",
            "knee_cmd",
            "hip",
            "knee",
            "fx_cmd",
            "fy_cmd",
            "fx",
            "fy",
            "clear_m",
            "tau_hip",
            "tau_knee",
        ] {
            header.push_str(&format!(",{leg}_{column}"));
        }
    }
    println!("{header}");
    let fk = |q_h: f64, q_s: f64| {
        (
            l1 * q_h.sin() + l2 * q_s.sin(),
            -l1 * q_h.cos() - l2 * q_s.cos(),
        )
    };
    sim.run_for(seconds, |s: &TickSample| {
        let t = &s.truth;
        let mut line = format!(
            "{:.3},{:.4},{:.4},{:.4},{:.3},{:.2},{:.2},{:.2}",
            s.time_s,
            t.position_m[0],
            t.position_m[1],
            t.position_m[2],
            t.velocity_m_s[0],
            t.roll_rad.to_degrees(),
            t.pitch_rad.to_degrees(),
            t.yaw_rad.to_degrees()
        );
        for leg in 0..4 {
            let (h, k) = (2 * leg, 2 * leg + 1);
            let cmd = [s.commanded_rad[h], s.commanded_rad[k]].map(|q| q.unwrap_or(f64::NAN));
            let (fxc, fyc) = fk(cmd[0], cmd[1]);
            let (fx, fy) = fk(s.joint_rad[h], s.joint_rad[k]);
            let hip = [
                if leg < 2 { 0.5 * dx } else { -0.5 * dx },
                if leg % 2 == 0 { 0.5 * dy } else { -0.5 * dy },
                0.0,
            ];
            // The ball's centre is one radius up the shank from the IK's foot point.
            let (ball_x, ball_y) = fk(s.joint_rad[h], s.joint_rad[k]);
            let up = (
                s.joint_rad[k].sin() * radius,
                -s.joint_rad[k].cos() * radius,
            );
            let local = [hip[0] + ball_x - up.0, hip[1], ball_y - up.1];
            let world = to_world(local, t.roll_rad, t.pitch_rad, t.yaw_rad);
            let clearance = t.position_m[2] + world[2] - radius;
            line.push_str(&format!(
                ",{:.1},{},{:.2},{:.2},{:.2},{:.2},{:.4},{:.4},{:.4},{:.4},{:.4},{:.3},{:.3}",
                s.record.cpg.phase_rad[leg].to_degrees(),
                u8::from(t.contacts[leg]),
                cmd[0].to_degrees(),
                cmd[1].to_degrees(),
                s.joint_rad[h].to_degrees(),
                s.joint_rad[k].to_degrees(),
                fxc,
                fyc,
                fx,
                fy,
                clearance,
                t.torque_n_m[h],
                t.torque_n_m[k],
            ));
        }
        println!("{line}");
    });
    Ok(())
}
