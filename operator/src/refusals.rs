//! Zenoh reports a link the robot refused (a wrong password or certificate) only as a
//! multi-line transport dump in its logs, and the command then fails with "no robot
//! answered". This layer notes such refusals, whatever the log level, so that the one-sentence
//! error can say what most likely went wrong instead of printing the dump.

use std::sync::atomic::{AtomicU64, Ordering};
use tracing::{Event, Level, Subscriber};
use tracing_subscriber::layer::{Context, Layer};

static REFUSED_LINKS: AtomicU64 = AtomicU64::new(0);

/// The tracing layer that counts refused link openings.
pub struct RefusalCounter;

impl<S: Subscriber> Layer<S> for RefusalCounter {
    fn on_event(&self, event: &Event<'_>, _ctx: Context<'_, S>) {
        let meta = event.metadata();
        if *meta.level() <= Level::WARN
            && meta
                .target()
                .starts_with("zenoh_transport::unicast::establishment")
        {
            REFUSED_LINKS.fetch_add(1, Ordering::Relaxed);
        }
    }
}

/// How many link openings the other side refused so far in this process.
pub fn refused_links() -> u64 {
    REFUSED_LINKS.load(Ordering::Relaxed)
}

/// The sentence to add to an error when links were refused, if any were.
pub fn hint() -> Option<String> {
    let n = refused_links();
    (n > 0).then(|| {
        format!(
            "the other side refused to open the link ({n} times): check --user and \
             --password, or the TLS certificate and key (-v shows zenoh's own messages)"
        )
    })
}
