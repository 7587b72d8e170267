//! The dashboard's I/O shell: terminal set-up and restore (also from a panic hook), a thread
//! reading crossterm events, zenoh callbacks and the round-trip task, all feeding one channel
//! into [`App::apply`], whose effects are carried out here.
//!
//! The event loop never waits on the network: commands wait in the app's outbox and go to the
//! publisher threads ([`super::lane`]); the loop's own ticks hand over the heartbeats, so a loop
//! that stops turning (a hung terminal write, a stuck draw) stops them, and the robot's watchdog
//! stops the robot.

use std::io::{stdout, Stdout};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Arc;
use std::time::Duration;

use anyhow::{anyhow, Result};
use ratatui::backend::CrosstermBackend;
use ratatui::crossterm::event::{self, Event as TermEvent};
use ratatui::crossterm::execute;
use ratatui::crossterm::terminal::{
    disable_raw_mode, enable_raw_mode, EnterAlternateScreen, LeaveAlternateScreen,
};
use ratatui::Terminal;
use stoch_protocol::{Info, Keys, WireMessage};
use tokio::sync::{mpsc, watch};
use tokio::time::Instant;
use zenoh::Session;

use super::app::{App, AppEvent, Effect};
use super::lane::{zenoh_publisher, Lanes};
use super::render::render;
use super::DashboardOptions;
use crate::link::{declare_operator_token, subscribe_robot, Discovery, RobotSubscriptions};

/// Test-only: set to `1`, it arms the hidden key `Z`, which freezes the dashboard's event loop
/// (not the process) so that an end-to-end test can show that the heartbeats stop with it.
pub const TEST_FREEZE_ENV: &str = "STOCH_OPERATOR_TEST_FREEZE";

const FRAME: Duration = Duration::from_millis(40);
const RTT_EVERY: Duration = Duration::from_secs(1);
const RTT_TIMEOUT: Duration = Duration::from_millis(800);

type Term = Terminal<CrosstermBackend<Stdout>>;

/// Restores the terminal; safe to call more than once.
pub fn restore_terminal() {
    let _ = disable_raw_mode();
    let _ = execute!(
        stdout(),
        LeaveAlternateScreen,
        ratatui::crossterm::cursor::Show
    );
}

/// Raw mode and the alternate screen, with a panic hook that restores the terminal first.
fn setup_terminal() -> Result<Term> {
    let previous = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        restore_terminal();
        previous(info);
    }));
    enable_raw_mode().map_err(|e| anyhow!("could not put the terminal in raw mode: {e}"))?;
    execute!(stdout(), EnterAlternateScreen)
        .map_err(|e| anyhow!("could not open the alternate screen: {e}"))?;
    Terminal::new(CrosstermBackend::new(stdout()))
        .map_err(|e| anyhow!("could not start the terminal: {e}"))
}

/// Restores the terminal when dropped, so every way out of the dashboard restores it.
struct TerminalGuard;

impl Drop for TerminalGuard {
    fn drop(&mut self) {
        restore_terminal();
    }
}

/// A sender that counts what it had to drop when the channel was full.
#[derive(Clone)]
struct Feed {
    tx: mpsc::Sender<AppEvent>,
    dropped: Arc<AtomicU64>,
    start: Instant,
}

impl Feed {
    fn at(&self) -> Duration {
        self.start.elapsed()
    }

    fn send(&self, event: AppEvent) {
        if self.tx.try_send(event).is_err() {
            self.dropped.fetch_add(1, Ordering::Relaxed);
        }
    }

    fn notice(&self, text: impl Into<String>) {
        self.send(AppEvent::Notice {
            text: text.into(),
            at: self.at(),
        });
    }
}

/// Reads terminal events on a plain thread (crossterm's reads block).
fn spawn_key_reader(feed: Feed, stop: Arc<AtomicBool>) -> std::thread::JoinHandle<()> {
    std::thread::spawn(move || {
        while !stop.load(Ordering::Relaxed) {
            match event::poll(Duration::from_millis(100)) {
                Ok(true) => match event::read() {
                    // Keys must not be dropped: wait for room.
                    Ok(TermEvent::Key(key)) => {
                        if feed.tx.blocking_send(AppEvent::Key(key)).is_err() {
                            return;
                        }
                    }
                    Ok(_) => {}
                    Err(e) => {
                        feed.notice(format!("terminal read failed: {e}"));
                        return;
                    }
                },
                Ok(false) => {}
                Err(_) => return,
            }
        }
    })
}

