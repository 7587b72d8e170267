//! Starting a whole robot: hardware, controller, loop thread and Zenoh node, in one process.
//!
//! `stoch-robot` uses this, and so do the operator's `demo` and the tests, which start a
//! simulated robot in-process on loopback.

use crate::config::RobotConfig;
use crate::core::Controller;
use crate::node::RobotNode;
use crate::recorder::writer::{RecorderHandle, RecorderSettings};
use crate::runtime::clock::MonotonicClock;
use crate::runtime::control_loop::{channels, ControlLoop};
use crate::runtime::mailbox::DesiredState;
use crate::runtime::realtime;
use crate::runtime::scheduler::{self, RunSummary};
use anyhow::Context;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use stoch_hardware::config::PlantKind;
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
    recorder: Option<RecorderHandle>,
    _recorder_queryable: zenoh::query::Queryable<()>,
}

/// Opens the hardware the configuration and `kind` ask for, with the calibrated prescale. On the
/// simulated bus, `[hardware.sim] plant` picks the plant; the physics plant's legs are
/// `[control.geometry]`'s, the lengths the IK uses, so the two cannot drift apart.
pub fn open_configured_hardware(
    config: &RobotConfig,
    kind: HardwareKind,
) -> anyhow::Result<Box<dyn RobotHardware>> {
    let prescale = crate::core::servo::PwmTiming::new(
        config.control.pwm.oscillator_hz,
        config.control.pwm.frequency_hz,
    )
    .prescale;
    if kind == HardwareKind::Sim && config.hardware.sim.plant == PlantKind::Physics {
        let legs = leg_lengths(config);
        let hardware = stoch_physics::physics_hardware(&config.hardware, legs, prescale)
            .map_err(|e| anyhow::anyhow!("{e}"))?;
        return Ok(Box::new(hardware));
    }
    open_hardware(kind, &config.hardware, prescale).map_err(|e| anyhow::anyhow!("{e}"))
}

/// The hip spacing (front to hind, left to right, m) of `[hardware.sim.physics]`: one number for
/// the physics plant, the viewer model (`describe`) and the odometry, so that they cannot disagree.
pub fn hip_spacing_m(config: &RobotConfig) -> [f64; 2] {
    config.hardware.sim.physics.hip_spacing_m
}

/// The leg lengths of `[control.geometry]`, for the physics plant.
pub fn leg_lengths(config: &RobotConfig) -> stoch_physics::LegLengths {
    stoch_physics::LegLengths {
        thigh_m: config.control.geometry.thigh_m,
        shank_m: config.control.geometry.shank_m,
    }
}

/// Starts a robot on `hardware` (use [`open_configured_hardware`], or a simulated one a test
/// keeps a handle to for fault injection). Its flight recorder keeps the last minute in memory
/// for `stoch-operator fetch-recording` but writes no file (see [`launch_with_recorder`]).
pub fn launch(
    config: &RobotConfig,
    kind: HardwareKind,
    hardware: Box<dyn RobotHardware>,
) -> anyhow::Result<RunningRobot> {
    launch_with_recorder(config, kind, hardware, None)
}

/// [`launch`], with the flight recorder writing its files (e-stop, fault, shutdown, request)
/// into `recorder_dir` when one is given.
pub fn launch_with_recorder(
    config: &RobotConfig,
    kind: HardwareKind,
    hardware: Box<dyn RobotHardware>,
    recorder_dir: Option<std::path::PathBuf>,
) -> anyhow::Result<RunningRobot> {
    config
        .validate()
        .map_err(|e| anyhow::anyhow!("configuration: {e}"))?;
    let keys = Keys::new(&config.robot_id).map_err(|e| anyhow::anyhow!("{e}"))?;
    let controller =
        Controller::new(&config.control).map_err(|e| anyhow::anyhow!("configuration: {e}"))?;
    if let Some(advice) = config.control.advisory("control.") {
        tracing::warn!("{advice}");
    }
    let initial = DesiredState {
        setpoints: config.setpoints,
        ..DesiredState::default()
    };
    let (loop_side, net_side) = channels(initial);
    let shutdown = net_side.shutdown.clone();

    let zenoh_config = config.zenoh.to_zenoh_config()?;
    if let Some(warning) = crate::node::settings::exposure_warning(&zenoh_config) {
        tracing::warn!("{warning}");
    }
    let session = open_session(zenoh_config, &config.zenoh)?;
    claim_robot_id(&session, &keys, config.zenoh.wait_if_id_taken)?;
    let config_toml = toml::to_string(config).unwrap_or_default();
    let info = Info::new(
        config.robot_id.clone(),
        env!("CARGO_PKG_VERSION"),
        kind == HardwareKind::Sim,
        config.rate_hz,
        config_toml.clone(),
    );
    let recorder_session = session.clone();
    let (node, wake) = RobotNode::start(
        session,
        keys.clone(),
        net_side,
        info,
        config.zenoh.json_mirror,
    )
    .map_err(|e| anyhow::anyhow!("cannot declare the robot's zenoh resources: {e}"))?;
    node.shared.set_velocity_maps(&config.control.velocity);

    let mut control = ControlLoop::new(
        controller,
        &config.safety,
        config.rate_hz,
        hardware,
        loop_side,
    )
    .with_hip_spacing_m(hip_spacing_m(config));
    control.set_wake(wake);
    let (tap, feed) = crate::recorder::tap(config.rate_hz);
    control.set_recorder(tap);
    let recorder = start_recorder(config, config_toml, recorder_dir, feed)?;
    let recorder_queryable =
        crate::node::queryable::declare_recorder(&recorder_session, &keys, recorder.requester())
            .map_err(|e| anyhow::anyhow!("cannot declare the recorder queryable: {e}"))?;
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
        recorder: Some(recorder),
        _recorder_queryable: recorder_queryable,
    })
}

