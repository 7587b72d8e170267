//! The mode state machine: relax, stand, walk, sit, estop and reset (docs/safety.md).
//!
//! - `relax`: outputs off.
//! - `stand`: ramp from the *measured* pose (or the last command) to the stand pose at the
//!   commanded height, then hold; from `walk`, first bring stride and frequency to zero.
//! - `walk`: the CPG runs. Needs a live operator. From `relax` or `sit` it stands first.
//! - `sit`: ramp to the rest pose, then relax.
//! - `estop`: outputs off at once, latched until `reset` (which leads to `relax`).
//!
//! The watchdog and faults act here too, so one place decides what the servos do. The requests
//! and those reactions (`handle_request`, `enforce`) are in `modes/requests.rs`; this file has
//! the types, the tick and what each mode does with the servos (`advance`).

use super::config::SafetyConfig;
use super::events::{FaultSet, LoopEvent, ModeReason};
use super::ramp::{Pose, PoseRamp};
use crate::core::{Controller, FootPosition};
use crate::runtime::mode_requests::TakenRequests;
use stoch_protocol::status::{RobotMode, Watchdog};
use stoch_protocol::{Mode, Setpoints};

mod requests;

/// What the servos should do this tick.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Actuation {
    /// PWM outputs full-off: the servos go limp.
    Off,
    /// Drive the joints to this pose (still subject to the loop's final limit gate).
    Pose(Pose),
}

/// Everything the machine looks at in one tick.
#[derive(Clone, Copy, Debug)]
pub struct ModeInputs {
    pub now_s: f64,
    pub dt_s: f64,
    /// New mode requests in arrival order (each request is seen once).
    pub requests: TakenRequests,
    pub setpoints: Setpoints,
    /// The measured pose, when every encoder read is valid.
    pub measured: Option<Pose>,
    pub watchdog: Watchdog,
    pub faults: FaultSet,
    pub new_faults: FaultSet,
    /// A terminating signal: sit, relax, and let the loop exit; only `estop` is obeyed.
    pub shutdown: bool,
}

/// What to do after bringing the stride to zero.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
enum AfterStop {
    Stand,
    Sit,
}

#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
enum State {
    Relax,
    Standing(PoseRamp),
    Walking { stopping: Option<(f64, AfterStop)> },
    Sitting(PoseRamp),
    Estop,
}

impl State {
    fn mode(&self) -> RobotMode {
        match self {
            State::Relax => RobotMode::Relax,
            State::Standing(_) => RobotMode::Stand,
            State::Walking { .. } => RobotMode::Walk,
            State::Sitting(_) => RobotMode::Sit,
            State::Estop => RobotMode::Estop,
        }
    }
}

/// ω below this counts as stopped, rad/s.
const STOPPED_OMEGA_RAD_S: f64 = 0.05;

/// The machine's state without its configuration: `Copy`, so the loop can take it without
/// allocating, and serialisable, so a flight recording can start from it.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ModeState {
    state: State,
    walk_after_stand: bool,
    last_pose: Option<Pose>,
    start_request: Option<Mode>,
}

#[derive(Clone, Debug)]
pub struct ModeMachine {
    config: SafetyConfig,
    state: State,
    /// Walk was asked for while standing up: walk once the stand ramp ends.
    walk_after_stand: bool,
    last_pose: Option<Pose>,
    /// A request made by the configuration (e.g. `start_mode = "stand"`), taken on the first tick.
    start_request: Option<Mode>,
    /// What the last tick applied (see [`ModeMachine::applied`]).
    applied: Setpoints,
}

/// The setpoints applied outside `walk`: no stride, no turn, the pose ramping to `height_m`.
fn at_rest(setpoints: &Setpoints, height_m: f64) -> Setpoints {
    Setpoints {
        frequency_hz: 0.0,
        amplitude: 0.0,
        turn: 0.0,
        height_m,
        ..*setpoints
    }
}

