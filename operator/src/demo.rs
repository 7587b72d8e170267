//! `stoch-operator demo`: a simulated robot in this process, on loopback, with the dashboard
//! on it. The robot is the real one (loop, drivers on the simulated bus, Zenoh node); only the
//! hardware is simulated, so everything the dashboard shows is what a robot would send.

use anyhow::{Context, Result};
use std::path::PathBuf;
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
}

impl DemoOptions {
    pub fn new(port: u16, robot_id: impl Into<String>) -> Self {
        DemoOptions {
            port,
            robot_id: robot_id.into(),
            robot_config: None,
            operator: None,
            heartbeat_hz: 10.0,
        }
    }

    /// The simulated robot's configuration: the file's (or the defaults), on loopback only.
    pub fn robot_config(&self) -> Result<RobotConfig> {
        let mut config = match &self.robot_config {
            Some(path) => RobotConfig::load(path)?,
            None => RobotConfig::default(),
        };
        config.robot_id = self.robot_id.clone();
        config.zenoh.listen = vec![self.endpoint()];
        config.zenoh.connect.clear();
        config.zenoh.multicast_scouting = false;
        config.zenoh.gossip_scouting = false;
        // A laptop demo needs no real-time priority; the loop still runs at its rate.
        config.realtime.enabled = false;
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
    let mut dashboard = DashboardOptions::new(SessionOptions::loopback(options.endpoint()));
    dashboard.robot = Some(options.robot_id.clone());
    dashboard.heartbeat_hz = options.heartbeat_hz;
    if let Some(operator) = options.operator.clone() {
        dashboard.operator = operator;
    }
    let result = run_dashboard(dashboard);
    eprintln!("stopping the simulated robot (it sits down first)");
    robot.stop()?;
    result
}
