//! The telemetry thread: drains the loop's rings and publishes every key, postcard first and
//! then the JSON mirror. Woken by the loop after each tick (and by rejections), so telemetry
//! leaves within microseconds of the tick that produced it.

use super::commands::NodeShared;
use super::events::to_event;
use crate::runtime::clock::monotonic_now_ns;
use crate::runtime::control_loop::StampedEvent;
use crate::runtime::record::{LoopStatus, TickRecord};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;
use stoch_protocol::status::Event;
use stoch_protocol::zenoh_qos as qos;
use stoch_protocol::{Format, Keys, Qos, Schema, TelemetryKind, WireMessage};
use zenoh::Wait;

/// A key's postcard publisher and, with the mirror on, its JSON twin.
struct Pair {
    postcard: zenoh::pubsub::Publisher<'static>,
    json: Option<zenoh::pubsub::Publisher<'static>>,
}

impl Pair {
    /// Declares both with the protocol's quality of service for `schema` in each format.
    fn declare(
        session: &zenoh::Session,
        keys: &Keys,
        schema: Schema,
        mirror: bool,
    ) -> zenoh::Result<Pair> {
        let declare = |key: String, format: Format| {
            let qos = Qos::of(schema, format);
            session
                .declare_publisher(key)
                .encoding(schema.encoding(format))
                .priority(qos::priority(qos))
                .congestion_control(qos::congestion(qos))
                .express(qos.express)
                .wait()
        };
        let postcard = declare(keys.key(schema), Format::Postcard)?;
        let json = match (mirror, keys.mirror(schema)) {
            (true, Some(key)) => Some(declare(key, Format::Json)?),
            _ => None,
        };
        Ok(Pair { postcard, json })
    }

    fn put<T: WireMessage>(&self, message: &T) {
        let formats = [
            (Some(&self.postcard), Format::Postcard),
            (self.json.as_ref(), Format::Json),
        ];
        for (publisher, format) in formats {
            let Some(publisher) = publisher else { continue };
            match message.encode(format) {
                Ok(bytes) => {
                    if let Err(e) = publisher.put(bytes).wait() {
                        tracing::warn!("publishing {} failed: {e}", publisher.key_expr());
                    }
                }
                Err(e) => tracing::error!("cannot encode {}: {e}", T::SCHEMA),
            }
        }
    }
}

/// Every publisher of the robot.
pub struct Publishers {
    joints: Pair,
    cpg: Pair,
    imu: Pair,
    limits: Pair,
    health: Pair,
    /// `telemetry/body`: put only by a simulated robot on the physics plant.
    body: Pair,
    odometry: Pair,
    status: Pair,
    events: Pair,
}

impl Publishers {
    pub fn declare(
        session: &zenoh::Session,
        keys: &Keys,
        mirror: bool,
    ) -> zenoh::Result<Publishers> {
        // Quality of service per key from the protocol's one table (`stoch_protocol::qos`):
        // everything here drops per reader rather than blocks, so a reader that stops reading
        // loses its own frames while this thread keeps serving the others; status and events
        // go ahead of telemetry, and commands (another direction) ahead of both.
        let pair = |schema| Pair::declare(session, keys, schema, mirror);
        let telemetry = |kind| pair(Schema::Telemetry(kind));
        Ok(Publishers {
            joints: telemetry(TelemetryKind::Joints)?,
            cpg: telemetry(TelemetryKind::Cpg)?,
            imu: telemetry(TelemetryKind::Imu)?,
            limits: telemetry(TelemetryKind::Limits)?,
            health: telemetry(TelemetryKind::Loop)?,
            body: telemetry(TelemetryKind::Body)?,
            odometry: telemetry(TelemetryKind::Odometry)?,
            status: pair(Schema::Status)?,
            events: pair(Schema::Events)?,
        })
    }
}

const PERIODIC_NS: u64 = 1_000_000_000;

/// What decides whether `status` changed (not the counters, which would make every hostile
/// command republish it).
#[derive(Clone, Debug, PartialEq)]
struct StatusKey {
    loop_status: LoopStatus,
    authority: super::commands::AuthorityKey,
}

struct Pump {
    publishers: Publishers,
    shared: Arc<NodeShared>,
    last_status: Option<(StatusKey, u64)>,
    last_limits: Option<([bool; 8], u64)>,
    latest: Option<LoopStatus>,
    latest_tick: (u64, u64),
}

impl Pump {
    fn record(&mut self, record: &TickRecord) {
        let p = &self.publishers;
        p.joints.put(&record.joints);
        p.cpg.put(&record.cpg);
        p.imu.put(&record.imu);
        p.odometry.put(&record.odometry);
        let limits_due = self.last_limits.is_none_or(|(pressed, at)| {
            pressed != record.limits.pressed || record.stamp_ns >= at + PERIODIC_NS
        });
        if limits_due {
            p.limits.put(&record.limits);
            self.last_limits = Some((record.limits.pressed, record.stamp_ns));
        }
        if let Some(health) = &record.health {
            p.health.put(health);
        }
        if let Some(body) = &record.body {
            p.body.put(body);
        }
        self.latest = Some(record.status);
        self.latest_tick = (record.tick, record.stamp_ns);
        self.shared.lock().last_tick = record.tick;
        self.shared.on_loop_status(&record.status);
        self.status(false);
    }

    /// Publishes status when it changed, when a second has passed, or when `force`d.
    fn status(&mut self, force: bool) {
        let Some(loop_status) = self.latest else {
            return;
        };
        let now_ns = monotonic_now_ns();
        let (status, authority) = self.shared.lock().status(&loop_status, self.latest_tick);
        let key = StatusKey {
            loop_status,
            authority,
        };
        let due = match &self.last_status {
            None => true,
            Some((last, at)) => *last != key || now_ns >= at + PERIODIC_NS,
        };
        if !(due || force) {
            return;
        }
        self.publishers.status.put(&status);
        self.last_status = Some((key, now_ns));
    }

    fn event(&self, event: &Event) {
        self.publishers.events.put(event);
    }
}

/// The thread body; returns when `stop` is set, after a last drain.
pub fn run(
    publishers: Publishers,
    mut records: rtrb::Consumer<TickRecord>,
    mut loop_events: rtrb::Consumer<StampedEvent>,
    shared: Arc<NodeShared>,
    stop: Arc<AtomicBool>,
) {
    let mut pump = Pump {
        publishers,
        shared,
        last_status: None,
        last_limits: None,
        latest: None,
        latest_tick: (0, 0),
    };
    loop {
        let stopping = stop.load(Ordering::SeqCst);
        while let Ok(stamped) = loop_events.pop() {
            pump.event(&to_event(&stamped));
        }
        while let Ok(record) = records.pop() {
            pump.record(&record);
        }
        pump.shared.flush_rejections(monotonic_now_ns());
        let pending = std::mem::take(&mut pump.shared.lock().pending_events);
        for event in &pending {
            pump.event(event);
        }
        pump.status(false);
        if stopping {
            return;
        }
        std::thread::park_timeout(Duration::from_millis(100));
    }
}
