//! The gamepad mapping (pure): sticks, dead zones, buttons, disconnection, the stick rate limit
//! and the configuration. The disconnection rule through the reducer is in `reducer_gamepad`.

use std::time::Duration;

use stoch_operator::config::{OperatorConfig, DEFAULT_CONFIG};
use stoch_operator::gamepad::mapping::shape;
use stoch_operator::gamepad::{
    map, stick_targets, Button, Buttons, GamepadConfig, PadAction, PadIntent, PadState,
    StickLimiter, StickSetpoint, TurnStick,
};
use stoch_protocol::{range, Gait, Mode};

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

#[test]
fn the_dead_zone_is_cut_out_and_the_rest_rescaled() {
    for v in [0.0, 0.05, -0.1, 0.15, -0.15] {
        assert_eq!(shape(v, 0.15), 0.0, "{v} is inside the dead zone");
    }
    assert!((shape(1.0, 0.15) - 1.0).abs() < 1e-9);
    assert!((shape(-1.0, 0.15) + 1.0).abs() < 1e-9);
    // Just outside: a small step, not a jump to 0.15.
    let just_out = shape(0.16, 0.15);
    assert!(just_out > 0.0 && just_out < 0.02, "{just_out}");
    // Halfway through the live travel.
    assert!((shape(0.575, 0.15) - 0.5).abs() < 1e-6);
    // Out-of-range and broken readings.
    assert!((shape(1.7, 0.15) - 1.0).abs() < 1e-9);
    assert_eq!(shape(f32::NAN, 0.15), 0.0);
    assert_eq!(shape(f32::INFINITY, 0.15), 0.0);
}

#[test]
fn the_left_stick_drives_amplitude_and_frequency_the_right_one_turns() {
    let c = GamepadConfig::default();
    let rest = stick_targets(&c, &pad(0.0, 0.0, 0.0, &[]));
    assert_eq!(
        (rest.amplitude, rest.frequency_hz, rest.turn),
        (0.0, 1.0, 0.0)
    );
    let forward = stick_targets(&c, &pad(0.0, 1.0, 0.0, &[]));
    assert_eq!((forward.amplitude, forward.frequency_hz), (1.0, 2.5));
    let back = stick_targets(&c, &pad(0.0, -1.0, 0.0, &[]));
    assert_eq!((back.amplitude, back.frequency_hz), (-1.0, 2.5));
    // Right on the stick is a right turn: negative on the wire.
    assert_eq!(stick_targets(&c, &pad(0.0, 0.0, 1.0, &[])).turn, -1.0);
    assert_eq!(stick_targets(&c, &pad(0.0, 0.0, -1.0, &[])).turn, 1.0);
    // With the right stick turning, the left stick's sideways travel does nothing.
    assert_eq!(stick_targets(&c, &pad(1.0, 0.0, 0.0, &[])).turn, 0.0);
    // Inside the dead zone is rest.
    assert_eq!(stick_targets(&c, &pad(0.1, 0.12, -0.14, &[])), rest);
    let left = GamepadConfig {
        turn_stick: TurnStick::Left,
        max_turn: 0.5,
        ..GamepadConfig::default()
    };
    assert_eq!(stick_targets(&left, &pad(1.0, 0.0, 1.0, &[])).turn, -0.5);
}

#[test]
fn stick_setpoints_stay_inside_the_wire_ranges() {
    let configs = [
        GamepadConfig::default(),
        GamepadConfig {
            frequency_range_hz: [0.0, 3.0],
            dead_zone: 0.0,
            ..GamepadConfig::default()
        },
        GamepadConfig {
            frequency_range_hz: [3.0, 3.0],
            dead_zone: 0.5,
            ..GamepadConfig::default()
        },
    ];
    let values = [
        -2.0f32,
        -1.0,
        -0.99,
        -0.5,
        -0.16,
        0.0,
        0.3,
        0.999,
        1.0,
        5.0,
        f32::NAN,
    ];
    for c in &configs {
        let mut limiter = StickLimiter::default();
        let mut t = 0;
        for &x in &values {
            for &y in &values {
                let targets = stick_targets(c, &pad(x, y, x, &[]));
                assert!(range::AMPLITUDE.contains(&targets.amplitude));
                assert!(range::FREQUENCY_HZ.contains(&targets.frequency_hz));
                assert!(range::TURN.contains(&targets.turn));
                t += 200;
                for s in limiter.admit(c, targets, ms(t)) {
                    let (v, r) = match s {
                        StickSetpoint::Amplitude(v) => (v, range::AMPLITUDE),
                        StickSetpoint::FrequencyHz(v) => (v, range::FREQUENCY_HZ),
                        StickSetpoint::Turn(v) => (v, range::TURN),
                    };
                    assert!(r.contains(&v), "{s:?} is outside {r:?}");
                }
            }
        }
    }
}

