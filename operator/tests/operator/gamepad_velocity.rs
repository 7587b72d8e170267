//! The gamepad in velocity drive mode: the sticks' velocity (pure), its limiter, the toggle
//! button and what goes out through the reducer.

use std::time::Duration;

use stoch_operator::config::OperatorConfig;
use stoch_operator::gamepad::{
    velocity_target, Button, Buttons, GamepadConfig, PadAction, PadState, TurnStick,
    VelocityLimiter,
};
use stoch_operator::tui::outbox::Lane;
use stoch_operator::tui::{App, AppEvent};
use stoch_protocol::{Command, Message, RobotMode, VelocityCommand};

use super::fixture::{message, status};

fn pad(left_x: f32, left_y: f32, right_x: f32, buttons: &[Button]) -> PadState {
    PadState {
        connected: true,
        left_x,
        left_y,
        right_x,
        right_y: 0.0,
        buttons: Buttons::of(buttons),
    }
}

fn ms(n: u64) -> Duration {
    Duration::from_millis(n)
}

fn v(forward_m_s: f64, yaw_rate_rad_s: f64) -> VelocityCommand {
    VelocityCommand {
        forward_m_s,
        yaw_rate_rad_s,
    }
}

#[test]
fn full_travel_is_the_range_maximum_and_the_dead_zone_is_cut_out() {
    let c = GamepadConfig::default();
    assert_eq!(velocity_target(&c, &pad(0.0, 1.0, 0.0, &[])), v(0.6, 0.0));
    assert_eq!(velocity_target(&c, &pad(0.0, -1.0, 0.0, &[])), v(-0.6, 0.0));
    // Right is negative, left positive, as on the wire.
    assert_eq!(velocity_target(&c, &pad(0.0, 0.0, 1.0, &[])), v(0.0, -1.0));
    assert_eq!(velocity_target(&c, &pad(0.0, 0.0, -1.0, &[])), v(0.0, 1.0));
    // Inside the dead zone (0.15): nothing; halfway through the rest of the travel: half.
    assert_eq!(velocity_target(&c, &pad(0.1, 0.15, -0.1, &[])), v(0.0, 0.0));
    let half = velocity_target(&c, &pad(0.0, 0.575, 0.0, &[]));
    assert!((half.forward_m_s - 0.3).abs() < 1e-9, "{half:?}");
    // The left stick's sideways axis turns when so configured; the right one then does not.
    let left = GamepadConfig {
        turn_stick: TurnStick::Left,
        ..GamepadConfig::default()
    };
    assert_eq!(
        velocity_target(&left, &pad(-1.0, 0.0, 1.0, &[])),
        v(0.0, 1.0)
    );
    // A smaller configured maximum, and hostile readings stay inside the wire's ranges.
    let slow = GamepadConfig {
        max_forward_m_s: 0.3,
        max_yaw_rate_rad_s: 0.5,
        ..GamepadConfig::default()
    };
    assert_eq!(
        velocity_target(&slow, &pad(0.0, 5.0, -7.0, &[])),
        v(0.3, 0.5)
    );
    let nan = velocity_target(&c, &pad(0.0, f32::NAN, f32::INFINITY, &[]));
    assert_eq!(nan, v(0.0, 0.0));
}

#[test]
fn the_limiter_sends_on_change_at_most_once_per_interval_and_rest_at_once() {
    let c = GamepadConfig::default(); // 100 ms
    let mut l = VelocityLimiter::default();
    // Sticks that stay at rest send nothing.
    assert_eq!(l.admit(&c, v(0.0, 0.0), ms(0)), None);
    assert_eq!(l.admit(&c, v(0.3, 0.0), ms(10)), Some(v(0.3, 0.0)));
    // No change, or one below the hysteresis: nothing.
    assert_eq!(l.admit(&c, v(0.3, 0.0), ms(200)), None);
    assert_eq!(l.admit(&c, v(0.31, 0.01), ms(300)), None);
    // A change within the interval waits; a later call sends it, with both axes.
    assert_eq!(l.admit(&c, v(0.4, 0.2), ms(350)), Some(v(0.4, 0.2)));
    assert_eq!(l.admit(&c, v(0.5, 0.2), ms(400)), None);
    assert_eq!(l.admit(&c, v(0.5, 0.2), ms(450)), Some(v(0.5, 0.2)));
    // One axis changing carries the other's last value.
    assert_eq!(l.admit(&c, v(0.5, -0.3), ms(600)), Some(v(0.5, -0.3)));
    // Letting go is sent at once, whatever the interval.
    assert_eq!(l.admit(&c, v(0.0, 0.0), ms(610)), Some(v(0.0, 0.0)));
    assert_eq!(l.admit(&c, v(0.0, 0.0), ms(900)), None);
    // Values are on the stick grid (0.02 m/s, 0.05 rad/s).
    assert_eq!(l.admit(&c, v(0.333, 0.123), ms(1000)), Some(v(0.34, 0.1)));
    l.reset();
    assert_eq!(l.admit(&c, v(0.0, 0.0), ms(1010)), None);
}

