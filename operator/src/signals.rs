//! Stopping on a signal: every subcommand that runs until stopped ends cleanly (exit 0, files
//! finished, terminal restored) on SIGINT, SIGTERM or SIGHUP, rather than dying by them.

use std::future::Future;

/// Installs the SIGINT, SIGTERM and SIGHUP handlers now and returns a future that resolves on
/// the first of them (SIGINT only off Unix).
///
/// The handlers are installed when this is *called*, not when the future is first polled: a
/// `select!` that finds another branch ready may not poll it for a while, and until a handler
/// is installed the default action of SIGTERM kills the process with a half-written file.
/// Must be called inside the Tokio runtime.
pub fn stop_requested() -> impl Future<Output = ()> {
    #[cfg(unix)]
    {
        use tokio::signal::unix::{signal, SignalKind};
        let handlers = [
            signal(SignalKind::interrupt()),
            signal(SignalKind::terminate()),
            signal(SignalKind::hangup()),
        ];
        async move {
            match handlers {
                [Ok(mut int), Ok(mut term), Ok(mut hangup)] => {
                    tokio::select! {
                        _ = int.recv() => {}
                        _ = term.recv() => {}
                        _ = hangup.recv() => {}
                    }
                }
                _ => {
                    tracing::warn!("could not install the signal handlers; only Ctrl-C stops");
                    let _ = tokio::signal::ctrl_c().await;
                }
            }
        }
    }
    #[cfg(not(unix))]
    {
        async {
            let _ = tokio::signal::ctrl_c().await;
        }
    }
}
