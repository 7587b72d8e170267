//! Body telemetry (`telemetry/body`, simulation only) in the reducer, and the body panel's
//! numbers, track extents and decimation.

use std::f64::consts::{FRAC_PI_2, PI};
use std::time::Duration;

use stoch_operator::tui::body::{Motion, TRACK_CAPACITY, TRACK_WINDOW};
use stoch_operator::tui::body_panel::{body_lines, decimate, TrackView, MIN_SPAN_M};
use stoch_operator::tui::{App, AppEvent};
use stoch_protocol::{BodyFrame, Message};

use super::fixture::{body_frame, message, presence};

fn driving() -> App {
    let mut app = App::new("laptop", Some("dog1".to_string()));
    let _ = app.apply(presence("dog1", true, 0.0));
    app
}

fn moving(velocity_m_s: [f64; 3], yaw_rad: f64) -> BodyFrame {
    BodyFrame {
        velocity_m_s,
        yaw_rad,
        ..BodyFrame::default()
    }
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-9
}

fn text(lines: &[ratatui::text::Line]) -> Vec<String> {
    lines.iter().map(ToString::to_string).collect()
}

#[test]
fn a_body_frame_is_kept_and_counts_as_telemetry() {
    let mut app = driving();
    assert!(!app.body.present());
    let frame = body_frame(7, 1.0);
    app.apply(message("dog1", Message::Body(frame), 0.5));
    assert!(app.body.present());
    assert_eq!(app.body.last, Some(frame));
    assert_eq!(app.link.last_telemetry, Some(Duration::from_millis(500)));
    let point = app.body.track.last().expect("a track point").1;
    assert_eq!(point, (frame.position_m[0], frame.position_m[1]));
}

#[test]
fn body_frames_of_another_robot_are_ignored_and_switching_robot_clears_them() {
    let mut app = driving();
    app.apply(message("dog2", Message::Body(body_frame(1, 0.1)), 0.1));
    assert!(!app.body.present());
    app.apply(message("dog1", Message::Body(body_frame(2, 0.2)), 0.2));
    assert!(app.body.present());
    let _ = app.apply(presence("dog2", true, 0.3));
    let _ = app.apply(AppEvent::Key(super::keys::key(
        ratatui::crossterm::event::KeyCode::Char('o'),
    )));
    let _ = app.apply(AppEvent::Key(super::keys::key(
        ratatui::crossterm::event::KeyCode::Down,
    )));
    let _ = app.apply(AppEvent::Key(super::keys::key(
        ratatui::crossterm::event::KeyCode::Enter,
    )));
    assert_eq!(app.robot.as_deref(), Some("dog2"));
    assert!(!app.body.present(), "dog1's body must not show for dog2");
    assert!(app.body.track.is_empty());
}

#[test]
fn the_track_stays_bounded_at_1_khz_and_still_covers_the_window() {
    let mut app = driving();
    // One minute of frames at 1 kHz.
    for tick in 0..60_000u64 {
        let t = tick as f64 * 1e-3;
        app.apply(message("dog1", Message::Body(body_frame(tick, t)), t));
    }
    assert!(app.body.track.len() <= TRACK_CAPACITY);
    let recent: Vec<_> = app
        .body
        .track
        .since(app.now.saturating_sub(TRACK_WINDOW))
        .collect();
    let oldest = app.now - recent.first().expect("recent points").0;
    assert!(
        oldest >= TRACK_WINDOW - Duration::from_millis(50),
        "the ring holds only {oldest:?} of the {TRACK_WINDOW:?} window"
    );
    assert!(recent.len() >= 390, "{} points", recent.len());
}

#[test]
fn a_position_that_is_not_finite_stays_out_of_the_track() {
    let mut app = driving();
    let mut frame = body_frame(1, 0.0);
    frame.position_m = [f64::NAN, 0.0, 0.2];
    app.apply(message("dog1", Message::Body(frame), 0.1));
    assert!(app.body.present());
    assert!(app.body.track.is_empty());
}

#[test]
fn speed_forward_speed_and_heading_from_a_known_frame() {
    let m = Motion::of(&moving([0.3, 0.4, 0.0], 0.0));
    assert!(close(m.horizontal_m_s, 0.5), "{m:?}");
    assert!(close(m.forward_m_s, 0.3), "{m:?}");
    assert!(close(m.heading_deg, 0.0), "{m:?}");
    // Heading along the velocity: all of it is forward.
    let m = Motion::of(&moving([0.3, 0.4, 0.0], 0.4_f64.atan2(0.3)));
    assert!(close(m.forward_m_s, 0.5), "{m:?}");
    assert!(close(m.heading_deg, 53.130_102_354_155_98), "{m:?}");
    // Facing +y, moving -x (sideways to the right) and vertically: no forward speed.
    let m = Motion::of(&moving([-0.2, 0.0, 0.7], FRAC_PI_2));
    assert!(
        close(m.horizontal_m_s, 0.2) && close(m.forward_m_s, 0.0),
        "{m:?}"
    );
    // Walking backwards.
    let m = Motion::of(&moving([-0.1, 0.0, 0.0], 0.0));
    assert!(close(m.forward_m_s, -0.1), "{m:?}");
}

