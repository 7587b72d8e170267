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
        let weights = default_weights(gait);
        GaitConfig {
            offsets_cycles: default_offsets_cycles(gait),
            weights_x: weights.x,
            weights_y: weights.y,
            frequency_band_hz: default_frequency_band_hz(gait),
            legs: LegPaths::default(),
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
    fn merged_onto(self, gait: Gait) -> GaitConfig {
        let base = GaitConfig::default_for(gait);
        GaitConfig {
            offsets_cycles: self.offsets_cycles.unwrap_or(base.offsets_cycles),
            weights_x: self.weights_x.unwrap_or(base.weights_x),
            weights_y: self.weights_y.unwrap_or(base.weights_y),
            frequency_band_hz: self.frequency_band_hz.unwrap_or(base.frequency_band_hz),
            legs: self.legs,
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
