//! The simulated trunk's ground truth (`telemetry/body`) as the dashboard keeps it: the last
//! frame and a bounded top-down track. Only a simulated robot sends it, so all of this stays
//! empty, and the body panel away, for a real one.

use std::time::Duration;

use stoch_protocol::BodyFrame;

use super::ring::Ring;

/// How far back the top-down track reaches.
pub const TRACK_WINDOW: Duration = Duration::from_secs(10);
/// At most one track point per this much time: `telemetry/body` comes every tick (up to 1 kHz),
/// far more than a panel a few dozen cells wide can show.
pub const TRACK_GAP: Duration = Duration::from_millis(25);
/// The track ring's capacity: [`TRACK_WINDOW`] at [`TRACK_GAP`], and a tenth more for arrival
/// jitter, so memory stays bounded whatever the robot sends.
pub const TRACK_CAPACITY: usize = 440;

/// What the dashboard remembers of `telemetry/body`.
#[derive(Clone, Debug, PartialEq)]
pub struct BodyView {
    /// The last frame; `None` until a (simulated) robot sends one.
    pub last: Option<BodyFrame>,
    /// World (x, y) of the trunk, m, oldest first, keyed by arrival time.
    pub track: Ring<(f64, f64)>,
}

impl Default for BodyView {
    fn default() -> BodyView {
        BodyView {
            last: None,
            track: Ring::new(TRACK_CAPACITY, TRACK_GAP),
        }
    }
}

impl BodyView {
    /// Takes a frame received at `at`. A position that is not finite is shown in the numbers but
    /// kept out of the track, whose extents it would otherwise blow up.
    pub fn push(&mut self, at: Duration, frame: BodyFrame) {
        let [x, y, _] = frame.position_m;
        if x.is_finite() && y.is_finite() {
            self.track.push(at, (x, y));
        }
        self.last = Some(frame);
    }

    /// Whether there is anything to show: body telemetry has been seen from this robot.
    pub fn present(&self) -> bool {
        self.last.is_some()
    }

    /// The track points of the last [`TRACK_WINDOW`] before `now`, oldest first.
    pub fn recent(&self, now: Duration) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.track
            .since(now.saturating_sub(TRACK_WINDOW))
            .map(|(_, p)| *p)
    }
}

/// The motion numbers the panel shows, derived from one frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Motion {
    /// Speed over the ground (world x and y), m/s.
    pub horizontal_m_s: f64,
    /// Velocity along the trunk's heading (yaw only, so pitch does not shrink it), m/s.
    pub forward_m_s: f64,
    /// Yaw, wrapped to -180..180 deg; 0 is the start's forward, positive turns left.
    pub heading_deg: f64,
    pub yaw_rate_deg_s: f64,
}

impl Motion {
    pub fn of(frame: &BodyFrame) -> Motion {
        let [vx, vy, _] = frame.velocity_m_s;
        let (sin, cos) = frame.yaw_rad.sin_cos();
        Motion {
            horizontal_m_s: vx.hypot(vy),
            forward_m_s: vx * cos + vy * sin,
            heading_deg: wrap_deg(frame.yaw_rad.to_degrees()),
            yaw_rate_deg_s: frame.yaw_rate_rad_s.to_degrees(),
        }
    }
}

/// `deg` in -180 (excluded) to 180.
fn wrap_deg(deg: f64) -> f64 {
    let wrapped = (deg + 180.0).rem_euclid(360.0) - 180.0;
    if wrapped == -180.0 {
        180.0
    } else {
        wrapped
    }
}
