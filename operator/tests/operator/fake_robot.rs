//! A wire-level FAKE robot for the operator's tests. It is not the real robot (that lives in
//! `stoch-robot`): it only behaves like one on the wire, through `stoch-protocol`'s types and
//! codecs. It listens on its own loopback port, subscribes to `cmd/**`, applies valid commands
//! to its status and publishes `status` on change and at 1 Hz, publishes a `rejected` event for
//! invalid commands, publishes telemetry frames (joints, cpg, imu, odometry at `telemetry_hz`,
//! loop at 2 Hz, limits at 1 Hz), answers `info`, and holds `stoch/<id>/alive` (declared last, so that
//! seeing the token means its subscriber is declared).

use std::sync::{Arc, Mutex};
use std::time::Duration;

use stoch_protocol::{
    decode_command_at, Command, DriveMode, Event, Format, Info, Keys, LimitsFrame, LoopHealth,
    Mode, OdometryFrame, RobotMode, Status, TelemetryKind, WireMessage,
};
use tokio::sync::mpsc;
use tokio::task::JoinHandle;
use zenoh::Session;

use super::common::free_endpoint;

/// What the fake publishes.
enum Out {
    Status,
    Event(Event),
}

#[derive(Default)]
pub struct Seen {
    /// Every valid command received, heartbeats included.
    pub commands: Vec<Command>,
    pub rejected: u64,
}

pub struct FakeRobot {
    pub id: String,
    pub endpoint: String,
    pub seen: Arc<Mutex<Seen>>,
    session: Session,
    tasks: Vec<JoinHandle<()>>,
    _subscriber: zenoh::pubsub::Subscriber<()>,
    _token: zenoh::liveliness::LivelinessToken,
}

async fn put<T: WireMessage>(session: &Session, key: String, message: &T) {
    let bytes = message.encode(Format::Postcard).expect("encode");
    let _ = session
        .put(key, bytes)
        .encoding(T::encoding(Format::Postcard))
        .await;
}

fn initial_status() -> Status {
    let mut s = Status {
        mode: RobotMode::Stand,
        ..Status::default()
    };
    s.set_setpoints(stoch_protocol::Setpoints::default());
    s
}

impl FakeRobot {
    /// Starts a fake robot `id` listening on a free loopback port, telemetry at 20 Hz.
    pub async fn start(id: &str) -> FakeRobot {
        FakeRobot::start_with(id, 20.0).await
    }

    pub async fn start_with(id: &str, telemetry_hz: f64) -> FakeRobot {
        FakeRobot::start_on(id, &free_endpoint(), telemetry_hz).await
    }

