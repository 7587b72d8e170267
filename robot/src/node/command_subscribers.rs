//! The robot's subscriptions to its command keys.
//!
//! One subscriber per command key (`stoch/<id>/cmd/frequency`, ...), and `stoch/<id>/cmd/**` for
//! every other key under `cmd/`, whose samples are rejected with a reason. Why not `cmd/**`
//! alone: Zenoh caches the route of a sample only for a key that has a declaration of its own.
//! A command key covered by nothing but the wildcard is matched against every declaration of the
//! session on every sample, which cost a command 15 to 20 µs at the median and more at the tail
//! over a raw put to a declared key (BENCHMARKS.md, command latency). Each sample is handled
//! once: a per-key subscriber takes only its own key, the wildcard only the keys no per-key
//! subscriber takes (a put to `cmd/*` reaches every subscriber, and only the wildcard's handles it).

use super::commands::NodeShared;
use std::sync::Arc;
use stoch_protocol::{CommandKind, Keys};
use zenoh::pubsub::Subscriber;
use zenoh::sample::Sample;
use zenoh::Wait;

/// Keeps the command subscriptions alive; dropping it undeclares them.
pub struct CommandSubscribers {
    _per_key: Vec<Subscriber<()>>,
    _others: Subscriber<()>,
}

/// Subscribes to the robot's command keys; a sample's attachment names its sender.
pub fn declare(
    session: &zenoh::Session,
    keys: &Keys,
    shared: Arc<NodeShared>,
) -> zenoh::Result<CommandSubscribers> {
    let command_keys: Arc<[String]> = CommandKind::ALL.iter().map(|k| keys.cmd(*k)).collect();
    let mut per_key = Vec::with_capacity(command_keys.len());
    for key in command_keys.iter() {
        let (own, shared) = (key.clone(), shared.clone());
        let subscriber = session
            .declare_subscriber(key.clone())
            .callback(move |sample| {
                if sample.key_expr().as_str() == own {
                    handle(&shared, &sample);
                }
            })
            .wait()?;
        per_key.push(subscriber);
    }
    let others = session
        .declare_subscriber(keys.cmd_all())
        .callback(move |sample| {
            let key = sample.key_expr().as_str();
            if !command_keys.iter().any(|own| own == key) {
                handle(&shared, &sample);
            }
        })
        .wait()?;
    Ok(CommandSubscribers {
        _per_key: per_key,
        _others: others,
    })
}

fn handle(shared: &NodeShared, sample: &Sample) {
    let encoding = sample.encoding().to_string();
    let payload = sample.payload().to_bytes();
    let attachment = sample.attachment().map(|a| a.to_bytes());
    shared.on_command_from(
        sample.key_expr().as_str(),
        Some(encoding.as_str()),
        attachment.as_deref(),
        &payload,
    );
}
