//! The loop's event codes as protocol events with sentences a person can act on.

use crate::runtime::control_loop::StampedEvent;
use crate::safety::events::RefusalReason;
use crate::safety::{FaultCode, LoopEvent, ModeReason};
use stoch_protocol::status::{Event, EventKind, Fault, Watchdog};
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
    }
}

fn watchdog_text(state: Watchdog) -> &'static str {
    match state {
        Watchdog::Ok => "operator heartbeats are arriving",
        Watchdog::NoOperator => "no operator yet",
        Watchdog::OperatorLostStand => "operator lost: stopping and standing",
        Watchdog::OperatorLostSit => "operator still lost: sitting down",
    }
}

/// The protocol event for a loop event.
pub fn to_event(stamped: &StampedEvent) -> Event {
    let (tick, stamp) = (stamped.tick, stamped.stamp_ns);
    match stamped.event {
        LoopEvent::ModeChanged { from, to, reason } => Event::new(
            tick,
            stamp,
            EventKind::Mode,
            format!("mode {from} → {to} ({})", reason_text(reason)),
        ),
        LoopEvent::RequestRefused {
            requested,
            mode,
            why,
        } => Event {
            key: Some("cmd/mode".into()),
            ..Event::new(
                tick,
                stamp,
                EventKind::Rejected,
                format!(
                    "cmd/mode: {requested} refused in mode {mode}: {}",
                    refusal_text(why)
                ),
            )
        },
        LoopEvent::FaultRaised(code) => Event::new(
            tick,
            stamp,
            EventKind::Fault,
            format!("fault {}: {}", fault_of(code), fault_sentence(code)),
        ),
        LoopEvent::FaultCleared(code) => Event::new(
            tick,
            stamp,
            EventKind::FaultCleared,
            format!("fault {} cleared", fault_of(code)),
        ),
        LoopEvent::Watchdog { to, .. } => Event::new(
            tick,
            stamp,
            EventKind::Watchdog,
            format!("watchdog {}: {}", to.name(), watchdog_text(to)),
        ),
    }
}
