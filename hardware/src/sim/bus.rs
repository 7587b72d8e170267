//! The simulated bus handles: [`SimI2c`] and [`SimSpi`] implement the embedded-hal 1.0 traits on
//! a shared [`SimWorld`], so the real drivers run on it unchanged.
//!
//! The world sits behind an `Arc<Mutex<_>>`: only the loop thread and tests touch it, each
//! transaction holds the lock for microseconds, and a poisoned lock (a panicking test) is
//! recovered because the world is plain data.

use std::sync::{Arc, Mutex, MutexGuard, PoisonError};

use embedded_hal::i2c::{self, ErrorKind, I2c, Operation};
use embedded_hal::spi::{self, SpiDevice};

use super::device::RegisterDevice;
use super::pca9685::ALL_CALL_ADDRESS;
use super::world::SimWorld;
use crate::error::{BusErrorClass, NACK_ADDRESS};

/// What the simulated bus can answer instead of data.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SimBusError {
    /// No device acknowledged the address (none there, or a NACK fault).
    Nack,
    /// The transfer timed out (a timeout fault).
    Timeout,
    /// The SPI transfer failed (an SPI fault).
    SpiFailure,
}

impl core::fmt::Display for SimBusError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            SimBusError::Nack => "no acknowledge",
            SimBusError::Timeout => "timed out",
            SimBusError::SpiFailure => "SPI transfer failed",
        })
    }
}

impl i2c::Error for SimBusError {
    fn kind(&self) -> ErrorKind {
        match self {
            SimBusError::Nack => NACK_ADDRESS,
            SimBusError::Timeout | SimBusError::SpiFailure => ErrorKind::Other,
        }
    }
}

impl spi::Error for SimBusError {
    fn kind(&self) -> spi::ErrorKind {
        spi::ErrorKind::Other
    }
}

impl BusErrorClass for SimBusError {
    fn is_timeout(&self) -> bool {
        *self == SimBusError::Timeout
    }
}

/// One recorded I2C transaction.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct I2cLogEntry {
    pub address: u8,
    pub ops: Vec<LoggedOp>,
    pub result: Result<(), SimBusError>,
}

/// One operation of a recorded transaction (reads hold the bytes the device returned).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum LoggedOp {
    Write(Vec<u8>),
    Read(Vec<u8>),
}

impl I2cLogEntry {
    /// All bytes written in this transaction, in order.
    pub fn written(&self) -> Vec<u8> {
        let writes = self.ops.iter().filter_map(|op| match op {
            LoggedOp::Write(bytes) => Some(bytes.as_slice()),
            LoggedOp::Read(_) => None,
        });
        writes.flatten().copied().collect()
    }

    /// True for a transaction made of exactly one write.
    pub fn is_single_write(&self) -> bool {
        matches!(self.ops.as_slice(), [LoggedOp::Write(_)])
    }
}

/// A shareable handle on one simulated world; hands out bus handles.
#[derive(Clone)]
pub struct SimBus {
    world: Arc<Mutex<SimWorld>>,
}

impl SimBus {
    pub fn new(world: SimWorld) -> Self {
        SimBus {
            world: Arc::new(Mutex::new(world)),
        }
    }

    /// Locks the world (for inspection, fault injection, advancing time).
    pub fn lock(&self) -> MutexGuard<'_, SimWorld> {
        self.world.lock().unwrap_or_else(PoisonError::into_inner)
    }

    pub fn i2c(&self) -> SimI2c {
        SimI2c { bus: self.clone() }
    }

    pub fn spi(&self) -> SimSpi {
        SimSpi { bus: self.clone() }
    }
}

/// An I2C bus handle on the simulated world.
#[derive(Clone)]
pub struct SimI2c {
    bus: SimBus,
}

impl i2c::ErrorType for SimI2c {
    type Error = SimBusError;
}

