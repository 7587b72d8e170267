//! The odometry's slip correction, resolved from `[control.odometry]` into fixed-size tables so
//! the tick only interpolates (no allocation).
//!
//! On the physics plant a no-slip leg odometry over-reads a trot's distance 1.2 to 1.5 times:
//! the feet slip back while loaded, and the phase window counts legs that are still (or
//! already) in the air (SIMULATION.md, section Odometry). What it over-reads depends on the
//! gait and its setpoints, which the robot knows, so the table is indexed by them.

use super::config::{OdometryConfig, MAX_SLIP_POINTS};
use stoch_protocol::Gait;

/// One gait's table: frequency, forward scale, backward scale.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Table {
    points: [[f64; 3]; MAX_SLIP_POINTS],
    len: usize,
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
            let mut points = [[0.0; 3]; MAX_SLIP_POINTS];
            let rows = table
                .frequency_hz
                .iter()
                .zip(&table.forward_scale)
                .zip(&table.backward_scale)
                .take(MAX_SLIP_POINTS);
            let mut len = 0;
            for ((f, fwd), back) in rows {
                points[len] = [*f, *fwd, *back];
                len += 1;
            }
            if len > 0 {
                scale.tables[gait.index()] = Some(Table { points, len });
            }
        }
        scale
    }

    /// What the no-slip leg velocity is multiplied by while walking `gait` at these setpoints:
    /// linear in frequency between the table's points (the end values outside them), the
    /// forward column for a positive amplitude, the backward one for a negative.
    pub fn scale(&self, gait: Gait, frequency_hz: f64, amplitude: f64) -> f64 {
        let Some(table) = self.tables[gait.index()] else {
            return 1.0;
        };
        let column = if amplitude < 0.0 { 2 } else { 1 };
        let points = &table.points[..table.len];
        let (first, last) = (points[0], points[table.len - 1]);
        // A non-finite frequency takes the first point, as one below the table does.
        if frequency_hz.is_nan() || frequency_hz <= first[0] {
            return first[column];
        }
        if frequency_hz >= last[0] {
            return last[column];
        }
        for pair in points.windows(2) {
            let (a, b) = (pair[0], pair[1]);
            if frequency_hz <= b[0] {
                let t = (frequency_hz - a[0]) / (b[0] - a[0]);
                return a[column] + t * (b[column] - a[column]);
            }
        }
        last[column]
    }
}
