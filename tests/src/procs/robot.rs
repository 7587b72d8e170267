//! `stoch-robot --sim --no-realtime` as a process, peer-to-peer or as a client of a router.

use std::process::{Command, ExitStatus};
use std::time::Duration;

use stoch_protocol::Keys;
use zenoh::Session;

use super::{temp_file, Proc};
use crate::net::{client_session, endpoint, free_port, peer_session, wait_listening};
use crate::{wait_for_robot, TIMEOUT};

/// How the robot is reached.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RobotNet {
    /// Peer mode, listening on 127.0.0.1:port; operators connect to it directly.
    Listen(u16),
    /// Client mode of the router on 127.0.0.1:port, listening on nothing.
    Client(u16),
}

impl RobotNet {
    /// The endpoint operators and test sessions connect to.
    pub fn endpoint(self) -> String {
        match self {
            RobotNet::Listen(port) | RobotNet::Client(port) => endpoint(port),
        }
    }

    /// A test session that reaches the robot this way (not yet waiting for it).
    pub fn session(self) -> Session {
        match self {
            RobotNet::Listen(port) => peer_session(port),
            RobotNet::Client(port) => client_session(port),
        }
    }
}

/// What robot to start.
#[derive(Clone, Debug)]
pub struct RobotSpec {
    pub id: String,
    pub net: RobotNet,
    /// More of the robot's TOML configuration, e.g. a `[safety]` table.
    pub config: String,
    /// Let the loop try real-time priority and locked memory (as deployed); off by default.
    pub realtime: bool,
    /// More command-line flags, after the ones the spec sets.
    pub extra_args: Vec<String>,
}

impl RobotSpec {
    /// Peer mode on a free port.
    pub fn peer(id: &str) -> RobotSpec {
        RobotSpec {
            id: id.to_string(),
            net: RobotNet::Listen(free_port()),
            config: String::new(),
            realtime: false,
            extra_args: Vec::new(),
        }
    }

    /// A client of the router on `router_port`.
    pub fn client(id: &str, router_port: u16) -> RobotSpec {
        RobotSpec {
            id: id.to_string(),
            net: RobotNet::Client(router_port),
            config: String::new(),
            realtime: false,
            extra_args: Vec::new(),
        }
    }

    /// Appends TOML to the configuration file.
    pub fn with_config(mut self, toml: &str) -> RobotSpec {
        self.config.push_str(toml);
        self.config.push('\n');
        self
    }

    /// Adds command-line flags.
    pub fn with_args(mut self, args: &[&str]) -> RobotSpec {
        self.extra_args.extend(args.iter().map(|a| a.to_string()));
        self
    }

    /// Without `--no-realtime`: the loop tries SCHED_FIFO and `mlockall` where permitted.
    pub fn realtime(mut self) -> RobotSpec {
        self.realtime = true;
        self
    }

    /// The configuration file: scouting off, no listener in client mode, then `config`.
    fn config_file(&self) -> String {
        let listen = match self.net {
            RobotNet::Listen(port) => format!("[\"{}\"]", endpoint(port)),
            RobotNet::Client(_) => "[]".to_string(),
        };
        format!(
            "[zenoh]\nlisten = {listen}\nmulticast_scouting = false\ngossip_scouting = false\n\n{}",
            self.config
        )
    }

    /// The command line: `--listen` in peer mode, `--mode client --connect` in client mode.
    fn args(&self, config: &str) -> Vec<String> {
        let mut args: Vec<String> = ["--config", config, "--sim"].map(String::from).into();
        if !self.realtime {
            args.push("--no-realtime".into());
        }
        args.extend(["--robot-id".into(), self.id.clone()]);
        match self.net {
            RobotNet::Listen(port) => args.extend(["--listen".into(), endpoint(port)]),
            RobotNet::Client(port) => {
                args.extend(["--mode", "client", "--connect"].map(String::from));
                args.push(endpoint(port));
            }
        }
        args.extend(self.extra_args.iter().cloned());
        args
    }
}

/// A running `stoch-robot`.
pub struct RobotProc {
    pub spec: RobotSpec,
    pub keys: Keys,
    pub proc: Proc,
    /// Its `--recorder-dir`: a temporary folder, so tests leave no flight recordings behind.
    pub recordings: tempfile::TempDir,
}

impl RobotProc {
    /// Starts it; in peer mode, returns once it listens.
    pub fn start(spec: RobotSpec) -> RobotProc {
        let keys = Keys::new(&spec.id).expect("a valid robot id");
        let file = temp_file("toml", &spec.config_file());
        let path = file.path().to_string_lossy().into_owned();
        let recordings = tempfile::Builder::new()
            .prefix("stoch-recordings-")
            .tempdir()
            .expect("a temporary folder for the flight recorder");
        let mut command = Command::new(crate::bins::robot());
        command.args(spec.args(&path));
        command.arg("--recorder-dir").arg(recordings.path());
        let proc = Proc::spawn(&format!("stoch-robot {}", spec.id), command, vec![file]);
        if let RobotNet::Listen(port) = spec.net {
            wait_listening(port, TIMEOUT);
        }
        RobotProc {
            spec,
            keys,
            proc,
            recordings,
        }
    }

    pub fn id(&self) -> &str {
        &self.spec.id
    }

    /// A test session that reaches the robot and has seen its liveliness token.
    pub fn observe(&self) -> Session {
        let session = self.spec.net.session();
        wait_for_robot(&session, &self.keys);
        session
    }

    /// True once its loop thread reported real-time priority (see [`RobotSpec::realtime`]).
    pub fn realtime_granted(&self) -> bool {
        self.proc
            .stderr_text()
            .contains("control loop runs at real-time priority")
    }

    /// SIGTERM, then waits for it to sit, relax and exit.
    pub fn stop(&mut self) -> ExitStatus {
        self.proc.signal(libc::SIGTERM);
        self.proc.wait_exit(Duration::from_secs(20))
    }
}
