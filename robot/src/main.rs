//! `stoch-robot`: the robot's control program.

use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;
use stoch_hardware::HardwareKind;
use stoch_robot::config::RobotConfig;
use stoch_robot::launch;
use stoch_robot::node::ZenohMode;

mod bench_cmd;
mod plan_cmd;

#[derive(Parser, Debug)]
#[command(
    name = "stoch-robot",
    version,
    about = "Control software for the Stoch quadruped",
    args_conflicts_with_subcommands = true
)]
struct Cli {
    /// Robot configuration file (TOML); every key is optional.
    #[arg(long, global = true, value_name = "FILE")]
    config: Option<PathBuf>,
    #[command(flatten)]
    run: RunArgs,
    #[command(subcommand)]
    command: Option<Command>,
}

/// Running the robot (the default when no subcommand is given).
#[derive(Args, Debug, Default)]
struct RunArgs {
    /// Use the simulated hardware bus (the default).
    #[arg(long, conflicts_with = "hardware")]
    sim: bool,
    /// Which hardware: `sim` or `pi` (the real robot).
    #[arg(long, value_name = "pi|sim")]
    hardware: Option<HardwareKind>,
    /// Robot id: keys are `stoch/<id>/...`.
    #[arg(long, value_name = "ID")]
    robot_id: Option<String>,
    /// Loop rate, Hz (10 to 1000).
    #[arg(long, value_name = "HZ")]
    rate: Option<f64>,
    /// Zenoh endpoint to listen on (repeatable; replaces the configured list).
    #[arg(long, value_name = "EP")]
    listen: Vec<String>,
    /// Zenoh endpoint to connect to (repeatable; replaces the configured list).
    #[arg(long, value_name = "EP")]
    connect: Vec<String>,
    /// Zenoh mode.
    #[arg(long, value_enum)]
    mode: Option<ZenohMode>,
    /// A zenoh configuration file (JSON5); these flags override it.
    #[arg(long, value_name = "FILE")]
    zenoh_config: Option<PathBuf>,
    /// Do not mirror telemetry as JSON under `stoch/<id>/json/`.
    #[arg(long)]
    no_json: bool,
    /// Do not try real-time priority or locked memory.
    #[arg(long)]
    no_realtime: bool,
    /// Print the commented default configuration and exit.
    #[arg(long)]
    print_default_config: bool,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Run the controller offline over a script of timed setpoint changes and write a CSV.
    Plan(plan_cmd::PlanArgs),
    /// Find the encoder offsets by homing each joint on its limit switch (robot lifted).
    Calibrate(CalibrateArgs),
    /// Measure the benchmarks of DESIGN.md section 7 (BENCHMARKS.md lists them).
    Bench(bench_cmd::BenchArgs),
}

#[derive(Args, Debug)]
struct CalibrateArgs {
    /// Use the simulated hardware bus (the default).
    #[arg(long, conflicts_with = "hardware")]
    sim: bool,
    /// Which hardware: `sim` or `pi`.
    #[arg(long, value_name = "pi|sim")]
    hardware: Option<HardwareKind>,
    /// Write the `[hardware.encoders]` section to this file (default: standard output).
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
    /// Also set `hardware.encoders.offset_rad` in the `--config` file, keeping its comments.
    #[arg(long, requires = "config")]
    update_config: bool,
}

fn main() {
    tracing_subscriber::fmt()
        .with_writer(std::io::stderr)
        .with_target(false)
        .init();
    let code = match run(Cli::parse()) {
        Ok(()) => 0,
        Err(error) => {
            eprintln!("stoch-robot: {error:#}");
            1
        }
    };
    std::process::exit(code);
}

fn load_config(path: Option<&PathBuf>) -> anyhow::Result<RobotConfig> {
    match path {
        Some(path) => RobotConfig::load(path),
        None => Ok(RobotConfig::default()),
    }
}

fn run(cli: Cli) -> anyhow::Result<()> {
    if cli.run.print_default_config {
        print!("{}", stoch_robot::config::DEFAULT_CONFIG_TOML);
        return Ok(());
    }
    let config = load_config(cli.config.as_ref())?;
    match cli.command {
        Some(Command::Plan(args)) => plan_cmd::run(&config, args),
        Some(Command::Bench(args)) => bench_cmd::run(args),
        Some(Command::Calibrate(args)) => {
            let kind = args.hardware.unwrap_or(HardwareKind::Sim);
            let update = if args.update_config {
                cli.config.as_ref()
            } else {
                None
            };
            stoch_robot::calibrate::command::run(&config, kind, args.out.as_deref(), update)
        }
        None => run_robot(config, cli.run),
    }
}

fn apply_flags(config: &mut RobotConfig, args: &RunArgs) {
    if let Some(id) = &args.robot_id {
        config.robot_id = id.clone();
    }
    if let Some(rate) = args.rate {
        config.rate_hz = rate;
    }
    if !args.listen.is_empty() {
        config.zenoh.listen = args.listen.clone();
    }
    if !args.connect.is_empty() {
        config.zenoh.connect = args.connect.clone();
    }
    if let Some(mode) = args.mode {
        config.zenoh.mode = mode;
    }
    if let Some(file) = &args.zenoh_config {
        config.zenoh.config_file = Some(file.clone());
    }
    if args.no_json {
        config.zenoh.json_mirror = false;
    }
    if args.no_realtime {
        config.realtime.enabled = false;
    }
}

fn run_robot(mut config: RobotConfig, args: RunArgs) -> anyhow::Result<()> {
    apply_flags(&mut config, &args);
    config.validate().map_err(|e| anyhow::anyhow!("{e}"))?;
    let kind = args.hardware.unwrap_or(HardwareKind::Sim);
    let hardware = launch::open_configured_hardware(&config, kind)?;
    let robot = launch::launch(&config, kind, hardware)?;
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(1)
        .enable_all()
        .build()?;
    let signal = runtime.block_on(wait_for_signal(&robot))?;
    if let Some(name) = signal {
        tracing::info!("{name}: sitting down, relaxing and exiting");
    }
    robot.request_shutdown();
    let summary = robot.wait()?;
    tracing::info!(
        "stopped after {} ticks ({} missed, {} overruns)",
        summary.ticks,
        summary.missed_ticks,
        summary.overruns
    );
    Ok(())
}

/// Waits for SIGINT or SIGTERM (returning its name), or for the loop to end on its own.
async fn wait_for_signal(robot: &launch::RunningRobot) -> anyhow::Result<Option<&'static str>> {
    use tokio::signal::unix::{signal, SignalKind};
    let mut terminate = signal(SignalKind::terminate())?;
    let mut interrupt = signal(SignalKind::interrupt())?;
    let mut poll = tokio::time::interval(std::time::Duration::from_millis(100));
    loop {
        tokio::select! {
            _ = terminate.recv() => return Ok(Some("SIGTERM")),
            _ = interrupt.recv() => return Ok(Some("SIGINT")),
            _ = poll.tick() => if robot.is_finished() { return Ok(None) },
        }
    }
}
