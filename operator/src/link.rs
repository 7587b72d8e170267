//! What every subcommand does on the wire: publish a command, decode what the robot sends,
//! subscribe to one robot, and discover robots through their liveliness tokens.

use std::collections::BTreeSet;
use std::time::Duration;

use anyhow::Result;
use stoch_protocol::{decode, parse_key, Command, DecodeError, Format, KeyKind, Keys, Message};
use tokio::sync::mpsc;
use tokio::time::Instant;
use zenoh::sample::{Sample, SampleKind};
use zenoh::Session;

use crate::session::zerr;

/// One decoded sample from a robot.
#[derive(Clone, Debug, PartialEq)]
pub struct Incoming {
    pub robot: String,
    /// The full key, e.g. `stoch/dog1/telemetry/joints`.
    pub key: String,
    /// The key suffix after `stoch/<id>/`, e.g. `telemetry/joints`.
    pub suffix: String,
    pub message: Message,
}

/// Decodes a sample with the protocol's one decoder, passing its encoding string.
pub fn decode_sample(sample: &Sample) -> Result<Incoming, DecodeError> {
    let key = sample.key_expr().as_str();
    let encoding = sample.encoding().to_string();
    let payload = sample.payload().to_bytes();
    let message = decode(key, Some(&encoding), &payload)?;
    let parsed = parse_key(key)?;
    let suffix = key
        .splitn(3, '/')
        .nth(2)
        .unwrap_or_default()
        .trim_start_matches("json/")
        .to_string();
    Ok(Incoming {
        robot: parsed.robot_id,
        key: key.to_string(),
        suffix,
        message,
    })
}

/// Declares the operator's presence token `stoch/<id>/operators/<op-id>`: the robot's watchdog
/// stops it stepping at once when this token disappears.
pub async fn declare_operator_token(
    session: &Session,
    keys: &Keys,
    operator: &str,
) -> Result<zenoh::liveliness::LivelinessToken> {
    let token_key = keys.operator(operator)?;
    session
        .liveliness()
        .declare_token(&token_key)
        .await
        .map_err(|e| {
            zerr(
                &format!("could not declare the operator token {token_key}"),
                e,
            )
        })
}

/// Publishes one command in postcard, with its encoding string and the protocol's quality of
/// service for its key (`stoch_protocol::qos`): `cmd/mode` (e-stop) at the highest priority,
/// the others just below, all express and blocking rather than dropped when zenoh's queue is
/// full (zenoh's default for a put drops after 1 ms, which lost commands on a loaded machine).
pub async fn publish(session: &Session, keys: &Keys, command: &Command) -> Result<()> {
    publish_as(session, keys, command, None).await
}

/// [`publish`], naming `sender` (an operator id) in the sample's attachment, as PROTOCOL.md
/// ("Who sent a command") asks of an operator: the robot obeys only its holder's commands.
pub async fn publish_as(
    session: &Session,
    keys: &Keys,
    command: &Command,
    sender: Option<&str>,
) -> Result<()> {
    let bytes = command
        .encode(Format::Postcard)
        .map_err(|e| zerr("could not encode the command", e))?;
    let key = keys.cmd(command.kind());
    let qos = stoch_protocol::Qos::of_command(command.kind());
    session
        .put(&key, bytes)
        .encoding(command.encoding(Format::Postcard))
        .priority(stoch_protocol::zenoh_qos::priority(qos))
        .congestion_control(stoch_protocol::zenoh_qos::congestion(qos))
        .express(qos.express)
        .attachment(sender.map(stoch_protocol::sender_attachment))
        .await
        .map_err(|e| zerr(&format!("could not publish on {key}"), e))
}