impl ModeMachine {
    pub fn new(config: &SafetyConfig) -> Self {
        ModeMachine {
            config: config.clone(),
            state: State::Relax,
            walk_after_stand: false,
            last_pose: None,
            start_request: None,
            applied: at_rest(&Setpoints::default(), Setpoints::default().height_m),
        }
    }

    /// Queues a request to be handled on the first tick, as if an operator had sent it.
    pub fn queue_start_request(&mut self, mode: Mode) {
        self.start_request = Some(mode);
    }

    pub fn take_start_request(&mut self) -> Option<Mode> {
        self.start_request.take()
    }

    pub fn mode(&self) -> RobotMode {
        self.state.mode()
    }

    /// The state the flight recorder keeps (see [`ModeState`]).
    pub fn snapshot(&self) -> ModeState {
        ModeState {
            state: self.state,
            walk_after_stand: self.walk_after_stand,
            last_pose: self.last_pose,
            start_request: self.start_request,
        }
    }

    /// Puts back a state taken by [`ModeMachine::snapshot`].
    pub fn restore(&mut self, snapshot: &ModeState) {
        self.state = snapshot.state;
        self.walk_after_stand = snapshot.walk_after_stand;
        self.last_pose = snapshot.last_pose;
        self.start_request = snapshot.start_request;
    }

    /// The setpoints the last tick applied, as opposed to those asked for: while walking the
    /// controller's (frequency and amplitude 0 while a stop is under way); outside `walk` no
    /// stride and no turn, and the height the pose ramps to (the sit height while sitting).
    pub fn applied(&self) -> Setpoints {
        self.applied
    }

    pub fn estop_latched(&self) -> bool {
        self.state == State::Estop
    }

    /// True once relaxed after a shutdown request: the loop may exit.
    pub fn is_relaxed(&self) -> bool {
        matches!(self.state, State::Relax | State::Estop)
    }

    fn ramp_speed_rad_s(&self) -> f64 {
        self.config.ramp_speed_deg_s.to_radians()
    }

    /// The pose to start a ramp from: measured if known, else the last command.
    fn start_pose(&self, inputs: &ModeInputs) -> Option<Pose> {
        match self.state {
            State::Relax | State::Estop => inputs.measured.or(self.last_pose),
            _ => self.last_pose.or(inputs.measured),
        }
    }

    fn pose_at_height(controller: &Controller, height_m: f64) -> Pose {
        let p = controller.params();
        let foot = FootPosition::new(p.kinematics.forward(p.stand_pose).x_m, -height_m);
        let joints = p.limits.clamp_to_box(p.kinematics.inverse(foot).joints).0;
        [joints; 4]
    }

    fn go(&mut self, to: State, reason: ModeReason, emit: &mut impl FnMut(LoopEvent)) {
        let from = self.state.mode();
        self.state = to;
        if from != to.mode() {
            emit(LoopEvent::ModeChanged {
                from,
                to: to.mode(),
                reason,
            });
        }
    }

    fn begin_stand(
        &mut self,
        inputs: &ModeInputs,
        controller: &Controller,
        reason: ModeReason,
        emit: &mut impl FnMut(LoopEvent),
    ) -> bool {
        let Some(start) = self.start_pose(inputs) else {
            return false;
        };
        let limits = &controller.params().limits;
        let start = start.map(|j| limits.clamp_to_box(j).0);
        let target = Self::pose_at_height(controller, inputs.setpoints.height_m);
        self.go(
            State::Standing(PoseRamp::new(start, target, self.ramp_speed_rad_s())),
            reason,
            emit,
        );
        true
    }

