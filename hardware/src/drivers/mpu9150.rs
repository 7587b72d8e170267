//! The MPU-9150's accelerometer and gyro (an MPU-6050 core), register by register.
//!
//! No maintained embedded-hal 1.0 crate covers the MPU-9150 with its bypassed AK8975, and the part
//! needs only a handful of registers, so the driver is written here. Configuration: ±2 g, ±500 °/s,
//! 44 Hz digital low-pass, I2C master off and bypass on (so the AK8975 appears on the main bus).
//!
//! **Why it reads the FIFO.** The chip samples at 200 Hz into its FIFO, and each read returns
//! the mean of every sample since the last one. Reading only the latest sample once a tick would
//! sample the trunk at the same instant of every 20 ms servo update: the ripple those updates put
//! on the acceleration and rate then reads as a constant offset (a tilt of several degrees, a yaw
//! drift of tens of degrees a minute), which no filter downstream can remove. The mean of the
//! tick's samples is the tick's average, which is what the attitude filter and the odometry
//! integrate. Four 200 Hz samples a tick cover the 50 Hz update's first three harmonics exactly;
//! the 44 Hz low-pass cuts the fourth, which aliases, to a twentieth.

use embedded_hal::i2c::I2c;

use crate::error::{BusErrorClass, Device, HwError};

/// Register addresses used.
pub mod reg {
    pub const SMPLRT_DIV: u8 = 0x19;
    pub const CONFIG: u8 = 0x1A;
    pub const GYRO_CONFIG: u8 = 0x1B;
    pub const ACCEL_CONFIG: u8 = 0x1C;
    pub const FIFO_EN: u8 = 0x23;
    pub const INT_PIN_CFG: u8 = 0x37;
    pub const INT_STATUS: u8 = 0x3A;
    pub const ACCEL_XOUT_H: u8 = 0x3B;
    pub const USER_CTRL: u8 = 0x6A;
    pub const PWR_MGMT_1: u8 = 0x6B;
    pub const FIFO_COUNT_H: u8 = 0x72;
    pub const FIFO_COUNT_L: u8 = 0x73;
    pub const FIFO_R_W: u8 = 0x74;
    pub const WHO_AM_I: u8 = 0x75;
}

/// USER_CTRL bits.
pub mod user_ctrl {
    pub const FIFO_EN: u8 = 0x40;
    pub const I2C_MST_EN: u8 = 0x20;
    /// Empties the FIFO; takes effect while FIFO_EN is 0 and clears itself.
    pub const FIFO_RESET: u8 = 0x04;
}

/// FIFO_EN bits: which channels each sample appends.
pub mod fifo_en {
    pub const TEMP: u8 = 0x80;
    pub const XG: u8 = 0x40;
    pub const YG: u8 = 0x20;
    pub const ZG: u8 = 0x10;
    pub const ACCEL: u8 = 0x08;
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
/// SMPLRT_DIV for 200 Hz (the 1 kHz filtered output divided by 1 + 4): four samples a tick.
pub const SAMPLE_RATE_DIVIDER: u8 = 4;
/// CONFIG DLPF_CFG = 3: 44 Hz accelerometer, 42 Hz gyro bandwidth.
pub const DLPF_44_HZ: u8 = 0x03;
/// Every channel into the FIFO: each sample is one 14-byte frame laid out as the data
/// registers are, so a frame decodes like a burst.
pub const FIFO_ALL_CHANNELS: u8 =
    fifo_en::TEMP | fifo_en::XG | fifo_en::YG | fifo_en::ZG | fifo_en::ACCEL;
/// The FIFO's size; 1024 is not a whole number of frames, so a count above 73 frames means the
/// FIFO overflowed and the frame boundaries are lost.
pub const FIFO_CAPACITY_BYTES: usize = 1024;
/// The most whole frames the FIFO holds (73, 365 ms at 200 Hz).
pub const FIFO_MAX_FRAMES: usize = FIFO_CAPACITY_BYTES / BURST_BYTES;

/// One sample in SI units, sensor frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MpuSample {
    pub accel_mps2: [f64; 3],
    pub gyro_rad_s: [f64; 3],
    pub temperature_c: f64,
    /// How many FIFO samples were averaged; 0 when the FIFO was empty or overflowed and the
    /// data registers' latest sample was read instead.
    pub averaged_samples: u16,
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

