//! Fault detection: bus errors counted, sensor faults debounced, stuck joints timed, and a
//! servo board that keeps failing escalated to an e-stop (docs/safety.md, section Faults).

use super::config::SafetyConfig;
use super::events::{FaultCode, FaultSet, LoopEvent};
use stoch_hardware::{JointReading, ReadReport, JOINT_COUNT};

/// Debounces a boolean health signal: raised after `ticks` bad in a row, cleared after `ticks` good.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
struct Debounce {
    bad: u32,
    good: u32,
}

impl Debounce {
    /// Returns Some(true) to raise, Some(false) to clear, None for no change.
    fn update(&mut self, ok: bool, ticks: u32, active: bool) -> Option<bool> {
        if ok {
            self.bad = 0;
            self.good = self.good.saturating_add(1);
            (active && self.good >= ticks).then_some(false)
        } else {
            self.good = 0;
            self.bad = self.bad.saturating_add(1);
            (!active && self.bad >= ticks).then_some(true)
        }
    }
}

/// One tick's commands for the stuck-joint check ([`FaultMonitor::on_tracking`]), rad.
#[derive(Clone, Copy, Debug)]
pub struct Tracking<'a> {
    /// What the mode commanded, before the loop's gate.
    pub asked: &'a [f64; JOINT_COUNT],
    /// What the gate sent to the servos.
    pub sent: &'a [f64; JOINT_COUNT],
    /// The lead limit (0: off).
    pub lead_rad: f64,
}

/// Tracks every fault and the bus error counters reported in `telemetry/loop`.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FaultMonitor {
    sensor_ticks: u32,
    failures_to_estop: u32,
    stuck_error_rad: f64,
    stuck_time_s: f64,
    active: FaultSet,
    raised_this_tick: FaultSet,
    servo_failures: u32,
    encoders: [Debounce; JOINT_COUNT],
    imu: Debounce,
    adcs: Debounce,
    stuck_for_s: [f64; JOINT_COUNT],
    pub i2c_errors: u64,
    pub spi_errors: u64,
}

impl FaultMonitor {
    pub fn new(config: &SafetyConfig) -> Self {
        FaultMonitor {
            sensor_ticks: config.sensor_fault_ticks,
            failures_to_estop: config.servo_failures_to_estop,
            stuck_error_rad: config.stuck_joint_error_deg.to_radians(),
            stuck_time_s: config.stuck_joint_time_s,
            active: FaultSet::default(),
            raised_this_tick: FaultSet::default(),
            servo_failures: 0,
            encoders: [Debounce::default(); JOINT_COUNT],
            imu: Debounce::default(),
            adcs: Debounce::default(),
            stuck_for_s: [0.0; JOINT_COUNT],
            i2c_errors: 0,
            spi_errors: 0,
        }
    }

    pub fn active(&self) -> FaultSet {
        self.active
    }

    /// Faults raised since the last call: the mode machine reacts to each rising edge once,
    /// including those of the previous tick's servo write.
    pub fn take_raised(&mut self) -> FaultSet {
        std::mem::take(&mut self.raised_this_tick)
    }

    fn apply(&mut self, fault: FaultCode, change: Option<bool>, emit: &mut impl FnMut(LoopEvent)) {
        match change {
            Some(true) if self.active.insert(fault) => {
                self.raised_this_tick.insert(fault);
                emit(LoopEvent::FaultRaised(fault));
            }
            Some(false) if self.active.remove(fault) => emit(LoopEvent::FaultCleared(fault)),
            _ => {}
        }
    }

