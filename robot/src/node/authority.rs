//! Control authority: at most one operator holds control, and only its setpoint and mode
//! commands (and anyone's `estop`) are obeyed while it does (protocol/PROTOCOL.md, section
//! Operators, heartbeats and control authority).
//!
//! This is the "who"; the "when" (the lease lapsing) is decided by the loop's watchdog on the
//! loop's clock, and reported back with the epoch it judged, so a lapse is only ever applied to
//! the holder it was about.

use stoch_protocol::status::ControlCause;
use stoch_protocol::{Command, Mode};

/// Who holds control, and a counter that changes whenever that changes.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Control {
    holder: Option<String>,
    epoch: u64,
}

impl Control {
    pub fn holder(&self) -> Option<&str> {
        self.holder.as_deref()
    }

    /// Bumped at every change of holder (to another operator or to none).
    pub fn epoch(&self) -> u64 {
        self.epoch
    }

    pub fn is_held_by(&self, operator: &str) -> bool {
        self.holder.as_deref() == Some(operator)
    }

    /// Hands control to `to` (or frees it); returns the previous holder.
    pub fn set(&mut self, to: Option<&str>) -> Option<String> {
        self.epoch += 1;
        std::mem::replace(&mut self.holder, to.map(str::to_string))
    }

    /// Whether a setpoint or mode command from `sender` may act: always while control is free,
    /// always for `estop`, otherwise only from the holder. `Err` carries the holder.
    pub fn permits(&self, command: &Command, sender: Option<&str>) -> Result<(), &str> {
        match (&self.holder, command) {
            (None, _) | (_, Command::Mode(Mode::Estop)) => Ok(()),
            (Some(holder), _) if sender == Some(holder.as_str()) => Ok(()),
            (Some(holder), _) => Err(holder),
        }
    }
}

/// The rejection sentence for a command from someone other than the holder.
pub fn not_in_control(robot: &str, key: &str, holder: &str, sender: Option<&str>) -> String {
    let tail = match sender {
        Some(_) => String::new(),
        None => " (this command named no operator: send your operator id as the sample's \
                 attachment)"
            .to_string(),
    };
    format!("{key}: {robot} is controlled by {holder}; take control to drive it{tail}")
}

/// The sentence of a `control` event.
pub fn change_sentence(from: Option<&str>, to: Option<&str>, cause: ControlCause) -> String {
    match (from, to, cause) {
        (None, Some(to), ControlCause::FirstHeartbeat) => {
            format!("{to} took control (control was free and its heartbeats arrived)")
        }
        (Some(from), Some(to), _) => format!("{to} took control from {from}"),
        (None, Some(to), _) => format!("{to} took control (control was free)"),
        (Some(from), None, ControlCause::TokenGone) => format!(
            "{from}'s liveliness token went away: its control lapsed, the robot stops stepping \
             and stands, and control is free"
        ),
        (Some(from), None, _) => format!(
            "{from}'s heartbeats stopped for the watchdog's stand time: its control lapsed, the \
             robot stops stepping and stands, and control is free"
        ),
        (None, None, _) => "control is free".to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_the_holder_drives_and_anyone_may_estop() {
        let mut c = Control::default();
        let walk = Command::Mode(Mode::Walk);
        assert_eq!(c.permits(&walk, None), Ok(()), "free: anyone");
        assert_eq!(c.set(Some("a")), None);
        assert_eq!(c.epoch(), 1);
        assert_eq!(c.permits(&walk, Some("a")), Ok(()));
        assert_eq!(c.permits(&walk, Some("b")), Err("a"));
        assert_eq!(c.permits(&Command::Frequency(1.0), None), Err("a"));
        assert_eq!(c.permits(&Command::Mode(Mode::Estop), Some("b")), Ok(()));
        assert_eq!(c.permits(&Command::Mode(Mode::Estop), None), Ok(()));
        assert_eq!(c.permits(&Command::Mode(Mode::Reset), Some("b")), Err("a"));
        assert_eq!(c.set(None).as_deref(), Some("a"));
        assert_eq!(c.epoch(), 2);
    }

    #[test]
    fn the_rejection_names_the_holder() {
        assert_eq!(
            not_in_control("stoch", "cmd/frequency", "laptop-a", Some("tablet")),
            "cmd/frequency: stoch is controlled by laptop-a; take control to drive it"
        );
        assert!(not_in_control("stoch", "cmd/mode", "laptop-a", None).contains("attachment"));
    }
}
