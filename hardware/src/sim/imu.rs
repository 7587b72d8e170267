//! Register-level MPU-9150 (MPU-6050 core) and AK8975.
//!
//! The MPU powers up asleep (PWR_MGMT_1 = 0x40), answers WHO_AM_I 0x68, scales its samples by the
//! configured ranges, and auto-increments through bursts. Awake, it filters the true signals at
//! every physics substep with the low-pass that CONFIG selects ([`MpuDlpf`]), takes a sample at
//! the rate SMPLRT_DIV sets, latches it in the data registers and, when USER_CTRL and FIFO_EN say
//! so, appends it to the FIFO ([`MpuFifo`]), which FIFO_COUNT and FIFO_R_W read out. The AK8975 only answers while the MPU's
//! bypass is on and its I2C master is off; a single measurement (CNTL = 1) takes 7.3 ms of
//! simulated time, sets ST1 DRDY, and reading the data clears DRDY.

use super::device::RegisterDevice;
use super::mpu_dlpf::{gyro_output_rate_hz, MpuDlpf};
use super::mpu_fifo::MpuFifo;
use crate::drivers::ak8975::{reg as ak_reg, ST1_DRDY, ST2_HOFL, UT_PER_LSB, WIA_VALUE};
use crate::drivers::mpu9150::{
    fifo_en, reg, user_ctrl, BYPASS_EN, PWR_SLEEP, STANDARD_GRAVITY_MPS2, WHO_AM_I_VALUE,
};

const PWR_DEVICE_RESET: u8 = 0x80;
const DATA_REGS: core::ops::RangeInclusive<u8> = reg::ACCEL_XOUT_H..=0x48;
/// INT_STATUS bits: FIFO overflow, data ready.
const INT_FIFO_OFLOW: u8 = 0x10;
const INT_DATA_RDY: u8 = 0x01;
/// USER_CTRL's self-clearing reset bits (signal paths, I2C master, FIFO).
const USER_CTRL_RESET_BITS: u8 = 0x07;
/// Slack on the sample clock, so that sums of equal steps land on the sample instant.
const SAMPLE_CLOCK_SLACK_S: f64 = 1e-9;
/// Time of one AK8975 single measurement.
pub const AK_MEASUREMENT_S: f64 = 0.0073;

/// The MPU-9150's accel/gyro registers.
#[derive(Clone, Debug)]
pub struct MpuModel {
    regs: [u8; 128],
    pointer: u8,
    has_sample: bool,
    data_ready: bool,
    dlpf: MpuDlpf,
    fifo: MpuFifo,
    /// Time since the last sample, on the chip's own sample clock.
    since_sample_s: f64,
}

impl MpuModel {
    pub fn new() -> Self {
        let mut regs = [0u8; 128];
        regs[usize::from(reg::PWR_MGMT_1)] = PWR_SLEEP;
        regs[usize::from(reg::WHO_AM_I)] = WHO_AM_I_VALUE;
        MpuModel {
            regs,
            pointer: 0,
            has_sample: false,
            data_ready: false,
            dlpf: MpuDlpf::default(),
            fifo: MpuFifo::new(),
            since_sample_s: 0.0,
        }
    }

    pub fn register(&self, address: u8) -> u8 {
        self.regs[usize::from(address & 0x7F)]
    }

    pub fn is_awake(&self) -> bool {
        self.register(reg::PWR_MGMT_1) & PWR_SLEEP == 0
    }

    pub fn bypass_enabled(&self) -> bool {
        self.register(reg::INT_PIN_CFG) & BYPASS_EN != 0
            && self.register(reg::USER_CTRL) & user_ctrl::I2C_MST_EN == 0
    }

    /// True when awake without a sample yet: the world should sample now.
    pub fn wants_sample(&self) -> bool {
        self.is_awake() && !self.has_sample
    }

    /// The time between samples: the gyro output rate divided by 1 + SMPLRT_DIV.
    pub fn sample_period_s(&self) -> f64 {
        let divider = 1.0 + f64::from(self.register(reg::SMPLRT_DIV));
        divider / gyro_output_rate_hz(self.register(reg::CONFIG))
    }

    /// Bytes waiting in the FIFO.
    pub fn fifo_len(&self) -> usize {
        self.fifo.len()
    }

