//! `stoch-bench`: the benchmarks of BENCHMARKS.md (its section Targets lists the figures).

use clap::{Parser, ValueEnum};
use std::path::PathBuf;
use stoch_bench::{self as bench, report, report::Section};

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Which {
    /// Loop wake-up lateness and compute per tick, against cyclictest.
    Loop,
    /// Command put -> arrival -> applying tick, against raw Zenoh.
    Latency,
    /// Telemetry loss and latency of one robot at 50 Hz.
    Telemetry,
    /// N robots through one router.
    Scale,
    /// Resident memory and stripped binary sizes.
    Cost,
    /// The control tick against Python with numpy.
    Tick,
    /// The live Foxglove bridge: rate, latency, and its cost to the robot.
    Foxglove,
    /// What a frozen reader and one behind a slow link cost the others, and commands.
    SlowReaders,
    /// Every benchmark, one after the other.
    All,
}

/// Measure the performance figures that BENCHMARKS.md lists. Reports; never fails on slowness.
///
/// `telemetry`, `scale` and `cost` start the `stoch-robot` binary from this program's build
/// directory (build both: `cargo build --release --workspace --bins`), or $STOCH_BENCH_ROBOT.
#[derive(Parser, Debug)]
#[command(name = "stoch-bench", version)]
pub struct BenchArgs {
    /// Which benchmark.
    #[arg(value_enum)]
    which: Which,
    /// Short mode (a few seconds each), as `.ci/run` runs it.
    #[arg(long)]
    short: bool,
    /// Duration of each timed benchmark, s (default: 60, telemetry 600; 5 with --short).
    #[arg(long, value_name = "N")]
    seconds: Option<f64>,
    /// Loop rate, Hz (10 to 1000).
    #[arg(long, value_name = "HZ", default_value_t = 50.0)]
    rate: f64,
    /// Robots for `scale` (default 16; 4 with --short).
    #[arg(long, value_name = "N")]
    robots: Option<usize>,
    /// SCHED_FIFO priority of the loop thread and of cyclictest.
    #[arg(long, value_name = "PRIO", default_value_t = 80)]
    priority: i32,
    /// Run cyclictest after the loop instead of at the same moment.
    #[arg(long)]
    sequential_cyclictest: bool,
    /// Fail when cyclictest is missing or fails.
    #[arg(long)]
    require_cyclictest: bool,
    /// `loop`: walk in velocity drive (0.2 m/s turning at 0.25 rad/s) with the attitude feedback
    /// on (the closed loop's cost).
    #[arg(long)]
    closed_loop: bool,
    /// The Python interpreter for the numpy tick (default: $STOCH_BENCH_PYTHON,
    /// target/venv-bench/bin/python, python3).
    #[arg(long, value_name = "PATH")]
    python: Option<PathBuf>,
    /// A zenoh configuration (JSON5) for the robot processes of `telemetry` and `scale`,
    /// passed as their `--zenoh-config` (e.g. to try other queue or drop settings).
    #[arg(long, value_name = "FILE")]
    robot_zenoh_config: Option<PathBuf>,
    /// Print one JSON report instead of the summary.
    #[arg(long)]
    json: bool,
    /// Also write the JSON report to this file.
    #[arg(long, value_name = "FILE.json")]
    out: Option<PathBuf>,
}

impl BenchArgs {
    fn seconds(&self, full: f64) -> f64 {
        self.seconds.unwrap_or(if self.short { 5.0 } else { full })
    }

    fn validate(&self) -> anyhow::Result<()> {
        if !(10.0..=1000.0).contains(&self.rate) {
            anyhow::bail!(
                "--rate {} is out of range; allowed 10 to 1000 Hz",
                self.rate
            );
        }
        if let Some(s) = self.seconds {
            if !(s.is_finite() && s > 0.0 && s <= 86_400.0) {
                anyhow::bail!("--seconds {s} is not allowed; expected a positive number of seconds up to 86400");
            }
        }
        if self.robots.is_some_and(|n| n == 0 || n > 64) {
            anyhow::bail!("--robots must be 1 to 64");
        }
        if !(1..=99).contains(&self.priority) {
            anyhow::bail!(
                "--priority {} is out of range; allowed 1 to 99",
                self.priority
            );
        }
        Ok(())
    }
}

