//! Starting a whole robot: hardware, controller, loop thread and Zenoh node, in one process.
//!
//! `stoch-robot` uses this, and so do the operator's `demo` and the tests, which start a
//! simulated robot in-process on loopback.

use crate::config::RobotConfig;
use crate::core::Controller;
use crate::node::RobotNode;
use crate::runtime::clock::MonotonicClock;
use crate::runtime::control_loop::{channels, ControlLoop};
use crate::runtime::mailbox::DesiredState;
use crate::runtime::realtime;
use crate::runtime::scheduler::{self, RunSummary};
use anyhow::Context;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use stoch_hardware::{open_hardware, HardwareKind, RobotHardware};
use stoch_protocol::status::Info;
use stoch_protocol::Keys;
use zenoh::Wait;

/// A robot whose loop thread and node are running.
pub struct RunningRobot {
    node: Option<RobotNode>,
    control: Option<std::thread::JoinHandle<RunSummary>>,
    shutdown: Arc<AtomicBool>,
    keys: Keys,
}

/// Opens the hardware the configuration and `kind` ask for, with the calibrated prescale.
pub fn open_configured_hardware(
    config: &RobotConfig,
    kind: HardwareKind,
) -> anyhow::Result<Box<dyn RobotHardware>> {
    let prescale = crate::core::servo::PwmTiming::new(
        config.control.pwm.oscillator_hz,
        config.control.pwm.frequency_hz,
    )
    .prescale;
    open_hardware(kind, &config.hardware, prescale).map_err(|e| anyhow::anyhow!("{e}"))
}

/// Starts a robot on `hardware` (use [`open_configured_hardware`], or a simulated one a test
/// keeps a handle to for fault injection).
pub fn launch(
    config: &RobotConfig,
    kind: HardwareKind,
    hardware: Box<dyn RobotHardware>,
) -> anyhow::Result<RunningRobot> {
    config
        .validate()
        .map_err(|e| anyhow::anyhow!("configuration: {e}"))?;
    let keys = Keys::new(&config.robot_id).map_err(|e| anyhow::anyhow!("{e}"))?;
    let controller =
        Controller::new(&config.control).map_err(|e| anyhow::anyhow!("configuration: {e}"))?;
    let initial = DesiredState {
        setpoints: config.setpoints,
        ..DesiredState::default()
    };
    let (loop_side, net_side) = channels(initial);
    let shutdown = net_side.shutdown.clone();

    let zenoh_config = config.zenoh.to_zenoh_config()?;
    let session = zenoh::open(zenoh_config)
        .wait()
        .map_err(|e| anyhow::anyhow!("cannot open the zenoh session: {e}"))?;
    let config_toml = toml::to_string(config).unwrap_or_default();
    let info = Info::new(
        config.robot_id.clone(),
        env!("CARGO_PKG_VERSION"),
        kind == HardwareKind::Sim,
        config.rate_hz,
        config_toml,
    );
    let (node, wake) = RobotNode::start(
        session,
        keys.clone(),
        net_side,
        info,
        config.zenoh.json_mirror,
    )
    .map_err(|e| anyhow::anyhow!("cannot declare the robot's zenoh resources: {e}"))?;

    let mut control = ControlLoop::new(
        controller,
        &config.safety,
        config.rate_hz,
        hardware,
        loop_side,
    );
    control.set_wake(wake);
    let realtime_config = config.realtime.clone();
    let thread = std::thread::Builder::new()
        .name("stoch-control".into())
        .spawn(move || {
            if realtime_config.enabled {
                realtime::try_enable(realtime_config.priority);
            }
            scheduler::run(&mut control, &mut MonotonicClock, None)
        })
        .context("cannot start the control thread")?;
    tracing::info!(
        "control loop running at {} Hz on {} hardware",
        config.rate_hz,
        kind
    );
    Ok(RunningRobot {
        node: Some(node),
        control: Some(thread),
        shutdown,
        keys,
    })
}

impl RunningRobot {
    pub fn keys(&self) -> &Keys {
        &self.keys
    }

    pub fn node(&self) -> Option<&RobotNode> {
        self.node.as_ref()
    }

    /// Asks the loop to sit, relax and stop (what SIGINT and SIGTERM do).
    pub fn request_shutdown(&self) {
        self.shutdown.store(true, Ordering::SeqCst);
    }

    /// True once the loop thread has ended.
    pub fn is_finished(&self) -> bool {
        self.control.as_ref().is_none_or(|t| t.is_finished())
    }

    /// Waits for the loop to finish (after [`RunningRobot::request_shutdown`]) and closes the node.
    pub fn wait(mut self) -> anyhow::Result<RunSummary> {
        let summary = match self.control.take() {
            Some(thread) => thread
                .join()
                .map_err(|_| anyhow::anyhow!("the control thread panicked"))?,
            None => RunSummary {
                ticks: 0,
                missed_ticks: 0,
                overruns: 0,
            },
        };
        if let Some(node) = self.node.take() {
            node.shutdown();
        }
        Ok(summary)
    }

    /// Shuts down and waits.
    pub fn stop(self) -> anyhow::Result<RunSummary> {
        self.request_shutdown();
        self.wait()
    }
}

impl Drop for RunningRobot {
    fn drop(&mut self) {
        self.shutdown.store(true, Ordering::SeqCst);
        if let Some(thread) = self.control.take() {
            let _ = thread.join();
        }
    }
}
