//! Steps 1 and 2 of [`ModeMachine::tick`]: the mode requests (an operator's, or the start-up
//! configuration's) and the reactions no request can override (servo-board fault, shutdown,
//! stuck joint, watchdog).
//!
//! Kept apart from the tick and the motion of each mode (`modes.rs`) so that the rules
//! docs/safety.md states, which request is refused when and what the watchdog and faults force,
//! read together without the ramps and the CPG stepping around them.

use super::{AfterStop, ModeInputs, ModeMachine, State};
use crate::core::Controller;
use crate::safety::events::{FaultCode, FaultSet, LoopEvent, ModeReason, RefusalReason};
use stoch_protocol::status::Watchdog;
use stoch_protocol::Mode;

fn has_stuck_joint(faults: FaultSet) -> bool {
    faults.iter().any(|f| matches!(f, FaultCode::StuckJoint(_)))
}

impl ModeMachine {
    fn refuse(&self, requested: Mode, why: RefusalReason, emit: &mut impl FnMut(LoopEvent)) {
        emit(LoopEvent::RequestRefused {
            requested,
            mode: self.state.mode(),
            why,
        });
    }

    /// From walking, first bring stride and frequency to zero; elsewhere act at once.
    fn stop_then(
        &mut self,
        after: AfterStop,
        inputs: &ModeInputs,
        controller: &Controller,
        reason: ModeReason,
        emit: &mut impl FnMut(LoopEvent),
    ) {
        self.walk_after_stand = false;
        match (self.state, after) {
            (State::Walking { stopping: None }, _) => {
                self.state = State::Walking {
                    stopping: Some((inputs.now_s, after)),
                }
            }
            (
                State::Walking {
                    stopping: Some((since, _)),
                },
                _,
            ) => {
                self.state = State::Walking {
                    stopping: Some((since, after)),
                }
            }
            (State::Standing(_), AfterStop::Stand) => {}
            (_, AfterStop::Stand) => {
                if !self.begin_stand(inputs, controller, reason, emit) {
                    self.refuse(Mode::Stand, RefusalReason::NoMeasuredPose, emit);
                }
            }
            (State::Sitting(_), AfterStop::Sit) => {}
            (_, AfterStop::Sit) => self.begin_sit(inputs, controller, reason, emit),
        }
    }

    pub(super) fn handle_request(
        &mut self,
        mode: Mode,
        inputs: &ModeInputs,
        controller: &mut Controller,
        emit: &mut impl FnMut(LoopEvent),
    ) {
        let reason = ModeReason::Request;
        match mode {
            Mode::Estop => {
                self.walk_after_stand = false;
                self.go(State::Estop, reason, emit);
            }
            _ if inputs.shutdown => self.refuse(mode, RefusalReason::ShuttingDown, emit),
            Mode::Reset if self.state == State::Estop => self.go(State::Relax, reason, emit),
            Mode::Reset => self.refuse(mode, RefusalReason::NothingToReset, emit),
            _ if self.state == State::Estop => self.refuse(mode, RefusalReason::EstopLatched, emit),
            Mode::Relax => {
                self.walk_after_stand = false;
                self.go(State::Relax, reason, emit);
            }
            Mode::Stand => self.stop_then(AfterStop::Stand, inputs, controller, reason, emit),
            Mode::Sit => self.stop_then(AfterStop::Sit, inputs, controller, reason, emit),
            Mode::Walk => self.request_walk(inputs, controller, emit),
        }
    }

    fn request_walk(
        &mut self,
        inputs: &ModeInputs,
        controller: &mut Controller,
        emit: &mut impl FnMut(LoopEvent),
    ) {
        if inputs.watchdog != Watchdog::Ok {
            return self.refuse(Mode::Walk, RefusalReason::NoLiveOperator, emit);
        }
        if has_stuck_joint(inputs.faults) {
            return self.refuse(Mode::Walk, RefusalReason::Faulted, emit);
        }
        match self.state {
            State::Walking { .. } => self.state = State::Walking { stopping: None },
            State::Standing(ramp) if ramp.is_done() => {
                self.start_walking(inputs, controller, ModeReason::Request, emit)
            }
            State::Standing(_) => self.walk_after_stand = true,
            _ => {
                if self.begin_stand(inputs, controller, ModeReason::Request, emit) {
                    self.walk_after_stand = true;
                } else {
                    self.refuse(Mode::Walk, RefusalReason::NoMeasuredPose, emit);
                }
            }
        }
    }

    /// Reactions that no request can override: faults, shutdown and the watchdog.
    pub(super) fn enforce(
        &mut self,
        inputs: &ModeInputs,
        controller: &Controller,
        emit: &mut impl FnMut(LoopEvent),
    ) {
        if inputs.new_faults.contains(FaultCode::ServoBoard) {
            self.walk_after_stand = false;
            self.go(State::Estop, ModeReason::Fault, emit);
            return;
        }
        if inputs.shutdown && !matches!(self.state, State::Relax | State::Estop | State::Sitting(_))
        {
            self.stop_then(
                AfterStop::Sit,
                inputs,
                controller,
                ModeReason::Shutdown,
                emit,
            );
        }
        let walking = matches!(self.state, State::Walking { stopping: None });
        if walking && has_stuck_joint(inputs.new_faults) {
            self.stop_then(
                AfterStop::Stand,
                inputs,
                controller,
                ModeReason::Fault,
                emit,
            );
        }
        match inputs.watchdog {
            Watchdog::OperatorLostStand if walking || self.walk_after_stand => self.stop_then(
                AfterStop::Stand,
                inputs,
                controller,
                ModeReason::Watchdog,
                emit,
            ),
            Watchdog::OperatorLostSit
                if matches!(self.state, State::Standing(_) | State::Walking { .. }) =>
            {
                self.stop_then(
                    AfterStop::Sit,
                    inputs,
                    controller,
                    ModeReason::Watchdog,
                    emit,
                )
            }
            _ => {}
        }
    }
}
