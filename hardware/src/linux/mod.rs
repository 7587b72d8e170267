//! The real robot on a Raspberry Pi: one `/dev/i2c-1` shared by the servo board, the IMU and the
//! limit-switch ADCs (through [`crate::SharedI2c`]), and `/dev/spidev0.0` for the encoders.
//! Everything compiles on any Linux; the devices are only opened by [`PiHardware::open`].

mod i2c;
mod pi;
mod spi;

pub use i2c::LinuxI2c;
pub use pi::PiHardware;
pub use spi::PiSpi;
