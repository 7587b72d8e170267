//! The loop's event codes as protocol events with sentences a person can act on.

use crate::runtime::control_loop::StampedEvent;
use crate::safety::events::RefusalReason;
use crate::safety::{FaultCode, LoopEvent, ModeReason};
use stoch_protocol::status::{
    Event, EventDetail, EventKind, Fault, ModeCause, RejectReason, Watchdog,
};
use stoch_protocol::telemetry::Joint;

/// The protocol's name for a fault.
pub fn fault_of(code: FaultCode) -> Fault {
    let joint = |j: u8| Joint::ALL.get(usize::from(j)).copied();
    match code {
        FaultCode::ServoBoard => Fault::ServoBoard,
        FaultCode::ImuLost => Fault::ImuLost,
        FaultCode::LimitSwitches => Fault::Other("limit-switches".into()),
        FaultCode::Encoder(j) => {
            joint(j).map_or(Fault::Other(format!("encoder:{j}")), Fault::Encoder)
        }
        FaultCode::StuckJoint(j) => {
            joint(j).map_or(Fault::Other(format!("stuck-joint:{j}")), Fault::StuckJoint)
        }
    }
}

fn fault_sentence(code: FaultCode) -> String {
    match code {
        FaultCode::ServoBoard => "the servo board stopped answering after retries: e-stop; check its power and I2C wiring, then reset".into(),
        FaultCode::ImuLost => "the IMU stopped answering: attitude is not updated; check its cable".into(),
        FaultCode::LimitSwitches => "the limit-switch ADCs stopped answering; check the ADS1115 wiring".into(),
        FaultCode::Encoder(j) => format!("the encoder of {} keeps failing its checks: its measured angle is not trusted", fault_of(FaultCode::Encoder(j))),
        FaultCode::StuckJoint(j) => format!("{} does not follow its command: the robot stops stepping; check for a jam or a slipped horn", fault_of(FaultCode::StuckJoint(j))),
    }
}

fn reason_text(reason: ModeReason) -> &'static str {
    match reason {
        ModeReason::Request => "as requested",
        ModeReason::Sequence => "next stage of the transition",
        ModeReason::Watchdog => "operator lost",
        ModeReason::Fault => "because of a fault",
        ModeReason::Shutdown => "shutting down",
    }
}

fn refusal_text(why: RefusalReason) -> &'static str {
    match why {
        RefusalReason::EstopLatched => "the e-stop is latched; send mode reset first",
        RefusalReason::NoLiveOperator => "walking needs a live operator sending heartbeats",
        RefusalReason::NoMeasuredPose => "no valid encoder reading to start from",
        RefusalReason::NothingToReset => "reset only clears an e-stop, and none is latched",
        RefusalReason::Faulted => "a stuck joint is reported; clear the fault first",
        RefusalReason::ShuttingDown => {
            "the robot is shutting down (sitting, then relaxing); only estop is still honoured"
        }
    }
}

fn watchdog_text(state: Watchdog) -> &'static str {
    match state {
        Watchdog::Ok => "the heartbeats of the operator in control are arriving",
        Watchdog::NoOperator => "no operator yet",
        Watchdog::OperatorLostStand => "operator lost: stopping and standing, and control is free",
        Watchdog::OperatorLostSit => "operator still lost: sitting down",
    }
}

fn cause_of(reason: ModeReason) -> ModeCause {
    match reason {
        ModeReason::Request => ModeCause::Request,
        ModeReason::Sequence => ModeCause::Sequence,
        ModeReason::Watchdog => ModeCause::Watchdog,
        ModeReason::Fault => ModeCause::Fault,
        ModeReason::Shutdown => ModeCause::Shutdown,
    }
}

fn refusal_reason(why: RefusalReason) -> RejectReason {
    match why {
        RefusalReason::EstopLatched => RejectReason::EstopLatched,
        RefusalReason::NoLiveOperator => RejectReason::NoLiveOperator,
        RefusalReason::NoMeasuredPose => RejectReason::NoMeasuredPose,
        RefusalReason::NothingToReset => RejectReason::NothingToReset,
        RefusalReason::Faulted => RejectReason::Faulted,
        RefusalReason::ShuttingDown => RejectReason::ShuttingDown,
    }
}

/// The protocol event for a loop event: the sentence, and the same facts as fields.
pub fn to_event(stamped: &StampedEvent) -> Event {
    let (tick, stamp) = (stamped.tick, stamped.stamp_ns);
    let event =
        |kind, message: String, detail| Event::with_detail(tick, stamp, kind, message, detail);
    match stamped.event {
        LoopEvent::ModeChanged { from, to, reason } => event(
            EventKind::Mode,
            format!("mode {from} → {to} ({})", reason_text(reason)),
            EventDetail::Mode {
                from,
                to,
                cause: cause_of(reason),
            },
        ),
        LoopEvent::RequestRefused {
            requested,
            mode,
            why,
        } => Event::rejection(
            tick,
            stamp,
            "cmd/mode",
            refusal_reason(why),
            (None, None),
            format!(
                "cmd/mode: {requested} refused in mode {mode}: {}",
                refusal_text(why)
            ),
        ),
        LoopEvent::FaultRaised(code) => event(
            EventKind::Fault,
            format!("fault {}: {}", fault_of(code), fault_sentence(code)),
            EventDetail::Fault {
                fault: fault_of(code),
            },
        ),
        LoopEvent::FaultCleared(code) => event(
            EventKind::FaultCleared,
            format!("fault {} cleared", fault_of(code)),
            EventDetail::Fault {
                fault: fault_of(code),
            },
        ),
        LoopEvent::Watchdog { from, to } => event(
            EventKind::Watchdog,
            format!("watchdog {}: {}", to.name(), watchdog_text(to)),
            EventDetail::Watchdog { from, to },
        ),
    }
}