    /// Listens on `endpoint`.
    pub async fn start_on(id: &str, endpoint: &str, telemetry_hz: f64) -> FakeRobot {
        let endpoint = endpoint.to_string();
        let config = stoch_test_support::zenoh_config("peer", std::slice::from_ref(&endpoint), &[]);
        let session = zenoh::open(config).await.expect("fake robot session");
        let keys = Keys::new(id).expect("robot id");
        let status = Arc::new(Mutex::new(initial_status()));
        let seen = Arc::new(Mutex::new(Seen::default()));
        let (tx, mut rx) = mpsc::unbounded_channel::<Out>();

        // Commands: decode and validate with the protocol; apply or reject.
        let (st, sn, tx_cmd) = (status.clone(), seen.clone(), tx.clone());
        let subscriber = session
            .declare_subscriber(keys.cmd_all())
            .callback(move |sample| {
                let key = sample.key_expr().as_str().to_string();
                let enc = sample.encoding().to_string();
                let bytes = sample.payload().to_bytes();
                match decode_command_at(&key, Some(&enc), &bytes) {
                    Ok(command) => {
                        let mut s = st.lock().expect("status");
                        let mut sp = s.setpoints();
                        let changed = match command {
                            Command::Mode(Mode::Reset) => {
                                s.estop_latched = false;
                                s.mode = RobotMode::Relax;
                                true
                            }
                            Command::Mode(m) => {
                                s.mode = RobotMode::from_mode(m).unwrap_or(s.mode);
                                s.estop_latched = m == Mode::Estop;
                                true
                            }
                            Command::Heartbeat(_) => false,
                            // Velocity drive mode, as the robot: cmd/velocity enters it, an
                            // explicit frequency, amplitude or turn leaves it.
                            Command::Velocity(v) => {
                                s.drive_mode = DriveMode::Velocity;
                                s.velocity = Some(v);
                                true
                            }
                            ref c => {
                                if matches!(
                                    c,
                                    Command::Frequency(_)
                                        | Command::Amplitude(_)
                                        | Command::Turn(_)
                                ) {
                                    s.drive_mode = DriveMode::Setpoints;
                                    s.velocity = None;
                                }
                                sp.apply(c);
                                s.set_setpoints(sp);
                                true
                            }
                        };
                        if changed {
                            s.accepted_commands += 1;
                        }
                        drop(s);
                        sn.lock().expect("seen").commands.push(command);
                        if changed {
                            let _ = tx_cmd.send(Out::Status);
                        }
                    }
                    Err(e) => {
                        st.lock().expect("status").rejected_commands += 1;
                        sn.lock().expect("seen").rejected += 1;
                        let _ = tx_cmd.send(Out::Event(Event::rejected(0, 0, &e)));
                    }
                }
            })
            .await
            .expect("cmd subscriber");

        let mut tasks = Vec::new();
        // Status and events publisher.
        let (s2, k2, st2) = (session.clone(), keys.clone(), status.clone());
        tasks.push(tokio::spawn(async move {
            while let Some(out) = rx.recv().await {
                match out {
                    Out::Status => {
                        let s = st2.lock().expect("status").clone();
                        put(&s2, k2.status(), &s).await;
                    }
                    Out::Event(e) => put(&s2, k2.events(), &e).await,
                }
            }
        }));
        // Status at 1 Hz.
        let tx_status = tx.clone();
        tasks.push(tokio::spawn(async move {
            let mut every = tokio::time::interval(Duration::from_secs(1));
            loop {
                every.tick().await;
                if tx_status.send(Out::Status).is_err() {
                    return;
                }
            }
        }));
        // Telemetry.
        let (s3, k3) = (session.clone(), keys.clone());
        tasks.push(tokio::spawn(async move {
            let period = Duration::from_secs_f64(1.0 / telemetry_hz);
            let mut every = tokio::time::interval(period);
            let per_second = telemetry_hz.round().max(1.0) as u64;
            for tick in 0u64.. {
                every.tick().await;
                let stamp_ns = tick * period.as_nanos() as u64;
                let t = tick as f64 / telemetry_hz;
                let (joints, cpg, imu) = super::fixture::frames(tick, stamp_ns, t);
                put(&s3, k3.telemetry(TelemetryKind::Joints), &joints).await;
                put(&s3, k3.telemetry(TelemetryKind::Cpg), &cpg).await;
                put(&s3, k3.telemetry(TelemetryKind::Imu), &imu).await;
                let odometry = OdometryFrame {
                    tick,
                    stamp_ns,
                    position_m: [0.1 * t, 0.0],
                    velocity_m_s: [0.1, 0.0],
                    distance_m: 0.1 * t,
                    ..OdometryFrame::default()
                };
                put(&s3, k3.telemetry(TelemetryKind::Odometry), &odometry).await;
                if tick % per_second == 0 {
                    let limits = LimitsFrame {
                        tick,
                        stamp_ns,
                        ..LimitsFrame::default()
                    };
                    put(&s3, k3.telemetry(TelemetryKind::Limits), &limits).await;
                }
                if tick % (per_second / 2).max(1) == 0 {
                    let health = LoopHealth {
                        tick,
                        stamp_ns,
                        rate_hz: 50.0,
                        ticks: tick,
                        ..LoopHealth::default()
                    };
                    put(&s3, k3.telemetry(TelemetryKind::Loop), &health).await;
                }
            }
        }));
        // Info queryable.
        let queryable = session
            .declare_queryable(keys.info())
            .await
            .expect("info queryable");
        let id_owned = id.to_string();
        tasks.push(tokio::spawn(async move {
            let info = Info::new(id_owned, "0.0.0-fake", true, 50.0, "");
            while let Ok(query) = queryable.recv_async().await {
                let bytes = info.encode(Format::Postcard).expect("encode info");
                let _ = query
                    .reply(query.key_expr().clone(), bytes)
                    .encoding(Info::encoding(Format::Postcard))
                    .await;
            }
        }));
        let token = session
            .liveliness()
            .declare_token(keys.alive())
            .await
            .expect("alive token");
        FakeRobot {
            id: id.to_string(),
            endpoint,
            seen,
            session,
            tasks,
            _subscriber: subscriber,
            _token: token,
        }
    }

    /// Commands received other than heartbeats.
    pub fn commands(&self) -> Vec<Command> {
        let seen = self.seen.lock().expect("seen");
        seen.commands
            .iter()
            .filter(|c| !matches!(c, Command::Heartbeat(_)))
            .cloned()
            .collect()
    }

    pub async fn stop(self) {
        for t in &self.tasks {
            t.abort();
        }
        let _ = self.session.close().await;
    }
}
