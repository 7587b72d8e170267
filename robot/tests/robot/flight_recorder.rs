//! The flight recorder on the in-process loop rig (simulated time): a walk with gait,
//! frequency and turn changes, faults and an e-stop replays bit for bit, from the start and from
//! a keyframe inside the run; a changed output is reported with its tick and field; a damaged
//! file is refused; and recording allocates nothing in the loop.

use crate::alloc_counter::allocations_on_this_thread;
use crate::loop_rig::LoopRig;
use proptest::prelude::*;
use std::sync::OnceLock;
use stoch_hardware::sim::Fault;
use stoch_protocol::status::RobotMode;
use stoch_protocol::{Gait, Mode, Setpoints};
use stoch_robot::config::RobotConfig;
use stoch_robot::core::velocity::VelocityTarget;
use stoch_robot::recorder::format::{decode, encode, Recording, RecordingError};
use stoch_robot::recorder::history::History;
use stoch_robot::recorder::replay::replay;
use stoch_robot::recorder::writer::{Recorder, RecorderSettings};
use stoch_robot::recorder::{tap, RecorderFeed};
use stoch_robot::safety::{FaultCode, LoopEvent};

/// The loop rig with its recorder drained after every tick, as the recorder thread would.
struct RecordingRig {
    rig: LoopRig,
    recorder: Recorder,
}

impl RecordingRig {
    fn new() -> Self {
        let config = RobotConfig::default();
        let mut rig = LoopRig::with_config(config.clone());
        let (tap, feed) = tap(config.rate_hz);
        rig.control.set_recorder(tap);
        let settings = RecorderSettings {
            dir: None,
            robot_id: config.robot_id.clone(),
            config_toml: toml::to_string(&config).expect("the configuration serialises"),
            rate_hz: config.rate_hz,
        };
        RecordingRig {
            rig,
            recorder: Recorder::new(settings, feed),
        }
    }

    fn run(&mut self, ticks: usize) {
        for _ in 0..ticks {
            self.rig.run(1);
            self.recorder.drain();
        }
    }

    fn run_until(&mut self, max_ticks: usize, mode: RobotMode) {
        for _ in 0..max_ticks {
            self.run(1);
            if self.rig.current_mode() == mode {
                return;
            }
        }
        panic!("not in {mode:?} after {max_ticks} ticks");
    }

    fn setpoints(&mut self, change: impl FnOnce(&mut Setpoints)) {
        let mut setpoints = self.rig.desired.setpoints;
        change(&mut setpoints);
        self.rig.setpoints(setpoints);
    }
}

/// About 17 s: stand up, walk, change gait, frequency and turn, lose the IMU (a sensor fault
/// raised and cleared), fail two servo writes, then an operator e-stop, a reset and a relax.
fn eventful_walk(r: &mut RecordingRig) {
    r.rig.heartbeats(Some(5));
    r.rig.mode(Mode::Walk);
    r.run_until(400, RobotMode::Walk);
    r.run(50);
    r.setpoints(|s| s.gait = Gait::Bound);
    r.run(60);
    r.setpoints(|s| s.frequency_hz = 1.4);
    r.run(60);
    r.setpoints(|s| s.turn = 0.6);
    r.run(60);
    r.setpoints(|s| {
        s.gait = Gait::Walk;
        s.turn = -0.4;
        s.frequency_hz = 2.6;
    });
    r.run(60);
    r.rig.inject(Fault::ImuLoss);
    r.run(20);
    r.rig.clear(Fault::ImuLoss);
    r.run(20);
    r.rig.inject(Fault::I2cNack { address: 0x40 });
    r.run(1);
    r.rig.clear(Fault::I2cNack { address: 0x40 });
    r.run(30);
    r.rig.mode(Mode::Estop);
    r.run(30);
    r.rig.mode(Mode::Reset);
    r.run(20);
    r.rig.mode(Mode::Relax);
    r.run(20);
}

/// The eventful walk's recording, made once (the walk takes a moment in debug).
fn walk_recording() -> &'static Recording {
    static RECORDING: OnceLock<Recording> = OnceLock::new();
    RECORDING.get_or_init(|| {
        let mut r = RecordingRig::new();
        eventful_walk(&mut r);
        let rig = &r.rig;
        assert!(rig.saw(|e| matches!(e, LoopEvent::FaultRaised(FaultCode::ImuLost))));
        assert!(rig.saw(|e| matches!(e, LoopEvent::FaultCleared(FaultCode::ImuLost))));
        assert!(rig.records.iter().any(|t| t.status.estop_latched));
        assert_eq!(r.rig.control.recorder_drops(), 0);
        r.recorder.recording("test").expect("a recording")
    })
}