    fn begin_sit(
        &mut self,
        inputs: &ModeInputs,
        controller: &Controller,
        reason: ModeReason,
        emit: &mut impl FnMut(LoopEvent),
    ) {
        match self.start_pose(inputs) {
            Some(start) => {
                let limits = &controller.params().limits;
                let start = start.map(|j| limits.clamp_to_box(j).0);
                let target = Self::pose_at_height(controller, self.config.sit_height_m);
                self.go(
                    State::Sitting(PoseRamp::new(start, target, self.ramp_speed_rad_s())),
                    reason,
                    emit,
                );
            }
            // Nothing known about the pose: relaxing is the only safe way down.
            None => self.go(State::Relax, reason, emit),
        }
    }

    fn start_walking(
        &mut self,
        inputs: &ModeInputs,
        controller: &mut Controller,
        reason: ModeReason,
        emit: &mut impl FnMut(LoopEvent),
    ) {
        self.walk_after_stand = false;
        let pose = self
            .last_pose
            .unwrap_or_else(|| Self::pose_at_height(controller, inputs.setpoints.height_m));
        controller.start_from_pose(&inputs.setpoints, &pose);
        self.go(State::Walking { stopping: None }, reason, emit);
    }

    /// One tick: handles the request, enforces safety, and advances the current mode.
    pub fn tick(
        &mut self,
        inputs: &ModeInputs,
        controller: &mut Controller,
        emit: &mut impl FnMut(LoopEvent),
    ) -> Actuation {
        for mode in inputs.requests.iter() {
            self.handle_request(mode, inputs, controller, emit);
        }
        self.enforce(inputs, controller, emit);
        let actuation = self.advance(inputs, controller, emit);
        self.applied = match self.state {
            State::Walking { .. } => controller.output().setpoints,
            State::Sitting(_) => at_rest(&inputs.setpoints, self.config.sit_height_m),
            _ => at_rest(&inputs.setpoints, inputs.setpoints.height_m),
        };
        self.last_pose = match actuation {
            Actuation::Pose(pose) => Some(pose),
            Actuation::Off => None,
        };
        actuation
    }

    fn advance(
        &mut self,
        inputs: &ModeInputs,
        controller: &mut Controller,
        emit: &mut impl FnMut(LoopEvent),
    ) -> Actuation {
        match self.state {
            State::Relax | State::Estop => Actuation::Off,
            State::Standing(mut ramp) => {
                let target = Self::pose_at_height(controller, inputs.setpoints.height_m);
                if *ramp.target() != target {
                    ramp = PoseRamp::new(ramp.pose(), target, self.ramp_speed_rad_s());
                }
                let pose = ramp.step(inputs.dt_s);
                self.state = State::Standing(ramp);
                if ramp.is_done() && self.walk_after_stand {
                    self.last_pose = Some(pose);
                    self.start_walking(inputs, controller, ModeReason::Sequence, emit);
                }
                Actuation::Pose(pose)
            }
            State::Walking { stopping } => {
                let mut setpoints = inputs.setpoints;
                if stopping.is_some() {
                    setpoints.frequency_hz = 0.0;
                    setpoints.amplitude = 0.0;
                }
                let out = controller.step(&setpoints, inputs.dt_s);
                let pose: Pose = out.legs.map(|l| l.commanded);
                if let Some((since_s, after)) = stopping {
                    let stopped = out.omega_rad_s < STOPPED_OMEGA_RAD_S
                        || inputs.now_s - since_s >= self.config.stop_timeout_s;
                    if stopped {
                        self.last_pose = Some(pose);
                        match after {
                            AfterStop::Stand => {
                                self.begin_stand(inputs, controller, ModeReason::Sequence, emit)
                            }
                            AfterStop::Sit => {
                                self.begin_sit(inputs, controller, ModeReason::Sequence, emit);
                                true
                            }
                        };
                    }
                }
                Actuation::Pose(pose)
            }
            State::Sitting(mut ramp) => {
                let pose = ramp.step(inputs.dt_s);
                self.state = State::Sitting(ramp);
                if ramp.is_done() {
                    self.go(State::Relax, ModeReason::Sequence, emit);
                    return Actuation::Off;
                }
                Actuation::Pose(pose)
            }
        }
    }
}
