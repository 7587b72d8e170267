//! The telemetry thread: drains the loop's rings and publishes every key, postcard first and
//! then the JSON mirror. Woken by the loop after each tick (and by rejections), so telemetry
//! leaves within microseconds of the tick that produced it.

use super::commands::NodeShared;
use super::events::{fault_of, to_event};
use crate::runtime::clock::monotonic_now_ns;
use crate::runtime::control_loop::StampedEvent;
use crate::runtime::record::{LoopStatus, TickRecord};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;
use stoch_protocol::status::{Event, Status};
use stoch_protocol::{Format, Keys, Schema, TelemetryKind, WireMessage};
use zenoh::qos::CongestionControl;
use zenoh::Wait;

/// A key's postcard publisher and, with the mirror on, its JSON twin.
struct Pair {
    postcard: zenoh::pubsub::Publisher<'static>,
    json: Option<zenoh::pubsub::Publisher<'static>>,
}

impl Pair {
    fn declare(
        session: &zenoh::Session,
        keys: &Keys,
        schema: Schema,
        mirror: bool,
        congestion: CongestionControl,
    ) -> zenoh::Result<Pair> {
        let declare = |key: String, encoding: &'static str| {
            session
                .declare_publisher(key)
                .encoding(encoding)
                .congestion_control(congestion)
                .express(true)
                .wait()
        };
        let postcard = declare(keys.key(schema), schema.postcard_encoding())?;
        let json = match (mirror, keys.mirror(schema)) {
            (true, Some(key)) => Some(declare(key, schema.json_encoding())?),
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
    status: Pair,
    events: Pair,
}

impl Publishers {
    pub fn declare(
        session: &zenoh::Session,
        keys: &Keys,
        mirror: bool,
    ) -> zenoh::Result<Publishers> {
        // Telemetry blocks rather than drops when zenoh's queue is full: dropping after zenoh's
        // 1 ms wait lost frames on a loaded machine, and the target is zero loss. Only this
        // thread waits; the control loop's ring absorbs 10 s at 50 Hz (and counts any overflow),
        // and zenoh closes a link that stays blocked.
        let telemetry = |kind| {
            Pair::declare(
                session,
                keys,
                Schema::Telemetry(kind),
                mirror,
                CongestionControl::Block,
            )
        };
        Ok(Publishers {
            joints: telemetry(TelemetryKind::Joints)?,
            cpg: telemetry(TelemetryKind::Cpg)?,
            imu: telemetry(TelemetryKind::Imu)?,
            limits: telemetry(TelemetryKind::Limits)?,
            health: telemetry(TelemetryKind::Loop)?,
            status: Pair::declare(
                session,
                keys,
                Schema::Status,
                mirror,
                CongestionControl::Block,
            )?,
            events: Pair::declare(
                session,
                keys,
                Schema::Events,
                mirror,
                CongestionControl::Block,
            )?,
        })
    }
}

const PERIODIC_NS: u64 = 1_000_000_000;

/// What decides whether `status` changed (not the counters, which would make every hostile
/// command republish it).
#[derive(Clone, Debug, PartialEq)]
struct StatusKey {
    loop_status: LoopStatus,
    operator: Option<String>,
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
        self.latest = Some(record.status);
        self.latest_tick = (record.tick, record.stamp_ns);
        self.shared.lock().last_tick = record.tick;
        self.status(false);
    }

    /// Publishes status when it changed, when a second has passed, or when `force`d.
    fn status(&mut self, force: bool) {
        let Some(loop_status) = self.latest else {
            return;
        };
        let now_ns = monotonic_now_ns();
        let (operator, accepted, rejected) = {
            let state = self.shared.lock();
            (
                state.active_operator.clone(),
                state.accepted,
                state.rejected,
            )
        };
        let key = StatusKey {
            loop_status,
            operator: operator.clone(),
        };
        let due = match &self.last_status {
            None => true,
            Some((last, at)) => *last != key || now_ns >= at + PERIODIC_NS,
        };
        if !(due || force) {
            return;
        }
        let mut status = Status {
            tick: self.latest_tick.0,
            stamp_ns: self.latest_tick.1,
            mode: loop_status.mode,
            estop_latched: loop_status.estop_latched,
            faults: loop_status.faults.iter().map(fault_of).collect(),
            watchdog: loop_status.watchdog,
            active_operator: operator,
            rejected_commands: rejected,
            accepted_commands: accepted,
            ..Status::default()
        };
        status.set_setpoints(loop_status.setpoints);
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
