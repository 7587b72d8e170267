//! Command-line flags: parsed by clap, then resolved into each subcommand's options.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Duration;

use anyhow::{anyhow, Result};
use clap::{Args, Parser, Subcommand};

use crate::config::OperatorConfig;
#[cfg(feature = "demo")]
use crate::demo::{run_demo, DemoOptions};
use crate::hold::{hold, HoldOptions};
use crate::link::FindError;
use crate::record::{record, RecordOptions};
use crate::send::{join_values, send, SendError, SendOptions, Setting};
use crate::session::{SessionMode, SessionOptions};
use crate::tui::{run_dashboard, DashboardOptions};
use crate::watch::{watch, WatchOptions};

/// Drive and watch a Stoch quadruped over Zenoh. Without a subcommand, opens the dashboard.
#[derive(Debug, Parser)]
#[command(name = "stoch-operator", version)]
pub struct Cli {
    #[command(flatten)]
    pub common: CommonArgs,
    #[command(subcommand)]
    pub command: Option<Cmd>,
}

/// Options every subcommand takes.
#[derive(Debug, Clone, Args)]
pub struct CommonArgs {
    /// Zenoh endpoint to connect to (repeatable) [default: tcp/127.0.0.1:7447]
    #[arg(long, value_name = "EP", global = true)]
    pub connect: Vec<String>,
    /// Zenoh endpoint to listen on (repeatable)
    #[arg(long, value_name = "EP", global = true)]
    pub listen: Vec<String>,
    /// Zenoh session mode [default: peer]
    #[arg(long, value_enum, global = true)]
    pub mode: Option<SessionMode>,
    /// Zenoh configuration file (JSON5), loaded first; the flags override it
    #[arg(long, value_name = "FILE", global = true)]
    pub zenoh_config: Option<PathBuf>,
    /// Robot id [default: the only robot found]
    #[arg(long, value_name = "ID", global = true)]
    pub robot: Option<String>,
    /// Operator id for the heartbeat and presence token [default: the hostname]
    #[arg(long, value_name = "ID", global = true)]
    pub operator: Option<String>,
    /// Zenoh user name (user-password authentication)
    #[arg(long, value_name = "NAME", env = "STOCH_USER", global = true)]
    pub user: Option<String>,
    /// Zenoh password (prefer the environment variable to the command line)
    #[arg(long, env = "STOCH_PASSWORD", hide_env_values = true, global = true)]
    pub password: Option<String>,
    /// CA certificate (PEM) that signed the robot's TLS certificate, for tls/ endpoints
    #[arg(long, value_name = "FILE", global = true)]
    pub tls_ca: Option<PathBuf>,
    /// Client certificate (PEM) for mutual TLS; its common name is the role
    #[arg(long, value_name = "FILE", global = true)]
    pub tls_cert: Option<PathBuf>,
    /// Private key (PEM) of --tls-cert
    #[arg(long, value_name = "FILE", global = true)]
    pub tls_key: Option<PathBuf>,
    /// More log output (-v info, -vv debug)
    #[arg(short, long, action = clap::ArgAction::Count, global = true)]
    pub verbose: u8,
    /// Heartbeat rate of the dashboard and `hold`, 10 to 20 Hz
    #[arg(long, value_name = "HZ", default_value_t = 10.0, global = true)]
    pub heartbeat_hz: f64,
    /// Operator configuration (TOML): the dashboard's `[gamepad]` mapping
    /// [default: operator/default-config.toml's values]
    #[arg(long, value_name = "FILE", global = true)]
    pub config: Option<PathBuf>,
    /// Log to this file (the dashboard logs to a file in the temporary directory by default)
    #[arg(long, value_name = "FILE", global = true)]
    pub log_file: Option<PathBuf>,
}

