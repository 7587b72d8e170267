//! The IMU as the loop sees it: MPU-9150 accel/gyro, the AK8975 behind its bypass, the attitude
//! filter, and the bookkeeping that turns repeated failures into [`HwError::ImuLost`].
//!
//! Reactions, so the loop can rely on them:
//! - a failed read returns the bus error (NACK, timeout) and marks the reading invalid;
//! - after `lost_after_failures` failures in a row the error becomes `ImuLost`, the attitude filter
//!   is reset, and every later read first re-initialises the chip (one transaction while it stays
//!   silent), so a chip that browned out and came back asleep recovers by itself;
//! - an all-zero sample (the chip reset and sleeps) counts as a failure and forces that re-init;
//! - magnetometer trouble never invalidates accel, gyro, roll or pitch: yaw then follows the gyro.

use embedded_hal::i2c::I2c;

use crate::config::ImuConfig;
use crate::drivers::{Ak8975, AttitudeFilter, Mpu9150};
use crate::error::{BusErrorClass, HwError};
use crate::readings::ImuReading;

/// A magnetometer sample older than this is not fused (a measurement takes 7.3 ms).
const MAG_STALE_AFTER_S: f64 = 0.1;

/// The whole IMU.
pub struct Imu<I2C> {
    mpu: Mpu9150<I2C>,
    mag: Option<Ak8975<I2C>>,
    filter: AttitudeFilter,
    lost_after_failures: u32,
    failures: u32,
    mpu_needs_init: bool,
    mag_needs_init: bool,
    last_mag_ut: Option<[f64; 3]>,
    mag_age_s: f64,
}

impl<I2C> Imu<I2C>
where
    I2C: I2c,
    I2C::Error: BusErrorClass,
{
    /// `mag_i2c` is only used when the config enables the magnetometer.
    pub fn new(mpu_i2c: I2C, mag_i2c: I2C, config: &ImuConfig) -> Self {
        let mag = config
            .use_magnetometer
            .then(|| Ak8975::new(mag_i2c, config.magnetometer_address));
        Imu {
            mpu: Mpu9150::new(mpu_i2c, config.address),
            mag,
            filter: AttitudeFilter::new(config.filter_beta),
            lost_after_failures: config.lost_after_failures.max(1),
            failures: 0,
            mpu_needs_init: true,
            mag_needs_init: true,
            last_mag_ut: None,
            mag_age_s: f64::INFINITY,
        }
    }

    /// Initialises both chips now. On failure the next reads retry.
    pub fn init(&mut self) -> Result<(), HwError> {
        self.mpu.init()?;
        self.mpu_needs_init = false;
        if let Some(mag) = self.mag.as_mut() {
            mag.init()?;
        }
        self.mag_needs_init = false;
        Ok(())
    }

    /// Reads one sample into `out` and fuses it. Returns the IMU's and the magnetometer's errors.
    pub fn read(&mut self, dt_s: f64, out: &mut ImuReading) -> (Option<HwError>, Option<HwError>) {
        if let Err(e) = self.read_mpu(out) {
            out.valid = false;
            out.mag_valid = false;
            return (Some(e), None);
        }
        let mag_error = self.read_mag(dt_s, out).err();
        let fresh_mag = self.last_mag_ut.filter(|_| out.mag_valid);
        match self
            .filter
            .update(dt_s, out.gyro_rad_s, out.accel_mps2, fresh_mag)
        {
            Some(attitude) => {
                out.roll_rad = attitude.roll_rad;
                out.pitch_rad = attitude.pitch_rad;
                out.yaw_rad = attitude.yaw_rad;
                out.valid = true;
            }
            None => out.valid = false,
        }
        (None, mag_error)
    }

    fn read_mpu(&mut self, out: &mut ImuReading) -> Result<(), HwError> {
        if self.mpu_needs_init {
            self.mpu.init().map_err(|e| self.failure(e))?;
            self.mpu_needs_init = false;
            self.mag_needs_init = true;
            self.filter.reset();
            tracing::info!("IMU initialised");
        }
        let sample = self.mpu.read().map_err(|e| self.failure(e))?;
        if sample.accel_mps2 == [0.0; 3] && sample.gyro_rad_s == [0.0; 3] {
            self.mpu_needs_init = true;
            return Err(self.failure(HwError::ImuReset));
        }
        self.failures = 0;
        out.accel_mps2 = sample.accel_mps2;
        out.gyro_rad_s = sample.gyro_rad_s;
        out.temperature_c = sample.temperature_c;
        Ok(())
    }

    fn read_mag(&mut self, dt_s: f64, out: &mut ImuReading) -> Result<(), HwError> {
        self.mag_age_s += dt_s.max(0.0);
        let result = self.poll_mag(dt_s);
        if let Some(mag_ut) = self.last_mag_ut {
            out.mag_ut = mag_ut;
        }
        out.mag_valid = self.last_mag_ut.is_some() && self.mag_age_s <= MAG_STALE_AFTER_S;
        result
    }

    fn poll_mag(&mut self, dt_s: f64) -> Result<(), HwError> {
        let Some(mag) = self.mag.as_mut() else {
            return Ok(());
        };
        if self.mag_needs_init {
            mag.init()?;
            self.mag_needs_init = false;
        }
        if let Some(sample) = mag.poll(dt_s)? {
            self.last_mag_ut = Some(sample);
            self.mag_age_s = 0.0;
        }
        Ok(())
    }

    /// Counts a failure; at the threshold the error becomes `ImuLost` and a re-init is scheduled.
    fn failure(&mut self, error: HwError) -> HwError {
        self.failures = self.failures.saturating_add(1);
        if self.failures < self.lost_after_failures {
            return error;
        }
        if self.failures == self.lost_after_failures {
            tracing::warn!(%error, "IMU lost");
        }
        self.mpu_needs_init = true;
        self.filter.reset();
        HwError::ImuLost {
            consecutive_failures: self.failures,
        }
    }
}
