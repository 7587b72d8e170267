//! The ratatui dashboard: one [`App`] state, a pure reducer ([`App::apply`]), a pure
//! [`render`](mod@render), and an I/O shell ([`shell`]) that feeds terminal keys and zenoh samples into the
//! reducer and carries out its effects (publish, switch robot, quit).

pub mod app;
pub mod authority;
pub mod body;
pub mod body_panel;
pub mod drive;
pub mod estop;
pub mod keys;
pub mod lane;
pub mod outbox;
pub mod plots;
pub mod render;
pub mod ring;
pub mod shell;
pub mod velocity;
pub mod velocity_panel;

// The reducer's events and effects; `app` re-exports them.
mod event;

use anyhow::{anyhow, Result};

pub use app::{App, AppEvent, Effect};
pub use keys::{action_for, Action};
pub use render::render;

use crate::session::SessionOptions;

/// Lowest and highest heartbeat rates, Hz (protocol/PROTOCOL.md, section 3).
pub const HEARTBEAT_HZ: std::ops::RangeInclusive<f64> = 10.0..=20.0;

/// Everything the dashboard needs. `demo` builds one with
/// `SessionOptions::loopback(endpoint)` after starting the simulated robot.
#[derive(Clone, Debug)]
pub struct DashboardOptions {
    pub session: SessionOptions,
    /// Drive this robot; `None` drives the only robot present, or, with several, the one the
    /// operator chooses in the robot list (see [`drive`]).
    pub robot: Option<String>,
    /// The operator id for the heartbeat and the liveliness token.
    pub operator: String,
    /// Heartbeat rate, 10 to 20 Hz.
    pub heartbeat_hz: f64,
    /// The gamepad mapping (the `[gamepad]` table of `--config`); `enabled = false` reads none.
    pub gamepad: crate::gamepad::GamepadConfig,
}

impl DashboardOptions {
    /// Defaults: the hostname as operator id, 10 Hz heartbeat, the robot chosen as [`drive`]
    /// says.
    pub fn new(session: SessionOptions) -> DashboardOptions {
        DashboardOptions {
            session,
            robot: None,
            operator: crate::session::default_operator_id(),
            heartbeat_hz: 10.0,
            gamepad: crate::gamepad::GamepadConfig::default(),
        }
    }

    pub fn validate(&self) -> Result<()> {
        stoch_protocol::validate_operator_id(&self.operator)
            .map_err(|e| anyhow!("--operator: {e}"))?;
        if let Some(r) = &self.robot {
            stoch_protocol::validate_robot_id(r).map_err(|e| anyhow!("--robot: {e}"))?;
        }
        self.gamepad
            .validate()
            .map_err(|e| anyhow!("--config: {e}"))?;
        if !HEARTBEAT_HZ.contains(&self.heartbeat_hz) {
            return Err(anyhow!(
                "--heartbeat-hz: {} is out of range; allowed 10 to 20 Hz",
                self.heartbeat_hz
            ));
        }
        Ok(())
    }
}

/// Runs the dashboard from async code (inside a tokio runtime) until the user quits.
pub async fn dashboard(options: DashboardOptions) -> Result<()> {
    shell::run(options).await
}

/// Runs the dashboard on a new tokio runtime, blocking until the user quits. Do not call it from
/// inside a runtime: use [`dashboard`] there.
pub fn run_dashboard(options: DashboardOptions) -> Result<()> {
    tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .map_err(|e| anyhow!("could not start the async runtime: {e}"))?
        .block_on(dashboard(options))
}
