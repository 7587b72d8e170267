//! The gait table as configuration: offsets, path weights and frequency bands per gait.
//!
//! A file may override any part of any gait; what it leaves out keeps *that gait's* default,
//! so the file is read as overrides and merged onto the defaults.

use crate::core::gait::{default_frequency_band_hz, default_offsets_cycles, default_weights};
use crate::core::trajectory::{BasisWeights, PathWeights};
use serde::{Deserialize, Serialize};
use stoch_protocol::Gait;

/// Path weights over the basis `[1, cos φ, sin φ, cos 2φ, sin 2φ, sin 3φ]`, metres.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PathWeightsConfig {
    pub weights_x: BasisWeights,
    pub weights_y: BasisWeights,
}

impl From<PathWeightsConfig> for PathWeights {
    fn from(w: PathWeightsConfig) -> Self {
        PathWeights {
            x: w.weights_x,
            y: w.weights_y,
        }
    }
}

/// Optional per-leg path weights that replace the gait's for that leg.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LegPaths {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fl: Option<PathWeightsConfig>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fr: Option<PathWeightsConfig>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub hl: Option<PathWeightsConfig>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub hr: Option<PathWeightsConfig>,
}

impl LegPaths {
    pub fn in_leg_order(&self) -> [Option<PathWeightsConfig>; 4] {
        [self.fl, self.fr, self.hl, self.hr]
    }
}

/// The hind legs' path of `bound` and `gallop` (their shared weights): the high-duty 75 %
/// stance and 0.07 m sweep, with the stance 1 cm shallower (y ≈ −0.197 m) and a low 2 cm swing.
/// With the front path below this holds the trunk about 3.5° nose-up between front and hind
/// pair, against the nose-down pitch of the front swing (SIMULATION.md, section Bound, gallop
/// and pronk).
pub const PITCH_COMP_HIND: PathWeightsConfig = PathWeightsConfig {
    weights_x: [0.0004, 0.0196, 0.0185, 0.00984, -0.00067, -0.00286],
    weights_y: [-0.19729, 0.00372, -0.0034, 0.00039, -0.00398, -0.00213],
};

/// The front legs' path of `bound` and `gallop`: the same x as [`PITCH_COMP_HIND`], y fitted to
/// a 0.5 cm deeper stance and a 9 cm half-sine swing target, which the six-term basis turns into
/// a swing top 6 cm above mid-stance and a stance that reaches 4 cm below the touchdown point
/// early on. While the front pair swings only the hind pair carries the trunk, 0.125 m behind
/// the centre of mass, and the front hips drop (1.3 cm traced with the old 1.9 cm lift): the
/// high swing clears that drop, and the deep early stance lifts the front back up after it.
/// Both were needed: with the old front path the swing feet dragged forward on the floor and
/// the bound crept backwards.
pub const PITCH_COMP_FRONT: PathWeightsConfig = PathWeightsConfig {
    weights_x: [0.0004, 0.0196, 0.0185, 0.00984, -0.00067, -0.00286],
    weights_y: [-0.2028, 0.01676, -0.01528, 0.00177, -0.01791, -0.00958],
};

/// The per-leg paths a gait has by default: the pitch-compensating front path for the gaits
/// whose front pair swings together (bound, gallop, pronk). Pronk pitches like a bound (with the
/// high-duty path its hind pair lands about half a cycle after the front at 1.5 and 2 Hz, and
/// the trunk pitches 6 to 11° rms) and walks forward on the same pair of paths.
pub fn default_legs(gait: Gait) -> LegPaths {
    match gait {
        Gait::Bound | Gait::Gallop | Gait::Pronk => LegPaths {
            fl: Some(PITCH_COMP_FRONT),
            fr: Some(PITCH_COMP_FRONT),
            ..LegPaths::default()
        },
        _ => LegPaths::default(),
    }
}

/// The shared path weights a gait has by default (the hind path where [`default_legs`] gives
/// the front legs their own).
fn default_shared_weights(gait: Gait) -> PathWeights {
    match gait {
        Gait::Bound | Gait::Gallop | Gait::Pronk => PITCH_COMP_HIND.into(),
        _ => default_weights(gait),
    }
}