    /// Counts and debounces the errors of one sensor read.
    pub fn on_read(&mut self, report: &ReadReport, emit: &mut impl FnMut(LoopEvent)) {
        let ticks = self.sensor_ticks;
        self.spi_errors += u64::from(report.encoder_bus.is_some());
        for joint in 0..JOINT_COUNT {
            let ok = report.encoder_bus.is_none() && report.encoders[joint].is_none();
            self.spi_errors += u64::from(report.encoders[joint].is_some());
            let fault = FaultCode::Encoder(joint as u8);
            let change = self.encoders[joint].update(ok, ticks, self.active.contains(fault));
            self.apply(fault, change, emit);
        }
        let i2c = [
            report.imu,
            report.magnetometer,
            report.limit_adcs[0],
            report.limit_adcs[1],
        ];
        self.i2c_errors += i2c.iter().filter(|e| e.is_some()).count() as u64;
        let change = self.imu.update(
            report.imu.is_none(),
            ticks,
            self.active.contains(FaultCode::ImuLost),
        );
        self.apply(FaultCode::ImuLost, change, emit);
        let adcs_ok = report.limit_adcs.iter().all(Option::is_none);
        let change = self.adcs.update(
            adcs_ok,
            ticks,
            self.active.contains(FaultCode::LimitSwitches),
        );
        self.apply(FaultCode::LimitSwitches, change, emit);
    }

    /// Records one servo-board write: `attempts` transactions were tried, `ok` if one succeeded.
    pub fn on_servo_write(&mut self, attempts: u32, ok: bool, emit: &mut impl FnMut(LoopEvent)) {
        let failed_attempts = if ok {
            attempts.saturating_sub(1)
        } else {
            attempts
        };
        self.i2c_errors += u64::from(failed_attempts);
        self.servo_failures = if ok {
            0
        } else {
            self.servo_failures.saturating_add(1)
        };
        let change = if ok {
            Some(false)
        } else if self.servo_failures >= self.failures_to_estop {
            Some(true)
        } else {
            None
        };
        self.apply(FaultCode::ServoBoard, change, emit);
    }

    /// Whether `joint`, read at `measured_rad`, is further from its commands than a joint that
    /// follows them can be ([`FaultMonitor::on_tracking`] says which bounds).
    fn behind(&self, tracking: &Tracking<'_>, joint: usize, measured_rad: f64) -> bool {
        let asked_far = (tracking.asked[joint] - measured_rad).abs() > self.stuck_error_rad;
        let lead = tracking.lead_rad;
        // A hold that binds sends the reading ± the lead exactly, up to rounding.
        let sent_far = lead > 0.0 && (tracking.sent[joint] - measured_rad).abs() > lead + 1e-9;
        asked_far || sent_far
    }

    /// Compares commanded and measured joints while the servos are driven (`None` with outputs
    /// off, which resets the timers and clears stuck-joint faults). `tracking.asked` is the
    /// mode's command before the loop's gate, held to `stuck_joint_error_deg`. With the lead
    /// limit on, `tracking.sent` (what the gate let out) is also held to the lead: the gate
    /// keeps a healthy joint within it, so a joint that stays further from what it was sent does
    /// not follow, or its encoder reads it wrongly (an offset error between the lead and the
    /// stuck bound freezes the command without taking the mode's target 25° away).
    pub fn on_tracking(
        &mut self,
        tracking: Option<Tracking<'_>>,
        measured: &[JointReading; JOINT_COUNT],
        dt_s: f64,
        emit: &mut impl FnMut(LoopEvent),
    ) {
        for (joint, reading) in measured.iter().enumerate() {
            let fault = FaultCode::StuckJoint(joint as u8);
            let behind = tracking
                .filter(|_| reading.valid)
                .map(|t| self.behind(&t, joint, reading.angle_rad));
            match behind {
                Some(true) => {
                    self.stuck_for_s[joint] += dt_s;
                    if self.stuck_for_s[joint] >= self.stuck_time_s {
                        self.apply(fault, Some(true), emit);
                    }
                }
                // Leaky: a joint that only now and then comes within the bound (a periodic
                // command sweeping past a jammed joint) still accumulates stuck time.
                Some(false) => {
                    self.stuck_for_s[joint] = (self.stuck_for_s[joint] - dt_s).max(0.0);
                    if self.stuck_for_s[joint] == 0.0 {
                        self.apply(fault, Some(false), emit);
                    }
                }
                // Unknown: an invalid reading keeps the timer; outputs off clears everything.
                None if tracking.is_none() => {
                    self.stuck_for_s[joint] = 0.0;
                    self.apply(fault, Some(false), emit);
                }
                None => {}
            }
        }
    }
}
