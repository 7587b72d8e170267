//! Real-time priority and locked memory for the loop thread, where permitted.

/// What could be enabled.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RealtimeReport {
    pub fifo_priority: Option<i32>,
    pub memory_locked: bool,
}

/// Tries SCHED_FIFO at `priority` for the calling thread and `mlockall`; logs plainly what was
/// not permitted (e.g. without CAP_SYS_NICE or `LimitRTPRIO`) and carries on either way.
pub fn try_enable(priority: i32) -> RealtimeReport {
    let param = libc::sched_param {
        sched_priority: priority,
    };
    // SAFETY: pthread_self is always valid; the parameter struct lives for the call.
    let rc = unsafe { libc::pthread_setschedparam(libc::pthread_self(), libc::SCHED_FIFO, &param) };
    let fifo_priority = if rc == 0 {
        tracing::info!("control loop runs at real-time priority SCHED_FIFO {priority}");
        Some(priority)
    } else {
        tracing::warn!(
            "real-time priority not permitted ({}); the loop runs at normal priority and its timing will be worse. \
             Grant it with `LimitRTPRIO=90` in the systemd unit or `ulimit -r 90`.",
            std::io::Error::from_raw_os_error(rc)
        );
        None
    };
    // SAFETY: mlockall takes flags only.
    let memory_locked = unsafe { libc::mlockall(libc::MCL_CURRENT | libc::MCL_FUTURE) } == 0;
    if memory_locked {
        tracing::info!("memory locked: the loop will not page-fault on swapped-out memory");
    } else {
        tracing::warn!(
            "locking memory not permitted ({}); page faults may delay ticks. Grant it with `LimitMEMLOCK=infinity`.",
            std::io::Error::last_os_error()
        );
    }
    RealtimeReport {
        fifo_priority,
        memory_locked,
    }
}