/// One gait.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GaitConfig {
    /// Phase leads Φ in FL, FR, HL, HR order, in cycles (Φ = 2π × cycles).
    pub offsets_cycles: [f64; 4],
    pub weights_x: BasisWeights,
    pub weights_y: BasisWeights,
    /// Recommended stride-frequency band, Hz (advisory; shown to the operator).
    pub frequency_band_hz: [f64; 2],
    #[serde(skip_serializing_if = "legs_are_default")]
    pub legs: LegPaths,
}

fn legs_are_default(legs: &LegPaths) -> bool {
    *legs == LegPaths::default()
}

impl GaitConfig {
    pub fn default_for(gait: Gait) -> Self {
        let weights = default_shared_weights(gait);
        GaitConfig {
            offsets_cycles: default_offsets_cycles(gait),
            weights_x: weights.x,
            weights_y: weights.y,
            frequency_band_hz: default_frequency_band_hz(gait),
            legs: default_legs(gait),
        }
    }
}

/// What a file may say about one gait.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(default, deny_unknown_fields)]
struct GaitOverride {
    offsets_cycles: Option<[f64; 4]>,
    weights_x: Option<BasisWeights>,
    weights_y: Option<BasisWeights>,
    frequency_band_hz: Option<[f64; 2]>,
    legs: LegPaths,
}

impl GaitOverride {
    /// A leg the file names takes the file's path. A leg it leaves out keeps the default's
    /// per-leg path only while the file leaves the gait's shared weights alone too: a file that
    /// sets `weights_x` or `weights_y` means that path for every leg it does not name.
    fn merged_onto(self, gait: Gait) -> GaitConfig {
        let base = GaitConfig::default_for(gait);
        let keeps_default_legs = self.weights_x.is_none() && self.weights_y.is_none();
        let leg = |ours: Option<PathWeightsConfig>, default: Option<PathWeightsConfig>| {
            ours.or(default.filter(|_| keeps_default_legs))
        };
        let legs = LegPaths {
            fl: leg(self.legs.fl, base.legs.fl),
            fr: leg(self.legs.fr, base.legs.fr),
            hl: leg(self.legs.hl, base.legs.hl),
            hr: leg(self.legs.hr, base.legs.hr),
        };
        GaitConfig {
            offsets_cycles: self.offsets_cycles.unwrap_or(base.offsets_cycles),
            weights_x: self.weights_x.unwrap_or(base.weights_x),
            weights_y: self.weights_y.unwrap_or(base.weights_y),
            frequency_band_hz: self.frequency_band_hz.unwrap_or(base.frequency_band_hz),
            legs,
        }
    }
}

