//! `stoch-robot plan`: run the controller offline over a script of timed setpoint changes and
//! write one CSV row per tick. Deterministic: the same script gives the same bytes.

mod csv_rows;
mod script;

pub use script::{PlanScript, ScriptError, ScriptStep};

use crate::core::{Controller, TickOutput};
use std::io::Write;

/// How to run a plan.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlanOptions {
    /// Length of the run; `None` means 5 s after the last step.
    pub seconds: Option<f64>,
    pub rate_hz: f64,
}

/// Seconds a plan runs past its last step when `--seconds` is not given.
pub const TAIL_S: f64 = 5.0;

/// Runs `script` through `controller`, calling `each_tick` for every tick from t = 0.
pub fn run<F: FnMut(&TickOutput)>(
    controller: &mut Controller,
    script: &PlanScript,
    options: PlanOptions,
    mut each_tick: F,
) {
    let dt_s = 1.0 / options.rate_hz;
    let seconds = options.seconds.unwrap_or(script.last_step_s() + TAIL_S);
    let last_tick = (seconds * options.rate_hz).round() as u64;
    let mut setpoints = script.initial_setpoints();
    let mut next_step = script.steps_at_start();
    each_tick(controller.start_walking(&setpoints));
    for tick in 1..=last_tick {
        while let Some(step) = script.step.get(next_step) {
            if step.first_tick(options.rate_hz) > tick {
                break;
            }
            step.apply_to(&mut setpoints);
            next_step += 1;
        }
        each_tick(controller.step(&setpoints, dt_s));
    }
}

/// Runs a plan and writes the CSV to `out`.
pub fn write_csv<W: Write>(
    controller: &mut Controller,
    script: &PlanScript,
    options: PlanOptions,
    out: W,
) -> std::io::Result<()> {
    let mut writer = csv::Writer::from_writer(out);
    writer.write_record(csv_rows::header())?;
    let mut result = Ok(());
    let mut row = Vec::new();
    run(controller, script, options, |tick| {
        if result.is_ok() {
            csv_rows::fill(&mut row, tick, options.rate_hz);
            result = writer.write_record(&row);
        }
    });
    result?;
    writer.flush()
}
