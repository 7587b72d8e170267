//! The dashboard's I/O shell: terminal set-up and restore (also from a panic hook), a thread
//! reading crossterm events, zenoh callbacks, the heartbeat and round-trip tasks, all feeding
//! one channel into [`App::apply`], whose effects are carried out here.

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
use stoch_protocol::{Command, Heartbeat, Info, Keys, WireMessage};
use tokio::sync::{mpsc, watch};
use tokio::time::Instant;
use zenoh::Session;

use super::app::{App, AppEvent, Effect};
use super::render::render;
use super::DashboardOptions;
use crate::link::{
    declare_operator_token, publish, subscribe_robot, Discovery, RobotSubscriptions,
};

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

/// Heartbeats to whichever robot `robot` names, at `hz`, until the task is dropped; `seq`
/// starts at 0 and goes up by one per heartbeat. The first failure of a run of failures goes to
/// `on_error`.
pub async fn heartbeat_loop(
    session: Session,
    operator: String,
    hz: f64,
    robot: watch::Receiver<Option<String>>,
    on_error: impl Fn(String),
) {
    let mut interval = tokio::time::interval(Duration::from_secs_f64(1.0 / hz));
    interval.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Skip);
    let mut seq = 0u64;
    let mut failing = false;
    loop {
        interval.tick().await;
        let keys = robot.borrow().as_deref().and_then(|r| Keys::new(r).ok());
        let Some(keys) = keys else { continue };
        let hb = Command::Heartbeat(Heartbeat {
            operator: operator.clone(),
            seq,
        });
        seq += 1;
        match publish(&session, &keys, &hb).await {
            Ok(()) => failing = false,
            Err(e) if !failing => {
                failing = true;
                on_error(format!("heartbeat failed: {e:#}"));
            }
            Err(_) => {}
        }
    }
}

fn spawn_heartbeat(
    session: Session,
    operator: String,
    hz: f64,
    robot: watch::Receiver<Option<String>>,
    feed: Feed,
) {
    tokio::spawn(heartbeat_loop(session, operator, hz, robot, move |e| {
        feed.notice(e)
    }));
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
    keys: Keys,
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
        keys,
        _subscriptions: subscriptions,
        _token: token,
    })
}

/// Resolves on SIGINT or (on Unix) SIGTERM, so that the terminal is restored then too.
pub(crate) async fn stop_requested() {
    #[cfg(unix)]
    {
        use tokio::signal::unix::{signal, SignalKind};
        match signal(SignalKind::terminate()) {
            Ok(mut term) => {
                tokio::select! {
                    _ = tokio::signal::ctrl_c() => {}
                    _ = term.recv() => {}
                }
            }
            Err(_) => {
                let _ = tokio::signal::ctrl_c().await;
            }
        }
    }
    #[cfg(not(unix))]
    {
        let _ = tokio::signal::ctrl_c().await;
    }
}

/// Runs the dashboard on this terminal until `q`.
pub async fn run(options: DashboardOptions) -> Result<()> {
    options.validate()?;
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
    spawn_heartbeat(
        session.clone(),
        options.operator.clone(),
        options.heartbeat_hz,
        robot_rx.clone(),
        feed.clone(),
    );
    spawn_rtt(session.clone(), robot_rx, feed.clone());

    let mut app = App::new(options.operator.clone(), options.robot.clone());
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
    let mut frame = tokio::time::interval(FRAME);
    frame.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Skip);

    let stop_signal = stop_requested();
    tokio::pin!(stop_signal);
    let result: Result<()> = async {
        loop {
            for effect in std::mem::take(&mut pending) {
                match effect {
                    Effect::Publish(command) => match &driving {
                        Some(d) => {
                            if let Err(e) = publish(&session, &d.keys, &command).await {
                                let _ = app.apply(AppEvent::Notice {
                                    text: format!("{e:#}"),
                                    at: feed.at(),
                                });
                            }
                        }
                        None => {
                            let _ = app.apply(AppEvent::Notice {
                                text: "not connected to a robot; command not sent".to_string(),
                                at: feed.at(),
                            });
                        }
                    },
                    Effect::SelectRobot(robot) => {
                        driving = None;
                        match drive(&session, &robot, &options.operator, &feed).await {
                            Ok(d) => driving = Some(d),
                            Err(e) => feed.notice(format!("{e:#}")),
                        }
                        robot_tx.send_replace(Some(robot));
                    }
                    Effect::Quit => return Ok(()),
                }
            }
            tokio::select! {
                event = rx.recv() => match event {
                    Some(event) => pending = app.apply(event),
                    None => return Ok(()),
                },
                // SIGINT or SIGTERM from outside (in raw mode Ctrl-C arrives as a key).
                _ = &mut stop_signal => return Ok(()),
                _ = frame.tick() => {
                    app.apply(AppEvent::Tick { now: feed.at() });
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
    drop(rx);
    drop(driving);
    drop(terminal);
    restore_terminal();
    let _ = reader.join();
    let _ = session.close().await;
    result
}
