//! A TCP proxy between one reader's session and the robot that paces the robot-to-reader
//! direction to a fixed rate (a slow radio link) and passes the other direction at full speed.
//!
//! The proxy reads from the robot only as fast as it may forward, through a socket whose
//! receive buffer is a few KiB, so the robot's own TCP send buffer and then zenoh's queue for
//! this reader fill, as behind a real slow link; nothing is buffered in the proxy itself.

use std::io::{Read, Write};
use std::net::{Shutdown, SocketAddr, TcpListener, TcpStream};
use std::os::fd::FromRawFd;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// The receive buffer asked for on the robot side (the kernel doubles it).
const UPSTREAM_RCVBUF_BYTES: libc::c_int = 4096;
/// What one paced read forwards at most.
const CHUNK_BYTES: usize = 512;
/// The most a link that was idle may send at once: 50 ms of its rate.
const BURST: Duration = Duration::from_millis(50);

/// The proxy; dropping it closes every connection through it.
pub struct PacedProxy {
    port: u16,
    stop: Arc<AtomicBool>,
    /// Robot-to-reader bytes forwarded so far.
    pub forwarded: Arc<AtomicU64>,
    streams: Arc<Mutex<Vec<TcpStream>>>,
    accept: Option<JoinHandle<()>>,
}

impl PacedProxy {
    /// Listens on a free port of 127.0.0.1 and forwards each connection to `robot_port`,
    /// robot-to-reader at `rate_bytes_s`.
    pub fn start(robot_port: u16, rate_bytes_s: f64) -> Result<PacedProxy, String> {
        let fail = |e: std::io::Error| format!("the paced proxy cannot listen on 127.0.0.1: {e}");
        let listener = TcpListener::bind("127.0.0.1:0").map_err(fail)?;
        let port = listener.local_addr().map_err(fail)?.port();
        listener.set_nonblocking(true).map_err(fail)?;
        let stop = Arc::new(AtomicBool::new(false));
        let forwarded = Arc::new(AtomicU64::new(0));
        let streams = Arc::new(Mutex::new(Vec::new()));
        let (flag, count, held) = (stop.clone(), forwarded.clone(), streams.clone());
        let accept = std::thread::spawn(move || {
            while !flag.load(Ordering::Relaxed) {
                match listener.accept() {
                    Ok((reader, _)) => {
                        let _ = reader.set_nonblocking(false);
                        connect_pair(reader, robot_port, rate_bytes_s, &flag, &count, &held);
                    }
                    Err(_) => std::thread::sleep(Duration::from_millis(10)),
                }
            }
        });
        Ok(PacedProxy {
            port,
            stop,
            forwarded,
            streams,
            accept: Some(accept),
        })
    }

    /// `tcp/127.0.0.1:<port>`: what the slow reader connects to.
    pub fn endpoint(&self) -> String {
        crate::endpoint(self.port)
    }
}

impl Drop for PacedProxy {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Ok(streams) = self.streams.lock() {
            for s in streams.iter() {
                let _ = s.shutdown(Shutdown::Both);
            }
        }
        if let Some(accept) = self.accept.take() {
            let _ = accept.join();
        }
    }
}

/// Opens the robot side with a small receive buffer and starts both directions.
fn connect_pair(
    reader: TcpStream,
    robot_port: u16,
    rate_bytes_s: f64,
    stop: &Arc<AtomicBool>,
    forwarded: &Arc<AtomicU64>,
    held: &Arc<Mutex<Vec<TcpStream>>>,
) {
    let Some(robot) = connect_small_rcvbuf(robot_port) else {
        let _ = reader.shutdown(Shutdown::Both);
        return;
    };
    let clones = (reader.try_clone(), robot.try_clone());
    let (Ok(reader_up), Ok(robot_up)) = clones else {
        return;
    };
    if let Ok(mut v) = held.lock() {
        v.extend(
            [reader.try_clone(), robot.try_clone()]
                .into_iter()
                .flatten(),
        );
    }
    let (flag, count) = (stop.clone(), forwarded.clone());
    std::thread::spawn(move || paced_copy(robot, reader, rate_bytes_s, &flag, &count));
    std::thread::spawn(move || plain_copy(reader_up, robot_up));
}

/// A TCP connection to 127.0.0.1:`port` whose receive buffer was set before connecting, so
/// the window it advertises stays small.
fn connect_small_rcvbuf(port: u16) -> Option<TcpStream> {
    // SAFETY: plain socket calls on a descriptor this function owns until it is wrapped.
    unsafe {
        let fd = libc::socket(libc::AF_INET, libc::SOCK_STREAM | libc::SOCK_CLOEXEC, 0);
        if fd < 0 {
            return None;
        }
        let size = UPSTREAM_RCVBUF_BYTES;
        libc::setsockopt(
            fd,
            libc::SOL_SOCKET,
            libc::SO_RCVBUF,
            (&size as *const libc::c_int).cast(),
            std::mem::size_of::<libc::c_int>() as libc::socklen_t,
        );
        let stream = TcpStream::from_raw_fd(fd);
        let address = SocketAddr::from(([127, 0, 0, 1], port));
        let SocketAddr::V4(v4) = address else {
            return None;
        };
        let sin = libc::sockaddr_in {
            sin_family: libc::AF_INET as libc::sa_family_t,
            sin_port: v4.port().to_be(),
            sin_addr: libc::in_addr {
                s_addr: u32::from(*v4.ip()).to_be(),
            },
            sin_zero: [0; 8],
        };
        let rc = libc::connect(
            fd,
            (&sin as *const libc::sockaddr_in).cast(),
            std::mem::size_of::<libc::sockaddr_in>() as libc::socklen_t,
        );
        (rc == 0).then_some(stream)
    }
}

/// Robot to reader at `rate_bytes_s`, with at most [`BURST`] of credit after an idle spell.
fn paced_copy(
    mut from: TcpStream,
    mut to: TcpStream,
    rate_bytes_s: f64,
    stop: &AtomicBool,
    forwarded: &AtomicU64,
) {
    let mut buf = [0u8; CHUNK_BYTES];
    let mut next = Instant::now();
    while !stop.load(Ordering::Relaxed) {
        if let Some(wait) = next.checked_duration_since(Instant::now()) {
            std::thread::sleep(wait);
        }
        let n = match from.read(&mut buf) {
            Ok(0) | Err(_) => break,
            Ok(n) => n,
        };
        if to.write_all(&buf[..n]).is_err() {
            break;
        }
        forwarded.fetch_add(n as u64, Ordering::Relaxed);
        let floor = Instant::now().checked_sub(BURST).unwrap_or(next);
        next = next.max(floor) + Duration::from_secs_f64(n as f64 / rate_bytes_s);
    }
    let _ = to.shutdown(Shutdown::Both);
    let _ = from.shutdown(Shutdown::Both);
}

/// Reader to robot, at full speed.
fn plain_copy(mut from: TcpStream, mut to: TcpStream) {
    let _ = std::io::copy(&mut from, &mut to);
    let _ = to.shutdown(Shutdown::Both);
    let _ = from.shutdown(Shutdown::Both);
}
