//! Why the leg odometry reads what it reads: one walking run on the physics plant, with the
//! estimator's per-leg stance set (`telemetry/odometry`'s `stance`) set against the plant's true
//! foot contacts and true foot velocities.
//!
//! `cargo run --release -p stoch-robot --example odometry_diagnosis -- GAIT FREQUENCY_HZ
//! [AMPLITUDE] [TURN] [SECONDS] [CONFIG]`
//!
//! CONFIG is a robot config file (default: the built-in defaults), for example one with
//! `[control.attitude] enabled = true` to see what the feedback does to the estimate.
//!
//! A leg the estimator counts contributes `−ṗ − ω × p`, which is the trunk's velocity minus the
//! world velocity of the foot point it tracks (the IK foot point, fixed on the shank). So each
//! counted leg's error is exactly minus that point's true velocity over the ground: zero for a
//! planted foot, the slip for a sliding one, whatever the swing does for a foot in the air. The
//! run prints that error per leg split by the plant's contact, binned by the phase within the
//! stance window, and the contact point's own velocity (slip without the ball's rolling).

use std::f64::consts::TAU;
use stoch_protocol::{Gait, Setpoints};
use stoch_robot::config::RobotConfig;
use stoch_robot::core::odometry::StanceWindows;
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

/// The inverse of [`to_world`].
fn to_body(v: [f64; 3], roll: f64, pitch: f64, yaw: f64) -> [f64; 3] {
    let (sr, cr) = roll.sin_cos();
    let (sp, cp) = pitch.sin_cos();
    let (sy, cy) = yaw.sin_cos();
    let [x, y, z] = v;
    let (x2, y1) = (cy * x + sy * y, -sy * x + cy * y);
    let (x, z1) = (cp * x2 - sp * z, sp * x2 + cp * z);
    let (y, z) = (cr * y1 + sr * z1, -sr * y1 + cr * z1);
    [x, y, z]
}

struct Geometry {
    l1: f64,
    l2: f64,
    radius: f64,
    hips: [[f64; 2]; 4],
}

impl Geometry {
    /// A point fixed on leg `leg`'s shank, `(along from the knee, across forward, body y)`, in
    /// the world at sample `s`.
    fn shank_point_world(&self, s: &TickSample, leg: usize, point: [f64; 3]) -> [f64; 3] {
        let (qh, qs) = (s.joint_rad[2 * leg], s.joint_rad[2 * leg + 1]);
        let knee = [self.hips[leg][0] + self.l1 * qh.sin(), -self.l1 * qh.cos()];
        let d = [qs.sin(), -qs.cos()];
        let n = [qs.cos(), qs.sin()];
        let body = [
            knee[0] + point[0] * d[0] + point[1] * n[0],
            point[2],
            knee[1] + point[0] * d[1] + point[1] * n[1],
        ];
        let t = &s.truth;
        let w = to_world(body, t.roll_rad, t.pitch_rad, t.yaw_rad);
        [
            t.position_m[0] + w[0],
            t.position_m[1] + w[1],
            t.position_m[2] + w[2],
        ]
    }

    /// The IK foot point in shank coordinates.
    fn ik_point(&self, leg: usize) -> [f64; 3] {
        [self.l2, 0.0, self.hips[leg][1]]
    }

    /// The ball's lowest point at sample `s`, in shank coordinates (a material point of the
    /// shank at that instant).
    fn contact_point(&self, s: &TickSample, leg: usize) -> [f64; 3] {
        let t = &s.truth;
        let down = to_body([0.0, 0.0, -1.0], t.roll_rad, t.pitch_rad, t.yaw_rad);
        let qs = s.joint_rad[2 * leg + 1];
        let d = [qs.sin(), -qs.cos()];
        let n = [qs.cos(), qs.sin()];
        // From the ball's centre (l2 − r along the shank) one radius along `down`.
        let off = [self.radius * down[0], self.radius * down[2]];
        [
            self.l2 - self.radius + off[0] * d[0] + off[1] * d[1],
            off[0] * n[0] + off[1] * n[1],
            self.hips[leg][1] + self.radius * down[1],
        ]
    }
}

/// Heading-frame (forward, left) horizontal part of a world vector.
fn heading(v: [f64; 3], yaw: f64) -> [f64; 2] {
    let (sy, cy) = yaw.sin_cos();
    [cy * v[0] + sy * v[1], -sy * v[0] + cy * v[1]]
}

