//! `stoch-operator send`: publish one setpoint, then wait until the robot's status shows it in
//! force (exit 0), or the robot rejects it (exit 1), or no robot answers (exit 2).
//! `send velocity FORWARD_M_S YAW_RATE_RAD_S` takes two numbers; every other setting one value.

use std::time::Duration;

use stoch_protocol::{
    Command, CommandKind, DriveMode, EventKind, Gait, Keys, Message, Mode, RobotMode, Status,
    VelocityCommand,
};
use tokio::time::Instant;

use crate::link::{
    find_robot, publish_as, subscribe_status_and_events, wait_for_subscriber, FindError,
};
use crate::session::{zerr, SessionOptions};

/// The setting `send` changes: one command key.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Setting {
    Gait,
    Frequency,
    Amplitude,
    Turn,
    Height,
    Mode,
    /// Two numbers: forward speed (m/s) and yaw rate (rad/s, positive left).
    Velocity,
}

impl Setting {
    pub fn kind(self) -> CommandKind {
        match self {
            Setting::Gait => CommandKind::Gait,
            Setting::Frequency => CommandKind::Frequency,
            Setting::Amplitude => CommandKind::Amplitude,
            Setting::Turn => CommandKind::Turn,
            Setting::Height => CommandKind::Height,
            Setting::Mode => CommandKind::Mode,
            Setting::Velocity => CommandKind::Velocity,
        }
    }

    /// How many values the setting takes on the command line.
    pub fn arity(self) -> usize {
        match self {
            Setting::Velocity => 2,
            _ => 1,
        }
    }
}

/// The command line's values as the one string [`parse_request`] reads (space-separated), or
/// the sentence saying how many the setting takes.
pub fn join_values(setting: Setting, values: &[String]) -> Result<String, String> {
    let kind = setting.kind().suffix();
    match (setting.arity(), values.len()) {
        (want, got) if want == got => Ok(values.join(" ")),
        (2, got) => Err(format!(
            "{kind}: takes two numbers, the forward speed in m/s and the yaw rate in rad/s              (positive turns left), e.g. `send velocity 0.3 0.0`; {got} given"
        )),
        (_, got) => Err(format!("{kind}: takes one value; {got} given")),
    }
}

/// `FORWARD YAW` as a velocity command, or why not.
fn parse_velocity(value: &str) -> Result<Command, String> {
    let parts: Vec<&str> = value.split_whitespace().collect();
    let [forward, yaw] = parts.as_slice() else {
        return Err(format!(
            "takes two numbers, the forward speed in m/s and the yaw rate in rad/s; got {value:?}"
        ));
    };
    let number = |what: &str, text: &str| {
        text.parse::<f64>()
            .map_err(|_| format!("{what} {text:?} is not a number"))
    };
    Ok(Command::Velocity(VelocityCommand {
        forward_m_s: number("forward_m_s", forward)?,
        yaw_rate_rad_s: number("yaw_rate_rad_s", yaw)?,
    }))
}

/// What `send` publishes.
#[derive(Clone, Debug, PartialEq)]
pub enum Request {
    /// A typed command, postcard-encoded.
    Command(Command),
    /// With `--no-local-check`, a value that does not even parse goes as `text/plain`, so the
    /// robot can say what is wrong with it.
    Raw { kind: CommandKind, text: String },
}

impl Request {
    pub fn kind(&self) -> CommandKind {
        match self {
            Request::Command(c) => c.kind(),
            Request::Raw { kind, .. } => *kind,
        }
    }
}

/// Parses and (unless `local_check` is false) validates the value, as the robot would.
pub fn parse_request(setting: Setting, value: &str, local_check: bool) -> Result<Request, String> {
    let kind = setting.kind();
    let value = value.trim();
    let parsed: Result<Command, String> = match setting {
        Setting::Gait => value
            .parse::<Gait>()
            .map(Command::Gait)
            .map_err(|e| e.to_string()),
        Setting::Mode => value
            .parse::<Mode>()
            .map(Command::Mode)
            .map_err(|e| e.to_string()),
        Setting::Velocity => parse_velocity(value),
        _ => value
            .parse::<f64>()
            .map(|v| match setting {
                Setting::Frequency => Command::Frequency(v),
                Setting::Amplitude => Command::Amplitude(v),
                Setting::Turn => Command::Turn(v),
                _ => Command::Height(v),
            })
            .map_err(|_| format!("{value:?} is not a number")),
    };
    match parsed {
        Ok(command) if local_check => match command.validate() {
            Ok(()) => Ok(Request::Command(command)),
            Err(e) => Err(e.to_string()),
        },
        Ok(command) => Ok(Request::Command(command)),
        Err(e) if local_check => Err(format!("{}: {e}", kind.suffix())),
        Err(_) => Ok(Request::Raw {
            kind,
            text: value.to_string(),
        }),
    }
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-6
}

