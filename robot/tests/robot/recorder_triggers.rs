//! When the flight recorder writes its files: a second after a new fault or an e-stop, no
//! sooner than ten seconds after the previous automatic file, into the folder given, keeping
//! the newest fifty of the robot's files. Simulated time: the recorder is polled after each
//! tick of the loop rig, as its thread does.

use crate::loop_rig::LoopRig;
use std::path::{Path, PathBuf};
use stoch_hardware::sim::Fault;
use stoch_protocol::status::RobotMode;
use stoch_protocol::Mode;
use stoch_robot::config::RobotConfig;
use stoch_robot::recorder::format::decode;
use stoch_robot::recorder::replay::replay;
use stoch_robot::recorder::tap;
use stoch_robot::recorder::writer::{utc_stamp, Recorder, RecorderSettings};

struct Rig {
    rig: LoopRig,
    recorder: Recorder,
    written: Vec<(u64, PathBuf)>,
}

impl Rig {
    fn new(dir: &Path, robot_id: &str) -> Self {
        let config = RobotConfig {
            robot_id: robot_id.into(),
            ..RobotConfig::default()
        };
        let mut rig = LoopRig::with_config(config.clone());
        let (tap, feed) = tap(config.rate_hz);
        rig.control.set_recorder(tap);
        let settings = RecorderSettings {
            dir: Some(dir.to_path_buf()),
            robot_id: config.robot_id.clone(),
            config_toml: toml::to_string(&config).expect("serialises"),
            rate_hz: config.rate_hz,
        };
        Rig {
            rig,
            recorder: Recorder::new(settings, feed),
            written: Vec::new(),
        }
    }

    fn tick(&self) -> u64 {
        self.rig.last().tick
    }

    fn run(&mut self, ticks: usize) {
        for _ in 0..ticks {
            self.rig.run(1);
            if let Some(path) = self.recorder.poll() {
                self.written.push((self.tick(), path));
            }
        }
    }
}

fn replays(path: &Path) {
    let bytes = std::fs::read(path).expect("the file is there");
    let recording = decode(&bytes).expect("it reads back");
    let report = replay(&recording).expect("it replays");
    assert_eq!(report.difference, None, "{}", path.display());
}

#[test]
fn a_fault_and_an_estop_each_write_a_file_a_second_later_ten_seconds_apart() {
    let dir = tempfile::tempdir().expect("a folder");
    let mut r = Rig::new(dir.path(), "trigger");
    r.rig.heartbeats(Some(5));
    r.rig.mode(Mode::Walk);
    r.run(300);
    assert_eq!(r.rig.current_mode(), RobotMode::Walk);
    assert!(r.written.is_empty(), "nothing to write while all is well");

    r.rig.inject(Fault::ImuLoss);
    let injected = r.tick();
    r.run(120);
    let (fault_tick, fault_file) = r.written.first().cloned().expect("a fault file");
    assert!(fault_file.to_string_lossy().ends_with("-fault.stochrec"));
    // Raised after the debounce, written 50 ticks (1 s) later.
    assert!(
        fault_tick > injected + 50 && fault_tick < injected + 70,
        "{fault_tick}"
    );
    r.rig.clear(Fault::ImuLoss);

    r.rig.mode(Mode::Estop);
    r.run(700);
    let (estop_tick, estop_file) = r.written.get(1).cloned().expect("an e-stop file");
    assert!(estop_file.to_string_lossy().ends_with("-estop.stochrec"));
    assert_eq!(
        estop_tick,
        fault_tick + 500,
        "deferred to ten seconds after the fault file"
    );
    assert_eq!(r.written.len(), 2);
    replays(&fault_file);
    replays(&estop_file);
}

#[test]
fn the_folder_keeps_the_newest_fifty_files_of_this_robot() {
    let dir = tempfile::tempdir().expect("a folder");
    let name = |robot: &str, n: u64| {
        dir.path().join(format!(
            "{robot}-{}-fault.stochrec",
            utc_stamp(1_600_000_000_000 + n * 1000)
        ))
    };
    for n in 0..55 {
        std::fs::write(name("keep", n), b"old").expect("writes");
        std::fs::write(name("keep-2", n), b"another robot's").expect("writes");
    }
    let mut r = Rig::new(dir.path(), "keep");
    r.rig.heartbeats(Some(5));
    r.run(60);
    let written = r.recorder.write("request").expect("a file");
    let ours: Vec<_> = (0..55).filter(|n| name("keep", *n).exists()).collect();
    assert_eq!(ours, (6..55).collect::<Vec<_>>(), "the six oldest went");
    assert!(written.exists());
    assert!(
        (0..55).all(|n| name("keep-2", n).exists()),
        "another robot's files stay"
    );
    replays(&written);
}

#[test]
fn file_names_carry_the_utc_time() {
    assert_eq!(utc_stamp(0), "19700101T000000.000Z");
    assert_eq!(utc_stamp(951_782_400_000), "20000229T000000.000Z");
    assert_eq!(utc_stamp(1_797_327_303_250), "20261215T093503.250Z");
}