/// Starts the gamepad reader (when the configuration enables it). Its reports are
/// `try_send`s: a full channel drops a report (the next one follows 50 ms later, and the
/// reducer treats a silent pad as gone), and nothing here can block the event loop.
#[cfg(feature = "gamepad")]
fn spawn_gamepad(
    options: &DashboardOptions,
    feed: &Feed,
    stop: Arc<AtomicBool>,
) -> Option<std::thread::JoinHandle<()>> {
    if !options.gamepad.enabled {
        return None;
    }
    let (reports, notices) = (feed.clone(), feed.clone());
    let spawned = crate::gamepad::device::spawn(
        move |state| {
            reports.send(AppEvent::Gamepad {
                state,
                at: reports.at(),
            })
        },
        move |text| notices.notice(text),
        stop,
    );
    match spawned {
        Ok(handle) => Some(handle),
        Err(e) => {
            feed.notice(format!(
                "could not start the gamepad reader ({e}): keyboard only"
            ));
            None
        }
    }
}

/// This build has no gamepad reader (the `gamepad` feature is off): keyboard only.
#[cfg(not(feature = "gamepad"))]
fn spawn_gamepad(
    _options: &DashboardOptions,
    _feed: &Feed,
    _stop: Arc<AtomicBool>,
) -> Option<std::thread::JoinHandle<()>> {
    None
}

/// Times `stoch/<id>/info?brief` once a second.
fn spawn_rtt(session: Session, robot: watch::Receiver<Option<String>>, feed: Feed) {
    tokio::spawn(async move {
        let mut interval = tokio::time::interval(RTT_EVERY);
        loop {
            interval.tick().await;
            let Some(id) = robot.borrow().clone() else {
                continue;
            };
            let Ok(keys) = Keys::new(&id) else { continue };
            let sent = Instant::now();
            let selector = format!("{}?brief", keys.info());
            let rtt = match session.get(&selector).timeout(RTT_TIMEOUT).await {
                Ok(replies) => {
                    let first = tokio::time::timeout(RTT_TIMEOUT, replies.recv_async()).await;
                    match first {
                        Ok(Ok(reply)) => reply.result().ok().map(|sample| {
                            let elapsed = sent.elapsed();
                            let enc = sample.encoding().to_string();
                            if let Err(e) = Info::decode(Some(&enc), &sample.payload().to_bytes()) {
                                tracing::debug!("info reply did not decode: {e}");
                            }
                            elapsed
                        }),
                        _ => None,
                    }
                }
                Err(e) => {
                    tracing::debug!("info query failed: {e}");
                    None
                }
            };
            feed.send(AppEvent::Rtt {
                robot: id,
                rtt,
                at: feed.at(),
            });
        }
    });
}

/// What is held for the selected robot: its subscribers and the operator's liveliness token.
struct Driving {
    _subscriptions: RobotSubscriptions,
    _token: zenoh::liveliness::LivelinessToken,
}

async fn drive(session: &Session, robot: &str, operator: &str, feed: &Feed) -> Result<Driving> {
    let keys = Keys::new(robot)?;
    let (on_message, on_error) = (feed.clone(), feed.clone());
    let subscriptions = subscribe_robot(
        session,
        &keys,
        move |m| {
            on_message.send(AppEvent::Message {
                robot: m.robot,
                message: m.message,
                at: on_message.at(),
            })
        },
        move |e| on_error.notice(format!("undecodable sample: {e}")),
    )
    .await?;
    let token = declare_operator_token(session, &keys, operator).await?;
    Ok(Driving {
        _subscriptions: subscriptions,
        _token: token,
    })
}

/// The test hook's freeze: blocks the event loop's thread for good, as a terminal write that
/// never returns would. Only reachable with [`TEST_FREEZE_ENV`] set.
fn freeze_for_test() -> ! {
    tracing::warn!("{TEST_FREEZE_ENV}: the event loop is frozen on request (test hook)");
    loop {
        std::thread::sleep(Duration::from_secs(3600));
    }
}

