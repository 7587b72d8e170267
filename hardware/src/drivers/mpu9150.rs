//! The MPU-9150's accelerometer and gyro (an MPU-6050 core), register by register.
//!
//! No maintained embedded-hal 1.0 crate covers the MPU-9150 with its bypassed AK8975, and the part
//! needs only a handful of registers, so the driver is written here. Configuration: ±2 g, ±500 °/s,
//! 44 Hz digital low-pass, I2C master off and bypass on (so the AK8975 appears on the main bus).

use embedded_hal::i2c::I2c;

use crate::error::{BusErrorClass, Device, HwError};

/// Register addresses used.
pub mod reg {
    pub const SMPLRT_DIV: u8 = 0x19;
    pub const CONFIG: u8 = 0x1A;
    pub const GYRO_CONFIG: u8 = 0x1B;
    pub const ACCEL_CONFIG: u8 = 0x1C;
    pub const INT_PIN_CFG: u8 = 0x37;
    pub const ACCEL_XOUT_H: u8 = 0x3B;
    pub const USER_CTRL: u8 = 0x6A;
    pub const PWR_MGMT_1: u8 = 0x6B;
    pub const WHO_AM_I: u8 = 0x75;
}

/// WHO_AM_I of the MPU-6050 core (the same whatever the AD0 pin).
pub const WHO_AM_I_VALUE: u8 = 0x68;
/// PWR_MGMT_1 SLEEP bit; the chip powers up asleep.
pub const PWR_SLEEP: u8 = 0x40;
/// PWR_MGMT_1 value: awake, clocked from the X gyro PLL (more stable than the internal RC).
pub const PWR_WAKE_PLL_X: u8 = 0x01;
/// INT_PIN_CFG I2C_BYPASS_EN.
pub const BYPASS_EN: u8 = 0x02;
/// GYRO_CONFIG FS_SEL = 1 (±500 °/s) and ACCEL_CONFIG AFS_SEL = 0 (±2 g).
pub const GYRO_FS_500: u8 = 0x08;
pub const ACCEL_FS_2G: u8 = 0x00;
/// Sensitivities at those ranges.
pub const ACCEL_LSB_PER_G: f64 = 16384.0;
pub const GYRO_LSB_PER_DEG_S: f64 = 65.5;
/// Standard gravity, to turn g into m/s².
pub const STANDARD_GRAVITY_MPS2: f64 = 9.80665;
/// Accel (6), temperature (2), gyro (6) from ACCEL_XOUT_H.
pub const BURST_BYTES: usize = 14;

/// One sample in SI units, sensor frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MpuSample {
    pub accel_mps2: [f64; 3],
    pub gyro_rad_s: [f64; 3],
    pub temperature_c: f64,
}

/// The MPU-9150 accel/gyro.
pub struct Mpu9150<I2C> {
    i2c: I2C,
    address: u8,
}

impl<I2C> Mpu9150<I2C>
where
    I2C: I2c,
    I2C::Error: BusErrorClass,
{
    pub fn new(i2c: I2C, address: u8) -> Self {
        Mpu9150 { i2c, address }
    }

    /// Checks WHO_AM_I, wakes the chip, sets ranges and filter, and enables the bypass. Safe to
    /// call again after the chip was lost (a brown-out puts it back to sleep).
    pub fn init(&mut self) -> Result<(), HwError> {
        let found = self.read_register(reg::WHO_AM_I)?;
        if found != WHO_AM_I_VALUE {
            return Err(HwError::WrongDevice {
                device: Device::Imu,
                address: self.address,
                found,
                expected: WHO_AM_I_VALUE,
            });
        }
        let writes = [
            (reg::PWR_MGMT_1, PWR_WAKE_PLL_X),
            (reg::SMPLRT_DIV, 0),
            (reg::CONFIG, 0x03),
            (reg::GYRO_CONFIG, GYRO_FS_500),
            (reg::ACCEL_CONFIG, ACCEL_FS_2G),
            (reg::USER_CTRL, 0x00),
            (reg::INT_PIN_CFG, BYPASS_EN),
        ];
        for (register, value) in writes {
            self.write_register(register, value)?;
        }
        Ok(())
    }

    /// Reads accel, temperature and gyro in one burst.
    pub fn read(&mut self) -> Result<MpuSample, HwError> {
        let mut raw = [0u8; BURST_BYTES];
        self.i2c
            .write_read(self.address, &[reg::ACCEL_XOUT_H], &mut raw)
            .map_err(|e| self.error(&e))?;
        Ok(decode_burst(&raw))
    }

    fn read_register(&mut self, register: u8) -> Result<u8, HwError> {
        let mut value = [0u8; 1];
        self.i2c
            .write_read(self.address, &[register], &mut value)
            .map_err(|e| self.error(&e))?;
        Ok(value[0])
    }

    fn write_register(&mut self, register: u8, value: u8) -> Result<(), HwError> {
        self.i2c
            .write(self.address, &[register, value])
            .map_err(|e| self.error(&e))
    }

    fn error(&self, e: &I2C::Error) -> HwError {
        HwError::from_i2c(Device::Imu, self.address, e)
    }
}

/// Turns the 14 big-endian burst bytes into SI units.
pub fn decode_burst(raw: &[u8; BURST_BYTES]) -> MpuSample {
    let word = |i: usize| f64::from(i16::from_be_bytes([raw[2 * i], raw[2 * i + 1]]));
    let accel = |i| word(i) / ACCEL_LSB_PER_G * STANDARD_GRAVITY_MPS2;
    let gyro = |i| (word(i) / GYRO_LSB_PER_DEG_S).to_radians();
    MpuSample {
        accel_mps2: [accel(0), accel(1), accel(2)],
        temperature_c: word(3) / 340.0 + 35.0,
        gyro_rad_s: [gyro(4), gyro(5), gyro(6)],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn burst_decodes_to_si_units() {
        let mut raw = [0u8; BURST_BYTES];
        raw[4..6].copy_from_slice(&16384i16.to_be_bytes()); // +1 g on z
        raw[6..8].copy_from_slice(&(-3400i16).to_be_bytes()); // 25 °C
        raw[8..10].copy_from_slice(&(-655i16).to_be_bytes()); // -10 °/s on x
        let sample = decode_burst(&raw);
        assert!((sample.accel_mps2[2] - STANDARD_GRAVITY_MPS2).abs() < 1e-9);
        assert!((sample.temperature_c - 25.0).abs() < 1e-9);
        assert!((sample.gyro_rad_s[0] + 10f64.to_radians()).abs() < 1e-9);
    }
}
