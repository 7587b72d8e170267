//! [`SimRun`]: the real controller, loop and drivers on the physics plant, ticked by hand with
//! an injected clock, no threads and no Zenoh: faster than real time and deterministic.

use crate::config::RobotConfig;
use crate::core::Controller;
use crate::runtime::control_loop::{channels, ControlLoop, LoopEnds, TickTiming};
use crate::runtime::{DesiredState, TickRecord};
use crate::safety::OperatorToken;
use anyhow::Context;
use stoch_hardware::config::PlantKind;
use stoch_hardware::sim::GroundTruth;
use stoch_hardware::{SimBus, JOINT_COUNT};
use stoch_protocol::status::RobotMode;
use stoch_protocol::{Mode, Setpoints};

/// Heartbeats every this many ticks (0.1 s at 50 Hz: the operator's default rate).
const HEARTBEAT_EVERY_TICKS: u64 = 5;

/// One tick as the report sees it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TickSample {
    pub time_s: f64,
    pub record: TickRecord,
    pub truth: GroundTruth,
    pub joint_speed_rad_s: [f64; JOINT_COUNT],
    /// The joint angles the servos are commanded to (`None`: limp).
    pub commanded_rad: [Option<f64>; JOINT_COUNT],
    pub joint_rad: [f64; JOINT_COUNT],
    /// Height of the ground under the hips' midpoint, m (0 on the flat floor): the fall test
    /// measures the hips above it, so walking down a slope is not a fall.
    pub ground_m: f64,
}

/// A simulated robot and its loop, advanced one tick at a time.
pub struct SimRun {
    control: ControlLoop,
    ends: LoopEnds,
    desired: DesiredState,
    bus: SimBus,
    now_ns: u64,
    ticks: u64,
    dt_s: f64,
    last: Option<TickRecord>,
    last_compute_us: f64,
    /// A plant on the same terrain, only to read the ground's height (the terrain never moves;
    /// the loop's own plant sits behind the hardware trait). `None` on the flat floor.
    ground: Option<stoch_physics::PhysicsPlant>,
}

impl SimRun {
    /// The robot of `config` on the physics plant (whatever `[hardware.sim] plant` says), relaxed,
    /// with a live operator.
    pub fn new(config: &RobotConfig) -> anyhow::Result<Self> {
        let mut config = config.clone();
        config.hardware.sim.plant = PlantKind::Physics;
        config
            .validate()
            .map_err(|e| anyhow::anyhow!("configuration: {e}"))?;
        let prescale = crate::core::servo::PwmTiming::new(
            config.control.pwm.oscillator_hz,
            config.control.pwm.frequency_hz,
        )
        .prescale;
        let legs = crate::launch::leg_lengths(&config);
        let hardware = stoch_physics::physics_hardware(&config.hardware, legs, prescale)
            .map_err(|e| anyhow::anyhow!("{e}"))
            .context("the simulated robot does not start")?;
        let bus = hardware.bus().clone();
        let flat =
            config.hardware.sim.physics.terrain.kind == stoch_hardware::config::TerrainKind::Flat;
        let ground = (!flat).then(|| stoch_physics::PhysicsPlant::new(&config.hardware.sim, legs));
        let controller =
            Controller::new(&config.control).map_err(|e| anyhow::anyhow!("configuration: {e}"))?;
        let desired = DesiredState {
            setpoints: config.setpoints,
            operator_token: OperatorToken::Present,
            ..DesiredState::default()
        };
        let (loop_side, ends) = channels(desired);
        let control = ControlLoop::new(
            controller,
            &config.safety,
            config.rate_hz,
            Box::new(hardware),
            loop_side,
        )
        .with_hip_spacing_m(crate::launch::hip_spacing_m(&config));
        Ok(SimRun {
            control,
            ends,
            desired,
            bus,
            now_ns: 1_000_000_000,
            ticks: 0,
            dt_s: 1.0 / config.rate_hz,
            last: None,
            last_compute_us: 0.0,
            ground,
        })
    }