#[test]
fn a_button_acts_once_when_pressed_not_while_held_or_released() {
    let c = GamepadConfig::default();
    let idle = pad(0.0, 0.0, 0.0, &[]);
    let start = pad(0.0, 0.0, 0.0, &[Button::Start]);
    assert_eq!(
        map(&c, &idle, &start),
        vec![PadIntent::Press(PadAction::Mode(Mode::Walk))]
    );
    assert!(map(&c, &start, &start).is_empty(), "held");
    assert!(map(&c, &start, &idle).is_empty(), "released");
    // An unbound button does nothing.
    assert!(map(&c, &idle, &pad(0.0, 0.0, 0.0, &[Button::Mode])).is_empty());
    // Two at once, in button order.
    let both = pad(0.0, 0.0, 0.0, &[Button::RightBumper, Button::South]);
    assert_eq!(
        map(&c, &idle, &both),
        vec![
            PadIntent::Press(PadAction::Mode(Mode::Stand)),
            PadIntent::Press(PadAction::GaitStep(1)),
        ]
    );
    assert_eq!(
        map(&c, &idle, &pad(0.0, 0.0, 0.0, &[Button::North])),
        vec![PadIntent::Press(PadAction::Gait(Gait::Trot))]
    );
}

#[test]
fn the_estop_button_goes_alone_even_as_the_pad_connects() {
    let c = GamepadConfig::default();
    let idle = pad(0.0, 0.0, 0.0, &[]);
    let estop_and_walk = pad(0.0, 0.0, 0.0, &[Button::East, Button::Start]);
    let estop = vec![PadIntent::Press(PadAction::Mode(Mode::Estop))];
    assert_eq!(map(&c, &idle, &estop_and_walk), estop);
    // Buttons held while the pad connects do nothing, except the e-stop.
    let gone = PadState::DISCONNECTED;
    assert!(map(&c, &gone, &pad(0.0, 0.0, 0.0, &[Button::Start])).is_empty());
    assert_eq!(map(&c, &gone, &estop_and_walk), estop);
    // Walk, still held from connection, does not fire once the e-stop is let go.
    let walk_held = pad(0.0, 0.0, 0.0, &[Button::Start]);
    assert!(map(&c, &estop_and_walk, &walk_held).is_empty());
}

#[test]
fn a_disconnection_is_reported_once() {
    let c = GamepadConfig::default();
    let walking = pad(0.0, 1.0, 0.0, &[Button::Start]);
    let gone = PadState::DISCONNECTED;
    assert_eq!(map(&c, &walking, &gone), vec![PadIntent::Lost]);
    assert!(map(&c, &gone, &gone).is_empty());
}

#[test]
fn a_stick_at_rest_sends_nothing_so_the_keyboard_setpoints_stand() {
    let c = GamepadConfig::default();
    let mut limiter = StickLimiter::default();
    for t in 0..100 {
        let targets = stick_targets(&c, &pad(0.05, -0.1, 0.1, &[]));
        assert!(limiter.admit(&c, targets, ms(t * 50)).is_empty());
    }
}

#[test]
fn stick_changes_are_rate_limited_and_letting_go_is_sent_at_once() {
    let c = GamepadConfig::default();
    let mut limiter = StickLimiter::default();
    let at = |limiter: &mut StickLimiter, y: f32, x: f32, t: u64| {
        limiter.admit(&c, stick_targets(&c, &pad(0.0, y, x, &[])), ms(t))
    };
    assert_eq!(
        at(&mut limiter, 1.0, 0.0, 0),
        vec![
            StickSetpoint::Amplitude(1.0),
            StickSetpoint::FrequencyHz(2.5)
        ]
    );
    // 40 ms later: held back (100 ms per setpoint), then sent once the interval has passed.
    assert!(at(&mut limiter, 0.575, 0.0, 40).is_empty());
    assert_eq!(
        at(&mut limiter, 0.575, 0.0, 100),
        vec![
            StickSetpoint::Amplitude(0.5),
            StickSetpoint::FrequencyHz(1.75)
        ]
    );
    // The turn has its own interval.
    assert_eq!(
        at(&mut limiter, 0.575, 1.0, 120),
        vec![StickSetpoint::Turn(-1.0)]
    );
    // Let go 10 ms later: rest goes out at once, whatever the interval.
    assert_eq!(
        at(&mut limiter, 0.0, 0.0, 130),
        vec![
            StickSetpoint::Amplitude(0.0),
            StickSetpoint::FrequencyHz(1.0),
            StickSetpoint::Turn(0.0)
        ]
    );
    assert!(
        at(&mut limiter, 0.0, 0.0, 500).is_empty(),
        "rest is not resent"
    );
}

