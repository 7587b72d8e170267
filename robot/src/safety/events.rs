//! What the loop reports: fixed-size codes (no strings, so pushing one never allocates); the
//! network side turns them into protocol events with sentences.

use stoch_protocol::status::{RobotMode, Watchdog};
use stoch_protocol::Mode;

/// A fault the loop can raise.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum FaultCode {
    /// Writes to the PCA9685 keep failing (after retries): leads to e-stop.
    ServoBoard,
    /// A joint's encoder frames keep failing parity or status checks.
    Encoder(u8),
    /// Commanded and measured disagree beyond the bound for too long.
    StuckJoint(u8),
    /// The IMU stopped answering.
    ImuLost,
    /// The limit-switch ADCs stopped answering.
    LimitSwitches,
}

impl FaultCode {
    /// Bit position in a [`FaultSet`].
    const fn bit(self) -> u32 {
        match self {
            FaultCode::ServoBoard => 0,
            FaultCode::ImuLost => 1,
            FaultCode::LimitSwitches => 2,
            FaultCode::Encoder(j) => 8 + (j as u32 & 7),
            FaultCode::StuckJoint(j) => 16 + (j as u32 & 7),
        }
    }

    /// Every code, in bit order.
    pub fn all() -> impl Iterator<Item = FaultCode> {
        [
            FaultCode::ServoBoard,
            FaultCode::ImuLost,
            FaultCode::LimitSwitches,
        ]
        .into_iter()
        .chain((0..8).map(FaultCode::Encoder))
        .chain((0..8).map(FaultCode::StuckJoint))
    }
}

/// The set of active faults, as bits.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize,
)]
pub struct FaultSet(u32);

impl FaultSet {
    pub fn contains(self, fault: FaultCode) -> bool {
        self.0 & (1 << fault.bit()) != 0
    }

    pub fn insert(&mut self, fault: FaultCode) -> bool {
        let was = self.contains(fault);
        self.0 |= 1 << fault.bit();
        !was
    }

    pub fn remove(&mut self, fault: FaultCode) -> bool {
        let was = self.contains(fault);
        self.0 &= !(1 << fault.bit());
        was
    }

    pub fn is_empty(self) -> bool {
        self.0 == 0
    }

    pub fn iter(self) -> impl Iterator<Item = FaultCode> {
        FaultCode::all().filter(move |f| self.contains(*f))
    }
}

/// Why the mode changed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ModeReason {
    Request,
    /// A ramp or a stop finished and the next stage began.
    Sequence,
    Watchdog,
    Fault,
    Shutdown,
}

/// Something the loop wants the world to know.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LoopEvent {
    ModeChanged {
        from: RobotMode,
        to: RobotMode,
        reason: ModeReason,
    },
    /// A mode request that cannot be carried out in the current state.
    RequestRefused {
        requested: Mode,
        mode: RobotMode,
        why: RefusalReason,
    },
    FaultRaised(FaultCode),
    FaultCleared(FaultCode),
    Watchdog {
        from: Watchdog,
        to: Watchdog,
    },
}

/// Why a mode request was refused.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RefusalReason {
    /// E-stop is latched: only `reset` leaves it.
    EstopLatched,
    /// Walking needs a live operator (heartbeats within the watchdog time).
    NoLiveOperator,
    /// Standing needs a pose to start from: no valid encoder reading and nothing commanded yet.
    NoMeasuredPose,
    /// `reset` only clears an e-stop.
    NothingToReset,
    /// A fault forbids it (e.g. a stuck joint forbids walking).
    Faulted,
    /// The robot is shutting down (a signal): only `estop` is still honoured.
    ShuttingDown,
}