/// Starts the flight recorder thread and says where its files go.
fn start_recorder(
    config: &RobotConfig,
    config_toml: String,
    dir: Option<std::path::PathBuf>,
    feed: crate::recorder::RecorderFeed,
) -> anyhow::Result<RecorderHandle> {
    match &dir {
        Some(dir) => tracing::info!(
            "flight recorder: keeping the last {} s; files go to {} on e-stop, fault, shutdown \
             and request",
            crate::recorder::WINDOW_S,
            dir.display()
        ),
        None => tracing::info!(
            "flight recorder: keeping the last {} s in memory (no folder: no files)",
            crate::recorder::WINDOW_S
        ),
    }
    let settings = RecorderSettings {
        dir,
        robot_id: config.robot_id.clone(),
        config_toml,
        rate_hz: config.rate_hz,
    };
    crate::recorder::writer::spawn(settings, feed).context("cannot start the recorder thread")
}

/// True if another session holds this robot id's liveliness token.
fn id_taken(session: &zenoh::Session, keys: &Keys) -> anyhow::Result<bool> {
    let replies = session
        .liveliness()
        .get(keys.alive())
        .timeout(std::time::Duration::from_millis(500))
        .wait()
        .map_err(|e| anyhow::anyhow!("cannot ask who holds robot id {}: {e}", keys.robot_id()))?;
    Ok(replies
        .recv_timeout(std::time::Duration::from_millis(600))
        .ok()
        .flatten()
        .is_some())
}

/// Opens the zenoh session. A client-mode robot whose router is not up yet keeps trying every
/// `connect_retry_s` (saying so) instead of exiting, so the robot and its router can be started
/// in any order, e.g. by two systemd units. A peer opens at once or fails.
fn open_session(
    zenoh_config: zenoh::Config,
    settings: &crate::node::ZenohSettings,
) -> anyhow::Result<zenoh::Session> {
    let client = settings.effective_mode(&zenoh_config) == crate::node::ZenohMode::Client;
    let retry = std::time::Duration::from_secs_f64(settings.connect_retry_s);
    let mut failed_attempts = 0_u64;
    let mut last_log: Option<std::time::Instant> = None;
    loop {
        match zenoh::open(zenoh_config.clone()).wait() {
            Ok(session) => {
                if failed_attempts > 0 {
                    tracing::info!(
                        "reached the zenoh router after {failed_attempts} failed attempts"
                    );
                }
                return Ok(session);
            }
            Err(e) if client => {
                failed_attempts += 1;
                if last_log.is_none_or(|at| at.elapsed() >= std::time::Duration::from_secs(5)) {
                    tracing::warn!(
                        "cannot reach a zenoh router at {} yet ({e}); trying again every {:.1} s",
                        settings.connect.join(", "),
                        retry.as_secs_f64()
                    );
                    last_log = Some(std::time::Instant::now());
                }
                std::thread::sleep(retry);
            }
            Err(e) => anyhow::bail!("cannot open the zenoh session: {e}"),
        }
    }
}

/// Refuses to start (or waits, if asked) while another robot with this id is on the network:
/// two robots with one id would interleave their telemetry and both obey every command.
fn claim_robot_id(session: &zenoh::Session, keys: &Keys, wait: bool) -> anyhow::Result<()> {
    let mut last_log: Option<std::time::Instant> = None;
    while id_taken(session, keys)? {
        if !wait {
            anyhow::bail!(
                "another robot with id {0} is already on the network (its stoch/{0}/alive \
                 token is present); give this one another --robot-id, stop the other, or \
                 start with --wait-if-id-taken",
                keys.robot_id()
            );
        }
        if last_log.is_none_or(|at| at.elapsed() >= std::time::Duration::from_secs(5)) {
            tracing::warn!(
                "another robot with id {} is on the network; waiting for it to leave",
                keys.robot_id()
            );
            last_log = Some(std::time::Instant::now());
        }
        std::thread::sleep(std::time::Duration::from_millis(500));
    }
    Ok(())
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
        if let Some(recorder) = self.recorder.take() {
            recorder.finish(Some("shutdown"));
        }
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
