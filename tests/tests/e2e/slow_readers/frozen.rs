//! (a) A `stoch-operator watch` process frozen with SIGSTOP for longer than zenoh's lease:
//! its socket buffers and then zenoh's queue for it fill, and the robot's publisher must drop
//! its frames rather than wait for it.

use std::time::{Duration, Instant};

use stoch_protocol::Command;
use stoch_tests::{OperatorProc, TIMEOUT};

use super::{send, Scene, Window, MAX_DELAY_S};

/// Frozen this long: past zenoh's 10 s lease, after which the robot closes the link.
const FROZEN_S: f64 = 14.0;
/// The setpoint sent while it is frozen (not the default).
const FREQUENCY_HZ: f64 = 1.3;

#[test]
fn a_frozen_watch_costs_a_healthy_reader_no_frame_and_no_delay() {
    let scene = Scene::start("frozen");
    let watch = OperatorProc::new(scene.robot.spec.net, scene.robot.id())
        .args(&["watch", "--timeout", "10"])
        .spawn();
    watch.line(TIMEOUT, "watch printing telemetry", |l| {
        l.text.contains("joints")
    });
    let window = Window::open(&scene);
    let before = scene.ticks.seen();
    let _ = scene.ticks.take_max_delay_s();
    watch.freeze();
    let frozen_at = Instant::now();
    std::thread::sleep(Duration::from_secs_f64(FROZEN_S / 2.0));

    let sent_at = Instant::now();
    let setpoint = Command::Frequency(FREQUENCY_HZ);
    send(
        &scene.session,
        scene.keys(),
        &setpoint,
        Some(&scene.operator),
    );
    let (in_force_at, _) =
        scene
            .status
            .status_until(TIMEOUT, "the setpoint sent meanwhile in force", |s| {
                (s.frequency_hz - FREQUENCY_HZ).abs() < 1e-9
            });
    let command_s = super::secs(sent_at, in_force_at);
    eprintln!("setpoint in force {command_s:.3} s after its put, with watch frozen");
    assert!(
        command_s <= MAX_DELAY_S,
        "the setpoint took {command_s:.2} s"
    );

    let left = Duration::from_secs_f64(FROZEN_S).saturating_sub(frozen_at.elapsed());
    std::thread::sleep(left);
    let last = scene.ticks.seen().last_tick;
    let after = scene
        .ticks
        .past(last, TIMEOUT, "the healthy reader after the freeze");
    let delay_s = scene.ticks.take_max_delay_s();
    watch.thaw();
    window.close(&scene, FROZEN_S);

    let (received, lost) = (after.received - before.received, before.lost_until(&after));
    eprintln!("healthy reader while watch was frozen: {received} frames, {lost} lost, longest delay {delay_s:.3} s");
    assert!(received > 0, "the healthy reader received frames");
    assert_eq!(
        lost, 0,
        "the healthy reader lost frames: {before:?} → {after:?}"
    );
    assert_eq!(after.out_of_order, 0, "frames out of order");
    assert!(
        delay_s <= MAX_DELAY_S,
        "the healthy reader's frames were held up to {delay_s:.2} s by the frozen one"
    );
}
