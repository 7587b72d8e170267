//! `stoch-operator foxglove [--port N] [--listen-all] [--allow-teleop]`.

use anyhow::Result;
use clap::Args;

use super::{serve, BridgeOptions, DEFAULT_PORT};
use crate::cli::{seconds, CommonArgs};

/// Serve the robot to Foxglove (WebSocket protocol): 3D transforms and scene, telemetry, events
#[derive(Debug, Clone, Args)]
pub struct FoxgloveArgs {
    /// WebSocket port (0 picks a free one)
    #[arg(long, value_name = "N", default_value_t = DEFAULT_PORT)]
    pub port: u16,
    /// Listen on every interface instead of 127.0.0.1 only (anyone who can reach it can watch)
    #[arg(long)]
    pub listen_all: bool,
    /// Let Foxglove's Teleop and Publish panels command the robot (as operator `foxglove-<id>`)
    #[arg(long)]
    pub allow_teleop: bool,
    /// Seconds to wait for a robot, and for its info
    #[arg(long, value_name = "S", default_value_t = 3.0)]
    pub timeout: f64,
}

impl FoxgloveArgs {
    pub fn options(&self, common: &CommonArgs) -> Result<BridgeOptions> {
        let base = common
            .operator
            .clone()
            .unwrap_or_else(crate::session::default_operator_id);
        Ok(BridgeOptions {
            session: common.session(),
            robot: common.robot()?,
            port: self.port,
            listen_all: self.listen_all,
            allow_teleop: self.allow_teleop,
            operator: crate::session::sanitize_id(&format!("foxglove-{base}")),
            timeout: seconds("--timeout", self.timeout)?,
        })
    }
}

/// Runs the bridge until Ctrl-C, SIGTERM or SIGHUP; prints where to connect.
pub fn run(args: &FoxgloveArgs, common: &CommonArgs) -> Result<u8> {
    let options = args.options(common)?;
    let runtime = tokio::runtime::Runtime::new()?;
    let report = runtime.block_on(async {
        let stop = crate::signals::stop_requested();
        serve(
            &options,
            |address| {
                let mode = if options.allow_teleop { "teleop allowed" } else { "view only" };
                eprintln!("foxglove: open Foxglove and connect to ws://{address} ({mode}); stop with Ctrl-C");
            },
            stop,
        )
        .await
    })?;
    eprintln!(
        "foxglove: robot {}: {} messages in, {} transforms out, {} dropped",
        report.robot, report.received, report.transforms, report.dropped
    );
    Ok(0)
}

/// Starts a view-only bridge on its own thread and runtime (the demo's `--foxglove`): the
/// address goes to the log, not to the terminal, which the dashboard owns. It ends with the
/// process.
pub fn spawn_view_only(session: crate::session::SessionOptions, robot: String, port: u16) {
    let options = BridgeOptions {
        session,
        robot: Some(robot),
        port,
        listen_all: false,
        allow_teleop: false,
        operator: "foxglove-demo".into(),
        timeout: std::time::Duration::from_secs(10),
    };
    let spawned = std::thread::Builder::new()
        .name("foxglove-bridge".into())
        .spawn(move || {
            let runtime = match tokio::runtime::Runtime::new() {
                Ok(r) => r,
                Err(e) => return tracing::warn!("foxglove bridge: no runtime: {e}"),
            };
            let result = runtime.block_on(serve(
                &options,
                |address| {
                    tracing::info!("foxglove: connect Foxglove to ws://{address} (view only)")
                },
                std::future::pending::<()>(),
            ));
            if let Err(e) = result {
                tracing::warn!("foxglove bridge stopped: {e:#}");
            }
        });
    if let Err(e) = spawned {
        tracing::warn!("could not start the foxglove bridge: {e}");
    }
}