#[test]
fn heading_wraps_and_yaw_rate_is_in_degrees() {
    let frame = BodyFrame {
        yaw_rad: 1.5 * PI,
        yaw_rate_rad_s: 0.5,
        ..BodyFrame::default()
    };
    let m = Motion::of(&frame);
    assert!(close(m.heading_deg, -90.0), "{m:?}");
    assert!(close(m.yaw_rate_deg_s, 28.647_889_756_541_16), "{m:?}");
    let m = Motion::of(&moving([0.0; 3], -PI));
    assert!(close(m.heading_deg, 180.0), "{m:?}");
}

#[test]
fn the_panel_text_shows_speed_heading_yaw_rate_and_contacts() {
    let frame = BodyFrame {
        velocity_m_s: [0.3, 0.4, 0.0],
        yaw_rate_rad_s: -0.5,
        contacts: [true, false, false, true],
        ..BodyFrame::default()
    };
    assert_eq!(
        text(&body_lines(&frame, 28)),
        [
            "speed  0.50 m/s  fwd +0.30",
            "heading  +0.0 deg",
            "yaw rate -28.6 deg/s",
            "feet  FL● FR○ HL○ HR●",
        ]
    );
    // Narrow: speed and forward speed on lines of their own, none longer than 21 cells.
    let narrow = text(&body_lines(&frame, 20));
    assert_eq!(narrow[..2], ["speed  0.50 m/s", "fwd   +0.30 m/s"]);
    assert!(narrow.iter().all(|l| l.chars().count() <= 21), "{narrow:?}");
}

#[test]
fn track_extents_follow_the_track_with_one_scale_for_both_axes() {
    // A track 2 m long and 0.2 m wide in a panel of 28 x 15 cells (55 x 59 dot steps).
    let track = [(1.0, 0.0), (2.0, 0.1), (3.0, 0.2)];
    let view = TrackView::fit(track, 28, 15);
    let (w, h) = (view.x_m[1] - view.x_m[0], view.y_m[1] - view.y_m[0]);
    assert!(close(w / 55.0, view.m_per_dot) && close(h / 59.0, view.m_per_dot));
    // x sets the scale: the track, a margin of a twentieth each side, and 5 dots each side for
    // the robot's marker.
    assert!(close(w, 2.0 * 1.1 * 55.0 / 45.0), "{w}");
    assert!(view.x_m[0] < 1.0 && view.x_m[1] > 3.0, "{view:?}");
    assert!(view.y_m[0] < 0.0 && view.y_m[1] > 0.2, "{view:?}");
    // The track moves on: the extents follow it.
    let moved = TrackView::fit(track.map(|(x, y)| (x + 5.0, y - 3.0)), 28, 15);
    assert!(close(moved.x_m[0], view.x_m[0] + 5.0) && close(moved.y_m[1], view.y_m[1] - 3.0));
    // A robot standing still: at least the minimum span, centred on it.
    let still = TrackView::fit([(4.0, -1.0)], 28, 15);
    assert!(
        close(still.x_m[1] - still.x_m[0], MIN_SPAN_M * 55.0 / 45.0),
        "{still:?}"
    );
    assert!(close(still.x_m[0] + still.x_m[1], 8.0));
    // No points at all: a view round the origin, never NaN.
    let none = TrackView::fit([], 28, 15);
    assert!(none.m_per_dot.is_finite() && none.m_per_dot > 0.0);
}

#[test]
fn decimation_keeps_the_ends_and_drops_points_closer_than_a_dot() {
    let points: Vec<(f64, f64)> = (0..=100).map(|i| (f64::from(i) * 0.001, 0.0)).collect();
    let kept = decimate(&points, 0.01);
    assert_eq!(kept.first(), Some(&(0.0, 0.0)));
    assert_eq!(kept.last(), Some(&(0.1, 0.0)));
    assert!(
        kept.len() <= 12 && kept.len() >= 10,
        "{} points",
        kept.len()
    );
    assert!(kept.windows(2).all(|w| w[1].0 - w[0].0 > 0.0));
    assert!(decimate(&[], 0.01).is_empty());
}

#[test]
fn the_grid_gives_a_few_lines_at_a_round_spacing_inside_the_view() {
    let view = TrackView::fit([(0.0, 0.0), (2.0, 1.0)], 28, 15);
    assert_eq!(view.grid_m(), Some(1.0), "{view:?}");
    let grid = view.grid_points();
    assert!(!grid.is_empty() && grid.len() <= 36, "{grid:?}");
    for (x, y) in &grid {
        assert!(view.x_m[0] <= *x && *x <= view.x_m[1], "{x}");
        assert!(view.y_m[0] <= *y && *y <= view.y_m[1], "{y}");
        assert!(close(x.rem_euclid(1.0), 0.0) && close(y.rem_euclid(1.0), 0.0));
    }
    // Standing still: a fine grid.
    assert_eq!(TrackView::fit([(3.0, 3.0)], 28, 15).grid_m(), Some(0.2));
    // A view no spacing fits (a position far out): no grid, and no endless loop.
    let far = TrackView::fit([(-1e300, 0.0), (1e300, 0.0)], 28, 15);
    assert_eq!(far.grid_m(), None);
    assert!(far.grid_points().is_empty());
}