#[test]
fn a_wiggling_stick_sends_at_most_one_velocity_per_interval() {
    let c = GamepadConfig::default();
    let mut l = VelocityLimiter::default();
    let mut sent = 0;
    for i in 0..100u64 {
        // 5 ms reports over 0.5 s, both axes moving.
        let x = (i as f64 * 0.3).sin();
        if l.admit(&c, v(0.5 * x, -0.8 * x), ms(i * 5)).is_some() {
            sent += 1;
        }
    }
    // 500 ms at one per 100 ms, plus a return to rest at most between.
    assert!(sent <= 10, "{sent}");
    assert!(sent >= 4, "{sent}");
}

#[test]
fn velocity_keys_are_validated_by_name_and_the_button_parses() {
    for (text, expected) in [
        (
            "[gamepad]\nmax_forward_m_s = 0.8\n",
            "`gamepad.max_forward_m_s`: 0.8 is out of range; allowed 0 to 0.6 m/s",
        ),
        (
            "[gamepad]\nmax_yaw_rate_rad_s = -0.1\n",
            "`gamepad.max_yaw_rate_rad_s`: -0.1 is out of range; allowed 0 to 1 rad/s",
        ),
    ] {
        let e = OperatorConfig::parse(text, "pad.toml").expect_err(text);
        assert!(format!("{e:#}").contains(expected), "{e:#}");
    }
    let text = "[gamepad.buttons]\neast = \"estop\"\nmode = \"velocity-mode\"\n";
    let c = OperatorConfig::parse(text, "pad.toml")
        .expect("parses")
        .gamepad;
    assert_eq!(c.buttons[&Button::Mode], PadAction::ToggleVelocity);
    assert_eq!(
        GamepadConfig::default().buttons[&Button::LeftTrigger],
        PadAction::ToggleVelocity
    );
    assert!(GamepadConfig::default()
        .help()
        .contains(&("LT".to_string(), "velocity mode".to_string())));
}

/// The commands the reducer queued (heartbeats aside), each handed to its lane and done.
fn drain(app: &mut App) -> Vec<Command> {
    let now = app.now;
    let mut out = Vec::new();
    for lane in [Lane::Estop, Lane::Commands] {
        while let Some(item) = app.outbox.take(lane, now) {
            app.outbox.done(lane, item.id, None, now);
            if !matches!(item.command, Command::Heartbeat(_)) {
                out.push(item.command);
            }
        }
    }
    out
}

fn report(app: &mut App, state: PadState, at_ms: u64) -> Vec<Command> {
    let _ = app.apply(AppEvent::Gamepad {
        state,
        at: ms(at_ms),
    });
    drain(app)
}

#[test]
fn the_button_toggles_and_the_sticks_then_send_velocities() {
    let mut app = App::new("laptop", Some("dog1".to_string()));
    let mut s = status(1);
    s.mode = RobotMode::Stand;
    let _ = app.apply(message("dog1", Message::Status(s), 0.01));
    assert!(report(&mut app, pad(0.0, 0.0, 0.0, &[]), 100).is_empty());
    // The button: velocity mode, which starts at rest.
    assert_eq!(
        report(&mut app, pad(0.0, 0.0, 0.0, &[Button::LeftTrigger]), 150),
        [Command::Velocity(v(0.0, 0.0))]
    );
    assert!(app.velocity.active);
    // Forward and a little left: one cmd/velocity, never amplitude or frequency.
    assert_eq!(
        report(&mut app, pad(0.0, 1.0, -0.575, &[]), 300),
        [Command::Velocity(v(0.6, 0.5))]
    );
    // Within the interval nothing more; once it has passed, the new position.
    assert!(report(&mut app, pad(0.0, 0.575, -0.575, &[]), 350).is_empty());
    let _ = app.apply(AppEvent::Tick { now: ms(420) });
    assert_eq!(drain(&mut app), [Command::Velocity(v(0.3, 0.5))]);
    // Letting go stops at once.
    assert_eq!(
        report(&mut app, pad(0.0, 0.0, 0.0, &[]), 430),
        [Command::Velocity(v(0.0, 0.0))]
    );
    // The button again: setpoints mode, explicit frequency and turn; the stick at rest then
    // sends nothing, and moved it drives amplitude and frequency again.
    assert_eq!(
        report(&mut app, pad(0.0, 0.0, 0.0, &[Button::LeftTrigger]), 600),
        [Command::Frequency(2.0), Command::Turn(0.0)]
    );
    assert!(!app.velocity.active);
    assert!(report(&mut app, pad(0.0, 0.0, 0.0, &[]), 800).is_empty());
    let sent = report(&mut app, pad(0.0, 1.0, 0.0, &[]), 900);
    assert!(
        sent.iter()
            .all(|c| matches!(c, Command::Amplitude(_) | Command::Frequency(_))),
        "{sent:?}"
    );
}
