//! `stoch-operator demo`: a simulated robot in this process, on loopback, with the dashboard
//! on it. The robot is the real one (loop, drivers on the simulated bus, Zenoh node); only the
//! hardware is simulated, so everything the dashboard shows is what a robot would send.

use anyhow::{Context, Result};
use std::path::PathBuf;
use stoch_hardware::config::PlantKind;
use stoch_hardware::HardwareKind;
use stoch_robot::config::RobotConfig;
use stoch_robot::launch;

use crate::session::SessionOptions;
use crate::tui::{run_dashboard, DashboardOptions};

#[derive(Clone, Debug)]
pub struct DemoOptions {
    pub port: u16,
    pub robot_id: String,
    pub robot_config: Option<PathBuf>,
    pub operator: Option<String>,
    pub heartbeat_hz: f64,
    /// Run on the kinematic plant (servo models on a fixed body) instead of the physics plant.
    pub kinematic: bool,
    /// The dashboard's gamepad mapping (`--config`).
    pub gamepad: crate::gamepad::GamepadConfig,
    /// Also serve the robot to Foxglove (view only) on this WebSocket port.
    pub foxglove_port: Option<u16>,
}

impl DemoOptions {
    pub fn new(port: u16, robot_id: impl Into<String>) -> Self {
        DemoOptions {
            port,
            robot_id: robot_id.into(),
            robot_config: None,
            operator: None,
            heartbeat_hz: 10.0,
            kinematic: false,
            gamepad: crate::gamepad::GamepadConfig::default(),
            foxglove_port: None,
        }
    }

    /// The simulated robot's configuration: the file's (or the defaults), on loopback only, on the
    /// physics plant (a robot that walks, turns and falls) unless `kinematic`.
    pub fn robot_config(&self) -> Result<RobotConfig> {
        let mut config = match &self.robot_config {
            Some(path) => RobotConfig::load(path)?,
            None => RobotConfig::default(),
        };
        config.robot_id = self.robot_id.clone();
        config.zenoh.listen_only(vec![self.endpoint()]);
        config.zenoh.connect.clear();
        // A laptop demo needs no real-time priority; the loop still runs at its rate.
        config.realtime.enabled = false;
        config.hardware.sim.plant = if self.kinematic {
            PlantKind::Kinematic
        } else {
            PlantKind::Physics
        };
        Ok(config)
    }

    pub fn endpoint(&self) -> String {
        format!("tcp/127.0.0.1:{}", self.port)
    }
}

/// Starts the robot, runs the dashboard until the operator quits, then sits the robot down.
pub fn run_demo(options: DemoOptions) -> Result<()> {
    let config = options.robot_config()?;
    let hardware = launch::open_configured_hardware(&config, HardwareKind::Sim)?;
    let robot = launch::launch(&config, HardwareKind::Sim, hardware).with_context(|| {
        format!("cannot start the simulated robot on {} (is a robot already listening there? pass --port)", options.endpoint())
    })?;
    if let Some(port) = options.foxglove_port {
        let session = SessionOptions::loopback(options.endpoint());
        crate::foxglove::cli::spawn_view_only(session, options.robot_id.clone(), port);
    }
    let mut dashboard = DashboardOptions::new(SessionOptions::loopback(options.endpoint()));
    dashboard.robot = Some(options.robot_id.clone());
    dashboard.heartbeat_hz = options.heartbeat_hz;
    dashboard.gamepad = options.gamepad.clone();
    if let Some(operator) = options.operator.clone() {
        dashboard.operator = operator;
    }
    let result = run_dashboard(dashboard);
    eprintln!("stopping the simulated robot (it sits down first)");
    robot.stop()?;
    result
}
