//! [`SharedI2c`]: one I2C bus handed to several drivers.
//!
//! embedded-hal-bus's `MutexDevice` borrows its mutex, which would tie the drivers to a lifetime and
//! keep `PiHardware` from moving onto the loop thread; this owns the bus through an `Arc` instead.
//! Only the loop thread uses the bus, so the lock is never contended.

use std::sync::{Arc, Mutex, PoisonError};

use embedded_hal::i2c::{ErrorType, I2c, Operation};

/// A cloneable handle on one bus; each transaction locks it for its duration.
pub struct SharedI2c<T> {
    bus: Arc<Mutex<T>>,
}

impl<T> SharedI2c<T> {
    pub fn new(bus: T) -> Self {
        SharedI2c {
            bus: Arc::new(Mutex::new(bus)),
        }
    }
}

impl<T> Clone for SharedI2c<T> {
    fn clone(&self) -> Self {
        SharedI2c {
            bus: Arc::clone(&self.bus),
        }
    }
}

impl<T: ErrorType> ErrorType for SharedI2c<T> {
    type Error = T::Error;
}

impl<T: I2c> I2c for SharedI2c<T> {
    fn transaction(&mut self, address: u8, ops: &mut [Operation<'_>]) -> Result<(), T::Error> {
        // A panic while holding the lock leaves only a file descriptor behind: safe to reuse.
        let mut bus = self.bus.lock().unwrap_or_else(PoisonError::into_inner);
        bus.transaction(address, ops)
    }
}
