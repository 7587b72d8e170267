//! The live bridge: one robot's zenoh topics in, a Foxglove WebSocket server out.

use std::collections::HashMap;
use std::future::Future;
use std::net::SocketAddr;
use std::sync::Arc;
use std::time::Duration;

use anyhow::{anyhow, Result};
use foxglove::schemas::{FrameTransforms, Log, SceneUpdate};
use foxglove::websocket::{Capability, Client, ClientChannel, ServerListener};
use foxglove::{Channel, Context, PartialMetadata, RawChannel, Schema, WebSocketServer};
use stoch_protocol::{Keys, Message};
use tokio::sync::mpsc;

use super::{event_log, fetch_info, model_from_config_toml, SceneBuilder};
use super::{LOG_TOPIC, SCENE_TOPIC, TRANSFORMS_TOPIC};
use crate::link::{find_robot, subscribe_robot, Incoming};
use crate::record::now_ns;
use crate::schemas::json_schema;
use crate::session::SessionOptions;
use crate::watch::{message_json, topic_schema, TOPICS};

/// Options of `foxglove`.
#[derive(Clone, Debug)]
pub struct BridgeOptions {
    pub session: SessionOptions,
    pub robot: Option<String>,
    /// WebSocket port; 0 picks a free one (reported through `on_ready`).
    pub port: u16,
    /// Listen on every interface instead of loopback only.
    pub listen_all: bool,
    /// Let Foxglove's Teleop and Publish panels command the robot, as operator `operator`.
    pub allow_teleop: bool,
    pub operator: String,
    /// Discovery and `info` timeout.
    pub timeout: Duration,
}

/// What the bridge did, when it stops.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct BridgeReport {
    pub robot: String,
    /// Robot messages taken in, and transforms messages sent out.
    pub received: u64,
    pub transforms: u64,
    /// Messages dropped because the bridge fell behind (its queue was full).
    pub dropped: u64,
}

/// The JSON mirror channels, one per topic, named by the robot's keys as in `record`.
fn json_channels(
    ctx: &Arc<Context>,
    robot: &str,
) -> Result<HashMap<&'static str, Arc<RawChannel>>> {
    let mut channels = HashMap::new();
    for topic in TOPICS {
        let schema = topic_schema(topic).ok_or_else(|| anyhow!("no schema for {topic}"))?;
        let body = json_schema(schema).ok_or_else(|| anyhow!("no schema for {topic}"))?;
        let channel = ctx
            .channel_builder(format!("stoch/{robot}/{topic}"))
            .message_encoding("json")
            .schema(Schema::new(
                schema.name(),
                "jsonschema",
                body.to_string().into_bytes(),
            ))
            .build_raw()
            .map_err(|e| anyhow!("could not declare the Foxglove channel for {topic}: {e}"))?;
        channels.insert(topic, channel);
    }
    Ok(channels)
}

/// Client messages, forwarded to the bridge's task (the listener must not block).
struct Listener {
    tx: mpsc::Sender<(String, String, Vec<u8>)>,
}

impl ServerListener for Listener {
    fn on_message_data(&self, _client: Client, channel: &ClientChannel, payload: &[u8]) {
        let item = (
            channel.topic.clone(),
            channel.schema_name.clone(),
            payload.to_vec(),
        );
        if self.tx.try_send(item).is_err() {
            tracing::warn!(
                "teleop message on {} dropped: the bridge is behind",
                channel.topic
            );
        }
    }
}

/// Runs the bridge until `stop` resolves; `on_ready` gets the bound address once clients can
/// connect.
pub async fn serve(
    options: &BridgeOptions,
    on_ready: impl FnOnce(SocketAddr),
    stop: impl Future<Output = ()>,
) -> Result<BridgeReport> {
    stoch_protocol::validate_operator_id(&options.operator)
        .map_err(|e| anyhow!("--operator: {e}"))?;
    let session = options.session.open().await?;
    let result = serve_on(&session, options, on_ready, stop).await;
    let _ = session.close().await;
    result
}