    /// Feeds `dt_s` of the true specific force and rate (sensor frame, bias included) through
    /// the low-pass and runs the sample clock. True when a sample is due: the caller adds the
    /// noise to [`MpuModel::filtered`] and hands it to [`MpuModel::record_sample`]. A sample
    /// period shorter than `dt_s` gives one sample per call.
    pub fn sense(&mut self, dt_s: f64, accel_mps2: [f64; 3], gyro_rad_s: [f64; 3]) -> bool {
        if !self.is_awake() {
            return false;
        }
        self.dlpf
            .step(self.register(reg::CONFIG), dt_s, accel_mps2, gyro_rad_s);
        self.since_sample_s += dt_s;
        let period_s = self.sample_period_s();
        if self.since_sample_s + SAMPLE_CLOCK_SLACK_S < period_s {
            return false;
        }
        self.since_sample_s -= period_s;
        if self.since_sample_s + SAMPLE_CLOCK_SLACK_S >= period_s {
            self.since_sample_s = 0.0;
        }
        true
    }

    /// The low-pass output now (accel, gyro).
    pub fn filtered(&self) -> ([f64; 3], [f64; 3]) {
        self.dlpf.output()
    }

    /// Makes the low-pass pass these values as if they had been steady (a chip that just woke
    /// has no history).
    pub fn prime_filter(&mut self, accel_mps2: [f64; 3], gyro_rad_s: [f64; 3]) {
        self.dlpf.prime(accel_mps2, gyro_rad_s);
    }

    /// Forgets the filter's history (the body was moved by hand, not by physics).
    pub fn reset_filter(&mut self) {
        self.dlpf.reset();
    }

    /// Latches a sample and, if the FIFO is on, appends the channels FIFO_EN selects, in
    /// register order (accel, temperature, gyro x, y, z).
    pub fn record_sample(
        &mut self,
        accel_mps2: [f64; 3],
        gyro_rad_s: [f64; 3],
        temperature_c: f64,
    ) {
        self.set_sample(accel_mps2, gyro_rad_s, temperature_c);
        if !self.is_awake() || self.register(reg::USER_CTRL) & user_ctrl::FIFO_EN == 0 {
            return;
        }
        let enabled = self.register(reg::FIFO_EN);
        let data = usize::from(reg::ACCEL_XOUT_H);
        let channels = [
            (fifo_en::ACCEL, data, 6),
            (fifo_en::TEMP, data + 6, 2),
            (fifo_en::XG, data + 8, 2),
            (fifo_en::YG, data + 10, 2),
            (fifo_en::ZG, data + 12, 2),
        ];
        for (bit, at, len) in channels {
            if enabled & bit != 0 {
                self.fifo.push(&self.regs[at..at + len]);
            }
        }
    }

    /// Latches one sample (SI units, sensor frame) into the data registers, if awake.
    pub fn set_sample(&mut self, accel_mps2: [f64; 3], gyro_rad_s: [f64; 3], temperature_c: f64) {
        if !self.is_awake() {
            return;
        }
        let afs = (self.register(reg::ACCEL_CONFIG) >> 3) & 0x03;
        let fs = (self.register(reg::GYRO_CONFIG) >> 3) & 0x03;
        let accel_lsb = 16384.0 / f64::from(1u16 << afs) / STANDARD_GRAVITY_MPS2;
        let gyro_lsb = 131.0 / f64::from(1u16 << fs);
        let mut words = [0i16; 7];
        for axis in 0..3 {
            words[axis] = saturate(accel_mps2[axis] * accel_lsb);
            words[4 + axis] = saturate(gyro_rad_s[axis].to_degrees() * gyro_lsb);
        }
        words[3] = saturate((temperature_c - 35.0) * 340.0);
        for (i, word) in words.iter().enumerate() {
            let at = usize::from(reg::ACCEL_XOUT_H) + 2 * i;
            self.regs[at..at + 2].copy_from_slice(&word.to_be_bytes());
        }
        self.has_sample = true;
        self.data_ready = true;
    }

    fn read_register(&mut self, register: u8) -> u8 {
        match register {
            reg::FIFO_COUNT_H => (self.fifo.len() >> 8) as u8,
            reg::FIFO_COUNT_L => (self.fifo.len() & 0xFF) as u8,
            reg::FIFO_R_W => self.fifo.pop(),
            reg::INT_STATUS => {
                let overflow = if self.fifo.take_overflow() {
                    INT_FIFO_OFLOW
                } else {
                    0
                };
                let ready = if core::mem::take(&mut self.data_ready) {
                    INT_DATA_RDY
                } else {
                    0
                };
                overflow | ready
            }
            r => self.register(r),
        }
    }

