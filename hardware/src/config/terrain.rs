//! `[hardware.sim.physics.terrain]` and `[[hardware.sim.physics.pushes]]`: the ground the physics
//! plant's robot stands on and the shoves it receives (SIMULATION.md, section Terrain and pushes).
//! The defaults, a flat floor and no pushes, are the plant as it was before these keys existed.

use serde::{Deserialize, Serialize};

/// Slopes steeper than this are refused: the 0.8 friction holds up to 38.7°, and the legs, which
/// have no abduction, reach their stops well before that on a side slope.
pub const MAX_SLOPE_DEG: f64 = 30.0;
/// Rough-terrain and step heights above this are refused: the feet stand 0.2 m below the hips.
pub const MAX_TERRAIN_HEIGHT_M: f64 = 0.1;
/// A heightfield of more cells a side than this is refused (2000² heights are 32 MB).
pub const MAX_ROUGH_CELLS_PER_SIDE: f64 = 2000.0;
/// Pushes larger than this are refused: 20 N·s sends the 3.5 kg robot off at about 6 m/s.
pub const MAX_PUSH_N_S: f64 = 20.0;

/// What the ground is.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TerrainKind {
    /// A level floor at z = 0 (the default).
    #[default]
    Flat,
    /// A plane through the start point tilted by `slope_pitch_deg` and `slope_roll_deg`.
    Slope,
    /// A seeded pseudo-random heightfield of `rough_size_m` square around the start, on a level
    /// floor `rough_amplitude_m` below z = 0 that catches a robot walking off its edge.
    Rough,
    /// A level floor with a step of `step_height_m` at `step_distance_m` ahead of the start,
    /// spanning the width.
    Step,
}

impl TerrainKind {
    pub fn name(self) -> &'static str {
        match self {
            TerrainKind::Flat => "flat",
            TerrainKind::Slope => "slope",
            TerrainKind::Rough => "rough",
            TerrainKind::Step => "step",
        }
    }
}

/// The ground. Every key is validated whatever `kind` is; only the keys of `kind` are used.
/// World frame: x forward at start, y left, z up, origin on the ground under the start point.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TerrainConfig {
    pub kind: TerrainKind,
    /// The slope's attitude as a trunk's would be (rapier's ZYX Euler angles, the convention of
    /// `telemetry/body`): positive pitch is downhill ahead, positive roll is the left side up. A
    /// robot standing on it settles at about this pitch and roll.
    pub slope_pitch_deg: f64,
    pub slope_roll_deg: f64,
    /// Largest height of the rough terrain above or below z = 0: heights are uniform in
    /// [−amplitude, +amplitude] at each grid vertex, linear in between.
    pub rough_amplitude_m: f64,
    /// Spacing of the heightfield's grid vertices.
    pub rough_cell_m: f64,
    /// Side of the square heightfield, centred on the start point (the robot walks at up to
    /// 0.5 m/s: 20 m is 20 s in any direction).
    pub rough_size_m: f64,
    /// Seed of the heights: equal seeds give equal terrain, bit for bit.
    pub rough_seed: u64,
    /// Height of the step's top above the floor (negative: a step down).
    pub step_height_m: f64,
    /// Distance of the step's edge ahead of the start point (negative: the robot starts on it).
    pub step_distance_m: f64,
}

impl Default for TerrainConfig {
    fn default() -> Self {
        TerrainConfig {
            kind: TerrainKind::Flat,
            slope_pitch_deg: 0.0,
            slope_roll_deg: 0.0,
            rough_amplitude_m: 0.01,
            rough_cell_m: 0.05,
            rough_size_m: 20.0,
            rough_seed: 7,
            step_height_m: 0.03,
            step_distance_m: 0.5,
        }
    }
}

/// The frame a push's impulse is given in.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PushFrame {
    /// The trunk's heading at the push: x forward along the trunk's yaw, y to its left, both
    /// horizontal, z up. `[0, 3, 0]` is a sideways shove whatever way the robot faces or leans.
    #[default]
    Heading,
    /// The world frame (x forward at start, y left, z up).
    World,
}

