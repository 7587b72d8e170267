//! `stoch-robot plan`.

use anyhow::Context;
use clap::Args;
use std::io::Write;
use std::path::PathBuf;
use stoch_robot::config::RobotConfig;
use stoch_robot::core::Controller;
use stoch_robot::plan::{self, PlanOptions, PlanScript};

#[derive(Args, Debug)]
pub struct PlanArgs {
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
}

pub fn run(config: &RobotConfig, args: PlanArgs) -> anyhow::Result<()> {
    let rate_hz = args.rate.unwrap_or(config.rate_hz);
    anyhow::ensure!(
        rate_hz.is_finite() && (10.0..=1000.0).contains(&rate_hz),
        "--rate {rate_hz} is not allowed; use 10 to 1000 Hz"
    );
    if let Some(s) = args.seconds {
        anyhow::ensure!(
            s.is_finite() && (0.0..=86_400.0).contains(&s),
            "--seconds {s} is not allowed; use 0 to 86400 s"
        );
    }
    let path = &args.script;
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read the script {}", path.display()))?;
    let script =
        PlanScript::from_toml(&text).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    let mut controller =
        Controller::new(&config.control).map_err(|e| anyhow::anyhow!("configuration: {e}"))?;
    let options = PlanOptions {
        seconds: args.seconds,
        rate_hz,
    };
    match args.out {
        Some(out) => {
            let file = std::fs::File::create(&out)
                .with_context(|| format!("cannot create {}", out.display()))?;
            plan::write_csv(
                &mut controller,
                &script,
                options,
                std::io::BufWriter::new(file),
            )?;
            tracing::info!("wrote {}", out.display());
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