fn run_one(which: Which, a: &BenchArgs) -> Section {
    use bench::{cost, foxglove, latency, loop_timing, telemetry, tick};
    let telemetry_options = |seconds, robots| telemetry::TelemetryOptions {
        seconds,
        rate_hz: a.rate,
        robots,
        robot_args: a
            .robot_zenoh_config
            .iter()
            .flat_map(|f| ["--zenoh-config".into(), f.display().to_string()])
            .collect(),
    };
    match which {
        Which::Loop => loop_timing::run(&loop_timing::LoopOptions {
            seconds: a.seconds(60.0),
            rate_hz: a.rate,
            priority: a.priority,
            sequential: a.sequential_cyclictest,
            require_cyclictest: a.require_cyclictest,
            closed_loop: a.closed_loop,
        }),
        Which::Latency => latency::run(&latency::LatencyOptions {
            seconds: a.seconds(60.0),
            rate_hz: a.rate,
        }),
        Which::Telemetry => telemetry::run_single(&telemetry_options(a.seconds(600.0), 1)),
        Which::Scale => {
            let robots = a.robots.unwrap_or(if a.short { 4 } else { 16 });
            telemetry::run_scale(&telemetry_options(a.seconds(60.0), robots))
        }
        Which::Cost => cost::run(&cost::CostOptions {
            seconds: if a.short { 3.0 } else { 10.0 },
            rate_hz: a.rate,
        }),
        Which::Tick => {
            let (batches, python_batches) = if a.short { (11, 5) } else { (51, 21) };
            tick::run(&tick::TickOptions {
                batches,
                ticks_per_batch: 20_000,
                python_batches,
                python_ticks_per_batch: if a.short { 500 } else { 2000 },
                python: a.python.clone(),
            })
        }
        Which::Foxglove => foxglove::run(&foxglove::FoxgloveOptions {
            seconds: a.seconds(30.0),
            rate_hz: a.rate,
        }),
        Which::SlowReaders => bench::slow_readers::run(&bench::slow_readers::SlowReaderOptions {
            seconds: a.seconds(30.0),
            rate_hz: a.rate,
        }),
        Which::All => Section::failed("all", "internal: `all` is not one benchmark".into()),
    }
}

fn main() {
    // `slow-readers` runs this program again as the reader it freezes.
    if let Some(code) = bench::slow_readers::reader_child() {
        std::process::exit(code);
    }
    // The in-process robot of `latency` logs through tracing, as the robot binary does.
    tracing_subscriber::fmt()
        .with_writer(std::io::stderr)
        .with_target(false)
        .init();
    let code = match run(BenchArgs::parse()) {
        Ok(()) => 0,
        Err(error) => {
            eprintln!("stoch-bench: {error:#}");
            1
        }
    };
    std::process::exit(code);
}

fn run(args: BenchArgs) -> anyhow::Result<()> {
    args.validate()?;
    let started = report::utc_now();
    let machine = report::machine();
    let order = [
        Which::Tick,
        Which::Loop,
        Which::Latency,
        Which::Telemetry,
        Which::Scale,
        Which::Cost,
        Which::SlowReaders,
        Which::Foxglove,
    ];
    let selected: Vec<Which> = match args.which {
        Which::All => order.to_vec(),
        one => vec![one],
    };
    let mut sections = Vec::new();
    for which in selected {
        eprintln!("bench: running {which:?}");
        let before = report::cpu_times();
        let mut section = run_one(which, &args);
        report::machine_during(&mut section, before);
        if !args.json {
            print!("{}", report::to_text(&section));
        }
        sections.push(section);
    }
    let mode = if args.short { "short" } else { "full" };
    let json = report::to_json(machine.clone(), &started, mode, &sections);
    let text = serde_json::to_string_pretty(&json)?;
    if args.json {
        println!("{text}");
    } else {
        println!(
            "machine: {} | {} | {} cores | load {}",
            machine["uname"].as_str().unwrap_or("?"),
            machine["cpu_model"].as_str().unwrap_or("?"),
            machine["cores"],
            machine["loadavg_at_start"].as_str().unwrap_or("?")
        );
    }
    if let Some(path) = &args.out {
        std::fs::write(path, format!("{text}\n"))
            .map_err(|e| anyhow::anyhow!("cannot write the report to {}: {e}", path.display()))?;
    }
    let failed: Vec<String> = sections
        .iter()
        .filter_map(|s| s.error.as_ref().map(|e| format!("{}: {e}", s.name)))
        .collect();
    if !failed.is_empty() {
        anyhow::bail!(
            "{} benchmark(s) could not run: {}",
            failed.len(),
            failed.join("; ")
        );
    }
    Ok(())
}