    /// Checks WHO_AM_I, wakes the chip, sets ranges, filter and sample rate, starts the FIFO
    /// empty, and enables the bypass. Safe to call again after the chip was lost (a brown-out
    /// puts it back to sleep).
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
            (reg::SMPLRT_DIV, SAMPLE_RATE_DIVIDER),
            (reg::CONFIG, DLPF_44_HZ),
            (reg::GYRO_CONFIG, GYRO_FS_500),
            (reg::ACCEL_CONFIG, ACCEL_FS_2G),
            (reg::FIFO_EN, FIFO_ALL_CHANNELS),
            (reg::USER_CTRL, user_ctrl::FIFO_RESET),
            (reg::USER_CTRL, user_ctrl::FIFO_EN),
            (reg::INT_PIN_CFG, BYPASS_EN),
        ];
        for (register, value) in writes {
            self.write_register(register, value)?;
        }
        Ok(())
    }

    /// The mean of every sample since the last read, from the FIFO (two transactions: the
    /// count, then the frames in one burst). With the FIFO empty it reads the latest sample
    /// from the data registers; with it overflowed (the loop stalled for over 365 ms) it also
    /// empties it, so the next read starts on a frame boundary.
    pub fn read(&mut self) -> Result<MpuSample, HwError> {
        let mut count = [0u8; 2];
        self.i2c
            .write_read(self.address, &[reg::FIFO_COUNT_H], &mut count)
            .map_err(|e| self.error(&e))?;
        let count_bytes = usize::from(u16::from_be_bytes(count));
        // Past 73 whole frames the FIFO has overflowed (1024 is not a whole number of frames)
        // and its oldest frame is cut. Below that, a count that is not a whole number of frames
        // means a frame is being written: the whole ones are read, the rest waits for next time.
        if count_bytes > FIFO_MAX_FRAMES * BURST_BYTES {
            tracing::debug!(count_bytes, "MPU FIFO overflowed; emptied");
            self.write_register(reg::USER_CTRL, user_ctrl::FIFO_RESET)?;
            self.write_register(reg::USER_CTRL, user_ctrl::FIFO_EN)?;
            return self.read_latest();
        }
        let frames = count_bytes / BURST_BYTES;
        if frames == 0 {
            return self.read_latest();
        }
        let mut raw = [0u8; FIFO_MAX_FRAMES * BURST_BYTES];
        let bytes = &mut raw[..frames * BURST_BYTES];
        self.i2c
            .write_read(self.address, &[reg::FIFO_R_W], bytes)
            .map_err(|e| self.error(&e))?;
        Ok(mean_of_frames(bytes))
    }

    /// The latest sample from the data registers, in one burst.
    fn read_latest(&mut self) -> Result<MpuSample, HwError> {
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
        averaged_samples: 0,
    }
}

/// The mean of whole 14-byte FIFO frames (a trailing partial frame is ignored).
pub fn mean_of_frames(bytes: &[u8]) -> MpuSample {
    let mut sum = MpuSample::default();
    let mut frames = 0u16;
    for frame in bytes.chunks_exact(BURST_BYTES) {
        let mut raw = [0u8; BURST_BYTES];
        raw.copy_from_slice(frame);
        let sample = decode_burst(&raw);
        for axis in 0..3 {
            sum.accel_mps2[axis] += sample.accel_mps2[axis];
            sum.gyro_rad_s[axis] += sample.gyro_rad_s[axis];
        }
        sum.temperature_c += sample.temperature_c;
        frames = frames.saturating_add(1);
    }
    if frames == 0 {
        return sum;
    }
    let n = f64::from(frames);
    MpuSample {
        accel_mps2: sum.accel_mps2.map(|v| v / n),
        gyro_rad_s: sum.gyro_rad_s.map(|v| v / n),
        temperature_c: sum.temperature_c / n,
        averaged_samples: frames,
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

    #[test]
    fn fifo_frames_average_to_their_mean() {
        let mut bytes = [0u8; 3 * BURST_BYTES + 5];
        for (i, gyro_z) in [655i16, 1310, -655].iter().enumerate() {
            let frame = &mut bytes[i * BURST_BYTES..(i + 1) * BURST_BYTES];
            frame[4..6].copy_from_slice(&16384i16.to_be_bytes());
            frame[12..14].copy_from_slice(&gyro_z.to_be_bytes());
        }
        let mean = mean_of_frames(&bytes);
        assert_eq!(mean.averaged_samples, 3);
        assert!((mean.accel_mps2[2] - STANDARD_GRAVITY_MPS2).abs() < 1e-9);
        assert!((mean.gyro_rad_s[2] - (20f64 / 3.0).to_radians()).abs() < 1e-9);
        assert_eq!(mean_of_frames(&[]).averaged_samples, 0);
    }
}
