//! The gait table (docs/control-law.md, section Gait table): phase offsets and per-leg path weights
//! for each gait.

use super::geometry::LEG_COUNT;
use super::trajectory::PathWeights;
use stoch_protocol::Gait;

/// The default trot path. x is fitted to Stoch's recorded trot for 0.12 + 0.12 m links (0.138 m
/// stance sweep). y is re-fitted (least squares over the same basis) to a flat stance: the
/// recorded y dips 1.5 cm in the first 45° of stance and rises 1.9 cm after it, which on the
/// simulated robot throws the trunk up at twice the stride frequency, so the stance feet carry
/// almost no load mid-stance, exactly when they sweep fastest, and slip (trot 0.27 m/s at
/// 2.5 Hz instead of 0.6). The flat stance (within 5 mm over the first 58 % of the cycle, where
/// x sweeps back) lifts the foot 2.7 cm in swing (SIMULATION.md, section Trot).
pub const DEFAULT_WEIGHTS: PathWeights = PathWeights {
    x: [0.0000, 0.0638, 0.0173, 0.0045, -0.0075, 0.0015],
    y: [-0.20342, 0.00231, -0.0108, -0.00572, -0.00242, 0.00156],
};

/// Stoch's trot path as recorded (x and y), before the flat-stance fit of [`DEFAULT_WEIGHTS`].
pub const RECORDED_TROT_WEIGHTS: PathWeights = PathWeights {
    x: [0.0000, 0.0638, 0.0173, 0.0045, -0.0075, 0.0015],
    y: [-0.2000, -0.0020, -0.0149, -0.0013, -0.0046, -0.0029],
};

/// The core's fallback path for `bound`, `gallop` and `pronk` (their configured defaults are
/// the pitch-compensating front and hind paths of `core::config::gaits`, which walk forward
/// where this one creeps back or hops in place): stance 75 % of the cycle (flat within
/// 1.1 cm), a 0.069 m sweep and a 1.9 cm lift. With the trot's 58 % stance a fore or hind pair
/// (or all four feet) is in the air for 42 % of the cycle with the centre of mass 0.125 m
/// from the support line, and the trunk tips over within 2 s; with 75 % every pair overlaps
/// the other for a quarter of the cycle (SIMULATION.md, section Bound, gallop and pronk).
pub const HIGH_DUTY_WEIGHTS: PathWeights = PathWeights {
    x: [0.0, 0.02247, 0.02095, 0.0111, -0.00091, -0.00322],
    y: [-0.20678, 0.00443, -0.004, 0.00051, -0.0047, -0.00253],
};

/// The rocking path of `pace`: the leg is shortest at mid-stance (y −16.4 cm at 120°) and
/// longest around lift-off and through the swing (−20.2 cm), a 3.9 cm leg-length swing, with a
/// 0.085 m back-sweep over the first 68 % of the cycle centred 1 cm ahead of the hip. Least squares
/// over the basis to a 70 % stance whose height rises 4 cm mid-stance and a 1 cm swing lift.
/// With a lateral pair swinging, only the other pair, 0.12 m to the side of the centre of mass,
/// carries the trunk; with the trot's flat stance the trunk rolled towards the swinging side,
/// the swing feet dragged forward on the floor and the pace walked backwards. Here the stance
/// pair is at its shortest while the other pair swings (its swing is 72° to 180° of this leg's
/// phase), so it lowers its own side: the trunk rolls towards the feet that carry it, the
/// swinging side is the high one and its feet clear the floor (SIMULATION.md, section Pace).
pub const ROCKING_PACE_WEIGHTS: PathWeights = PathWeights {
    x: [0.01019, 0.02976, 0.02115, 0.01191, -0.00426, -0.00396],
    y: [-0.18576, -0.01121, 0.01583, -0.00059, -0.00303, -0.0011],
};

/// The high-step, short-stride path of `modified-trot-1`.
pub const HIGH_STEP_WEIGHTS: PathWeights = PathWeights {
    x: [0.0, 0.0165, 0.0054, 0.0025, -0.0035, -0.0002],
    y: [-0.1847, 0.0081, -0.0249, -0.0128, -0.0093, 0.0031],
};

/// Default phase leads Φ in FL, FR, HL, HR order, in cycles (Φ_i = 2π × cycles).
pub fn default_offsets_cycles(gait: Gait) -> [f64; LEG_COUNT] {
    match gait {
        Gait::Trot | Gait::ModifiedTrot1 => [0.0, 0.5, 0.5, 0.0],
        Gait::Bound => [0.0, 0.0, 0.5, 0.5],
        Gait::Walk => [0.0, 0.5, 0.25, 0.75],
        Gait::Gallop => [0.0, 0.9, 0.4, 0.5],
        Gait::ModifiedTrot2 => [0.0, 0.5, 0.6, 0.1],
        Gait::Pace => [0.0, 0.5, 0.0, 0.5],
        Gait::Pronk => [0.0, 0.0, 0.0, 0.0],
    }
}

/// Default path weights of a gait (the same for every leg).
pub fn default_weights(gait: Gait) -> PathWeights {
    match gait {
        Gait::ModifiedTrot1 => HIGH_STEP_WEIGHTS,
        Gait::Bound | Gait::Gallop | Gait::Pronk => HIGH_DUTY_WEIGHTS,
        Gait::Pace => ROCKING_PACE_WEIGHTS,
        _ => DEFAULT_WEIGHTS,
    }
}

/// Recommended stride-frequency band of a gait, Hz (advisory: shown to the operator).
pub fn default_frequency_band_hz(gait: Gait) -> [f64; 2] {
    match gait {
        Gait::Walk => [0.5, 1.5],
        Gait::Bound | Gait::Gallop => [1.5, 2.5],
        _ => [1.0, 2.5],
    }
}

/// One gait, resolved for the controller.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GaitParams {
    /// Φ_i in radians, FL first.
    pub offsets_rad: [f64; LEG_COUNT],
    pub weights: [PathWeights; LEG_COUNT],
    pub frequency_band_hz: [f64; 2],
}

/// Every gait, indexed by [`Gait::index`], so lookup in the tick is an array index.
#[derive(Clone, Debug, PartialEq)]
pub struct GaitTable {
    gaits: [GaitParams; Gait::ALL.len()],
}

impl GaitTable {
    pub fn new(gaits: [GaitParams; Gait::ALL.len()]) -> Self {
        GaitTable { gaits }
    }

    pub fn get(&self, gait: Gait) -> &GaitParams {
        &self.gaits[gait.index()]
    }
}