#[test]
fn a_stick_hovering_on_a_grid_line_does_not_flip_between_two_values() {
    let c = GamepadConfig {
        dead_zone: 0.0,
        ..GamepadConfig::default()
    };
    let mut limiter = StickLimiter::default();
    let first = limiter.admit(&c, stick_targets(&c, &pad(0.0, 0.52, 0.0, &[])), ms(0));
    assert!(first.contains(&StickSetpoint::Amplitude(0.5)), "{first:?}");
    // 0.524 and 0.526 round to 0.50 and 0.55: noise across the line sends nothing more.
    for i in 1..200u64 {
        let y = if i % 2 == 0 { 0.524 } else { 0.526 };
        let sent = limiter.admit(&c, stick_targets(&c, &pad(0.0, y, 0.0, &[])), ms(i * 150));
        assert!(sent.is_empty(), "at {i}: {sent:?}");
    }
    // A real move is sent.
    let moved = limiter.admit(&c, stick_targets(&c, &pad(0.0, 0.6, 0.0, &[])), ms(40_000));
    assert!(moved.contains(&StickSetpoint::Amplitude(0.6)), "{moved:?}");
}

#[test]
fn a_wiggling_stick_sends_at_most_two_commands_per_interval() {
    let c = GamepadConfig::default();
    let mut limiter = StickLimiter::default();
    let mut amplitude_commands = 0;
    // 10 s of a thumb shaking the stick across the whole travel, one report a millisecond.
    for t in 0..10_000u64 {
        let y = (((t * 7919) % 2001) as f32 / 1000.0) - 1.0;
        let sent = limiter.admit(&c, stick_targets(&c, &pad(0.0, y, 0.0, &[])), ms(t));
        amplitude_commands += sent
            .iter()
            .filter(|s| matches!(s, StickSetpoint::Amplitude(_)))
            .count();
    }
    // One change per 100 ms, plus the returns to rest that bypass it.
    assert!(amplitude_commands <= 2 * 100 + 2, "{amplitude_commands}");
    assert!(
        amplitude_commands >= 90,
        "{amplitude_commands}: the stick must still drive"
    );
}

#[test]
fn after_a_reset_the_stick_starts_from_rest_again() {
    let c = GamepadConfig::default();
    let mut limiter = StickLimiter::default();
    assert!(!limiter
        .admit(&c, stick_targets(&c, &pad(0.0, 1.0, 0.0, &[])), ms(0))
        .is_empty());
    limiter.reset();
    assert!(limiter
        .admit(&c, stick_targets(&c, &pad(0.0, 0.0, 0.0, &[])), ms(1))
        .is_empty());
}

#[test]
fn the_shipped_default_file_is_the_default_configuration() {
    let parsed = OperatorConfig::parse(DEFAULT_CONFIG, "operator/default-config.toml")
        .expect("the default file parses");
    assert_eq!(parsed, OperatorConfig::default());
    assert_eq!(
        OperatorConfig::parse("", "empty.toml").expect("empty"),
        OperatorConfig::default()
    );
}

#[test]
fn a_button_table_replaces_the_default_one() {
    let text = "[gamepad]\nturn_stick = \"left\"\n[gamepad.buttons]\nsouth = \"estop\"\nnorth = \"gait:pace\"\n";
    let c = OperatorConfig::parse(text, "pad.toml")
        .expect("parses")
        .gamepad;
    assert_eq!(c.turn_stick, TurnStick::Left);
    assert_eq!(c.buttons.len(), 2);
    assert_eq!(c.buttons[&Button::North], PadAction::Gait(Gait::Pace));
    assert_eq!(c.buttons[&Button::South], PadAction::Mode(Mode::Estop));
}

