//! Ports, ids, client sessions and the in-process router. Only 127.0.0.1 is ever used.

use std::time::{Duration, Instant};

use zenoh::{Session, Wait};

use crate::TIMEOUT;

// Ports, ids and the scouting-off session configuration are shared with the other suites.
pub use stoch_test_support::{endpoint, free_port, unique_id};

fn config(mode: &str, listen: &[String], connect: &[String]) -> zenoh::Config {
    stoch_test_support::zenoh_config(mode, listen, connect)
}

/// A peer session connected to `port` only (a robot listening there), listening on nothing.
pub fn peer_session(port: u16) -> Session {
    open(config("peer", &[], &[endpoint(port)]))
}

/// A peer session listening on 127.0.0.1:`port` and connecting to nothing: processes given
/// its endpoint connect to it directly.
pub fn listening_session(port: u16) -> Session {
    open(config("peer", &[endpoint(port)], &[]))
}

/// A client session of the router on `port`.
pub fn client_session(port: u16) -> Session {
    try_client_session(port).unwrap_or_else(|e| panic!("a test session opens: {e}"))
}

/// A client session of the router on `port`, or why it did not open (e.g. no router there).
pub fn try_client_session(port: u16) -> Result<Session, String> {
    zenoh::open(config("client", &[], &[endpoint(port)]))
        .wait()
        .map_err(|e| e.to_string())
}

fn open(config: zenoh::Config) -> Session {
    zenoh::open(config)
        .wait()
        .unwrap_or_else(|e| panic!("a test session opens: {e}"))
}

/// Blocks until something accepts TCP connections on 127.0.0.1:`port`.
pub fn wait_listening(port: u16, timeout: Duration) {
    let deadline = Instant::now() + timeout;
    let address = std::net::SocketAddr::from(([127, 0, 0, 1], port));
    while std::net::TcpStream::connect_timeout(&address, Duration::from_millis(200)).is_err() {
        assert!(
            Instant::now() < deadline,
            "nothing listened on 127.0.0.1:{port} within {timeout:?}"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// A Zenoh router (`mode: "router"`) in this process on 127.0.0.1, which can be closed and
/// reopened on the same port, as a restarted `zenohd` would be.
pub struct Router {
    port: u16,
    session: Option<Session>,
}

impl Router {
    /// A router on a free port.
    pub fn open() -> Router {
        Router::open_on(free_port())
    }

    /// A router on `port`, retrying while the port is still held (e.g. just after a close).
    pub fn open_on(port: u16) -> Router {
        let deadline = Instant::now() + TIMEOUT;
        loop {
            match zenoh::open(config("router", &[endpoint(port)], &[])).wait() {
                Ok(session) => {
                    return Router {
                        port,
                        session: Some(session),
                    }
                }
                Err(e) if Instant::now() < deadline => {
                    eprintln!("router on port {port} did not open yet ({e}); retrying");
                    std::thread::sleep(Duration::from_millis(100));
                }
                Err(e) => panic!("the router could not open on port {port}: {e}"),
            }
        }
    }

    pub fn port(&self) -> u16 {
        self.port
    }

    /// `tcp/127.0.0.1:<port>`, what clients connect to.
    pub fn endpoint(&self) -> String {
        endpoint(self.port)
    }

    /// The router's own session (e.g. to subscribe through it); `None` while closed.
    pub fn session(&self) -> Option<&Session> {
        self.session.as_ref()
    }

    /// Closes the router: every client loses its connection.
    pub fn close(&mut self) {
        if let Some(session) = self.session.take() {
            session
                .close()
                .wait()
                .unwrap_or_else(|e| panic!("the router closes: {e}"));
        }
    }

    /// Opens it again on the same port.
    pub fn reopen(&mut self) {
        self.close();
        *self = Router::open_on(self.port);
    }
}

impl Drop for Router {
    fn drop(&mut self) {
        if let Some(session) = self.session.take() {
            let _ = session.close().wait();
        }
    }
}
