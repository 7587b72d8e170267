//! The report's runs: every gait over a frequency sweep, the turn and amplitude sweeps, and every
//! gait transition pair, each on a fresh robot through the real loop.

use super::metrics::{Accumulator, RunMetrics, TracePoint};
use super::rig::SimRun;
use super::terrain_runs::{TerrainCase, PUSH_TIME_S};
use super::velocity::VelocityResult;
use crate::config::RobotConfig;
use crate::core::velocity::VelocityTarget;
use serde::Serialize;
use stoch_protocol::{Gait, Setpoints};

/// What a run does.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum RunKind {
    /// One gait at one frequency, straight, full stride.
    Gait,
    /// Trot with a turn setpoint.
    Turn,
    /// Trot with an amplitude setpoint.
    Amplitude,
    /// Walking one gait, then switched to another halfway.
    Transition,
    /// Trot on a terrain or under a push, open loop or with attitude feedback.
    Terrain,
    /// Trot in velocity drive, tracking a `cmd/velocity` (velocity.rs).
    Velocity,
}

/// One run's setpoints and timing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunSpec {
    pub kind: RunKind,
    pub gait: Gait,
    /// For a transition: the gait switched to at `switch_s`.
    pub to_gait: Option<Gait>,
    pub frequency_hz: f64,
    pub amplitude: f64,
    pub turn: f64,
    /// Walking before the measured window starts (the stand-up comes before this).
    pub settle_s: f64,
    pub measure_s: f64,
    /// For a terrain run: the terrain or push, and whether the attitude feedback is on.
    pub terrain: Option<(TerrainCase, bool)>,
    /// For a velocity run: the command tracked (frequency, amplitude and turn are the map's).
    pub velocity: Option<VelocityTarget>,
}

impl RunSpec {
    /// The report's reference run, which the others vary: trot at 2 Hz, full stride, straight,
    /// 3 s of settling and a 20 s window.
    pub const BASE: RunSpec = RunSpec {
        kind: RunKind::Gait,
        gait: Gait::Trot,
        to_gait: None,
        frequency_hz: 2.0,
        amplitude: 1.0,
        turn: 0.0,
        settle_s: 3.0,
        measure_s: 20.0,
        terrain: None,
        velocity: None,
    };

    /// `kind gait[>gait] frequency`, e.g. `transition trot>bound 2.0`.
    pub fn label(&self) -> String {
        let kind = match self.kind {
            RunKind::Gait => "gait",
            RunKind::Turn => "turn",
            RunKind::Amplitude => "amplitude",
            RunKind::Transition => "transition",
            RunKind::Terrain => "terrain",
            RunKind::Velocity => "velocity",
        };
        if let Some(v) = self.velocity {
            return format!(
                "{kind} {} {:.2} {:+.2}",
                self.gait, v.forward_m_s, v.yaw_rate_rad_s
            );
        }
        if let Some((case, feedback)) = self.terrain {
            let loop_kind = if feedback { "feedback" } else { "open" };
            return format!(
                "{kind} {} {:.1} {} {loop_kind}",
                self.gait,
                self.frequency_hz,
                case.name()
            );
        }
        match self.to_gait {
            Some(to) => format!("{kind} {}>{} {:.1}", self.gait, to, self.frequency_hz),
            None => format!("{kind} {} {:.1}", self.gait, self.frequency_hz),
        }
    }
}

/// One run's result.
#[derive(Clone, Debug, Serialize)]
pub struct RunResult {
    pub kind: RunKind,
    pub gait: &'static str,
    pub to_gait: Option<&'static str>,
    pub frequency_hz: f64,
    pub amplitude: f64,
    pub turn: f64,
    /// The gait table's touchdown lags after FL, `(−Φ) mod 1`, for the gait measured.
    pub expected_lag_cycles: [f64; 4],
    /// For a terrain run: its terrain or push, and whether the attitude feedback was on.
    pub terrain: Option<String>,
    pub attitude_feedback: Option<bool>,
    /// For a velocity run: command, ground truth, odometry and the verdict.
    pub velocity: Option<VelocityResult>,
    #[serde(flatten)]
    pub metrics: RunMetrics,
    #[serde(skip)]
    pub trace: Vec<TracePoint>,
    /// Wall time of each tick, µs (the loop's compute with the physics plant).
    #[serde(skip)]
    pub compute_us: Vec<f32>,
}