impl I2c for SimI2c {
    fn transaction(&mut self, address: u8, ops: &mut [Operation<'_>]) -> Result<(), SimBusError> {
        self.bus.lock().i2c_transaction(address, ops)
    }
}

/// The SPI device (the encoder chain's chip select) on the simulated world.
#[derive(Clone)]
pub struct SimSpi {
    bus: SimBus,
}

impl spi::ErrorType for SimSpi {
    type Error = SimBusError;
}

impl SpiDevice for SimSpi {
    fn transaction(&mut self, ops: &mut [spi::Operation<'_, u8>]) -> Result<(), SimBusError> {
        self.bus.lock().spi_transaction(ops)
    }
}

/// Which chip an address reaches.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Target {
    Pca,
    Mpu,
    Mag,
    Adc(usize),
}

impl SimWorld {
    pub(crate) fn i2c_transaction(
        &mut self,
        address: u8,
        ops: &mut [Operation<'_>],
    ) -> Result<(), SimBusError> {
        let result = self.route(address).map(|target| self.run(target, ops));
        if let Some(log) = self.log.as_mut() {
            log.push(record(address, ops, result));
        }
        result
    }

    fn route(&self, address: u8) -> Result<Target, SimBusError> {
        let a = &self.addresses;
        let imu_up = !self.faults.imu_lost;
        if self.faults.times_out(address) {
            Err(SimBusError::Timeout)
        } else if self.faults.nacks(address) {
            Err(SimBusError::Nack)
        } else if address == a.pca || (address == ALL_CALL_ADDRESS && self.pca.answers_all_call()) {
            Ok(Target::Pca)
        } else if address == a.mpu && imu_up {
            Ok(Target::Mpu)
        } else if address == a.mag && imu_up && self.mpu.bypass_enabled() {
            Ok(Target::Mag)
        } else if let Some(index) = a.adcs.iter().position(|adc| *adc == address) {
            Ok(Target::Adc(index))
        } else {
            Err(SimBusError::Nack)
        }
    }

    fn run(&mut self, target: Target, ops: &mut [Operation<'_>]) {
        let device: &mut dyn RegisterDevice = match target {
            Target::Pca => &mut self.pca,
            Target::Mpu => &mut self.mpu,
            Target::Mag => &mut self.ak,
            Target::Adc(index) => &mut self.adcs[index],
        };
        run_ops(device, ops);
        if target == Target::Mpu && self.mpu.wants_sample() {
            self.latch_first_imu_sample();
        }
    }

    pub(crate) fn spi_transaction(
        &mut self,
        ops: &mut [spi::Operation<'_, u8>],
    ) -> Result<(), SimBusError> {
        if self.faults.spi_failure {
            return Err(SimBusError::SpiFailure);
        }
        let chain = self.encoders.chain_bytes(&self.joint_angles_rad());
        // The chain shifts continuously while chip select is held, across operations.
        let mut clocked = 0usize;
        for op in ops.iter_mut() {
            let (read, len): (&mut [u8], usize) = match op {
                spi::Operation::Read(buf) | spi::Operation::TransferInPlace(buf) => {
                    let len = buf.len();
                    (buf, len)
                }
                spi::Operation::Write(bytes) => (&mut [], bytes.len()),
                spi::Operation::Transfer(read, write) => {
                    let len = read.len().max(write.len());
                    (read, len)
                }
                spi::Operation::DelayNs(_) => (&mut [], 0),
            };
            for (i, slot) in read.iter_mut().enumerate() {
                *slot = chain.get(clocked + i).copied().unwrap_or(0);
            }
            clocked += len;
        }
        Ok(())
    }
}

/// Feeds one transaction to a device: each write segment starts with the register pointer;
/// adjacent operations of the same kind form one segment.
fn run_ops(device: &mut dyn RegisterDevice, ops: &mut [Operation<'_>]) {
    let mut in_write_segment = false;
    let mut expect_pointer = false;
    for op in ops.iter_mut() {
        match op {
            Operation::Write(bytes) => {
                if !in_write_segment {
                    in_write_segment = true;
                    expect_pointer = true;
                }
                for &byte in bytes.iter() {
                    if expect_pointer {
                        device.set_pointer(byte);
                        expect_pointer = false;
                    } else {
                        device.write_data(byte);
                    }
                }
            }
            Operation::Read(buf) => {
                in_write_segment = false;
                buf.iter_mut().for_each(|b| *b = device.read_data());
            }
        }
    }
    device.stop();
}

fn record(address: u8, ops: &[Operation<'_>], result: Result<(), SimBusError>) -> I2cLogEntry {
    let ops = ops
        .iter()
        .map(|op| match op {
            Operation::Write(bytes) => LoggedOp::Write(bytes.to_vec()),
            Operation::Read(buf) => LoggedOp::Read(buf.to_vec()),
        })
        .collect();
    I2cLogEntry {
        address,
        ops,
        result,
    }
}
