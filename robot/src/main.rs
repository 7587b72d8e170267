//! `stoch-robot`: the robot's control program.

use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;
use stoch_hardware::HardwareKind;
use stoch_robot::config::RobotConfig;
use stoch_robot::launch;
use stoch_robot::node::ZenohMode;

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
    /// Simulate the robot's physics (a rigid-body robot that walks, turns and falls) under the
    /// simulated bus; implies `--sim` (`[hardware.sim] plant = "physics"`).
    #[arg(long, conflicts_with = "hardware")]
    physics: bool,
    /// Robot id: keys are `stoch/<id>/...`.
    #[arg(long, value_name = "ID")]
    robot_id: Option<String>,
    /// Loop rate, Hz (10 to 1000).
    #[arg(long, value_name = "HZ")]
    rate: Option<f64>,
    /// Zenoh endpoint to listen on (repeatable; replaces the configured list).
    #[arg(long, value_name = "EP")]
    listen: Vec<String>,
    /// Listen nowhere (a robot in client mode reaching a router needs no listener).
    #[arg(long, conflicts_with = "listen")]
    no_listen: bool,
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
    /// If a robot with this id is already on the network, wait for it to leave instead of
    /// refusing to start.
    #[arg(long)]
    wait_if_id_taken: bool,
    /// Print the commented default configuration and exit.
    #[arg(long)]
    print_default_config: bool,
    /// Folder for the flight recorder's files (the last minute, written on e-stop, fault,
    /// SIGTERM and request) [default: $XDG_STATE_HOME/stoch/recordings, else
    /// ~/.local/state/stoch/recordings, else ./recordings]
    #[arg(long, value_name = "DIR")]
    recorder_dir: Option<PathBuf>,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Run the controller offline over a script of timed setpoint changes and write a CSV.
    Plan(plan_cmd::PlanArgs),
    /// Find the encoder offsets by homing each joint on its limit switch (robot lifted).
    Calibrate(CalibrateArgs),
    /// Run the gait report on the physics plant, headless and faster than real time
    /// (SIMULATION.md): DIR/report.json, DIR/report.md and PNG plots.
    SimReport(SimReportArgs),
    /// Re-run the loop offline from a flight recording and check that every output reproduces
    /// bit for bit (exit 0), or name the first tick and field that differ (exit 1).
    Replay {
        /// A recording (.stochrec) written by the robot or by `stoch-operator fetch-recording`.
        file: PathBuf,
    },
    /// Run the real loop on the simulated bus for a scripted 9 s (walk, gait, frequency and
    /// turn changes, a fault, an e-stop), with no network and simulated time, and write its
    /// recording.
    RecordSim {
        /// The recording to write (.stochrec).
        #[arg(long, value_name = "FILE")]
        out: PathBuf,
    },
    /// Describe the robot for other tools: `describe --urdf` prints its URDF.
    Describe(stoch_robot::describe::DescribeArgs),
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

#[derive(Args, Debug)]
struct SimReportArgs {
    /// Directory for report.json, report.md and the plots.
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// One frequency per gait and only the transitions from trot (a smoke run).
    #[arg(long)]
    quick: bool,
    /// Only the runs whose label contains this text: `kind gait[>gait] frequency` (e.g. `gait
    /// trot 2.5`), a terrain run's terrain and loop (`terrain trot 2.0 rough feedback`), a
    /// velocity run's command (`velocity trot 0.30 +0.50`), or `odometry walk`.
    #[arg(long, value_name = "TEXT")]
    only: Option<String>,
    /// Measure the trot's velocity map instead (about 16 runs) and print it as the TOML table
    /// `[control.velocity.maps.trot]`, also written to DIR/velocity-map.toml.
    #[arg(long)]
    velocity_map: bool,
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
        Some(Command::Calibrate(args)) => {
            let kind = args.hardware.unwrap_or(HardwareKind::Sim);
            let update = if args.update_config {
                cli.config.as_ref()
            } else {
                None
            };
            stoch_robot::calibrate::command::run(&config, kind, args.out.as_deref(), update)
        }
        Some(Command::SimReport(args)) if args.velocity_map => {
            stoch_robot::sim_report::velocity::write_map(&config, &args.out)
        }
        Some(Command::SimReport(args)) => stoch_robot::sim_report::report::run(
            &config,
            &args.out,
            args.quick,
            args.only.as_deref(),
        ),
        Some(Command::Describe(args)) => stoch_robot::describe::run(&config, &args),
        Some(Command::Replay { file }) => replay(&file),
        Some(Command::RecordSim { out }) => stoch_robot::recorder::sim_record::run(&config, &out),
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
        config.zenoh.listen = Some(args.listen.clone());
    }
    if args.no_listen {
        config.zenoh.listen = Some(Vec::new());
    }
    if !args.connect.is_empty() {
        config.zenoh.connect = args.connect.clone();
    }
    if let Some(mode) = args.mode {
        config.zenoh.mode = Some(mode);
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
    if args.wait_if_id_taken {
        config.zenoh.wait_if_id_taken = true;
    }
    if args.physics {
        config.hardware.sim.plant = stoch_hardware::config::PlantKind::Physics;
    }
}

