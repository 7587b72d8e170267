//! `stoch-robot`: the robot's control program.

use anyhow::Context;
use clap::{Parser, Subcommand};
use std::io::Write;
use std::path::PathBuf;
use stoch_robot::config::RobotConfig;
use stoch_robot::core::Controller;
use stoch_robot::plan::{self, PlanOptions, PlanScript};

#[derive(Parser, Debug)]
#[command(
    name = "stoch-robot",
    version,
    about = "Control software for the Stoch quadruped"
)]
struct Cli {
    /// Robot configuration file (TOML); defaults are used when absent.
    #[arg(long, global = true, value_name = "FILE")]
    config: Option<PathBuf>,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Run the controller offline over a script of timed setpoint changes and write a CSV.
    Plan {
        /// The script: a TOML array of [[step]] tables with `at_s` and any of gait,
        /// frequency_hz, amplitude, turn, height_m.
        #[arg(long, value_name = "FILE")]
        script: PathBuf,
        /// How long to run, s (default: 5 s after the last step).
        #[arg(long, value_name = "S")]
        seconds: Option<f64>,
        /// Tick rate, Hz (default: the configuration's rate, 50 Hz).
        #[arg(long, value_name = "HZ")]
        rate: Option<f64>,
        /// Output CSV file (default: standard output).
        #[arg(long, value_name = "FILE.csv")]
        out: Option<PathBuf>,
    },
}

fn main() {
    tracing_subscriber::fmt()
        .with_writer(std::io::stderr)
        .with_target(false)
        .init();
    if let Err(error) = run(Cli::parse()) {
        eprintln!("stoch-robot: {error:#}");
        std::process::exit(1);
    }
}

fn run(cli: Cli) -> anyhow::Result<()> {
    let config = match &cli.config {
        Some(path) => RobotConfig::load(path)?,
        None => RobotConfig::default(),
    };
    match cli.command {
        Command::Plan {
            script,
            seconds,
            rate,
            out,
        } => plan_command(&config, &script, seconds, rate, out),
    }
}

fn plan_command(
    config: &RobotConfig,
    script_path: &PathBuf,
    seconds: Option<f64>,
    rate: Option<f64>,
    out: Option<PathBuf>,
) -> anyhow::Result<()> {
    let rate_hz = rate.unwrap_or(config.rate_hz);
    anyhow::ensure!(
        rate_hz.is_finite() && (10.0..=1000.0).contains(&rate_hz),
        "--rate {rate_hz} is not allowed; use 10 to 1000 Hz"
    );
    if let Some(s) = seconds {
        anyhow::ensure!(
            s.is_finite() && (0.0..=86_400.0).contains(&s),
            "--seconds {s} is not allowed; use 0 to 86400 s"
        );
    }
    let text = std::fs::read_to_string(script_path)
        .with_context(|| format!("cannot read the script {}", script_path.display()))?;
    let script = PlanScript::from_toml(&text)
        .map_err(|e| anyhow::anyhow!("{}: {e}", script_path.display()))?;
    let mut controller =
        Controller::new(&config.control).map_err(|e| anyhow::anyhow!("configuration: {e}"))?;
    let options = PlanOptions { seconds, rate_hz };
    match out {
        Some(path) => {
            let file = std::fs::File::create(&path)
                .with_context(|| format!("cannot create {}", path.display()))?;
            plan::write_csv(
                &mut controller,
                &script,
                options,
                std::io::BufWriter::new(file),
            )?;
            tracing::info!("wrote {}", path.display());
        }
        None => {
            let stdout = std::io::stdout();
            let mut lock = stdout.lock();
            plan::write_csv(&mut controller, &script, options, &mut lock)?;
            lock.flush()?;
        }
    }
    Ok(())
}
