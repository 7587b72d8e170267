//! `[hardware.sim] plant` and `[hardware.sim.physics]`: which plant moves the simulated robot, and
//! the physical truth of the rigid-body plant (`stoch-physics`). Plain numbers only: this crate
//! never depends on the physics engine. Every default and its source is in SIMULATION.md; the leg
//! lengths are not here: the plant takes them from `[control.geometry]`, the numbers the IK uses.

use serde::{Deserialize, Serialize};

use super::check_positive;
use super::terrain::{PushConfig, TerrainConfig};

/// Which plant the simulated bus runs on.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PlantKind {
    /// Eight servo models (first-order lag, 461°/s) on a fixed body: fast, the default.
    #[default]
    Kinematic,
    /// A rigid-body multibody robot on the configured terrain (`stoch-physics`): it walks, turns
    /// and falls.
    Physics,
}

impl PlantKind {
    pub fn name(self) -> &'static str {
        match self {
            PlantKind::Kinematic => "kinematic",
            PlantKind::Physics => "physics",
        }
    }
}

/// The simulated robot's body, links, servos and floor (SIMULATION.md, section Parameters).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PhysicsParams {
    /// Trunk mass without the battery (paper III-A: 3.1 kg, 3.7 kg with it).
    pub trunk_mass_kg: f64,
    /// Trunk box: length (paper: 0.4 m), width and height (chosen: 0.2 m, 0.08 m).
    pub trunk_size_m: [f64; 3],
    /// Hip axes: front to hind (paper: 0.25 m) and left to right (paper: 0.24 m).
    pub hip_spacing_m: [f64; 2],
    /// Centre of mass below the hip axis (paper: 35 mm).
    pub com_below_hip_m: f64,
    /// Thigh and shank (with its foot) masses: the trunk-to-link ratio of about 66:1.
    pub thigh_mass_kg: f64,
    pub shank_mass_kg: f64,
    /// Ball foot radius; the ball's lowest point is the IK's foot point when the shank is vertical.
    pub foot_radius_m: f64,
    /// Coulomb friction of foot and ground, whatever the terrain (rubber on a hard floor).
    pub friction: f64,
    /// Stall torques (paper table I: 29 and 35 kg·cm).
    pub hip_stall_torque_n_m: f64,
    pub knee_stall_torque_n_m: f64,
    /// No-load speed of both servos (paper table I); the torque falls linearly to 0 there.
    pub no_load_speed_deg_s: f64,
    /// Position error at which a servo's drive saturates at its stall torque (Kp = stall / band).
    pub proportional_band_deg: f64,
    /// Rotor inertia reflected through each gearbox (J_rotor · N²).
    pub hip_armature_kg_m2: f64,
    pub knee_armature_kg_m2: f64,
    /// Gearbox drag of an unpowered (limp) servo.
    pub limp_damping_n_m_s_per_rad: f64,
    /// The mechanical stops at each servo's `min_rad`/`max_rad`: a stiff spring and damper.
    pub stop_stiffness_n_m_per_rad: f64,
    pub stop_damping_n_m_s_per_rad: f64,
    /// Rapier solver iterations per 1 ms step: 1 runs 3x faster than rapier's default 4 and
    /// moves the trot's speed by under 5 % (SIMULATION.md, section Solver).
    pub solver_iterations: usize,
    /// The ground (`[hardware.sim.physics.terrain]`): flat unless asked otherwise.
    pub terrain: TerrainConfig,
    /// Shoves on the trunk (`[[hardware.sim.physics.pushes]]`): none unless asked.
    pub pushes: Vec<PushConfig>,
}

impl Default for PhysicsParams {
    fn default() -> Self {
        PhysicsParams {
            trunk_mass_kg: 3.1,
            trunk_size_m: [0.4, 0.2, 0.08],
            hip_spacing_m: [0.25, 0.24],
            com_below_hip_m: 0.035,
            thigh_mass_kg: 0.047,
            shank_mass_kg: 0.047,
            foot_radius_m: 0.01,
            friction: 0.8,
            hip_stall_torque_n_m: 2.84,
            knee_stall_torque_n_m: 3.43,
            no_load_speed_deg_s: 461.0,
            proportional_band_deg: 4.0,
            hip_armature_kg_m2: 0.003,
            knee_armature_kg_m2: 0.003,
            limp_damping_n_m_s_per_rad: 0.02,
            stop_stiffness_n_m_per_rad: 100.0,
            stop_damping_n_m_s_per_rad: 1.0,
            solver_iterations: 1,
            terrain: TerrainConfig::default(),
            pushes: Vec::new(),
        }
    }
}

impl PhysicsParams {
    pub(crate) fn validate(&self) -> Result<(), String> {
        let key = |name: &str| format!("hardware.sim.physics.{name}");
        let positive = [
            ("trunk_mass_kg", self.trunk_mass_kg),
            ("trunk_size_m[0]", self.trunk_size_m[0]),
            ("trunk_size_m[1]", self.trunk_size_m[1]),
            ("trunk_size_m[2]", self.trunk_size_m[2]),
            ("hip_spacing_m[0]", self.hip_spacing_m[0]),
            ("hip_spacing_m[1]", self.hip_spacing_m[1]),
            ("thigh_mass_kg", self.thigh_mass_kg),
            ("shank_mass_kg", self.shank_mass_kg),
            ("foot_radius_m", self.foot_radius_m),
            ("friction", self.friction),
            ("hip_stall_torque_n_m", self.hip_stall_torque_n_m),
            ("knee_stall_torque_n_m", self.knee_stall_torque_n_m),
            ("no_load_speed_deg_s", self.no_load_speed_deg_s),
            ("proportional_band_deg", self.proportional_band_deg),
            (
                "stop_stiffness_n_m_per_rad",
                self.stop_stiffness_n_m_per_rad,
            ),
        ];
        for (name, value) in positive {
            check_positive(&key(name), value)?;
        }
        let non_negative = [
            ("com_below_hip_m", self.com_below_hip_m),
            ("hip_armature_kg_m2", self.hip_armature_kg_m2),
            ("knee_armature_kg_m2", self.knee_armature_kg_m2),
            (
                "limp_damping_n_m_s_per_rad",
                self.limp_damping_n_m_s_per_rad,
            ),
            (
                "stop_damping_n_m_s_per_rad",
                self.stop_damping_n_m_s_per_rad,
            ),
        ];
        for (name, value) in non_negative {
            if !(value.is_finite() && value >= 0.0) {
                return Err(format!("{} = {value} must be zero or positive", key(name)));
            }
        }
        if !(1..=16).contains(&self.solver_iterations) {
            return Err(format!(
                "{} = {} must be 1 to 16",
                key("solver_iterations"),
                self.solver_iterations
            ));
        }
        self.terrain.validate()?;
        for (index, push) in self.pushes.iter().enumerate() {
            push.validate(index)?;
        }
        Ok(())
    }
}