fn encoded_walk() -> &'static [u8] {
    static BYTES: OnceLock<Vec<u8>> = OnceLock::new();
    BYTES.get_or_init(|| encode(walk_recording()).expect("encodes"))
}

#[test]
fn an_eventful_walk_replays_bit_for_bit_from_its_file() {
    let recording = decode(encoded_walk()).expect("the file reads back");
    assert_eq!(&recording, walk_recording());
    assert_eq!(
        recording.keyframe.tick, 0,
        "a run shorter than the window starts at tick 0"
    );
    let frames = &recording.frames;
    let saw = |f: &dyn Fn(&stoch_robot::recorder::frame::TickFrame) -> bool| frames.iter().any(f);
    assert!(saw(&|f| f.result.mode == RobotMode::Walk));
    assert!(saw(&|f| f.result.estop_latched));
    assert!(saw(&|f| f.input.servo_write_failures == 2));
    assert!(saw(&|f| f.input.read_errors != 0));
    let report = replay(&recording).expect("replays");
    assert_eq!(report.difference, None);
    assert_eq!(report.ticks, frames.len());
    assert_eq!(report.last_tick, frames.last().expect("frames").tick);
}

#[test]
fn a_recording_that_starts_at_a_keyframe_inside_the_run_replays_too() {
    // The history sees nothing of the first 130 ticks (as when the window has moved on past
    // them), so the recording must start from the keyframe at tick 150.
    let config = RobotConfig::default();
    let mut rig = LoopRig::with_config(config.clone());
    let (tap, mut feed) = tap(config.rate_hz);
    rig.control.set_recorder(tap);
    rig.heartbeats(Some(5));
    rig.mode(Mode::Walk);
    for _ in 0..130 {
        rig.run(1);
        discard(&mut feed);
    }
    let mut history = History::new(config.rate_hz);
    rig.setpoints(Setpoints {
        gait: Gait::Pace,
        turn: 0.3,
        ..rig.desired.setpoints
    });
    for _ in 0..200 {
        rig.run(1);
        history.drain(&mut feed, |_| {});
    }
    let stretch = history.stretch().expect("a stretch");
    assert_eq!(stretch.keyframe.tick, 150);
    let recording = Recording {
        keyframe: stretch.keyframe,
        frames: stretch.frames,
        ..walk_recording().clone()
    };
    assert_eq!(recording.frames[0].tick, 151);
    let report =
        replay(&decode(&encode(&recording).expect("encodes")).expect("decodes")).expect("replays");
    assert_eq!(report.difference, None);
    assert_eq!(report.ticks, 180);
}

#[test]
fn a_velocity_drive_recording_that_starts_mid_walk_replays_too() {
    // Velocity drive steers the gait from the odometry and its PI's state, so a replay from a
    // keyframe taken mid-walk must start from both, or its frequency and turn drift apart.
    let config = RobotConfig::default();
    let mut rig = LoopRig::with_config(config.clone());
    let (tap, mut feed) = tap(config.rate_hz);
    rig.control.set_recorder(tap);
    rig.heartbeats(Some(5));
    rig.mode(Mode::Walk);
    rig.desired.velocity = Some(VelocityTarget {
        forward_m_s: 0.3,
        yaw_rate_rad_s: 0.4,
    });
    rig.setpoints(rig.desired.setpoints);
    for _ in 0..280 {
        rig.run(1);
        discard(&mut feed);
    }
    let mut history = History::new(config.rate_hz);
    for _ in 0..200 {
        rig.run(1);
        history.drain(&mut feed, |_| {});
    }
    let stretch = history.stretch().expect("a stretch");
    assert_eq!(stretch.keyframe.tick, 300);
    assert!(
        stretch.keyframe.velocity_active,
        "velocity drive in force at the keyframe"
    );
    assert!(stretch.keyframe.odometry.estimate.distance_m > 0.0);
    let recording = Recording {
        keyframe: stretch.keyframe,
        frames: stretch.frames,
        ..walk_recording().clone()
    };
    let report =
        replay(&decode(&encode(&recording).expect("encodes")).expect("decodes")).expect("replays");
    assert_eq!(report.difference, None);
    assert_eq!(report.ticks, 180);

    // Without the odometry's and the PI's state the same stretch does not replay.
    let mut forgetful = recording.clone();
    forgetful.keyframe.odometry = Default::default();
    forgetful.keyframe.velocity = Default::default();
    let report = replay(&forgetful).expect("replays");
    assert!(
        report.difference.is_some(),
        "the keyframe's velocity state is what the replay needs"
    );
}