#[derive(Default, Clone, Copy)]
struct Mean {
    sum: f64,
    n: f64,
}
impl Mean {
    fn add(&mut self, v: f64) {
        self.sum += v;
        self.n += 1.0;
    }
    fn get(&self) -> f64 {
        self.sum / self.n.max(1.0)
    }
}

const BINS: usize = 10;

fn main() -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
    let gait: Gait = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(Gait::Trot);
    let frequency_hz: f64 = arg(2, 2.0);
    let amplitude: f64 = arg(3, 1.0);
    let turn: f64 = arg(4, 0.0);
    let seconds: f64 = arg(5, 10.0);
    let config = match std::env::args().nth(6) {
        Some(path) => RobotConfig::load(std::path::Path::new(&path))?,
        None => RobotConfig::default(),
    };
    let [dx, dy] = config.hardware.sim.physics.hip_spacing_m;
    let side = [1.0, -1.0, 1.0, -1.0];
    let end = [1.0, 1.0, -1.0, -1.0];
    let geometry = Geometry {
        l1: config.control.geometry.thigh_m,
        l2: config.control.geometry.shank_m,
        radius: config.hardware.sim.physics.foot_radius_m,
        hips: std::array::from_fn(|leg| [0.5 * dx * end[leg], 0.5 * dy * side[leg]]),
    };
    let controller = stoch_robot::core::Controller::new(&config.control)
        .map_err(|e| format!("configuration: {e}"))?;
    let windows = StanceWindows::new(&controller.params().gaits);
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
    sim.run_for(2.0, |_| {});
    let mut samples: Vec<TickSample> = Vec::new();
    sim.run_for(seconds, |s| samples.push(*s));
    let dt = sim.dt_s();

    // Per leg: counted ticks by contact category (both ends, one end, none); the counted leg's
    // forward error (−v_ik forward) by category; the contact point's forward velocity while in
    // contact; per phase bin of the window: contact fraction and error.
    let mut counted = [[0usize; 3]; 4];
    let mut err = [[Mean::default(); 3]; 4];
    let mut contact_slip = [Mean::default(); 4];
    let mut ik_slip = [Mean::default(); 4];
    let mut bin_contact = [[Mean::default(); BINS]; 4];
    let mut bin_err = [[Mean::default(); BINS]; 4];
    let mut bin_clear = [[Mean::default(); BINS]; 4];
    let mut uncounted_contact = [0usize; 4];
    let mut est_err = Mean::default();
    let mut est_v = Mean::default();
    let mut true_v = Mean::default();
    let mut legs_counted = Mean::default();
    let csv_path = std::env::var("ODO_CSV").ok();
    let mut csv = String::new();
    let kin = controller.params().kinematics;
    for k in 2..samples.len() {
        let (a, b, now) = (&samples[k - 2], &samples[k - 1], &samples[k]);
        let yaw = b.truth.yaw_rad;
        let v_true = heading(
            [
                (b.truth.position_m[0] - a.truth.position_m[0]) / dt,
                (b.truth.position_m[1] - a.truth.position_m[1]) / dt,
                0.0,
            ],
            yaw,
        );
        let odo = now.record.odometry;
        est_v.add(odo.velocity_m_s[0]);
        true_v.add(v_true[0]);
        est_err.add(odo.velocity_m_s[0] - v_true[0]);
        legs_counted.add(odo.stance.iter().filter(|s| **s).count() as f64);
        let phase_prev = b.record.cpg.phase_rad;
        if csv_path.is_some() {
            use std::fmt::Write as _;
            let _ = write!(
                csv,
                "{:.3},{:.4},{:.4},{:.4},{:.4},{:.4},{:.4}",
                now.time_s,
                v_true[0],
                odo.velocity_m_s[0],
                now.record.imu.roll_rad,
                now.record.imu.pitch_rad,
                b.truth.roll_rad,
                b.truth.pitch_rad
            );
            let imu = now.record.imu;
            for leg in 0..4 {
                let j = now.record.joints.joints;
                let (qh, qs) = (j[2 * leg].measured_rad, j[2 * leg + 1].measured_rad);
                let f = kin.forward(stoch_robot::core::LegJoints::new(qh, qs));
                let body = [geometry.hips[leg][0] + f.x_m, geometry.hips[leg][1], f.y_m];
                let lev = to_world(body, imu.roll_rad, imu.pitch_rad, 0.0);
                let jc = b.record.joints.joints;
                let eh = jc[2 * leg].commanded_rad - qh;
                let ek = jc[2 * leg + 1].commanded_rad - qs;
                let ik = geometry.ik_point(leg);
                let (p0, p1) = (
                    geometry.shank_point_world(a, leg, ik),
                    geometry.shank_point_world(b, leg, ik),
                );
                let v_ik = heading([(p1[0] - p0[0]) / dt, (p1[1] - p0[1]) / dt, 0.0], yaw);
                let _ = write!(
                    csv,
                    ",{:.1},{},{},{},{:.4},{:.5},{:.3},{:.3},{:.3},{:.3}",
                    phase_prev[leg].to_degrees(),
                    u8::from(odo.stance[leg]),
                    u8::from(a.truth.contacts[leg]),
                    u8::from(b.truth.contacts[leg]),
                    -v_ik[0],
                    lev[2],
                    eh.to_degrees(),
                    ek.to_degrees(),
                    b.truth.torque_n_m[2 * leg],
                    b.truth.torque_n_m[2 * leg + 1],
                );
            }
            csv.push('\n');
        }
        for leg in 0..4 {
            let ik = geometry.ik_point(leg);
            let (p0, p1) = (
                geometry.shank_point_world(a, leg, ik),
                geometry.shank_point_world(b, leg, ik),
            );
            let v_ik = heading([(p1[0] - p0[0]) / dt, (p1[1] - p0[1]) / dt, 0.0], yaw);
            let cp = geometry.contact_point(a, leg);
            let (c0, c1) = (
                geometry.shank_point_world(a, leg, cp),
                geometry.shank_point_world(b, leg, cp),
            );
            let v_c = heading([(c1[0] - c0[0]) / dt, (c1[1] - c0[1]) / dt, 0.0], yaw);
            let clearance = c0[2];
            let contacts = usize::from(a.truth.contacts[leg]) + usize::from(b.truth.contacts[leg]);
            if contacts == 2 {
                contact_slip[leg].add(v_c[0]);
                ik_slip[leg].add(v_ik[0]);
            }
            if !odo.stance[leg] {
                if contacts == 2 {
                    uncounted_contact[leg] += 1;
                }
                continue;
            }
            let category = 2 - contacts;
            counted[leg][category] += 1;
            err[leg][category].add(-v_ik[0]);
            let window = windows.window(now.record.cpg.gait, leg);
            let into = (phase_prev[leg] - window.start_rad).rem_euclid(TAU) / window.length_rad;
            let bin = ((into * BINS as f64) as usize).min(BINS - 1);
            bin_contact[leg][bin].add(if contacts == 2 { 1.0 } else { 0.0 });
            bin_err[leg][bin].add(-v_ik[0]);
            bin_clear[leg][bin].add(clearance);
        }
    }
    if let Some(path) = csv_path {
        std::fs::write(path, csv)?;
    }
    let names = ["FL", "FR", "HL", "HR"];
    println!(
        "{gait} {frequency_hz} Hz amp {amplitude} turn {turn}, {seconds} s: true forward {:.3} m/s, \
         estimated {:.3} m/s (error {:+.3}), legs counted per tick {:.2}",
        true_v.get(),
        est_v.get(),
        est_err.get(),
        legs_counted.get()
    );
    for leg in 0..4 {
        let w = windows.window(gait, leg);
        println!(
            "{} window {:.0}..{:.0}° ({:.0}°): counted {} ticks: both-contact {} (err {:+.3}), \
             one end {} (err {:+.3}), air {} (err {:+.3}); in contact but not counted {}; \
             in contact: contact point fwd {:+.3} m/s, ik point fwd {:+.3}",
            names[leg],
            w.start_rad.to_degrees(),
            (w.start_rad + w.length_rad).to_degrees(),
            w.length_rad.to_degrees(),
            counted[leg].iter().sum::<usize>(),
            counted[leg][0],
            err[leg][0].get(),
            counted[leg][1],
            err[leg][1].get(),
            counted[leg][2],
            err[leg][2].get(),
            uncounted_contact[leg],
            contact_slip[leg].get(),
            ik_slip[leg].get(),
        );
        let row = |m: &[Mean; BINS], digits: usize| {
            m.iter()
                .map(|b| format!("{:+.digits$}", b.get()))
                .collect::<Vec<_>>()
                .join(" ")
        };
        println!("   contact  {}", row(&bin_contact[leg], 2));
        println!("   err m/s  {}", row(&bin_err[leg], 2));
        println!(
            "   clear mm {}",
            row(
                &bin_clear[leg].map(|m| Mean {
                    sum: m.sum * 1000.0,
                    n: m.n
                }),
                0
            )
        );
    }
    Ok(())
}
