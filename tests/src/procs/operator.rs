//! `stoch-operator` as a process, with the common flags that reach one robot and scouting off.

use std::process::Command;
use std::time::Duration;

use tempfile::NamedTempFile;

use super::{temp_file, Finished, Proc, RobotNet};
use crate::TIMEOUT;

/// Loaded with `--zenoh-config`: the flags then set the mode and endpoints.
const NO_SCOUTING: &str =
    "{ scouting: { multicast: { enabled: false }, gossip: { enabled: false } } }";

/// A `stoch-operator` command line being built.
pub struct OperatorProc {
    args: Vec<String>,
    files: Vec<NamedTempFile>,
    robot: String,
    operator: Option<String>,
}

impl OperatorProc {
    /// `--connect <the robot's or router's endpoint> [--mode client] --robot <id>`.
    pub fn new(net: RobotNet, robot: &str) -> OperatorProc {
        let config = temp_file("json5", NO_SCOUTING);
        let mode = match net {
            RobotNet::Listen(_) => "peer",
            RobotNet::Client(_) => "client",
        };
        let mut args: Vec<String> = vec!["--zenoh-config".into()];
        args.push(config.path().to_string_lossy().into_owned());
        args.extend([
            "--mode".into(),
            mode.into(),
            "--connect".into(),
            net.endpoint(),
        ]);
        args.extend(["--robot".into(), robot.into()]);
        OperatorProc {
            args,
            files: vec![config],
            robot: robot.to_string(),
            operator: None,
        }
    }

    /// `--operator <id>`.
    pub fn operator(mut self, id: &str) -> OperatorProc {
        self.operator = Some(id.to_string());
        self.args(&["--operator", id])
    }

    /// One more `--connect` endpoint (e.g. a test session listening there).
    pub fn connect_also(self, endpoint: &str) -> OperatorProc {
        self.args(&["--connect", endpoint])
    }

    /// More arguments (the subcommand and its flags).
    pub fn args(mut self, args: &[&str]) -> OperatorProc {
        self.args.extend(args.iter().map(|a| a.to_string()));
        self
    }

    pub fn spawn(self) -> Proc {
        let mut command = Command::new(crate::bins::operator());
        command.args(&self.args);
        let name = format!("stoch-operator {}", self.args[4..].join(" "));
        Proc::spawn(&name, command, self.files)
    }

    /// Runs it to the end (at most `timeout`).
    pub fn run(self, timeout: Duration) -> Finished {
        self.spawn().finish(timeout)
    }

    /// `hold [--walk]` as `operator`, once it prints that it holds the robot.
    pub fn hold(net: RobotNet, robot: &str, operator: &str, walk: bool) -> Proc {
        OperatorProc::new(net, robot)
            .operator(operator)
            .spawn_hold(walk)
    }

    /// `hold [--walk]` (after [`OperatorProc::operator`]), once it prints that it holds the
    /// robot.
    pub fn spawn_hold(self, walk: bool) -> Proc {
        let operator = self.operator.clone().expect("hold needs --operator");
        let holding = format!("holding robot {} as operator {operator}", self.robot);
        let mut args = vec!["hold", "--timeout", "10"];
        if walk {
            args.push("--walk");
        }
        let proc = self.args(&args).spawn();
        proc.line(TIMEOUT, "saying it holds the robot", |l| {
            l.text.starts_with(&holding)
        });
        proc
    }
}