/// An impulse on the trunk's centre of mass at a simulated time: the plant applies it as the
/// force `impulse / dt` over the 1 ms physics step that starts nearest `time_s`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PushConfig {
    /// Simulated time since the plant was built (the simulated world's clock).
    pub time_s: f64,
    /// The impulse, in `frame`.
    pub impulse_n_s: [f64; 3],
    #[serde(default)]
    pub frame: PushFrame,
}

impl TerrainConfig {
    pub(crate) fn validate(&self) -> Result<(), String> {
        let key = |name: &str| format!("hardware.sim.physics.terrain.{name}");
        for (name, value) in [
            ("slope_pitch_deg", self.slope_pitch_deg),
            ("slope_roll_deg", self.slope_roll_deg),
        ] {
            if !(value.is_finite() && value.abs() <= MAX_SLOPE_DEG) {
                return Err(format!(
                    "{} = {value} must be within ±{MAX_SLOPE_DEG} degrees",
                    key(name)
                ));
            }
        }
        let amplitude = self.rough_amplitude_m;
        if !(amplitude.is_finite() && amplitude > 0.0 && amplitude <= MAX_TERRAIN_HEIGHT_M) {
            return Err(format!(
                "{} = {amplitude} must be above 0 and at most {MAX_TERRAIN_HEIGHT_M} m",
                key("rough_amplitude_m")
            ));
        }
        let cell = self.rough_cell_m;
        if !(cell.is_finite() && (0.01..=1.0).contains(&cell)) {
            return Err(format!(
                "{} = {cell} must be 0.01 to 1 m",
                key("rough_cell_m")
            ));
        }
        let size = self.rough_size_m;
        if !(size.is_finite() && size >= 1.0 && size / cell <= MAX_ROUGH_CELLS_PER_SIDE) {
            return Err(format!(
                "{} = {size} must be at least 1 m and at most {MAX_ROUGH_CELLS_PER_SIDE} cells \
                 of rough_cell_m = {cell} m",
                key("rough_size_m")
            ));
        }
        let height = self.step_height_m;
        if !(height.is_finite() && height.abs() <= MAX_TERRAIN_HEIGHT_M) {
            return Err(format!(
                "{} = {height} must be within ±{MAX_TERRAIN_HEIGHT_M} m",
                key("step_height_m")
            ));
        }
        let distance = self.step_distance_m;
        if !(distance.is_finite() && distance.abs() <= 20.0) {
            return Err(format!(
                "{} = {distance} must be within ±20 m",
                key("step_distance_m")
            ));
        }
        Ok(())
    }
}