    fn write_register(&mut self, register: u8, value: u8) {
        match register {
            reg::PWR_MGMT_1 if value & PWR_DEVICE_RESET != 0 => *self = MpuModel::new(),
            reg::PWR_MGMT_1 => {
                self.regs[usize::from(register)] = value;
                if !self.is_awake() {
                    self.has_sample = false;
                    self.since_sample_s = 0.0;
                    self.dlpf.reset();
                }
            }
            reg::USER_CTRL => {
                if value & user_ctrl::FIFO_RESET != 0 {
                    self.fifo.clear();
                }
                self.regs[usize::from(register)] = value & !USER_CTRL_RESET_BITS;
            }
            reg::WHO_AM_I | reg::FIFO_COUNT_H | reg::FIFO_COUNT_L | reg::FIFO_R_W => {}
            reg::INT_STATUS => {}
            r if DATA_REGS.contains(&r) => {}
            r => self.regs[usize::from(r & 0x7F)] = value,
        }
    }
}

impl Default for MpuModel {
    fn default() -> Self {
        Self::new()
    }
}

fn saturate(value: f64) -> i16 {
    value
        .round()
        .clamp(f64::from(i16::MIN), f64::from(i16::MAX)) as i16
}

impl RegisterDevice for MpuModel {
    fn set_pointer(&mut self, pointer: u8) {
        self.pointer = pointer;
    }

    fn write_data(&mut self, byte: u8) {
        self.write_register(self.pointer, byte);
        self.pointer = self.pointer.wrapping_add(1) & 0x7F;
    }

    /// Bursts auto-increment, except from FIFO_R_W, which a burst drains byte by byte.
    fn read_data(&mut self) -> u8 {
        let value = self.read_register(self.pointer);
        if self.pointer != reg::FIFO_R_W {
            self.pointer = self.pointer.wrapping_add(1) & 0x7F;
        }
        value
    }
}

/// The AK8975's registers and its measurement timer.
#[derive(Clone, Debug)]
pub struct AkModel {
    regs: [u8; 32],
    pointer: u8,
    remaining_s: Option<f64>,
}

impl AkModel {
    pub fn new() -> Self {
        let mut regs = [0u8; 32];
        regs[usize::from(ak_reg::WIA)] = WIA_VALUE;
        regs[0x10..0x13].fill(0x80); // ASA: sensitivity factor 1.0
        AkModel {
            regs,
            pointer: 0,
            remaining_s: None,
        }
    }

    /// Runs the measurement timer; when a measurement completes, latches `field_ut` (AK axes).
    pub fn advance(&mut self, dt_s: f64, field_ut: [f64; 3]) {
        let Some(remaining) = self.remaining_s else {
            return;
        };
        if remaining > dt_s {
            self.remaining_s = Some(remaining - dt_s);
            return;
        }
        self.remaining_s = None;
        let mut overflow = false;
        for (axis, value) in field_ut.iter().enumerate() {
            let counts = (value / UT_PER_LSB).round();
            overflow |= counts.abs() > 4095.0;
            let word = counts.clamp(-4095.0, 4095.0) as i16;
            let at = usize::from(ak_reg::HXL) + 2 * axis;
            self.regs[at..at + 2].copy_from_slice(&word.to_le_bytes());
        }
        self.regs[0x09] = if overflow { ST2_HOFL } else { 0 };
        self.regs[usize::from(ak_reg::ST1)] = ST1_DRDY;
        self.regs[usize::from(ak_reg::CNTL)] = 0; // back to power-down
    }

    pub fn measuring(&self) -> bool {
        self.remaining_s.is_some()
    }
}

impl Default for AkModel {
    fn default() -> Self {
        Self::new()
    }
}

impl RegisterDevice for AkModel {
    fn set_pointer(&mut self, pointer: u8) {
        self.pointer = pointer & 0x1F;
    }

    fn write_data(&mut self, byte: u8) {
        if self.pointer == ak_reg::CNTL {
            self.regs[usize::from(ak_reg::CNTL)] = byte & 0x0F;
            self.remaining_s = (byte & 0x0F == 0x01).then_some(AK_MEASUREMENT_S);
        }
        self.pointer = (self.pointer + 1) & 0x1F;
    }

    fn read_data(&mut self) -> u8 {
        let value = self.regs[usize::from(self.pointer)];
        if (ak_reg::HXL..=0x09).contains(&self.pointer) {
            self.regs[usize::from(ak_reg::ST1)] &= !ST1_DRDY;
        }
        self.pointer = (self.pointer + 1) & 0x1F;
        value
    }
}