macro_rules! gait_table {
    ($($field:ident => $gait:ident, $name:literal;)*) => {
        /// Every gait of the gait table (docs/control-law.md, section Gait table), keyed by its wire
        /// name.
        #[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
        #[serde(from = "GaitOverrides")]
        pub struct GaitsConfig {
            $(#[serde(rename = $name)] pub $field: GaitConfig,)*
        }

        #[derive(Default, Deserialize)]
        #[serde(default, deny_unknown_fields)]
        struct GaitOverrides {
            $(#[serde(rename = $name)] $field: GaitOverride,)*
        }

        impl From<GaitOverrides> for GaitsConfig {
            fn from(o: GaitOverrides) -> Self {
                GaitsConfig { $($field: o.$field.merged_onto(Gait::$gait),)* }
            }
        }

        impl Default for GaitsConfig {
            fn default() -> Self {
                GaitOverrides::default().into()
            }
        }

        impl GaitsConfig {
            pub fn get(&self, gait: Gait) -> &GaitConfig {
                match gait { $(Gait::$gait => &self.$field,)* }
            }
        }
    };
}

gait_table! {
    trot => Trot, "trot";
    bound => Bound, "bound";
    walk => Walk, "walk";
    gallop => Gallop, "gallop";
    modified_trot_1 => ModifiedTrot1, "modified-trot-1";
    modified_trot_2 => ModifiedTrot2, "modified-trot-2";
    pace => Pace, "pace";
    pronk => Pronk, "pronk";
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::config::parse_toml;
    use crate::core::gait::ROCKING_PACE_WEIGHTS;
    use crate::core::trajectory::basis;

    fn gaits(text: &str) -> GaitsConfig {
        parse_toml(text).expect("a valid gaits table")
    }

    #[test]
    fn bound_gallop_and_pronk_default_to_the_pitch_compensating_front_path() {
        for gait in [Gait::Bound, Gait::Gallop, Gait::Pronk] {
            let gc = GaitConfig::default_for(gait);
            assert_eq!(gc.legs.fl, Some(PITCH_COMP_FRONT));
            assert_eq!(gc.legs.fr, Some(PITCH_COMP_FRONT));
            assert_eq!((gc.legs.hl, gc.legs.hr), (None, None));
            assert_eq!(gc.weights_y, PITCH_COMP_HIND.weights_y);
        }
    }

    #[test]
    fn pace_defaults_to_the_rocking_path_on_every_leg() {
        let gc = GaitConfig::default_for(Gait::Pace);
        assert_eq!(gc.legs, LegPaths::default());
        assert_eq!(gc.weights_x, ROCKING_PACE_WEIGHTS.x);
        assert_eq!(gc.weights_y, ROCKING_PACE_WEIGHTS.y);
        assert_eq!(gc.offsets_cycles, [0.0, 0.5, 0.0, 0.5]);
    }

    /// The rocking pace's shape, which the roll mechanics need (SIMULATION.md, section Pace):
    /// the leg is shortest at mid-stance, while the other lateral pair swings, by more than 3 cm,
    /// and the foot sweeps back over that part of the cycle.
    #[test]
    fn the_rocking_pace_path_is_shortest_at_mid_stance() {
        let path = |w: &[f64; 6], phase_rad: f64| {
            w.iter()
                .zip(basis(phase_rad))
                .map(|(a, b)| a * b)
                .sum::<f64>()
        };
        let y = |deg: f64| path(&ROCKING_PACE_WEIGHTS.y, deg.to_radians());
        let x = |deg: f64| path(&ROCKING_PACE_WEIGHTS.x, deg.to_radians());
        assert!(
            y(120.0) - y(0.0) > 0.03,
            "shorter at mid-stance than at touchdown"
        );
        assert!(
            y(120.0) - y(285.0) > 0.035,
            "shorter at mid-stance than in swing"
        );
        assert!(x(0.0) - x(240.0) > 0.08, "the stance sweeps back");
        assert!(x(300.0) > x(270.0), "the swing returns forward");
    }

    #[test]
    fn a_file_that_leaves_a_gait_out_keeps_its_default_legs() {
        let parsed = gaits("[trot]\nfrequency_band_hz = [1.0, 2.0]\n");
        assert_eq!(parsed.bound, GaitConfig::default_for(Gait::Bound));
        let band_only = gaits("[bound]\nfrequency_band_hz = [1.0, 2.0]\n");
        assert_eq!(band_only.bound.legs, default_legs(Gait::Bound));
    }

    #[test]
    fn a_file_naming_one_leg_keeps_the_other_default_legs() {
        let parsed = gaits(
            "[bound.legs.fl]\nweights_x = [0, 0, 0, 0, 0, 0]\nweights_y = [-0.2, 0, 0, 0, 0, 0]\n",
        );
        assert_eq!(parsed.bound.legs.fl.map(|p| p.weights_y[0]), Some(-0.2));
        assert_eq!(parsed.bound.legs.fr, Some(PITCH_COMP_FRONT));
    }

    #[test]
    fn a_file_setting_the_shared_path_applies_it_to_every_leg_it_does_not_name() {
        let parsed = gaits("[gallop]\nweights_y = [-0.2, 0, 0, 0, 0, 0]\n");
        assert_eq!(parsed.gallop.legs, LegPaths::default());
        assert_eq!(parsed.gallop.weights_x, PITCH_COMP_HIND.weights_x);
    }
}
