//! The real-time loop: a dedicated thread that runs one fixed-order tick per period.
//!
//! It meets the network side only through wait-free structures: a one-slot mailbox of the
//! latest commands (in), and bounded rings of telemetry records and events (out) that drop and
//! count on overflow. It never blocks on the network and never takes a lock the network holds.

pub mod clock;
pub mod control_loop;
pub mod health;
pub mod mailbox;
pub mod mode_requests;
pub mod realtime;
pub mod record;
pub mod scheduler;

pub use clock::{Clock, ManualClock, MonotonicClock};
pub use control_loop::{ControlLoop, LoopChannels, LoopEnds};
pub use mailbox::{DesiredState, MailboxReader, MailboxWriter};
pub use record::{LoopStatus, TickRecord};