#[derive(Debug, Subcommand)]
pub enum Cmd {
    /// The terminal dashboard with keyboard control (the default)
    Dashboard,
    /// Publish one setpoint and wait until the robot's status shows it in force
    Send {
        /// The setting to change
        #[arg(value_enum)]
        setting: Setting,
        /// The value: a gait or mode name, or a number (Hz for frequency, m for height); for
        /// velocity two numbers, forward speed in m/s and yaw rate in rad/s (positive left)
        #[arg(allow_negative_numbers = true, required = true, num_args = 1..=2, value_name = "VALUE")]
        value: Vec<String>,
        /// Seconds to wait for the robot, again for its command subscriber, and again for the
        /// confirmation
        #[arg(long, value_name = "S", default_value_t = 3.0)]
        timeout: f64,
        /// Send even what fails the local range and name checks (the robot then rejects it)
        #[arg(long)]
        no_local_check: bool,
    },
    /// Print decoded telemetry, status and events, one line per message
    Watch {
        /// One JSON object a line: {"key", "topic", "message"}
        #[arg(long)]
        json: bool,
        /// Topics: joints, cpg, imu, limits, loop, body, odometry, telemetry, status, events
        /// [default: all]
        topics: Vec<String>,
        /// Seconds to wait for a robot when --robot is not given
        #[arg(long, value_name = "S", default_value_t = 3.0)]
        timeout: f64,
        /// Stop after this many messages
        #[arg(long, value_name = "N")]
        count: Option<u64>,
        /// Stop after this many seconds
        #[arg(long, value_name = "S")]
        seconds: Option<f64>,
    },
    /// Hold the robot headless: the operator token and heartbeats until SIGINT or SIGTERM
    Hold {
        /// Stop after this many seconds [default: at SIGINT or SIGTERM]
        #[arg(long, value_name = "S")]
        seconds: Option<f64>,
        /// Ask the robot to walk once it follows this operator
        #[arg(long)]
        walk: bool,
        /// Seconds to wait for the robot, and again for each confirmation
        #[arg(long, value_name = "S", default_value_t = 3.0)]
        timeout: f64,
    },
    /// Make a CA and the robot's, operators' and viewers' TLS certificates (for robot-mtls.json5)
    GenCerts(crate::certs::GenCertsArgs),
    /// Start a simulated robot in this process on loopback and open the dashboard on it
    #[cfg(feature = "demo")]
    Demo {
        /// Port the simulated robot listens on (127.0.0.1)
        #[arg(long, value_name = "PORT", default_value_t = 7447)]
        port: u16,
        /// Id of the simulated robot
        #[arg(long = "robot-id", value_name = "ID", default_value = "stoch")]
        robot_id: String,
        /// Robot configuration file (TOML) for the simulated robot [default: the defaults]
        #[arg(long, value_name = "FILE")]
        robot_config: Option<PathBuf>,
        /// Run the simulated robot on the kinematic plant (servo models on a fixed body) instead
        /// of the physics plant (a robot that walks)
        #[arg(long)]
        kinematic: bool,
        /// Also serve the robot to Foxglove, view only, on this WebSocket port (default 8765)
        #[arg(long, value_name = "PORT", num_args = 0..=1, default_missing_value = "8765")]
        foxglove: Option<u16>,
    },
    /// Not in this build: the operator was built without the `demo` feature. Kept, hidden, so
    /// that `stoch-operator demo` says why instead of "unrecognized subcommand".
    #[cfg(not(feature = "demo"))]
    #[command(hide = true)]
    Demo {
        #[arg(trailing_var_arg = true, allow_hyphen_values = true, hide = true)]
        args: Vec<String>,
    },
    Foxglove(crate::foxglove::cli::FoxgloveArgs),
    /// Fetch the robot's flight recording (its last minute of loop inputs and outputs) and
    /// write it to a file; `stoch-robot replay FILE` re-runs and checks it
    FetchRecording {
        // The help is an attribute, not a doc comment: rustdoc would read `<robot>` as HTML.
        #[arg(
            long,
            value_name = "FILE",
            help = "Output file [default: <robot>-<UTC time>.stochrec in the current folder]"
        )]
        out: Option<PathBuf>,
        /// Seconds to wait for the robot, and again for its answer
        #[arg(long, value_name = "S", default_value_t = 5.0)]
        timeout: f64,
    },
    /// Record telemetry, status and events to an MCAP file (opens in Foxglove)
    Record {
        /// Output file, e.g. run.mcap
        #[arg(long, value_name = "FILE.mcap")]
        out: PathBuf,
        /// Stop after this many seconds [default: at Ctrl-C, SIGTERM or SIGHUP]
        #[arg(long, value_name = "N")]
        seconds: Option<f64>,
        /// Seconds to wait for a robot when --robot is not given
        #[arg(long, value_name = "S", default_value_t = 3.0)]
        timeout: f64,
    },
}

/// A non-negative, finite number of seconds, or an error naming the flag.
pub fn seconds(flag: &str, s: f64) -> Result<Duration> {
    Duration::try_from_secs_f64(s)
        .map_err(|_| anyhow!("{flag}: {s} is not a valid number of seconds"))
}