/// Waits until a subscriber for `key` is known to this session, or `deadline` passes; returns
/// the publisher that matched it (keep it until the put is out), or `None`. A put before that
/// goes nowhere: seeing a robot's liveliness token does not mean its command subscribers have
/// reached this session yet (on a loaded machine, over TLS, a one-shot `send` lost its command
/// that way). Any subscriber whose key intersects counts; the robot declares its per-key
/// command subscribers before its `cmd/**` catch-all, so its catch-all's arrival implies theirs.
pub async fn wait_for_subscriber(
    session: &Session,
    key: &str,
    deadline: Instant,
) -> Result<Option<zenoh::pubsub::Publisher<'static>>> {
    let publisher = session
        .declare_publisher(key.to_string())
        .await
        .map_err(|e| zerr(&format!("could not declare a publisher on {key}"), e))?;
    let listener = publisher
        .matching_listener()
        .await
        .map_err(|e| zerr(&format!("could not watch the subscribers of {key}"), e))?;
    let matched = loop {
        if matched_now(&publisher).await {
            break true;
        }
        match tokio::time::timeout_at(deadline, listener.recv_async()).await {
            Ok(Ok(status)) if status.matching() => break true,
            Ok(Ok(_)) => {}
            Ok(Err(_)) | Err(_) => break matched_now(&publisher).await,
        }
    };
    drop(listener);
    Ok(matched.then_some(publisher))
}

async fn matched_now(publisher: &zenoh::pubsub::Publisher<'_>) -> bool {
    publisher
        .matching_status()
        .await
        .is_ok_and(|status| status.matching())
}

/// The subscribers that feed one robot's telemetry, status and events to a callback; dropping
/// this undeclares them.
pub struct RobotSubscriptions {
    _subscribers: Vec<zenoh::pubsub::Subscriber<()>>,
}

/// Subscribes to `telemetry/**`, `status` and `events` of one robot (postcard keys).
/// Samples that do not decode go to `on_error` as the decoder's sentence.
pub async fn subscribe_robot<F, E>(
    session: &Session,
    keys: &Keys,
    on_message: F,
    on_error: E,
) -> Result<RobotSubscriptions>
where
    F: Fn(Incoming) + Send + Sync + Clone + 'static,
    E: Fn(String) + Send + Sync + Clone + 'static,
{
    let all = vec![keys.telemetry_all(), keys.status(), keys.events()];
    subscribe_keys(session, all, on_message, on_error).await
}

/// One robot's `status` and `events`, decoded, as a channel (what `send` and `hold` wait on).
pub async fn subscribe_status_and_events(
    session: &Session,
    keys: &Keys,
) -> Result<(RobotSubscriptions, mpsc::UnboundedReceiver<Message>)> {
    let (tx, rx) = mpsc::unbounded_channel();
    let subscriptions = subscribe_keys(
        session,
        vec![keys.status(), keys.events()],
        move |m| {
            let _ = tx.send(m.message);
        },
        |e| tracing::warn!("undecodable sample: {e}"),
    )
    .await?;
    Ok((subscriptions, rx))
}

/// [`subscribe_robot`] for a chosen list of key expressions.
pub async fn subscribe_keys<F, E>(
    session: &Session,
    key_exprs: Vec<String>,
    on_message: F,
    on_error: E,
) -> Result<RobotSubscriptions>
where
    F: Fn(Incoming) + Send + Sync + Clone + 'static,
    E: Fn(String) + Send + Sync + Clone + 'static,
{
    let mut subscribers = Vec::new();
    for key in key_exprs {
        let (on_message, on_error) = (on_message.clone(), on_error.clone());
        let subscriber = session
            .declare_subscriber(&key)
            .callback(move |sample| match decode_sample(&sample) {
                Ok(incoming) => on_message(incoming),
                Err(e) => on_error(e.to_string()),
            })
            .await
            .map_err(|e| zerr(&format!("could not subscribe to {key}"), e))?;
        subscribers.push(subscriber);
    }
    Ok(RobotSubscriptions {
        _subscribers: subscribers,
    })
}

/// A robot's liveliness token appeared or went away.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Presence {
    pub robot: String,
    pub alive: bool,
}

/// Reads a liveliness sample on `stoch/<id>/alive`.
fn presence(sample: &Sample) -> Option<Presence> {
    let parsed = parse_key(sample.key_expr().as_str()).ok()?;
    (parsed.kind == KeyKind::Alive).then(|| Presence {
        robot: parsed.robot_id,
        alive: sample.kind() == SampleKind::Put,
    })
}

