//! (b) A reader behind a link paced to 8 KB/s robot-to-reader, subscribed to everything the
//! robot publishes (the JSON mirror too, about 20 times what the link carries): zenoh's queue
//! for it fills and stays full. The healthy reader keeps every frame, and an e-stop sent by a
//! session behind that same link is applied.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use stoch_protocol::{Command, Mode, RobotMode};
use stoch_tests::{wait_for_robot, RobotNet, TIMEOUT};
use zenoh::Wait;

use super::ticks::TickCounter;
use super::{send, Scene, Window, MAX_DELAY_S};
use stoch_test_support::proxy::PacedProxy;

const RATE_BYTES_S: f64 = 8000.0;
/// How long the flood goes on once the slow reader is losing frames, before and after the
/// e-stop.
const FLOOD_S: f64 = 5.0;
/// From the e-stop's put behind the slow link to the healthy reader seeing it in `status`.
const ESTOP_BOUND_S: f64 = 2.0;

#[test]
fn a_reader_behind_a_slow_link_costs_others_no_frame_and_its_estop_goes_through() {
    let scene = Scene::start("slowlink");
    let keys = scene.keys().clone();
    let RobotNet::Listen(port) = scene.robot.spec.net else {
        panic!("the robot listens")
    };
    let proxy = PacedProxy::start(port, RATE_BYTES_S).unwrap_or_else(|e| panic!("{e}"));
    let config = stoch_test_support::zenoh_config("peer", &[], &[proxy.endpoint()]);
    let slow = zenoh::open(config)
        .wait()
        .unwrap_or_else(|e| panic!("the slow session opens: {e}"));
    wait_for_robot(&slow, &keys);
    let slow_ticks = TickCounter::new(&slow, &keys);
    let everything = Arc::new(AtomicU64::new(0));
    let count = everything.clone();
    let _all = slow
        .declare_subscriber(format!("stoch/{}/**", keys.robot_id()))
        .callback(move |_| {
            count.fetch_add(1, Ordering::Relaxed);
        })
        .wait()
        .unwrap_or_else(|e| panic!("subscribe to everything: {e}"));
    slow_ticks.past(0, TIMEOUT, "the slow reader's first frame");

    let window = Window::open(&scene);
    let before = scene.ticks.seen();
    let _ = scene.ticks.take_max_delay_s();
    let deadline = Instant::now() + 4 * TIMEOUT;
    // Saturated: the slow reader loses `telemetry/joints` frames, or lags the healthy one by
    // 2 s (zenoh drops the JSON mirror first, so which comes first depends on the batches in
    // flight). A robot that waited for it instead would hold up the healthy reader meanwhile.
    let saturated = || {
        let slow = slow_ticks.seen();
        slow.lost > 0 || scene.ticks.seen().last_tick > slow.last_tick + 100
    };
    while !saturated() {
        let delay_s = scene.ticks.max_delay_s();
        assert!(
            delay_s <= MAX_DELAY_S,
            "the healthy reader's frames were held up {delay_s:.2} s by the slow one"
        );
        assert!(Instant::now() < deadline, "the slow link never saturated");
        std::thread::sleep(Duration::from_millis(50));
    }
    let saturated_at = Instant::now();
    std::thread::sleep(Duration::from_secs_f64(FLOOD_S));

    let sent_at = Instant::now();
    // From a script's session: no sender named, which any e-stop may be.
    send(&slow, &keys, &Command::Mode(Mode::Estop), None);
    let (seen_at, _) =
        scene
            .status
            .status_until(TIMEOUT, "the e-stop from behind the slow link", |s| {
                s.mode == RobotMode::Estop && s.estop_latched
            });
    let estop_s = super::secs(sent_at, seen_at);
    std::thread::sleep(Duration::from_secs_f64(FLOOD_S));
    let last = scene.ticks.seen().last_tick;
    let after = scene
        .ticks
        .past(last, TIMEOUT, "the healthy reader after the flood");
    let delay_s = scene.ticks.take_max_delay_s();
    let slow_seen = slow_ticks.seen();
    window.close(&scene, super::secs(saturated_at, Instant::now()));

    let (received, lost) = (after.received - before.received, before.lost_until(&after));
    eprintln!(
        "slow reader: {} joints frames, {} lost, {} samples of all keys, {} bytes through the link",
        slow_seen.received,
        slow_seen.lost,
        everything.load(Ordering::Relaxed),
        proxy.forwarded.load(Ordering::Relaxed)
    );
    eprintln!("e-stop from behind the slow link in force {estop_s:.3} s after its put");
    eprintln!("healthy reader: {received} frames, {lost} lost, longest delay {delay_s:.3} s");
    assert!(estop_s <= ESTOP_BOUND_S, "the e-stop took {estop_s:.2} s");
    assert!(received > 0, "the healthy reader received frames");
    assert_eq!(
        lost, 0,
        "the healthy reader lost frames: {before:?} → {after:?}"
    );
    assert_eq!(after.out_of_order, 0, "frames out of order");
    assert!(
        delay_s <= MAX_DELAY_S,
        "the healthy reader's frames were held up to {delay_s:.2} s by the slow one"
    );
}
