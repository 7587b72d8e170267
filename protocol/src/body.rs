//! The robot's legs and joints: their names and their order, defined once for every crate
//! (control core, hardware, operator, configuration files, wire).
//!
//! Leg order everywhere is FL, FR, HL, HR (index 0 to 3); joint order is hip then knee of each
//! leg in that order (index 0 to 7), which is also the default PCA9685 channel order.

use serde::{Deserialize, Serialize};
use std::fmt;

/// Number of legs.
pub const LEG_COUNT: usize = 4;
/// Number of actuated joints (hip and knee per leg): servos, encoders and limit switches.
pub const JOINT_COUNT: usize = 8;

/// The four legs, index 0 to 3.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Leg {
    Fl,
    Fr,
    Hl,
    Hr,
}

impl Leg {
    pub const ALL: [Leg; LEG_COUNT] = [Leg::Fl, Leg::Fr, Leg::Hl, Leg::Hr];

    /// `"fl"`, `"fr"`, `"hl"` or `"hr"`.
    pub const fn name(self) -> &'static str {
        match self {
            Leg::Fl => "fl",
            Leg::Fr => "fr",
            Leg::Hl => "hl",
            Leg::Hr => "hr",
        }
    }

    /// `"FL"`, `"FR"`, `"HL"` or `"HR"`: for people (plots, messages).
    pub const fn label(self) -> &'static str {
        match self {
            Leg::Fl => "FL",
            Leg::Fr => "FR",
            Leg::Hl => "HL",
            Leg::Hr => "HR",
        }
    }

    pub const fn index(self) -> usize {
        self as usize
    }

    /// Left legs are the inner side of a left turn.
    pub const fn is_left(self) -> bool {
        matches!(self, Leg::Fl | Leg::Hl)
    }

    /// The hip and knee of this leg.
    pub const fn joints(self) -> [Joint; 2] {
        [
            Joint::ALL[2 * self.index()],
            Joint::ALL[2 * self.index() + 1],
        ]
    }
}

/// The eight joints in PCA9685 channel order (docs/hardware.md): index 0 to 7.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Joint {
    FlHip,
    FlKnee,
    FrHip,
    FrKnee,
    HlHip,
    HlKnee,
    HrHip,
    HrKnee,
}

impl Joint {
    pub const ALL: [Joint; JOINT_COUNT] = [
        Joint::FlHip,
        Joint::FlKnee,
        Joint::FrHip,
        Joint::FrKnee,
        Joint::HlHip,
        Joint::HlKnee,
        Joint::HrHip,
        Joint::HrKnee,
    ];

    /// e.g. `"fl-hip"`.
    pub const fn name(self) -> &'static str {
        match self {
            Joint::FlHip => "fl-hip",
            Joint::FlKnee => "fl-knee",
            Joint::FrHip => "fr-hip",
            Joint::FrKnee => "fr-knee",
            Joint::HlHip => "hl-hip",
            Joint::HlKnee => "hl-knee",
            Joint::HrHip => "hr-hip",
            Joint::HrKnee => "hr-knee",
        }
    }

    /// Index in [`Joint::ALL`] and in [`JointsFrame::joints`](crate::telemetry::JointsFrame::joints); also the servo channel by default.
    pub const fn index(self) -> usize {
        self as usize
    }

    /// e.g. `"FL hip"`: for people (messages, plots, calibration prompts).
    pub const fn label(self) -> &'static str {
        match self {
            Joint::FlHip => "FL hip",
            Joint::FlKnee => "FL knee",
            Joint::FrHip => "FR hip",
            Joint::FrKnee => "FR knee",
            Joint::HlHip => "HL hip",
            Joint::HlKnee => "HL knee",
            Joint::HrHip => "HR hip",
            Joint::HrKnee => "HR knee",
        }
    }

    /// e.g. `"fl_hip"`: the key of this joint's table in configuration files.
    pub const fn config_key(self) -> &'static str {
        match self {
            Joint::FlHip => "fl_hip",
            Joint::FlKnee => "fl_knee",
            Joint::FrHip => "fr_hip",
            Joint::FrKnee => "fr_knee",
            Joint::HlHip => "hl_hip",
            Joint::HlKnee => "hl_knee",
            Joint::HrHip => "hr_hip",
            Joint::HrKnee => "hr_knee",
        }
    }

    /// The label of joint `index`, or `"unknown joint"` for an index out of range.
    pub fn label_of(index: usize) -> &'static str {
        Joint::ALL.get(index).map_or("unknown joint", |j| j.label())
    }

    pub const fn leg(self) -> Leg {
        Leg::ALL[self.index() / 2]
    }

    pub const fn is_knee(self) -> bool {
        self.index() % 2 == 1
    }

    pub fn from_name(name: &str) -> Option<Joint> {
        Joint::ALL.into_iter().find(|j| j.name() == name)
    }
}

impl fmt::Display for Joint {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_name_follows_the_one_order() {
        for (i, joint) in Joint::ALL.into_iter().enumerate() {
            assert_eq!(joint.index(), i);
            assert_eq!(joint.leg().joints()[i % 2], joint);
            assert_eq!(joint.config_key().replace('_', "-"), joint.name());
            assert_eq!(joint.label().to_lowercase().replace(' ', "-"), joint.name());
        }
        assert_eq!(Joint::label_of(8), "unknown joint");
        for leg in Leg::ALL {
            assert_eq!(leg.label().to_lowercase(), leg.name());
        }
    }
}
