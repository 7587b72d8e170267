//! `stoch-operator record`: telemetry, status and events to an MCAP file with JSON schemas
//! (schema encoding `jsonschema`, message encoding `json`), which Foxglove opens.
//!
//! One channel per topic, named by its key (`stoch/<id>/telemetry/joints`, ...), all declared at
//! the start. Each message is the protocol's JSON shape; `log_time` is the wall-clock receive
//! time (ns since the Unix epoch) and `publish_time` the frame's `stamp_ns` (the robot's
//! monotonic clock). Progress goes to stderr once a second; Ctrl-C, `--seconds` or the end of
//! the input all finish the file properly (summary and footer written).
//!
//! With the robot's model (from its `info`), the file also holds the 3D view the live bridge
//! serves, from the same code ([`crate::foxglove::SceneBuilder`]): `viz/transforms`
//! (`foxglove.FrameTransforms`) and `viz/scene` (`foxglove.SceneUpdate`), protobuf with their
//! schemas, stamped like the bridge (the robot's tick times on the Unix epoch), so a recording
//! replays in Foxglove's 3D panel. A robot that does not answer `info` is recorded without them.

use std::collections::{BTreeMap, HashMap};
use std::fs::File;
use std::io::BufWriter;
use std::path::PathBuf;
use std::time::{Duration, SystemTime, UNIX_EPOCH};

use anyhow::{anyhow, Context, Result};
use stoch_protocol::Keys;
use tokio::sync::mpsc;
use tokio::time::Instant;

use foxglove::Encode;

use crate::foxglove::{SceneBuilder, SCENE_TOPIC, TRANSFORMS_TOPIC};
use crate::link::{find_robot, subscribe_robot, Incoming};
use crate::schemas::json_schema;
use crate::session::SessionOptions;
use crate::watch::{message_json, topic_schema, TOPICS};

/// Options of `record`.
#[derive(Clone, Debug)]
pub struct RecordOptions {
    pub session: SessionOptions,
    pub robot: Option<String>,
    pub out: PathBuf,
    /// Stop after this long; otherwise at Ctrl-C.
    pub duration: Option<Duration>,
    /// Discovery timeout, when no `--robot` is given.
    pub timeout: Duration,
    /// Print progress to stderr.
    pub progress: bool,
}

/// What was written.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct RecordSummary {
    pub robot: String,
    /// Messages written per topic suffix.
    pub counts: BTreeMap<&'static str, u64>,
}

impl RecordSummary {
    pub fn total(&self) -> u64 {
        self.counts.values().sum()
    }

    /// `joints 100, cpg 100, ...`
    pub fn shown(&self) -> String {
        let parts: Vec<String> = self
            .counts
            .iter()
            .map(|(t, n)| format!("{} {n}", t.trim_start_matches("telemetry/")))
            .collect();
        parts.join(", ")
    }
}

/// An MCAP file being written: one JSON channel per topic of one robot.
pub struct McapRecorder {
    writer: mcap::Writer<BufWriter<File>>,
    channels: HashMap<&'static str, (u16, u32)>,
    summary: RecordSummary,
    scene: Option<SceneChannels>,
}

/// The 3D channels and the builder that fills them.
struct SceneChannels {
    builder: SceneBuilder,
    transforms: (u16, u32),
    scene: (u16, u32),
}

/// Declares a protobuf channel of a Foxglove well-known type.
fn protobuf_channel<T: Encode>(
    writer: &mut mcap::Writer<BufWriter<File>>,
    topic: &str,
) -> Result<u16> {
    let schema = T::get_schema().ok_or_else(|| anyhow!("no schema for {topic}"))?;
    let mcap_err = |e: mcap::McapError| anyhow!("MCAP {topic}: {e}");
    let id = writer
        .add_schema(&schema.name, &schema.encoding, &schema.data)
        .map_err(mcap_err)?;
    writer
        .add_channel(id, topic, &T::get_message_encoding(), &BTreeMap::new())
        .map_err(mcap_err)
}