fn discard(feed: &mut RecorderFeed) {
    while feed.frames.pop().is_ok() {}
    while feed.keyframes.pop().is_ok() {}
}

#[test]
fn a_changed_output_is_reported_with_its_tick_and_field() {
    let mut edited = walk_recording().clone();
    let k = edited
        .frames
        .iter()
        .position(|f| f.result.mode == RobotMode::Walk && f.result.counts.is_some())
        .expect("a walking tick")
        + 40;
    let tick = edited.frames[k].tick;
    let commanded = edited.frames[k]
        .result
        .commanded_rad
        .as_mut()
        .expect("a pose");
    commanded[3] = f64::from_bits(commanded[3].to_bits() ^ 1);
    let report =
        replay(&decode(&encode(&edited).expect("encodes")).expect("decodes")).expect("replays");
    let difference = report.difference.expect("the edit is found");
    assert_eq!(difference.tick, tick);
    assert_eq!(difference.field, "commanded_rad[3] (FR knee)");
    assert_eq!(report.ticks, k + 1);
    assert!(difference
        .to_string()
        .starts_with(&format!("tick {tick}: commanded_rad[3]")));
}

#[test]
fn a_changed_input_changes_what_the_replay_does() {
    let mut edited = walk_recording().clone();
    let k = edited
        .frames
        .iter()
        .position(|f| f.result.mode == RobotMode::Walk)
        .expect("a walking tick");
    edited.frames[k]
        .input
        .desired
        .mode_requests
        .push(Mode::Estop);
    let difference = replay(&edited).expect("replays").difference.expect("found");
    assert_eq!(difference.tick, edited.frames[k].tick);
    assert_eq!(difference.field, "mode");
}

#[test]
fn every_one_byte_edit_of_the_file_is_refused() {
    let bytes = encoded_walk();
    let positions = (0..64)
        .chain((64..bytes.len()).step_by(1999))
        .chain(bytes.len() - 8..bytes.len());
    for at in positions {
        let mut edited = bytes.to_vec();
        edited[at] ^= 0x5a;
        assert!(
            decode(&edited).is_err(),
            "an edit at byte {at} was accepted"
        );
    }
}

#[test]
fn damage_is_named_in_a_sentence() {
    let bytes = encoded_walk();
    let mut flipped = bytes.to_vec();
    flipped[bytes.len() / 2] ^= 1;
    assert!(matches!(
        decode(&flipped),
        Err(RecordingError::Checksum { .. })
    ));
    let truncated = &bytes[..bytes.len() - 100];
    assert!(matches!(
        decode(truncated),
        Err(RecordingError::WrongLength { .. })
    ));
    assert_eq!(decode(b"STOCH"), Err(RecordingError::TooShort { len: 5 }));
    let mut other = bytes.to_vec();
    other[..8].copy_from_slice(b"NOTSTOCH");
    assert_eq!(decode(&other), Err(RecordingError::NotARecording));
    let mut newer = bytes.to_vec();
    newer[8] = 9;
    let error = decode(&newer).expect_err("refused").to_string();
    assert!(error.contains("version 9"), "{error}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn corruptions_and_truncations_never_panic(
        edits in proptest::collection::vec((any::<prop::sample::Index>(), 1u8..=255), 1..4),
        cut in any::<prop::sample::Index>(),
        truncate in any::<bool>(),
    ) {
        let original = encoded_walk();
        let mut bytes = original.to_vec();
        for (at, xor) in &edits {
            let i = at.index(bytes.len());
            bytes[i] ^= xor;
        }
        if truncate {
            bytes.truncate(cut.index(bytes.len()));
        }
        prop_assume!(bytes != original);
        // A damaged file is refused; were one ever accepted, its replay must still not panic.
        if let Ok(recording) = decode(&bytes) {
            let _ = replay(&recording);
        }
        prop_assert!(decode(&bytes).is_err());
    }
}

#[test]
fn recording_allocates_nothing_in_the_loop_nor_in_the_history() {
    let mut r = RecordingRig::new();
    r.rig.heartbeats(Some(5));
    r.rig.mode(Mode::Walk);
    r.run_until(400, RobotMode::Walk);
    r.rig.records.reserve(1000);
    r.rig.events.reserve(1000);
    let before = allocations_on_this_thread();
    // Ten keyframes, a fault and an e-stop, with the frames drained into the minute-long
    // history as the recorder thread does.
    r.run(200);
    r.rig.inject(Fault::ImuLoss);
    r.run(100);
    r.rig.mode(Mode::Estop);
    r.run(200);
    assert_eq!(
        allocations_on_this_thread() - before,
        0,
        "recording allocated"
    );
    assert_eq!(r.rig.control.recorder_drops(), 0);
}

