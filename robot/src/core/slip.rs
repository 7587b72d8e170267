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

/// Up to [`MAX_SLIP_POINTS`] points of a scale over one setpoint, linear between them, the end
/// values outside.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Curve {
    x: [f64; MAX_SLIP_POINTS],
    y: [f64; MAX_SLIP_POINTS],
    len: usize,
}

impl Curve {
    /// The first [`MAX_SLIP_POINTS`] pairs of `x` and `y`.
    fn new(x: &[f64], y: &[f64]) -> Self {
        let mut curve = Curve {
            x: [0.0; MAX_SLIP_POINTS],
            y: [0.0; MAX_SLIP_POINTS],
            len: 0,
        };
        for (x, y) in x.iter().zip(y).take(MAX_SLIP_POINTS) {
            curve.x[curve.len] = *x;
            curve.y[curve.len] = *y;
            curve.len += 1;
        }
        curve
    }

    fn at(&self, at: f64) -> f64 {
        interpolate_clamped(&self.x[..self.len], &self.y[..self.len], at)
    }
}

/// One gait's table: the forward and backward scales over frequency, and the factor turning
/// multiplies them by over |turn| (`None`: no turn column).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Table {
    forward: Curve,
    backward: Curve,
    turn: Option<Curve>,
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
    /// From a validated configuration, the tables in force with the attitude feedback on or
    /// off ([`OdometryConfig::tables`]; extra points past [`MAX_SLIP_POINTS`] are dropped,
    /// validation refuses them).
    pub fn new(config: &OdometryConfig, attitude_feedback: bool) -> Self {
        let mut scale = SlipScale::default();
        for (gait, table) in config.tables(attitude_feedback) {
            let forward = Curve::new(&table.frequency_hz, &table.forward_scale);
            let backward = Curve::new(&table.frequency_hz, &table.backward_scale);
            if forward.len == 0 || backward.len == 0 {
                continue;
            }
            let turn = Some(Curve::new(&table.turn, &table.turn_scale)).filter(|c| c.len > 0);
            scale.tables[gait.index()] = Some(Table {
                forward,
                backward,
                turn,
            });
        }
        scale
    }

    /// What the no-slip leg velocity is multiplied by while walking `gait` at these setpoints:
    /// linear in frequency between the table's points (the end values outside them, and the
    /// first for a non-finite frequency), the forward column for a positive amplitude, the
    /// backward one for a negative; times the turn column's factor, linear in the inner side's
    /// stride drop ([`super::turning::inner_stride_drop`]: |turn| under the default turn law;
    /// 1 without a turn column, and for a non-finite drop).
    pub fn scale(&self, gait: Gait, frequency_hz: f64, amplitude: f64, stride_drop: f64) -> f64 {
        let Some(table) = &self.tables[gait.index()] else {
            return 1.0;
        };
        let column = if amplitude < 0.0 {
            &table.backward
        } else {
            &table.forward
        };
        let turning = match &table.turn {
            Some(curve) if stride_drop.is_finite() => curve.at(stride_drop.abs()),
            _ => 1.0,
        };
        column.at(frequency_hz) * turning
    }
}