/// Writes one message on a known channel and counts it.
fn write_encoded<T: Encode>(
    writer: &mut mcap::Writer<BufWriter<File>>,
    (channel_id, sequence): &mut (u16, u32),
    message: &T,
    log_time_ns: u64,
    publish_time_ns: u64,
) -> Result<()> {
    let mut data = Vec::with_capacity(message.encoded_len().unwrap_or(1024));
    message
        .encode(&mut data)
        .map_err(|e| anyhow!("could not encode a Foxglove message: {e}"))?;
    let header = mcap::records::MessageHeader {
        channel_id: *channel_id,
        sequence: *sequence,
        log_time: log_time_ns,
        publish_time: publish_time_ns,
    };
    *sequence = sequence.wrapping_add(1);
    writer
        .write_to_known_channel(&header, &data)
        .map_err(|e| anyhow!("could not write to the MCAP file: {e}"))
}

impl McapRecorder {
    pub fn create(path: &std::path::Path, robot: &str) -> Result<McapRecorder> {
        let file =
            File::create(path).with_context(|| format!("could not create {}", path.display()))?;
        let options = mcap::WriteOptions::new()
            .compression(None)
            .library(concat!("stoch-operator ", env!("CARGO_PKG_VERSION")));
        let mut writer = mcap::Writer::with_options(BufWriter::new(file), options)
            .map_err(|e| anyhow!("could not start the MCAP file {}: {e}", path.display()))?;
        let mut channels = HashMap::new();
        for topic in TOPICS {
            let schema = topic_schema(topic).ok_or_else(|| anyhow!("no schema for {topic}"))?;
            let body = json_schema(schema).ok_or_else(|| anyhow!("no schema for {topic}"))?;
            let mcap_err = |e: mcap::McapError| anyhow!("MCAP {topic}: {e}");
            let schema_id = writer
                .add_schema(schema.name(), "jsonschema", body.to_string().as_bytes())
                .map_err(mcap_err)?;
            let channel = writer
                .add_channel(
                    schema_id,
                    &format!("stoch/{robot}/{topic}"),
                    "json",
                    &BTreeMap::new(),
                )
                .map_err(mcap_err)?;
            channels.insert(topic, (channel, 0));
        }
        Ok(McapRecorder {
            writer,
            channels,
            summary: RecordSummary {
                robot: robot.to_string(),
                counts: TOPICS.iter().map(|t| (*t, 0)).collect(),
            },
            scene: None,
        })
    }

    /// Also writes the 3D channels, built by `builder` from the telemetry.
    pub fn with_scene(mut self, builder: SceneBuilder) -> Result<McapRecorder> {
        use foxglove::schemas::{FrameTransforms, SceneUpdate};
        let transforms = protobuf_channel::<FrameTransforms>(&mut self.writer, TRANSFORMS_TOPIC)?;
        let scene = protobuf_channel::<SceneUpdate>(&mut self.writer, SCENE_TOPIC)?;
        self.summary.counts.insert(TRANSFORMS_TOPIC, 0);
        self.summary.counts.insert(SCENE_TOPIC, 0);
        self.scene = Some(SceneChannels {
            builder,
            transforms: (transforms, 0),
            scene: (scene, 0),
        });
        Ok(self)
    }

    /// Writes one message; messages on other topics are ignored.
    pub fn write(&mut self, incoming: &Incoming, log_time_ns: u64) -> Result<()> {
        self.write_scene(incoming, log_time_ns)?;
        let Some((topic, (channel_id, sequence))) = self
            .channels
            .iter_mut()
            .find(|(t, _)| **t == incoming.suffix)
        else {
            return Ok(());
        };
        let header = mcap::records::MessageHeader {
            channel_id: *channel_id,
            sequence: *sequence,
            log_time: log_time_ns,
            publish_time: incoming.message.stamp_ns().unwrap_or(log_time_ns),
        };
        *sequence = sequence.wrapping_add(1);
        let data = message_json(&incoming.message).to_string();
        self.writer
            .write_to_known_channel(&header, data.as_bytes())
            .map_err(|e| anyhow!("could not write to the MCAP file: {e}"))?;
        *self.summary.counts.entry(topic).or_default() += 1;
        Ok(())
    }

