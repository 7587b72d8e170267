//! Operators' liveliness tokens `stoch/<id>/operators/<op-id>`: the watchdog stages start at
//! once when the active operator's token disappears (its session ended or timed out).

use super::commands::NodeShared;
use std::sync::Arc;
use stoch_protocol::Keys;
use zenoh::sample::SampleKind;
use zenoh::Wait;

pub fn declare(
    session: &zenoh::Session,
    keys: &Keys,
    shared: Arc<NodeShared>,
) -> zenoh::Result<zenoh::pubsub::Subscriber<()>> {
    let prefix = format!(
        "{}/",
        keys.operators_all()
            .trim_end_matches("/*")
            .trim_end_matches("/**")
    );
    session
        .liveliness()
        .declare_subscriber(keys.operators_all())
        .history(true)
        .callback(move |sample| {
            let key = sample.key_expr().as_str();
            let Some(operator) = key.strip_prefix(&prefix) else {
                return;
            };
            let present = sample.kind() == SampleKind::Put;
            shared.operator_token(operator, present);
        })
        .wait()
}
