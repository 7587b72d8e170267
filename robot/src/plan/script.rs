//! Plan scripts: a TOML array of timed setpoint changes.
//!
//! ```toml
//! [[step]]
//! at_s = 0.0
//! gait = "trot"
//! frequency_hz = 2.0
//! ```

use crate::core::config::{parse_toml, ConfigError};
use serde::Deserialize;
use std::fmt;
use std::ops::RangeInclusive;
use stoch_protocol::setpoint::range;
use stoch_protocol::{Gait, Setpoints};

/// One step: from `at_s` on, the named fields replace the setpoints in force.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScriptStep {
    pub at_s: f64,
    pub gait: Option<Gait>,
    pub frequency_hz: Option<f64>,
    pub amplitude: Option<f64>,
    pub turn: Option<f64>,
    pub height_m: Option<f64>,
}

/// A whole script.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanScript {
    #[serde(default)]
    pub step: Vec<ScriptStep>,
}

/// A script problem, naming the step (1-based, as a person counts) and the field.
#[derive(Clone, Debug, PartialEq)]
pub struct ScriptError {
    pub step: Option<usize>,
    pub field: String,
    pub message: String,
}

impl fmt::Display for ScriptError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match (self.step, self.field.is_empty()) {
            (Some(step), false) => {
                write!(f, "step {step}, field `{}`: {}", self.field, self.message)
            }
            (Some(step), true) => write!(f, "step {step}: {}", self.message),
            (None, false) => write!(f, "`{}`: {}", self.field, self.message),
            (None, true) => f.write_str(&self.message),
        }
    }
}

impl std::error::Error for ScriptError {}

impl From<ConfigError> for ScriptError {
    /// Turns a path like `step[2].frequency_hz` into step 3, field `frequency_hz`.
    fn from(e: ConfigError) -> Self {
        let parsed = e.key.strip_prefix("step[").and_then(|rest| {
            let (index, field) = rest.split_once(']')?;
            Some((
                index.parse::<usize>().ok()? + 1,
                field.trim_start_matches('.').to_string(),
            ))
        });
        match parsed {
            Some((step, field)) => ScriptError {
                step: Some(step),
                field,
                message: e.message,
            },
            None => ScriptError {
                step: None,
                field: e.key,
                message: e.message,
            },
        }
    }
}

fn check(
    step: usize,
    field: &str,
    value: Option<f64>,
    allowed: &RangeInclusive<f64>,
    unit: &str,
) -> Result<(), ScriptError> {
    match value {
        Some(v) if !(v.is_finite() && allowed.contains(&v)) => Err(ScriptError {
            step: Some(step),
            field: field.to_string(),
            message: format!(
                "{v} is out of range; allowed {:?} to {:?}{unit}",
                allowed.start(),
                allowed.end()
            ),
        }),
        _ => Ok(()),
    }
}

impl PlanScript {
    /// Parses and validates a script.
    pub fn from_toml(text: &str) -> Result<Self, ScriptError> {
        let script: PlanScript = parse_toml(text)?;
        script.validate()?;
        Ok(script)
    }

    fn validate(&self) -> Result<(), ScriptError> {
        if self.step.is_empty() {
            return Err(ScriptError {
                step: None,
                field: "step".into(),
                message: "the script has no steps; add at least one [[step]] with at_s".into(),
            });
        }
        let mut previous_s = 0.0;
        for (i, s) in self.step.iter().enumerate() {
            let n = i + 1;
            if !(s.at_s.is_finite() && s.at_s >= previous_s && s.at_s <= 86_400.0) {
                let message = format!("{} is not allowed; steps need times from {previous_s} s (the previous step) to 86400 s, in order", s.at_s);
                return Err(ScriptError {
                    step: Some(n),
                    field: "at_s".into(),
                    message,
                });
            }
            previous_s = s.at_s;
            check(
                n,
                "frequency_hz",
                s.frequency_hz,
                &range::FREQUENCY_HZ,
                " Hz",
            )?;
            check(n, "amplitude", s.amplitude, &range::AMPLITUDE, "")?;
            check(n, "turn", s.turn, &range::TURN, "")?;
            check(n, "height_m", s.height_m, &range::HEIGHT_M, " m")?;
        }
        Ok(())
    }

    /// Time of the last step, s.
    pub fn last_step_s(&self) -> f64 {
        self.step.last().map_or(0.0, |s| s.at_s)
    }

    /// The setpoints at t = 0: the defaults, walking the first step's gait, with every step at
    /// t = 0 applied, so the run starts in steady state.
    pub fn initial_setpoints(&self) -> Setpoints {
        let mut setpoints = Setpoints {
            gait: self.step.first().and_then(|s| s.gait).unwrap_or(Gait::Trot),
            ..Setpoints::default()
        };
        for step in &self.step[..self.steps_at_start()] {
            step.apply_to(&mut setpoints);
        }
        setpoints
    }

    /// How many leading steps take effect at t = 0.
    pub fn steps_at_start(&self) -> usize {
        self.step.iter().take_while(|s| s.at_s <= 0.0).count()
    }
}

impl ScriptStep {
    /// The first tick at or after `at_s` at `rate_hz`.
    pub fn first_tick(&self, rate_hz: f64) -> u64 {
        (self.at_s * rate_hz - 1e-9).ceil().max(0.0) as u64
    }

    pub fn apply_to(&self, setpoints: &mut Setpoints) {
        if let Some(g) = self.gait {
            setpoints.gait = g;
        }
        let fields = [
            (self.frequency_hz, &mut setpoints.frequency_hz),
            (self.amplitude, &mut setpoints.amplitude),
            (self.turn, &mut setpoints.turn),
            (self.height_m, &mut setpoints.height_m),
        ];
        for (value, slot) in fields {
            if let Some(v) = value {
                *slot = v;
            }
        }
    }
}