/// Runs the dashboard on this terminal until `q`.
pub async fn run(options: DashboardOptions) -> Result<()> {
    options.validate()?;
    // First, so that a signal at any later point restores the terminal instead of killing us.
    let stop_signal = crate::signals::stop_requested();
    let session = options.session.open().await?;
    let (tx, mut rx) = mpsc::channel(4096);
    let feed = Feed {
        tx,
        dropped: Arc::new(AtomicU64::new(0)),
        start: Instant::now(),
    };
    let presence_feed = feed.clone();
    let _discovery = Discovery::start(&session, move |p| {
        presence_feed.send(AppEvent::Presence {
            robot: p.robot,
            alive: p.alive,
            at: presence_feed.at(),
        })
    })
    .await?;
    let (robot_tx, robot_rx) = watch::channel(None::<String>);
    spawn_rtt(session.clone(), robot_rx, feed.clone());
    let (report_tx, mut reports) = mpsc::unbounded_channel();
    let publisher = zenoh_publisher(
        session.clone(),
        tokio::runtime::Handle::current(),
        options.operator.clone(),
    );
    let lanes = Lanes::spawn(publisher, report_tx)?;

    let mut app = App::new(options.operator.clone(), options.robot.clone());
    app.heartbeat = super::outbox::HeartbeatClock::new(options.heartbeat_hz);
    app.test_freeze_key = std::env::var_os(TEST_FREEZE_ENV).is_some_and(|v| v == "1");
    app.gamepad = crate::gamepad::PadControl::new(options.gamepad.clone());
    let mut driving: Option<Driving> = None;
    let mut pending: Vec<Effect> = options
        .robot
        .iter()
        .map(|r| Effect::SelectRobot(r.clone()))
        .collect();

    let mut terminal = setup_terminal()?;
    let _guard = TerminalGuard;
    let stop = Arc::new(AtomicBool::new(false));
    let reader = spawn_key_reader(feed.clone(), stop.clone());
    let pad_reader = spawn_gamepad(&options, &feed, stop.clone());
    let mut frame = tokio::time::interval(FRAME);
    frame.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Skip);
    let mut beat = tokio::time::interval(app.heartbeat.period);
    beat.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Skip);

    tokio::pin!(stop_signal);
    let result: Result<()> = async {
        loop {
            for effect in std::mem::take(&mut pending) {
                match effect {
                    Effect::SelectRobot(robot) => {
                        driving = None;
                        match drive(&session, &robot, &options.operator, &feed).await {
                            Ok(d) => driving = Some(d),
                            Err(e) => feed.notice(format!("{e:#}")),
                        }
                        robot_tx.send_replace(Some(robot));
                    }
                    Effect::FreezeForTest => freeze_for_test(),
                    Effect::Quit => return Ok(()),
                }
            }
            lanes.pump(&mut app.outbox, feed.at());
            tokio::select! {
                event = rx.recv() => match event {
                    Some(event) => pending = app.apply(event),
                    None => return Ok(()),
                },
                Some(done) = reports.recv() => {
                    pending = app.apply(AppEvent::Published { done, at: feed.at() });
                }
                // SIGINT or SIGTERM from outside (in raw mode Ctrl-C arrives as a key).
                _ = &mut stop_signal => return Ok(()),
                _ = beat.tick() => pending = app.apply(AppEvent::Tick { now: feed.at() }),
                _ = frame.tick() => {
                    pending = app.apply(AppEvent::Tick { now: feed.at() });
                    app.dropped = feed.dropped.load(Ordering::Relaxed);
                    terminal
                        .draw(|f| render(&app, f))
                        .map_err(|e| anyhow!("could not draw: {e}"))?;
                }
            }
            if app.quit && pending.is_empty() {
                return Ok(());
            }
        }
    }
    .await;
    stop.store(true, Ordering::Relaxed);
    drop(lanes);
    drop(rx);
    drop(driving);
    drop(terminal);
    restore_terminal();
    let _ = reader.join();
    if let Some(pad) = pad_reader {
        let _ = pad.join();
    }
    let _ = session.close().await;
    result
}
