//! Defects found by a hostile run, each proved fixed against the real `stoch-robot` process:
//! an e-stop racing other mode commands is never lost, a far-oversized put and churning
//! operator tokens leave the robot's memory flat, and a second robot with a taken id refuses
//! to start (or waits, when asked).

mod estop;
mod memory;
mod robot_id;
mod signals;