/// Whether `status` shows `command` in force. `sit` ends in `relax`, so both count; `reset`
/// is in force once the e-stop is no longer latched.
pub fn in_force(command: &Command, status: &Status) -> bool {
    match *command {
        Command::Gait(g) => status.gait == g,
        Command::Frequency(v) => close(status.frequency_hz, v),
        Command::Amplitude(v) => close(status.amplitude, v),
        Command::Turn(v) => close(status.turn, v),
        Command::Height(v) => close(status.height_m, v),
        Command::Mode(Mode::Reset) => !status.estop_latched,
        Command::Mode(Mode::Sit) => matches!(status.mode, RobotMode::Sit | RobotMode::Relax),
        Command::Mode(m) => RobotMode::from_mode(m) == Some(status.mode),
        Command::Heartbeat(_) => true,
        Command::TakeControl(ref id) => status.controlled_by.as_deref() == Some(id.as_str()),
        Command::Velocity(v) => {
            status.drive_mode == DriveMode::Velocity
                && status.velocity.is_some_and(|s| {
                    close(s.forward_m_s, v.forward_m_s) && close(s.yaw_rate_rad_s, v.yaw_rate_rad_s)
                })
        }
    }
}

/// One line about the setpoints and mode in force (and the velocity tracked, in velocity drive
/// mode).
pub fn describe_status(s: &Status) -> String {
    let drive = match (s.drive_mode, s.velocity) {
        (DriveMode::Velocity, Some(v)) => format!(
            ", velocity drive {:.2} m/s {:.2} rad/s",
            v.forward_m_s, v.yaw_rate_rad_s
        ),
        (DriveMode::Velocity, None) => ", velocity drive".to_string(),
        (DriveMode::Setpoints, _) => String::new(),
    };
    format!(
        "mode {}{}, gait {}, {:.2} Hz, amplitude {:.2}, turn {:.2}, height {:.3} m{drive}",
        s.mode,
        if s.estop_latched { " (latched)" } else { "" },
        s.gait,
        s.frequency_hz,
        s.amplitude,
        s.turn,
        s.height_m
    )
}

/// How `send` failed; [`SendError::exit_code`] is the process exit code.
#[derive(Debug, thiserror::Error)]
pub enum SendError {
    /// Caught locally, before anything was sent.
    #[error("{0}")]
    Invalid(String),
    #[error("robot {robot} rejected the command: {message}")]
    Rejected { robot: String, message: String },
    #[error(transparent)]
    Find(#[from] FindError),
    #[error("no robot answered within {secs} s: robot {robot} is present but sent no status")]
    NoStatus { robot: String, secs: f64 },
    #[error(
        "robot {robot} is present but its {key} subscriber did not reach this session within \
         {secs} s, so nothing was sent (is its node still starting, or the link congested?)"
    )]
    NotListening {
        robot: String,
        key: &'static str,
        secs: f64,
    },
    #[error("robot {robot} did not put {what} in force within {secs} s; its status shows {shown}")]
    NotInForce {
        robot: String,
        what: String,
        secs: f64,
        shown: String,
    },
    #[error(transparent)]
    Other(#[from] anyhow::Error),
}

impl SendError {
    /// 2 when no robot answered, 1 otherwise.
    pub fn exit_code(&self) -> u8 {
        match self {
            SendError::Find(FindError::NoRobot(_) | FindError::NotFound { .. })
            | SendError::NoStatus { .. }
            | SendError::NotListening { .. } => 2,
            _ => 1,
        }
    }
}

/// Options of `send`.
#[derive(Clone, Debug)]
pub struct SendOptions {
    pub session: SessionOptions,
    pub robot: Option<String>,
    pub setting: Setting,
    pub value: String,
    /// For discovery, again for the robot's command subscriber to reach this session, and again
    /// for the confirmation.
    pub timeout: Duration,
    pub local_check: bool,
    /// The operator id named in the command's attachment (`--operator`): while an operator
    /// holds control, the robot obeys only its commands.
    pub operator: Option<String>,
}

/// How long `send mode reset` waits for the robot's refusal after a status that shows no
/// e-stop latched, when it has not seen one latched: the refusal follows within a tick or two.
const RESET_REFUSAL_GRACE: Duration = Duration::from_secs(1);