/// Robot discovery: a liveliness subscriber (with history) on `stoch/*/alive` plus a liveliness
/// `get`, both feeding `on_presence`. Dropping it stops the subscriber.
pub struct Discovery {
    _subscriber: zenoh::pubsub::Subscriber<()>,
}

impl Discovery {
    pub async fn start<F>(session: &Session, on_presence: F) -> Result<Discovery>
    where
        F: Fn(Presence) + Send + Sync + Clone + 'static,
    {
        let cb = on_presence.clone();
        let subscriber = session
            .liveliness()
            .declare_subscriber(Keys::all_alive())
            .history(true)
            .callback(move |sample| {
                if let Some(p) = presence(&sample) {
                    cb(p)
                }
            })
            .await
            .map_err(|e| zerr("could not subscribe to robot liveliness", e))?;
        let replies = session
            .liveliness()
            .get(Keys::all_alive())
            .timeout(Duration::from_secs(2))
            .await
            .map_err(|e| zerr("could not query robot liveliness", e))?;
        tokio::spawn(async move {
            while let Ok(reply) = replies.recv_async().await {
                if let Some(p) = reply.result().ok().and_then(presence) {
                    on_presence(p)
                }
            }
        });
        Ok(Discovery {
            _subscriber: subscriber,
        })
    }
}

/// Why no robot could be chosen.
#[derive(Debug, thiserror::Error)]
pub enum FindError {
    #[error("no robot answered within {0} s; is the robot running, and does --connect reach it?")]
    NoRobot(f64),
    #[error("no robot answered within {secs} s as {robot:?}{}; check --robot and --connect", others(.seen))]
    NotFound {
        robot: String,
        secs: f64,
        seen: Vec<String>,
    },
    #[error("several robots answered ({}); choose one with --robot", .0.join(", "))]
    Several(Vec<String>),
    #[error(transparent)]
    Zenoh(#[from] anyhow::Error),
}

fn others(seen: &[String]) -> String {
    if seen.is_empty() {
        String::new()
    } else {
        format!(" (robots present: {})", seen.join(", "))
    }
}

/// Waits for the robot to choose: `wanted` if given, else the only robot present. After the first
/// robot shows up, waits `settle` more for others so that "the only robot" is not a race.
pub async fn find_robot(
    session: &Session,
    wanted: Option<&str>,
    timeout: Duration,
    settle: Duration,
) -> Result<String, FindError> {
    let (tx, mut rx) = mpsc::unbounded_channel();
    let _discovery = Discovery::start(session, move |p| {
        let _ = tx.send(p);
    })
    .await?;
    let deadline = Instant::now() + timeout;
    let mut seen = BTreeSet::new();
    let mut settle_until: Option<Instant> = None;
    loop {
        let until = settle_until.map_or(deadline, |s| s.min(deadline));
        match tokio::time::timeout_at(until, rx.recv()).await {
            Ok(Some(p)) if p.alive => {
                if wanted == Some(p.robot.as_str()) {
                    return Ok(p.robot);
                }
                seen.insert(p.robot);
                if wanted.is_none() && settle_until.is_none() {
                    settle_until = Some(Instant::now() + settle);
                }
            }
            Ok(Some(p)) => {
                seen.remove(&p.robot);
            }
            Ok(None) | Err(_) => break,
        }
        if settle_until.is_some_and(|s| Instant::now() >= s) {
            break;
        }
    }
    let secs = timeout.as_secs_f64();
    let seen: Vec<String> = seen.into_iter().collect();
    match (wanted, seen.as_slice()) {
        (Some(robot), _) => Err(FindError::NotFound {
            robot: robot.to_string(),
            secs,
            seen,
        }),
        (None, []) => Err(FindError::NoRobot(secs)),
        (None, [one]) => Ok(one.clone()),
        (None, _) => Err(FindError::Several(seen)),
    }
}
