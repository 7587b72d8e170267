//! The quality-of-service table ([`crate::qos`]) in zenoh's types, for every side that
//! publishes: the robot's publishers, the operator's commands, the tests and the benchmarks.
//! Behind the `zenoh` feature, so that the protocol alone depends on no zenoh.

use crate::qos::{Congestion, Priority, Qos};

/// Zenoh's priority for the table's.
pub fn priority(qos: Qos) -> zenoh::qos::Priority {
    use zenoh::qos::Priority as Z;
    match qos.priority {
        Priority::RealTime => Z::RealTime,
        Priority::InteractiveHigh => Z::InteractiveHigh,
        Priority::InteractiveLow => Z::InteractiveLow,
        Priority::DataHigh => Z::DataHigh,
        Priority::Data => Z::Data,
        Priority::DataLow => Z::DataLow,
        Priority::Background => Z::Background,
    }
}

/// Zenoh's congestion control for the table's.
pub fn congestion(qos: Qos) -> zenoh::qos::CongestionControl {
    match qos.congestion {
        Congestion::Block => zenoh::qos::CongestionControl::Block,
        Congestion::Drop => zenoh::qos::CongestionControl::Drop,
    }
}
