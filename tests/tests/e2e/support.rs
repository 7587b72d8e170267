//! The support library itself: binaries located next to the test executable, with a clear
//! error when they are missing; the router carries samples, and reopens on its own port.

use std::time::{Duration, Instant};

use stoch_tests::bins::{bin_dir, check_fresh, find_in};
use stoch_tests::net::{client_session, try_client_session};
use stoch_tests::{unique_id, Router, TIMEOUT};
use zenoh::Wait;

#[test]
fn binaries_are_found_next_to_the_test_executable() {
    let dir = bin_dir();
    assert!(
        dir.join("deps").is_dir(),
        "{} is target/<profile>",
        dir.display()
    );
    for name in ["stoch-robot", "stoch-operator"] {
        let path = find_in(&dir, name).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(path.parent(), Some(dir.as_path()));
    }
    let err = find_in(&dir, "stoch-nothing").expect_err("no such binary");
    assert!(
        err.contains("build them first with `cargo build --workspace --bins`"),
        "{err}"
    );
}

#[test]
fn a_binary_older_than_its_sources_is_refused() {
    let dir = tempfile::tempdir().expect("temporary directory");
    let binary = dir.path().join("bin");
    std::fs::write(&binary, "").expect("write");
    let sources = dir.path().join("src");
    std::fs::create_dir_all(sources.join("nested")).expect("mkdir");
    assert!(
        check_fresh(&binary, std::slice::from_ref(&sources)).is_ok(),
        "no sources yet"
    );
    let later = std::time::SystemTime::now() + Duration::from_secs(5);
    let source = sources.join("nested/lib.rs");
    std::fs::write(&source, "").expect("write");
    std::fs::File::options()
        .write(true)
        .open(&source)
        .and_then(|f| f.set_modified(later))
        .expect("set the modification time");
    let err = check_fresh(&binary, &[sources]).expect_err("stale");
    assert!(
        err.contains("is older than") && err.contains("nested/lib.rs"),
        "{err}"
    );
    assert!(err.contains("cargo build --workspace --bins"), "{err}");
}

/// One sample from one client session to another, through the router on `port`.
fn ping_through(port: u16, key: &str) {
    let (a, b) = (client_session(port), client_session(port));
    let subscriber = b.declare_subscriber(key).wait().expect("subscriber");
    let publisher = a.declare_publisher(key).wait().expect("publisher");
    let deadline = Instant::now() + TIMEOUT;
    while !publisher
        .matching_status()
        .wait()
        .expect("matching")
        .matching()
    {
        assert!(Instant::now() < deadline, "the subscriber never matched");
        std::thread::sleep(Duration::from_millis(10));
    }
    publisher.put("ping").wait().expect("put");
    let sample = subscriber
        .recv_timeout(TIMEOUT)
        .expect("subscriber open")
        .expect("the ping arrives through the router");
    assert_eq!(sample.payload().to_bytes().as_ref(), b"ping");
    a.close().wait().expect("close");
    b.close().wait().expect("close");
}

#[test]
fn the_router_carries_samples_and_reopens_on_the_same_port() {
    let mut router = Router::open();
    let port = router.port();
    let key = format!("e2e/{}/ping", unique_id("router"));
    ping_through(port, &key);
    router.close();
    assert!(
        try_client_session(port).is_err(),
        "with the router closed, a client has nothing to connect to"
    );
    router.reopen();
    assert_eq!(router.port(), port);
    ping_through(port, &key);
}