impl PushConfig {
    /// `index` is the push's place in `pushes`, for the message.
    pub(crate) fn validate(&self, index: usize) -> Result<(), String> {
        let key = |name: &str| format!("hardware.sim.physics.pushes[{index}].{name}");
        if !(self.time_s.is_finite() && self.time_s >= 0.0) {
            return Err(format!(
                "{} = {} must be zero or positive",
                key("time_s"),
                self.time_s
            ));
        }
        let [x, y, z] = self.impulse_n_s;
        let magnitude = (x * x + y * y + z * z).sqrt();
        if !(magnitude.is_finite() && magnitude <= MAX_PUSH_N_S) {
            return Err(format!(
                "{} = {:?} must be finite and at most {MAX_PUSH_N_S} N·s in magnitude",
                key("impulse_n_s"),
                self.impulse_n_s
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::HardwareConfig;

    fn parse(text: &str) -> HardwareConfig {
        toml::from_str(text).expect("the table parses")
    }

    fn error_of(config: &HardwareConfig) -> String {
        config.validate().expect_err("the value must be refused")
    }

    #[test]
    fn defaults_are_a_flat_floor_without_pushes() {
        let config = HardwareConfig::default();
        assert_eq!(config.sim.physics.terrain.kind, TerrainKind::Flat);
        assert!(config.sim.physics.pushes.is_empty());
        assert_eq!(config.validate(), Ok(()));
    }

    #[test]
    fn terrain_and_pushes_parse_from_toml() {
        let config = parse(
            "[sim.physics.terrain]\nkind = \"slope\"\nslope_roll_deg = 10.0\n\
             [[sim.physics.pushes]]\ntime_s = 5.0\nimpulse_n_s = [0.0, 3.0, 0.0]\n\
             [[sim.physics.pushes]]\ntime_s = 6.0\nimpulse_n_s = [1.0, 0.0, 0.0]\n\
             frame = \"world\"\n",
        );
        let physics = &config.sim.physics;
        assert_eq!(physics.terrain.kind, TerrainKind::Slope);
        assert_eq!(physics.terrain.slope_roll_deg, 10.0);
        assert_eq!(
            physics.terrain.rough_cell_m, 0.05,
            "unset keys keep defaults"
        );
        assert_eq!(physics.pushes.len(), 2);
        assert_eq!(physics.pushes[0].frame, PushFrame::Heading);
        assert_eq!(physics.pushes[1].frame, PushFrame::World);
        assert_eq!(config.validate(), Ok(()));
        let text = toml::to_string(&config).expect("serialises");
        assert_eq!(parse(&text), config, "round trip");
    }

    #[test]
    fn unknown_kinds_and_keys_are_refused() {
        let err = toml::from_str::<HardwareConfig>("[sim.physics.terrain]\nkind = \"hilly\"\n")
            .expect_err("no such terrain");
        assert!(err.to_string().contains("hilly"), "{err}");
        let err = toml::from_str::<HardwareConfig>("[sim.physics.terrain]\nslope_deg = 3.0\n")
            .expect_err("misspelt key");
        assert!(err.to_string().contains("slope_deg"), "{err}");
        let err = toml::from_str::<HardwareConfig>("[[sim.physics.pushes]]\ntime_s = 1.0\n")
            .expect_err("a push needs its impulse");
        assert!(err.to_string().contains("impulse_n_s"), "{err}");
    }

    #[test]
    fn every_bad_terrain_value_is_named_by_its_key() {
        type Spoil = fn(&mut TerrainConfig);
        let cases: [(&str, Spoil); 9] = [
            ("terrain.slope_pitch_deg", |t| t.slope_pitch_deg = 31.0),
            ("terrain.slope_roll_deg", |t| t.slope_roll_deg = f64::NAN),
            ("terrain.rough_amplitude_m", |t| t.rough_amplitude_m = 0.0),
            ("terrain.rough_amplitude_m", |t| t.rough_amplitude_m = 0.2),
            ("terrain.rough_cell_m", |t| t.rough_cell_m = 0.001),
            ("terrain.rough_size_m", |t| t.rough_size_m = 0.5),
            ("terrain.rough_size_m", |t| t.rough_size_m = 200.0),
            ("terrain.step_height_m", |t| t.step_height_m = -0.3),
            ("terrain.step_distance_m", |t| {
                t.step_distance_m = f64::INFINITY
            }),
        ];
        for (key, spoil) in cases {
            let mut config = HardwareConfig::default();
            spoil(&mut config.sim.physics.terrain);
            let err = error_of(&config);
            assert!(
                err.starts_with(&format!("hardware.sim.physics.{key} = ")),
                "{key}: {err}"
            );
        }
        let mut config = HardwareConfig::default();
        config.sim.physics.terrain.slope_roll_deg = -30.0;
        config.sim.physics.terrain.step_height_m = -0.05;
        config.sim.physics.terrain.step_distance_m = -1.0;
        assert_eq!(
            config.validate(),
            Ok(()),
            "limits and negative steps are valid"
        );
    }

    #[test]
    fn bad_pushes_are_named_with_their_index() {
        let push = |time_s, impulse_n_s| PushConfig {
            time_s,
            impulse_n_s,
            frame: PushFrame::Heading,
        };
        let mut config = HardwareConfig::default();
        config.sim.physics.pushes = vec![push(1.0, [0.0, 3.0, 0.0]), push(-1.0, [0.0; 3])];
        let err = error_of(&config);
        assert!(
            err.starts_with("hardware.sim.physics.pushes[1].time_s = -1"),
            "{err}"
        );
        config.sim.physics.pushes[1] = push(2.0, [0.0, f64::NAN, 0.0]);
        let err = error_of(&config);
        assert!(
            err.starts_with("hardware.sim.physics.pushes[1].impulse_n_s = "),
            "{err}"
        );
        config.sim.physics.pushes[1] = push(2.0, [15.0, 15.0, 0.0]);
        assert!(error_of(&config).contains("at most 20 N·s"));
        config.sim.physics.pushes[1] = push(0.0, [0.0, 0.0, -20.0]);
        assert_eq!(config.validate(), Ok(()));
    }
}