/// Which runs: `quick` keeps one frequency per gait and a few transitions (for tests and CI
/// smoke runs); the full set is what SIMULATION.md reports.
pub fn plan(quick: bool) -> Vec<RunSpec> {
    let base = RunSpec::BASE;
    let mut runs = Vec::new();
    let frequencies: &[f64] = if quick {
        &[2.0]
    } else {
        &[1.0, 1.5, 2.0, 2.5, 3.0]
    };
    for gait in Gait::ALL {
        for &frequency_hz in frequencies {
            runs.push(RunSpec {
                gait,
                frequency_hz,
                ..base
            });
        }
    }
    let short = RunSpec {
        measure_s: 8.0,
        ..base
    };
    for turn in [-1.0, -0.5, 0.5, 1.0] {
        runs.push(RunSpec {
            kind: RunKind::Turn,
            turn,
            ..short
        });
    }
    for amplitude in [-1.0, -0.5, 0.5] {
        runs.push(RunSpec {
            kind: RunKind::Amplitude,
            amplitude,
            ..short
        });
    }
    for from in Gait::ALL {
        for to in Gait::ALL {
            if from == to || (quick && from != Gait::Trot) {
                continue;
            }
            runs.push(RunSpec {
                kind: RunKind::Transition,
                gait: from,
                to_gait: Some(to),
                settle_s: 4.0,
                measure_s: 6.0,
                ..base
            });
        }
    }
    if !quick {
        runs.extend(super::velocity::plan(base));
        for case in TerrainCase::all() {
            for feedback in [false, true] {
                runs.push(RunSpec {
                    kind: RunKind::Terrain,
                    measure_s: if case.is_push() { 12.0 } else { 20.0 },
                    terrain: Some((case, feedback)),
                    ..base
                });
            }
        }
    }
    runs
}

/// The robot's whole mass (trunk and eight links), for the cost of transport.
fn total_mass_kg(config: &RobotConfig) -> f64 {
    let p = &config.hardware.sim.physics;
    p.trunk_mass_kg + 4.0 * (p.thigh_mass_kg + p.shank_mass_kg)
}

/// Runs one spec on a fresh robot: stand, walk `settle_s` (switching gait at its end for a
/// transition), then measure for `measure_s`.
pub fn execute(config: &RobotConfig, spec: &RunSpec) -> anyhow::Result<RunResult> {
    let terrain_config = spec
        .terrain
        .map(|(case, feedback)| case.apply(config, feedback));
    let config = terrain_config.as_ref().unwrap_or(config);
    let mut sim = SimRun::new(config)?;
    let setpoints = Setpoints {
        gait: spec.gait,
        frequency_hz: spec.frequency_hz,
        amplitude: spec.amplitude,
        turn: spec.turn,
        ..config.setpoints
    };
    sim.setpoints(setpoints);
    sim.velocity(spec.velocity);
    if !sim.start_walking() {
        anyhow::bail!("the robot did not reach walk mode");
    }
    let start_s = sim.time_s();
    let window_s = start_s + spec.settle_s;
    let mut acc = Accumulator::new(spec.frequency_hz, window_s, total_mass_kg(config));
    let mut compute_us = Vec::new();
    if spec.terrain.is_some_and(|(case, _)| case.is_push())
        && !(window_s < PUSH_TIME_S && PUSH_TIME_S < window_s + spec.measure_s)
    {
        anyhow::bail!(
            "{}: the push at {PUSH_TIME_S} s is outside the window ({window_s:.2} s on)",
            spec.label()
        );
    }
    sim.run_for(spec.settle_s, |s| acc.add(s));
    let measured = spec.to_gait.unwrap_or(spec.gait);
    if let Some(to) = spec.to_gait {
        sim.setpoints(Setpoints {
            gait: to,
            ..setpoints
        });
    }
    let ticks = (spec.measure_s / sim.dt_s()).round() as usize;
    let mut tally = super::velocity::Tally::default();
    for _ in 0..ticks {
        let Some(sample) = sim.tick() else { break };
        acc.add(&sample);
        tally.add(&sample);
        compute_us.push(sim.last_compute_us() as f32);
    }
    let offsets = config.control.gaits.get(measured).offsets_cycles;
    let metrics = acc.finish();
    let truth = [metrics.forward_speed_m_s, metrics.yaw_rate_rad_s];
    let velocity = spec.velocity.map(|target| tally.finish(target, truth));
    // A velocity run's setpoints are velocity drive's: their means over the window.
    let (frequency_hz, amplitude, turn) = velocity
        .map_or((spec.frequency_hz, spec.amplitude, spec.turn), |v| {
            (v.mean_frequency_hz, v.mean_amplitude, v.mean_turn)
        });
    Ok(RunResult {
        velocity,
        kind: spec.kind,
        gait: spec.gait.name(),
        to_gait: spec.to_gait.map(Gait::name),
        frequency_hz,
        amplitude,
        turn,
        expected_lag_cycles: offsets.map(|o| (-o).rem_euclid(1.0)),
        terrain: spec.terrain.map(|(case, _)| case.name()),
        attitude_feedback: spec.terrain.map(|(_, feedback)| feedback),
        metrics,
        trace: std::mem::take(&mut acc.trace),
        compute_us,
    })
}
