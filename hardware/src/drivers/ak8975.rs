//! The AK8975 magnetometer inside the MPU-9150, on the main bus through the MPU's I2C bypass.
//!
//! It runs in single-measurement mode: a measurement takes about 7.3 ms, so each poll checks ST1's
//! data-ready bit, and only when it is set reads HXL..ST2 and starts the next measurement. The
//! poll never waits. Factory sensitivity adjustment (ASA) is not applied; the nominal 0.3 µT/LSB is
//! within a few percent, which the attitude filter tolerates because it uses only the direction.

use embedded_hal::i2c::I2c;

use crate::error::{BusErrorClass, Device, HwError};

pub mod reg {
    pub const WIA: u8 = 0x00;
    pub const ST1: u8 = 0x02;
    pub const HXL: u8 = 0x03;
    pub const CNTL: u8 = 0x0A;
}

/// WIA (device id) of the AK8975.
pub const WIA_VALUE: u8 = 0x48;
/// CNTL value that starts one measurement.
pub const MODE_SINGLE: u8 = 0x01;
/// ST1 data-ready bit.
pub const ST1_DRDY: u8 = 0x01;
/// ST2 bits: data error (read while updating) and magnetic sensor overflow.
pub const ST2_DERR: u8 = 0x04;
pub const ST2_HOFL: u8 = 0x08;
/// Nominal sensitivity.
pub const UT_PER_LSB: f64 = 0.3;
/// Data (6 bytes) plus ST2, read in one burst from HXL.
pub const DATA_BYTES: usize = 7;
/// A measurement not ready after this long is assumed lost (e.g. its trigger never arrived).
const RETRIGGER_AFTER_S: f64 = 0.05;

/// The AK8975.
pub struct Ak8975<I2C> {
    i2c: I2C,
    address: u8,
    waited_s: f64,
}

impl<I2C> Ak8975<I2C>
where
    I2C: I2c,
    I2C::Error: BusErrorClass,
{
    pub fn new(i2c: I2C, address: u8) -> Self {
        Ak8975 {
            i2c,
            address,
            waited_s: 0.0,
        }
    }

    /// Checks the device id and starts the first measurement. The MPU's bypass must be on.
    pub fn init(&mut self) -> Result<(), HwError> {
        let mut id = [0u8; 1];
        self.i2c
            .write_read(self.address, &[reg::WIA], &mut id)
            .map_err(|e| self.error(&e))?;
        if id[0] != WIA_VALUE {
            return Err(HwError::WrongDevice {
                device: Device::Magnetometer,
                address: self.address,
                found: id[0],
                expected: WIA_VALUE,
            });
        }
        self.trigger()
    }

    /// Returns a new sample in the body frame (x forward, y left, z up), in µT, when one is ready;
    /// `Ok(None)` while the measurement is still running. `dt_s` is the time since the last poll.
    pub fn poll(&mut self, dt_s: f64) -> Result<Option<[f64; 3]>, HwError> {
        let mut st1 = [0u8; 1];
        self.i2c
            .write_read(self.address, &[reg::ST1], &mut st1)
            .map_err(|e| self.error(&e))?;
        if st1[0] & ST1_DRDY == 0 {
            self.waited_s += dt_s;
            if self.waited_s > RETRIGGER_AFTER_S {
                self.trigger()?;
            }
            return Ok(None);
        }
        let mut data = [0u8; DATA_BYTES];
        self.i2c
            .write_read(self.address, &[reg::HXL], &mut data)
            .map_err(|e| self.error(&e))?;
        self.trigger()?;
        decode_data(&data)
    }

    fn trigger(&mut self) -> Result<(), HwError> {
        self.waited_s = 0.0;
        self.i2c
            .write(self.address, &[reg::CNTL, MODE_SINGLE])
            .map_err(|e| self.error(&e))
    }

    fn error(&self, e: &I2C::Error) -> HwError {
        HwError::from_i2c(Device::Magnetometer, self.address, e)
    }
}

/// Decodes HXL..HZH (little-endian) and ST2. The AK8975's axes are the accelerometer's y, x and -z,
/// so the sample is rotated into the body frame here. A data error means a torn read: skip it.
pub fn decode_data(data: &[u8; DATA_BYTES]) -> Result<Option<[f64; 3]>, HwError> {
    let st2 = data[6];
    if st2 & ST2_HOFL != 0 {
        return Err(HwError::MagnetometerOverflow);
    }
    if st2 & ST2_DERR != 0 {
        return Ok(None);
    }
    let axis =
        |i: usize| f64::from(i16::from_le_bytes([data[2 * i], data[2 * i + 1]])) * UT_PER_LSB;
    let (mag_x, mag_y, mag_z) = (axis(0), axis(1), axis(2));
    Ok(Some([mag_y, mag_x, -mag_z]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn data_is_little_endian_and_rotated_into_the_body_frame() {
        let mut data = [0u8; DATA_BYTES];
        data[0..2].copy_from_slice(&100i16.to_le_bytes());
        data[2..4].copy_from_slice(&(-50i16).to_le_bytes());
        data[4..6].copy_from_slice(&10i16.to_le_bytes());
        let sample = decode_data(&data)
            .expect("no overflow")
            .expect("no data error");
        assert!((sample[0] + 15.0).abs() < 1e-9);
        assert!((sample[1] - 30.0).abs() < 1e-9);
        assert!((sample[2] + 3.0).abs() < 1e-9);
    }

    #[test]
    fn overflow_is_an_error_and_a_torn_read_is_skipped() {
        let mut data = [0u8; DATA_BYTES];
        data[6] = ST2_HOFL;
        assert_eq!(decode_data(&data), Err(HwError::MagnetometerOverflow));
        data[6] = ST2_DERR;
        assert_eq!(decode_data(&data), Ok(None));
    }
}