impl CommonArgs {
    pub fn session(&self) -> SessionOptions {
        SessionOptions {
            mode: self.mode,
            connect: self.connect.clone(),
            listen: self.listen.clone(),
            config_file: self.zenoh_config.clone(),
            user: self.user.clone(),
            password: self.password.clone(),
            tls_ca: self.tls_ca.clone(),
            tls_cert: self.tls_cert.clone(),
            tls_key: self.tls_key.clone(),
            gossip: true,
        }
    }

    /// `--robot`, checked against the id rule.
    pub fn robot(&self) -> Result<Option<String>> {
        if let Some(r) = &self.robot {
            stoch_protocol::validate_robot_id(r).map_err(|e| anyhow!("--robot: {e}"))?;
        }
        Ok(self.robot.clone())
    }
}

fn init_logging(common: &CommonArgs, dashboard: bool) -> Result<()> {
    use tracing::level_filters::LevelFilter;
    use tracing_subscriber::layer::SubscriberExt;
    use tracing_subscriber::util::SubscriberInitExt;
    // Zenoh's own messages (scouting warnings, transport dumps when a link is refused) mean
    // little to an operator: only with -v. A refused link becomes a sentence in the error.
    let (ours, zenoh) = match common.verbose {
        0 => (LevelFilter::WARN, LevelFilter::OFF),
        1 => (LevelFilter::INFO, LevelFilter::WARN),
        _ => (LevelFilter::DEBUG, LevelFilter::DEBUG),
    };
    let filter = tracing_subscriber::filter::Targets::new()
        .with_default(ours)
        .with_target("zenoh", zenoh)
        .with_target("zenoh_transport", zenoh)
        .with_target("zenoh_link_tcp", zenoh);
    let default_file = std::env::temp_dir().join("stoch-operator.log");
    let file: Option<&Path> = match (&common.log_file, dashboard) {
        (Some(f), _) => Some(f),
        (None, true) => Some(&default_file),
        (None, false) => None,
    };
    use tracing_subscriber::Layer;
    let registry = tracing_subscriber::registry().with(crate::refusals::RefusalCounter);
    match file {
        Some(path) => {
            let f = std::fs::OpenOptions::new()
                .create(true)
                .append(true)
                .open(path)
                .map_err(|e| anyhow!("--log-file: could not open {}: {e}", path.display()))?;
            let layer = tracing_subscriber::fmt::layer()
                .with_ansi(false)
                .with_writer(std::sync::Mutex::new(f))
                .with_filter(filter);
            registry.with(layer).init();
        }
        None => registry
            .with(
                tracing_subscriber::fmt::layer()
                    .with_writer(std::io::stderr)
                    .with_filter(filter),
            )
            .init(),
    }
    Ok(())
}

fn runtime() -> Result<tokio::runtime::Runtime> {
    tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .map_err(|e| anyhow!("could not start the async runtime: {e}"))
}

/// Exit code 2 when no robot answered, 1 for anything else.
fn code_of(e: &anyhow::Error) -> u8 {
    match e.downcast_ref::<FindError>() {
        Some(FindError::NoRobot(_) | FindError::NotFound { .. }) => 2,
        _ => 1,
    }
}

/// Prints the one-sentence error, with what a refused link most likely means if there was one.
fn report_error(message: &str) {
    match crate::refusals::hint() {
        Some(hint) => eprintln!("error: {message} ({hint})"),
        None => eprintln!("error: {message}"),
    }
}

/// Runs a parsed command line; returns the process exit code.
pub fn run(cli: Cli) -> ExitCode {
    let dashboard = matches!(
        cli.command,
        None | Some(Cmd::Dashboard) | Some(Cmd::Demo { .. })
    );
    if let Err(e) = init_logging(&cli.common, dashboard) {
        eprintln!("error: {e:#}");
        return ExitCode::from(1);
    }
    match dispatch(cli) {
        Ok(code) => ExitCode::from(code),
        Err(e) => {
            report_error(&format!("{e:#}"));
            ExitCode::from(code_of(&e))
        }
    }
}

