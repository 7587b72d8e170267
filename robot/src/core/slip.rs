//! The odometry's slip correction, resolved from `[control.odometry]` into fixed-size tables so
//! the tick only interpolates (no allocation).
//!
//! On the physics plant a no-slip leg odometry over-reads a trot's distance 1.2 to 1.5 times:
//! the feet slip back while loaded, and the phase window counts legs that are still (or
//! already) in the air (SIMULATION.md, section Odometry). What it over-reads depends on the
//! gait and its setpoints, which the robot knows, so the table is indexed by them.

use super::config::{OdometryConfig, MAX_SLIP_POINTS};
use super::velocity_map::interpolate_clamped;
use stoch_protocol::Gait;

/// One gait's table: frequency, and the forward and backward scales at it; |turn|, and the
/// factor turning multiplies those by (`turn_len` 0: none).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Table {
    frequency_hz: [f64; MAX_SLIP_POINTS],
    forward: [f64; MAX_SLIP_POINTS],
    backward: [f64; MAX_SLIP_POINTS],
    len: usize,
    turn: [f64; MAX_SLIP_POINTS],
    turn_scale: [f64; MAX_SLIP_POINTS],
    turn_len: usize,
}

/// Every gait's slip table; a gait without one has scale 1.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SlipScale {
    tables: [Option<Table>; Gait::ALL.len()],
}

impl Default for SlipScale {
    /// No correction for any gait.
    fn default() -> Self {
        SlipScale {
            tables: [None; Gait::ALL.len()],
        }
    }
}

impl SlipScale {
    /// From a validated configuration (extra points past [`MAX_SLIP_POINTS`] are dropped;
    /// validation refuses them).
    pub fn new(config: &OdometryConfig) -> Self {
        let mut scale = SlipScale::default();
        for (gait, table) in &config.slip_scale {
            let mut t = Table {
                frequency_hz: [0.0; MAX_SLIP_POINTS],
                forward: [0.0; MAX_SLIP_POINTS],
                backward: [0.0; MAX_SLIP_POINTS],
                len: 0,
                turn: [0.0; MAX_SLIP_POINTS],
                turn_scale: [0.0; MAX_SLIP_POINTS],
                turn_len: 0,
            };
            for (turn, k) in table
                .turn
                .iter()
                .zip(&table.turn_scale)
                .take(MAX_SLIP_POINTS)
            {
                t.turn[t.turn_len] = *turn;
                t.turn_scale[t.turn_len] = *k;
                t.turn_len += 1;
            }
            let rows = table
                .frequency_hz
                .iter()
                .zip(&table.forward_scale)
                .zip(&table.backward_scale)
                .take(MAX_SLIP_POINTS);
            for ((f, fwd), back) in rows {
                t.frequency_hz[t.len] = *f;
                t.forward[t.len] = *fwd;
                t.backward[t.len] = *back;
                t.len += 1;
            }
            if t.len > 0 {
                scale.tables[gait.index()] = Some(t);
            }
        }
        scale
    }

    /// What the no-slip leg velocity is multiplied by while walking `gait` at these setpoints:
    /// linear in frequency between the table's points (the end values outside them, and the
    /// first for a non-finite frequency), the forward column for a positive amplitude, the
    /// backward one for a negative; times the turn column's factor, linear in |turn| (1 without
    /// a turn column, and for a non-finite turn).
    pub fn scale(&self, gait: Gait, frequency_hz: f64, amplitude: f64, turn: f64) -> f64 {
        let Some(table) = &self.tables[gait.index()] else {
            return 1.0;
        };
        let column = if amplitude < 0.0 {
            &table.backward
        } else {
            &table.forward
        };
        let n = table.len;
        let straight = interpolate_clamped(&table.frequency_hz[..n], &column[..n], frequency_hz);
        let m = table.turn_len;
        let turning = if m == 0 || !turn.is_finite() {
            1.0
        } else {
            interpolate_clamped(&table.turn[..m], &table.turn_scale[..m], turn.abs())
        };
        straight * turning
    }
}