/// Runs `send`; on success returns the sentence to print.
pub async fn send(options: &SendOptions) -> Result<String, SendError> {
    let request = parse_request(options.setting, &options.value, options.local_check)
        .map_err(SendError::Invalid)?;
    let session = options.session.open().await?;
    let result = send_on(&session, options, &request).await;
    let _ = session.close().await;
    result
}

async fn send_on(
    session: &zenoh::Session,
    options: &SendOptions,
    request: &Request,
) -> Result<String, SendError> {
    let settle = Duration::from_millis(300);
    let robot = find_robot(session, options.robot.as_deref(), options.timeout, settle).await?;
    let keys = Keys::new(&robot).map_err(anyhow::Error::from)?;
    let (_subs, mut rx) = subscribe_status_and_events(session, &keys).await?;
    let kind = request.kind();
    // Held until the put is out: dropping it withdraws this session's interest in the
    // subscribers it matched.
    let Some(_matched) =
        wait_for_subscriber(session, &keys.cmd(kind), Instant::now() + options.timeout).await?
    else {
        return Err(SendError::NotListening {
            robot,
            key: kind.suffix(),
            secs: options.timeout.as_secs_f64(),
        });
    };
    match request {
        Request::Command(c) => publish_as(session, &keys, c, options.operator.as_deref()).await?,
        Request::Raw { text, .. } => {
            let qos = stoch_protocol::Qos::of_command(kind);
            session
                .put(keys.cmd(kind), text.clone())
                .encoding("text/plain")
                .priority(stoch_protocol::zenoh_qos::priority(qos))
                .congestion_control(stoch_protocol::zenoh_qos::congestion(qos))
                .express(qos.express)
                .await
        }
        .map_err(|e| zerr("could not publish", e))?,
    }
    tracing::info!("published {} = {}", kind.suffix(), options.value);
    let deadline = Instant::now() + options.timeout;
    let mut last_status: Option<Status> = None;
    // A status sent before the robot handled the command can already look like it in force.
    // For most commands that is true anyway; a reset with nothing latched is refused, so an
    // unlatched status confirms it only after a latched one, or once the refusal had time.
    let mut saw_latched = false;
    let mut unconfirmed: Option<(Instant, Status)> = None;
    let in_force_line = |c: &Command, s: &Status| {
        format!(
            "robot {robot}: {} {} in force ({})",
            kind.suffix(),
            shown_value(c),
            describe_status(s)
        )
    };
    loop {
        let wake = unconfirmed
            .as_ref()
            .map_or(deadline, |(t, _)| (*t).min(deadline));
        let message = match tokio::time::timeout_at(wake, rx.recv()).await {
            Ok(Some(message)) => message,
            Ok(None) => break,
            Err(_) => match (unconfirmed.take(), request) {
                (Some((_, s)), Request::Command(c)) => return Ok(in_force_line(c, &s)),
                _ => break,
            },
        };
        match (message, request) {
            (Message::Status(s), Request::Command(c @ Command::Mode(Mode::Reset)))
                if in_force(c, &s) && !saw_latched =>
            {
                if unconfirmed.is_none() {
                    unconfirmed = Some((Instant::now() + RESET_REFUSAL_GRACE, s.clone()));
                }
                last_status = Some(s);
            }
            (Message::Status(s), Request::Command(c)) if in_force(c, &s) => {
                return Ok(in_force_line(c, &s));
            }
            (Message::Status(s), _) => {
                saw_latched |= s.estop_latched;
                last_status = Some(s);
            }
            (Message::Event(e), _)
                if e.kind == EventKind::Rejected && e.key.as_deref() == Some(kind.suffix()) =>
            {
                return Err(SendError::Rejected {
                    robot,
                    message: e.message,
                });
            }
            _ => {}
        }
    }
    let secs = options.timeout.as_secs_f64();
    match last_status {
        None => Err(SendError::NoStatus { robot, secs }),
        Some(s) => Err(SendError::NotInForce {
            robot,
            what: format!("{} {}", kind.suffix(), options.value),
            secs,
            shown: describe_status(&s),
        }),
    }
}

/// The value of a command as the user would write it.
pub fn shown_value(c: &Command) -> String {
    match c {
        Command::Gait(g) => g.to_string(),
        Command::Mode(m) => m.to_string(),
        Command::Frequency(v) => format!("{v} Hz"),
        Command::Height(v) => format!("{v} m"),
        Command::Amplitude(v) | Command::Turn(v) => format!("{v}"),
        Command::Heartbeat(h) => format!("{} #{}", h.operator, h.seq),
        Command::TakeControl(id) => id.clone(),
        Command::Velocity(v) => format!("{} m/s, {} rad/s", v.forward_m_s, v.yaw_rate_rad_s),
    }
}
