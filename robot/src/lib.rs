//! Stoch robot.