    /// The 3D channels' messages for one robot message (joints frames give transforms, and
    /// some give a scene update), stamped on the robot's clock moved to the Unix epoch.
    fn write_scene(&mut self, incoming: &Incoming, log_time_ns: u64) -> Result<()> {
        let Some(sc) = &mut self.scene else {
            return Ok(());
        };
        let Some(out) = sc.builder.on_message(&incoming.message, log_time_ns) else {
            return Ok(());
        };
        let w = &mut self.writer;
        let t = out.stamp_unix_ns;
        if let Some(m) = &out.transforms {
            write_encoded(w, &mut sc.transforms, m, t, t)?;
            *self.summary.counts.entry(TRANSFORMS_TOPIC).or_default() += 1;
        }
        if let Some(m) = &out.scene {
            write_encoded(w, &mut sc.scene, m, t, t)?;
            *self.summary.counts.entry(SCENE_TOPIC).or_default() += 1;
        }
        Ok(())
    }

    pub fn summary(&self) -> &RecordSummary {
        &self.summary
    }

    /// Writes the summary section and footer and flushes.
    pub fn finish(mut self) -> Result<RecordSummary> {
        self.writer
            .finish()
            .map_err(|e| anyhow!("could not finish the MCAP file: {e}"))?;
        Ok(self.summary)
    }
}

/// Wall-clock time, ns since the Unix epoch.
pub fn now_ns() -> u64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map(|d| u64::try_from(d.as_nanos()).unwrap_or(u64::MAX))
        .unwrap_or(0)
}

/// The scene builder for a robot, from its `info`.
async fn scene_builder(
    session: &zenoh::Session,
    keys: &Keys,
    timeout: Duration,
) -> Result<SceneBuilder> {
    let info = crate::foxglove::fetch_info(session, keys, timeout).await?;
    let model = crate::foxglove::model_from_config_toml(&info.config_toml)?;
    Ok(SceneBuilder::new(model, info.rate_hz))
}

/// Runs `record` until `--seconds`, Ctrl-C, or the session ends.
pub async fn record(options: &RecordOptions) -> Result<RecordSummary> {
    // First, so that a signal at any later point finishes the file instead of killing us.
    let stop = crate::signals::stop_requested();
    let session = options.session.open().await?;
    let robot = match &options.robot {
        Some(r) => r.clone(),
        None => find_robot(&session, None, options.timeout, Duration::from_millis(300)).await?,
    };
    let keys = Keys::new(&robot)?;
    let mut recorder = McapRecorder::create(&options.out, &robot)?;
    match scene_builder(&session, &keys, options.timeout).await {
        Ok(builder) => recorder = recorder.with_scene(builder)?,
        Err(e) => tracing::warn!("recording without the 3D channels: {e:#}"),
    }
    let (tx, mut rx) = mpsc::channel::<(Incoming, u64)>(8192);
    let subs = subscribe_robot(
        &session,
        &keys,
        move |m| {
            let _ = tx.try_send((m, now_ns()));
        },
        |e| tracing::warn!("undecodable sample: {e}"),
    )
    .await?;
    let start = Instant::now();
    let deadline = options.duration.map(|d| start + d);
    let mut progress = tokio::time::interval(Duration::from_secs(1));
    progress.tick().await;
    tokio::pin!(stop);
    let far = start + Duration::from_secs(100 * 365 * 24 * 3600);
    if options.progress {
        eprintln!("recording robot {robot} to {}", options.out.display());
    }
    loop {
        tokio::select! {
            next = rx.recv() => match next {
                Some((incoming, at)) => recorder.write(&incoming, at)?,
                None => break,
            },
            _ = progress.tick() => if options.progress {
                let s = recorder.summary();
                eprintln!("{:>5.1} s  {} messages: {}", start.elapsed().as_secs_f64(),
                    s.total(), s.shown());
            },
            _ = tokio::time::sleep_until(deadline.unwrap_or(far)) => break,
            _ = &mut stop => break,
        }
    }
    drop(subs);
    while let Ok((incoming, at)) = rx.try_recv() {
        recorder.write(&incoming, at)?;
    }
    let summary = recorder.finish()?;
    if options.progress {
        eprintln!(
            "wrote {} ({:.1} s, {} messages: {})",
            options.out.display(),
            start.elapsed().as_secs_f64(),
            summary.total(),
            summary.shown()
        );
    }
    let _ = session.close().await;
    Ok(summary)
}
