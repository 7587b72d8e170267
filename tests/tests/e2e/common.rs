//! What the e2e tests share: a robot configuration with short safety times, and status checks.

use stoch_protocol::{RobotMode, Status, Watchdog};

/// Watchdog stages sooner than the defaults (0.5 s stand, 10 s sit, 3 s to stop), to keep the
/// suite short.
pub const SIT_AFTER_S: f64 = 3.0;
pub const STOP_TIMEOUT_S: f64 = 1.0;
pub const STAND_AFTER_S: f64 = 0.5;

pub fn fast_safety() -> String {
    format!(
        "[safety]\nstand_after_s = {STAND_AFTER_S}\nsit_after_s = {SIT_AFTER_S}\n\
         stop_timeout_s = {STOP_TIMEOUT_S}\n"
    )
}

/// Walking for `operator` with the watchdog ok.
pub fn walking_for(operator: &str) -> impl Fn(&Status) -> bool + '_ {
    move |s| {
        s.mode == RobotMode::Walk
            && s.watchdog == Watchdog::Ok
            && s.active_operator.as_deref() == Some(operator)
    }
}

/// Seconds from `from` to `to`.
pub fn secs(from: std::time::Instant, to: std::time::Instant) -> f64 {
    to.saturating_duration_since(from).as_secs_f64()
}