    /// Wall time of the last tick's `ControlLoop::tick` (controller, drivers, bus and the
    /// physics substeps: what the scheduler reports as compute), µs.
    pub fn last_compute_us(&self) -> f64 {
        self.last_compute_us
    }

    pub fn dt_s(&self) -> f64 {
        self.dt_s
    }

    pub fn time_s(&self) -> f64 {
        self.ticks as f64 * self.dt_s
    }

    /// The bus, to inspect the world or inject faults.
    pub fn bus(&self) -> &SimBus {
        &self.bus
    }

    pub fn mode(&mut self, mode: Mode) {
        self.desired.mode_requests.push(mode);
        self.ends.mailbox.publish(self.desired);
    }

    pub fn setpoints(&mut self, setpoints: Setpoints) {
        self.desired.setpoints = setpoints;
        self.desired.command_seq += 1;
        self.ends.mailbox.publish(self.desired);
    }

    /// Puts the robot in velocity drive tracking `target` (`None`: setpoints drive), as
    /// `cmd/velocity` does.
    pub fn velocity(&mut self, target: Option<crate::core::velocity::VelocityTarget>) {
        self.desired.velocity = target;
        self.desired.command_seq += 1;
        self.ends.mailbox.publish(self.desired);
    }

    pub fn current_setpoints(&self) -> Setpoints {
        self.desired.setpoints
    }

    /// The mode of the last tick (relax before the first).
    pub fn robot_mode(&self) -> RobotMode {
        self.last.map_or(RobotMode::Relax, |r| r.status.mode)
    }

    /// Runs one tick (with the operator's heartbeat every 0.1 s); `None` if the loop stopped.
    pub fn tick(&mut self) -> Option<TickSample> {
        if self.ticks.is_multiple_of(HEARTBEAT_EVERY_TICKS) {
            self.desired.heartbeats += 1;
            self.ends.mailbox.publish(self.desired);
        }
        self.now_ns += (self.dt_s * 1e9).round() as u64;
        let started = std::time::Instant::now();
        let keep = self.control.tick(TickTiming {
            now_ns: self.now_ns,
            dt_s: self.dt_s,
        });
        self.last_compute_us = started.elapsed().as_secs_f64() * 1e6;
        self.ticks += 1;
        while let Ok(record) = self.ends.records.pop() {
            self.last = Some(record);
        }
        while self.ends.events.pop().is_ok() {}
        if !keep {
            return None;
        }
        let world = self.bus.lock();
        let truth = world.ground_truth().unwrap_or_default();
        let [x_m, y_m, _] = truth.position_m;
        let ground_m = self
            .ground
            .as_ref()
            .and_then(|g| g.ground_height_m(x_m, y_m))
            .unwrap_or(0.0);
        Some(TickSample {
            time_s: self.time_s(),
            record: self.last.unwrap_or_default(),
            truth,
            joint_speed_rad_s: core::array::from_fn(|j| world.joint_velocity_rad_s(j)),
            commanded_rad: core::array::from_fn(|j| world.commanded_angle_rad(j)),
            joint_rad: world.joint_angles_rad(),
            ground_m,
        })
    }

    /// Runs `seconds` of ticks, handing each to `each`; false if the loop stopped.
    pub fn run_for(&mut self, seconds: f64, mut each: impl FnMut(&TickSample)) -> bool {
        let ticks = (seconds / self.dt_s).round() as u64;
        for _ in 0..ticks {
            match self.tick() {
                Some(sample) => each(&sample),
                None => return false,
            }
        }
        true
    }

    /// Stands up and starts walking with the setpoints in force; returns false if walk was not
    /// reached within 10 s.
    pub fn start_walking(&mut self) -> bool {
        self.mode(Mode::Walk);
        for _ in 0..(10.0 / self.dt_s) as u64 {
            if self.tick().is_none() {
                return false;
            }
            if self.robot_mode() == RobotMode::Walk {
                return true;
            }
        }
        false
    }
}