async fn serve_on(
    session: &zenoh::Session,
    options: &BridgeOptions,
    on_ready: impl FnOnce(SocketAddr),
    stop: impl Future<Output = ()>,
) -> Result<BridgeReport> {
    let settle = Duration::from_millis(300);
    let robot = find_robot(session, options.robot.as_deref(), options.timeout, settle).await?;
    let keys = Keys::new(&robot)?;
    let info = fetch_info(session, &keys, options.timeout).await?;
    let model = model_from_config_toml(&info.config_toml)?;
    let mut builder = SceneBuilder::new(model, info.rate_hz);

    let ctx = Context::new();
    let transforms: Channel<FrameTransforms> = ctx.channel_builder(TRANSFORMS_TOPIC).build();
    let scene: Channel<SceneUpdate> = ctx.channel_builder(SCENE_TOPIC).build();
    let log: Channel<Log> = ctx.channel_builder(LOG_TOPIC).build();
    let json = json_channels(&ctx, &robot)?;

    let (client_tx, mut client_rx) = mpsc::channel(256);
    let host = if options.listen_all {
        "0.0.0.0"
    } else {
        "127.0.0.1"
    };
    let mut server = WebSocketServer::new()
        .name(format!("stoch-operator foxglove ({robot})"))
        .context(&ctx)
        .bind(host, options.port)
        .supported_encodings(["json"]);
    if options.allow_teleop {
        server = server
            .capabilities([Capability::ClientPublish])
            .listener(Arc::new(Listener { tx: client_tx }));
    }
    let handle = server.start().await.map_err(|e| {
        anyhow!(
            "could not start the Foxglove server on {host}:{}: {e}",
            options.port
        )
    })?;
    let address = SocketAddr::new(
        host.parse().map_err(|e| anyhow!("{host}: {e}"))?,
        handle.port(),
    );

    let (tx, mut rx) = mpsc::channel::<(Incoming, u64)>(4096);
    let dropped = Arc::new(std::sync::atomic::AtomicU64::new(0));
    let dropped_in = dropped.clone();
    let _subs = subscribe_robot(
        session,
        &keys,
        move |m| {
            if tx.try_send((m, now_ns())).is_err() {
                dropped_in.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            }
        },
        |e| tracing::warn!("undecodable sample: {e}"),
    )
    .await?;
    let mut teleop =
        super::drive::Teleop::new(session.clone(), keys.clone(), options.operator.clone());
    on_ready(address);

    let mut report = BridgeReport {
        robot: robot.clone(),
        ..BridgeReport::default()
    };
    tokio::pin!(stop);
    let mut tick = tokio::time::interval(Duration::from_millis(50));
    loop {
        tokio::select! {
            next = rx.recv() => {
                let Some((incoming, at)) = next else { break };
                report.received += 1;
                let out = builder.on_message(&incoming.message, at);
                let stamp = incoming.message.stamp_ns().map_or(at, |s| builder.stamp_unix_ns(s, at));
                if let Some(channel) = json.get(incoming.suffix.as_str()) {
                    if channel.has_sinks() {
                        let data = message_json(&incoming.message).to_string();
                        channel.log_with_meta(data.as_bytes(), PartialMetadata::with_log_time(stamp));
                    }
                }
                if let Message::Event(e) = &incoming.message {
                    log.log_with_time(&event_log(&robot, e, stamp), stamp);
                }
                if let Some(out) = out {
                    if let Some(t) = &out.transforms {
                        transforms.log_with_time(t, out.stamp_unix_ns);
                        report.transforms += 1;
                    }
                    if let Some(s) = &out.scene {
                        scene.log_with_time(s, out.stamp_unix_ns);
                    }
                }
            }
            Some((topic, schema, payload)) = client_rx.recv() => {
                teleop.on_client_message(&topic, &schema, &payload).await;
            }
            _ = tick.tick() => teleop.keep_alive().await,
            _ = &mut stop => break,
        }
    }
    teleop.release();
    report.dropped = dropped.load(std::sync::atomic::Ordering::Relaxed);
    let _ = handle.stop();
    Ok(report)
}
