//! [`LinuxI2c`]: `linux-embedded-hal`'s `I2cdev` without its per-transaction allocation.
//!
//! `I2cdev::transaction` collects its messages into a `Vec` and reopens the device file whenever the
//! target address changes. The loop must not allocate per tick and talks to five addresses, so
//! this wrapper builds the one or two messages our drivers use on the stack and switches address
//! with the `I2C_SLAVE` ioctl on the one open file. Longer transactions fall back to `I2cdev`.

use embedded_hal::i2c::{ErrorType, I2c, Operation};
use linux_embedded_hal::i2cdev::core::{I2CMessage, I2CTransfer};
use linux_embedded_hal::i2cdev::linux::{LinuxI2CError, LinuxI2CMessage};
use linux_embedded_hal::{I2CError, I2cdev};

use crate::error::{BusErrorClass, InitError};

/// `/dev/i2c-N`, opened once.
pub struct LinuxI2c {
    dev: I2cdev,
    address: Option<u8>,
}

impl LinuxI2c {
    /// Opens the bus device file (nothing is sent).
    pub fn open(path: &str) -> Result<Self, InitError> {
        let dev = I2cdev::new(path).map_err(|e| InitError::Open {
            what: "the I2C bus",
            path: path.to_owned(),
            reason: e.to_string(),
            hint: "enable I2C (raspi-config, or dtparam=i2c_arm=on) and run as a user in the i2c group",
        })?;
        Ok(LinuxI2c { dev, address: None })
    }

    fn select(&mut self, address: u8) -> Result<(), I2CError> {
        if self.address != Some(address) {
            self.address = None;
            self.dev.set_slave_address(u16::from(address))?;
            self.address = Some(address);
        }
        Ok(())
    }
}

fn message<'a>(op: &'a mut Operation<'_>) -> LinuxI2CMessage<'a> {
    match op {
        Operation::Write(bytes) => LinuxI2CMessage::write(bytes),
        Operation::Read(buf) => LinuxI2CMessage::read(buf),
    }
}

impl ErrorType for LinuxI2c {
    type Error = I2CError;
}

impl I2c for LinuxI2c {
    fn transaction(&mut self, address: u8, ops: &mut [Operation<'_>]) -> Result<(), I2CError> {
        self.select(address)?;
        let device = &mut *self.dev;
        let result = match ops {
            [] => return Ok(()),
            [a] => device.transfer(&mut [message(a)]),
            [a, b] => device.transfer(&mut [message(a), message(b)]),
            _ => return I2c::transaction(&mut self.dev, address, ops),
        };
        result.map(drop).map_err(I2CError::from)
    }
}

impl BusErrorClass for I2CError {
    fn is_timeout(&self) -> bool {
        let errno = match self.inner() {
            LinuxI2CError::Errno(errno) => Some(*errno),
            LinuxI2CError::Io(e) => e.raw_os_error(),
        };
        errno.is_some_and(|errno| {
            std::io::Error::from_raw_os_error(errno).kind() == std::io::ErrorKind::TimedOut
        })
    }
}