fn dispatch(cli: Cli) -> Result<u8> {
    let common = cli.common;
    let session = common.session();
    let robot = common.robot()?;
    match cli.command.unwrap_or(Cmd::Dashboard) {
        Cmd::Dashboard => {
            let mut options = DashboardOptions::new(session);
            options.robot = robot;
            options.heartbeat_hz = common.heartbeat_hz;
            options.gamepad = OperatorConfig::load(common.config.as_deref())?.gamepad;
            if let Some(op) = common.operator {
                options.operator = op;
            }
            run_dashboard(options)?;
            Ok(0)
        }
        #[cfg(not(feature = "demo"))]
        Cmd::Demo { .. } => Err(anyhow!(
            "this stoch-operator was built without the `demo` feature (it links no robot); \
             build it with the default features: cargo run --release -p stoch-operator -- demo"
        )),
        #[cfg(feature = "demo")]
        Cmd::Demo {
            port,
            robot_id,
            robot_config,
            kinematic,
            foxglove,
        } => {
            let mut options = DemoOptions::new(port, robot_id);
            options.robot_config = robot_config;
            options.kinematic = kinematic;
            options.foxglove_port = foxglove;
            options.heartbeat_hz = common.heartbeat_hz;
            options.gamepad = OperatorConfig::load(common.config.as_deref())?.gamepad;
            if let Some(op) = common.operator {
                options.operator = Some(op);
            }
            run_demo(options)?;
            Ok(0)
        }
        Cmd::Foxglove(args) => crate::foxglove::cli::run(&args, &common),
        Cmd::GenCerts(args) => {
            if common.operator.is_some() {
                return Err(anyhow!(
                    "--operator is the operator id of the other subcommands; name operator \
                     certificates with --operator-cert NAME"
                ));
            }
            crate::certs::run(&args)
        }
        Cmd::Send {
            setting,
            value,
            timeout,
            no_local_check,
        } => {
            let value = match join_values(setting, &value) {
                Ok(v) => v,
                Err(e) => {
                    let e = SendError::Invalid(e);
                    report_error(&e.to_string());
                    return Ok(e.exit_code());
                }
            };
            let options = SendOptions {
                session,
                robot,
                setting,
                value,
                timeout: seconds("--timeout", timeout)?,
                local_check: !no_local_check,
                operator: common.operator.clone(),
            };
            match runtime()?.block_on(send(&options)) {
                Ok(line) => {
                    println!("{line}");
                    Ok(0)
                }
                Err(e) => {
                    report_error(&e.to_string());
                    Ok(e.exit_code())
                }
            }
        }
        Cmd::Hold {
            seconds: secs,
            walk,
            timeout,
        } => {
            let options = HoldOptions {
                session,
                robot,
                operator: common
                    .operator
                    .unwrap_or_else(crate::session::default_operator_id),
                heartbeat_hz: common.heartbeat_hz,
                walk,
                timeout: seconds("--timeout", timeout)?,
                duration: secs.map(|s| seconds("--seconds", s)).transpose()?,
            };
            let runtime = runtime()?;
            let stop = {
                let _inside = runtime.enter();
                crate::signals::stop_requested()
            };
            runtime.block_on(hold(&options, &mut std::io::stdout(), stop))?;
            Ok(0)
        }
        Cmd::Watch {
            json,
            topics,
            timeout,
            count,
            seconds: secs,
        } => {
            let options = WatchOptions {
                session,
                robot,
                json,
                topics,
                timeout: seconds("--timeout", timeout)?,
                count,
                duration: secs.map(|s| seconds("--seconds", s)).transpose()?,
            };
            let mut out = std::io::stdout();
            runtime()?.block_on(watch(&options, &mut out))?;
            Ok(0)
        }
        Cmd::FetchRecording { out, timeout } => {
            let options = crate::fetch_recording::FetchOptions {
                session,
                robot,
                out,
                timeout: seconds("--timeout", timeout)?,
            };
            let (path, bytes) =
                runtime()?.block_on(crate::fetch_recording::fetch_recording(&options))?;
            println!(
                "wrote the robot's flight recording ({bytes} bytes) to {}; check it with \
                 stoch-robot replay {}",
                path.display(),
                path.display()
            );
            Ok(0)
        }
        Cmd::Record {
            out,
            seconds: secs,
            timeout,
        } => {
            let options = RecordOptions {
                session,
                robot,
                out,
                duration: secs.map(|s| seconds("--seconds", s)).transpose()?,
                timeout: seconds("--timeout", timeout)?,
                progress: true,
            };
            runtime()?.block_on(record(&options))?;
            Ok(0)
        }
    }
}

/// Parses `std::env::args` and runs.
pub fn main() -> ExitCode {
    run(Cli::parse())
}