#[test]
fn the_loop_uses_no_platform_maths() {
    // f64's transcendental methods call the platform's libm, whose last bits differ between
    // aarch64 and x86_64; the loop's code uses the libm crate so recordings replay anywhere.
    let forbidden = [
        ".sin(",
        ".cos(",
        ".tan(",
        ".sin_cos(",
        ".asin(",
        ".acos(",
        ".atan(",
        ".atan2(",
        ".exp(",
        ".exp2(",
        ".exp_m1(",
        ".ln(",
        ".log(",
        ".log2(",
        ".log10(",
        ".ln_1p(",
        ".powf(",
        ".hypot(",
        ".sinh(",
        ".cosh(",
        ".tanh(",
        ".cbrt(",
    ];
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut folders: Vec<_> = ["core", "safety", "runtime"].map(|d| root.join(d)).into();
    let mut found = Vec::new();
    while let Some(folder) = folders.pop() {
        for entry in std::fs::read_dir(folder).expect("a source folder") {
            let path = entry.expect("an entry").path();
            if path.is_dir() {
                folders.push(path);
                continue;
            }
            let text = std::fs::read_to_string(&path).expect("a source file");
            for (n, line) in text.lines().enumerate() {
                let code = line.split("//").next().unwrap_or("");
                if let Some(f) = forbidden.iter().find(|f| code.contains(*f)) {
                    found.push(format!("{}:{}: {f}", path.display(), n + 1));
                }
            }
        }
    }
    assert!(
        found.is_empty(),
        "use libm:: instead of:\n{}",
        found.join("\n")
    );
}

#[test]
fn a_file_from_a_build_with_another_frame_layout_is_refused_by_name() {
    let mut other = walk_recording().clone();
    other.header.layout ^= 1;
    other.header.software_version = "0.0.9".into();
    let error = decode(&encode(&other).expect("encodes")).expect_err("refused");
    assert!(matches!(error, RecordingError::LayoutMismatch { .. }));
    assert!(
        error.to_string().contains("stoch-robot 0.0.9 (x86_64)"),
        "{error}"
    );
}

/// `stoch-robot replay FILE` as a user runs it: exit status and the sentence it prints.
fn replay_command(bytes: &[u8]) -> (bool, String) {
    let dir = tempfile::tempdir().expect("a folder");
    let file = dir.path().join("walk.stochrec");
    std::fs::write(&file, bytes).expect("writes");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_stoch-robot"))
        .arg("replay")
        .arg(&file)
        .output()
        .expect("stoch-robot runs");
    let text =
        String::from_utf8_lossy(&out.stdout).into_owned() + &String::from_utf8_lossy(&out.stderr);
    (out.status.success(), text)
}

#[test]
fn the_replay_command_confirms_refuses_or_names_the_difference() {
    let (ok, text) = replay_command(encoded_walk());
    assert!(
        ok && text.contains("every output reproduced bit for bit"),
        "{text}"
    );

    let mut damaged = encoded_walk().to_vec();
    damaged[5000] ^= 0x10;
    let (ok, text) = replay_command(&damaged);
    assert!(
        !ok && text.contains("is refused: the recording is corrupt"),
        "{text}"
    );
    assert!(!text.contains("panicked"), "{text}");

    let mut edited = walk_recording().clone();
    let k = edited.frames.len() / 2;
    let counts = edited.frames[k].result.counts.as_mut().expect("driven");
    counts[5] += 1;
    let tick = edited.frames[k].tick;
    let (ok, text) = replay_command(&encode(&edited).expect("encodes"));
    let wanted = format!("replay diverged after {k} identical ticks: tick {tick}: counts[5]");
    assert!(!ok && text.contains(&wanted), "{text}");
}

#[test]
fn the_scripted_sim_walk_that_ci_records_on_aarch64_replays() {
    use stoch_robot::recorder::sim_record::{check_scenario, record};
    let recording = record(&RobotConfig::default()).expect("the scripted run");
    let summary = check_scenario(&recording).expect("it walked, faulted and e-stopped");
    assert!(summary.contains("ticks walking"), "{summary}");
    assert_eq!(recording.frames.len(), 450);
    let again = decode(&encode(&recording).expect("encodes")).expect("decodes");
    assert_eq!(replay(&again).expect("replays").difference, None);
}