fn run_robot(mut config: RobotConfig, args: RunArgs) -> anyhow::Result<()> {
    apply_flags(&mut config, &args);
    config.validate().map_err(|e| anyhow::anyhow!("{e}"))?;
    let kind = args.hardware.unwrap_or(HardwareKind::Sim);
    let hardware = launch::open_configured_hardware(&config, kind)?;
    let recorder_dir = args
        .recorder_dir
        .clone()
        .unwrap_or_else(stoch_robot::recorder::writer::default_dir);
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(1)
        .enable_all()
        .build()?;
    // The handlers go in before anything else: a SIGTERM that lands while the robot starts
    // (its token is already visible to others) must stop it cleanly, not kill it.
    let mut signals = {
        let _inside = runtime.enter();
        StopSignals::install()?
    };
    let launching = runtime.spawn_blocking(move || {
        launch::launch_with_recorder(&config, kind, hardware, Some(recorder_dir))
    });
    let started = runtime.block_on(async {
        tokio::select! {
            launched = launching => launched.map_err(anyhow::Error::from).and_then(|r| r).map(Some),
            name = signals.next() => {
                tracing::info!("{name} while starting (waiting for a router or a free id): exiting");
                Ok(None)
            }
        }
    })?;
    let Some(robot) = started else {
        // The loop never started, so nothing moves; do not wait for the start-up to give up.
        runtime.shutdown_background();
        return Ok(());
    };
    let signal = runtime.block_on(wait_for_signal(&robot, &mut signals));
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

/// Every terminating signal that can be caught ends the robot as SIGTERM does: SIGHUP is what
/// an SSH logout sends to a robot started by hand, SIGQUIT is Ctrl-\\.
struct StopSignals {
    terminate: tokio::signal::unix::Signal,
    interrupt: tokio::signal::unix::Signal,
    hangup: tokio::signal::unix::Signal,
    quit: tokio::signal::unix::Signal,
}

impl StopSignals {
    /// Installs the handlers now (inside the runtime's context).
    fn install() -> anyhow::Result<StopSignals> {
        use tokio::signal::unix::{signal, SignalKind};
        Ok(StopSignals {
            terminate: signal(SignalKind::terminate())?,
            interrupt: signal(SignalKind::interrupt())?,
            hangup: signal(SignalKind::hangup())?,
            quit: signal(SignalKind::quit())?,
        })
    }

    /// The name of the next signal to arrive.
    async fn next(&mut self) -> &'static str {
        tokio::select! {
            _ = self.terminate.recv() => "SIGTERM",
            _ = self.interrupt.recv() => "SIGINT",
            _ = self.hangup.recv() => "SIGHUP",
            _ = self.quit.recv() => "SIGQUIT",
        }
    }
}

/// Waits for a terminating signal (returning its name), or for the loop to end on its own.
async fn wait_for_signal(
    robot: &launch::RunningRobot,
    signals: &mut StopSignals,
) -> Option<&'static str> {
    let mut poll = tokio::time::interval(std::time::Duration::from_millis(100));
    loop {
        tokio::select! {
            name = signals.next() => return Some(name),
            _ = poll.tick() => if robot.is_finished() { return None },
        }
    }
}

/// `stoch-robot replay FILE`: exit 0 when every output reproduced, 1 otherwise.
fn replay(file: &std::path::Path) -> anyhow::Result<()> {
    use stoch_robot::recorder::{format, replay};
    let bytes =
        std::fs::read(file).map_err(|e| anyhow::anyhow!("cannot read {}: {e}", file.display()))?;
    let recording = format::decode(&bytes)
        .map_err(|e| anyhow::anyhow!("{} is refused: {e}", file.display()))?;
    let h = &recording.header;
    println!(
        "{}: {} ticks at {} Hz recorded by stoch-robot {} on {} (robot {}, reason {})",
        file.display(),
        recording.frames.len(),
        h.rate_hz,
        h.software_version,
        h.arch,
        h.robot_id,
        h.reason
    );
    let report = replay::replay(&recording)?;
    match report.difference {
        None => {
            println!(
                "replayed ticks {} to {} on {}: every output reproduced bit for bit",
                report.first_tick,
                report.last_tick,
                std::env::consts::ARCH
            );
            Ok(())
        }
        Some(difference) => anyhow::bail!(
            "replay diverged after {} identical ticks: {difference}",
            report.ticks - 1
        ),
    }
}