#[test]
fn bad_configurations_are_refused_with_the_key_and_what_is_allowed() {
    let cases = [
        (
            "[gamepad]\ndead_zone = 0.7\n",
            "`gamepad.dead_zone`: 0.7 is out of range; allowed 0 to 0.5",
        ),
        (
            "[gamepad]\nfrequency_range_hz = [2.0, 1.0]\n",
            "give the low frequency first",
        ),
        (
            "[gamepad]\nfrequency_range_hz = [1.0, 4.0]\n",
            "allowed 0 to 3 Hz",
        ),
        (
            "[gamepad]\nupdate_interval_ms = 5\n",
            "`gamepad.update_interval_ms`: 5 is out of range",
        ),
        (
            "[gamepad.buttons]\nstart = \"walk\"\n",
            "no button is bound to `estop`",
        ),
        (
            "[gamepad.buttons]\nsouth = \"jump\"\n",
            "unknown action \"jump\"; allowed: walk",
        ),
        (
            "[gamepad.buttons]\nsouth = \"gait:hop\"\n",
            "unknown gait \"hop\"",
        ),
        ("[gamepad.buttons]\npaddle = \"estop\"\n", "paddle"),
        ("[gamepad]\nspeed = 1\n", "speed"),
    ];
    for (text, expected) in cases {
        let e = OperatorConfig::parse(text, "pad.toml").expect_err(text);
        let message = format!("{e:#}");
        assert!(message.starts_with("pad.toml: "), "{message}");
        assert!(message.contains(expected), "{text}: {message}");
    }
}

#[test]
fn the_help_entries_show_the_sticks_then_the_estop_first() {
    let help = GamepadConfig::default().help();
    assert_eq!(help[0], ("LS fwd/back".to_string(), "speed".to_string()));
    assert_eq!(help[1], ("RS left/right".to_string(), "turn".to_string()));
    assert_eq!(help[2], ("B".to_string(), "E-STOP".to_string()));
    assert!(help.contains(&("Start".to_string(), "walk".to_string())));
    assert!(help.contains(&("RB".to_string(), "next gait".to_string())));
    assert_eq!(help.len(), 2 + GamepadConfig::default().buttons.len());
}

/// The real device reader on this machine (CI has no gamepad): it starts, stops when told, and
/// leaves no pad connected behind it. With a pad plugged in, its last report must be the
/// disconnection the reader sends as it ends.
#[cfg(feature = "gamepad")]
#[test]
fn the_device_reader_stops_when_told_and_leaves_no_pad_connected() {
    use std::sync::atomic::{AtomicBool, Ordering};
    use std::sync::{mpsc, Arc};
    let (tx, rx) = mpsc::channel();
    let stop = Arc::new(AtomicBool::new(false));
    let reports = tx.clone();
    let handle = stoch_operator::gamepad::device::spawn(
        move |state| {
            let _ = reports.send(Some(state));
        },
        |_notice| {},
        stop.clone(),
    )
    .expect("the reader thread starts");
    std::thread::sleep(Duration::from_millis(300));
    stop.store(true, Ordering::Relaxed);
    let (done_tx, done_rx) = mpsc::channel();
    std::thread::spawn(move || {
        let _ = handle.join();
        let _ = done_tx.send(());
    });
    done_rx
        .recv_timeout(Duration::from_secs(20))
        .expect("the reader ends within 20 s of being told to stop");
    drop(tx);
    let states: Vec<PadState> = rx.iter().flatten().collect();
    if let Some(last) = states.last() {
        assert!(
            !last.connected,
            "the last report must be a disconnection: {states:?}"
        );
    }
}

/// `--config` with a bad `[gamepad]` table stops the dashboard (and the demo) before it opens,
/// with the file, the key and what is allowed; exit 1.
#[test]
fn the_dashboard_refuses_a_bad_gamepad_configuration_before_it_starts() {
    let dir = std::env::temp_dir().join(format!("stoch-gamepad-config-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temporary directory");
    let file = dir.join("pad.toml");
    std::fs::write(&file, "[gamepad]\ndead_zone = 0.9\n").expect("write the file");
    let path = file.to_str().expect("utf-8 path");
    let mut runs = vec![vec!["--config", path]];
    if cfg!(feature = "demo") {
        runs.push(vec!["--config", path, "demo"]);
    }
    for args in runs {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_stoch-operator"))
            .args(&args)
            .stdin(std::process::Stdio::null())
            .output()
            .expect("run stoch-operator");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {stderr}");
        assert!(
            stderr.contains("pad.toml: `gamepad.dead_zone`: 0.9 is out of range; allowed 0 to 0.5"),
            "{args:?}: {stderr}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
