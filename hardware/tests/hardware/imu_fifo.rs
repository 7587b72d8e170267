//! The MPU's FIFO and low-pass on the simulated bus, read by the real driver: a read returns the
//! mean of the tick's samples (not its last instant), an overflow is recovered on a frame
//! boundary, and the chip's init writes are the documented ones.

use stoch_hardware::config::HardwareConfig;
use stoch_hardware::drivers::mpu9150::{reg, user_ctrl, Mpu9150, FIFO_ALL_CHANNELS};
use stoch_hardware::sim::SimBus;
use stoch_hardware::SimWorld;

const MPU_ADDRESS: u8 = 0x68;

/// A noiseless world with the MPU driver initialised on it.
fn noiseless_mpu() -> (SimBus, Mpu9150<stoch_hardware::sim::SimI2c>) {
    let mut config = HardwareConfig::default();
    config.sim.imu.gyro_noise_rad_s = 0.0;
    config.sim.imu.accel_noise_mps2 = 0.0;
    let bus = SimBus::new(SimWorld::new(&config));
    let mut mpu = Mpu9150::new(bus.i2c(), MPU_ADDRESS);
    mpu.init().expect("the simulated MPU answers");
    (bus, mpu)
}

#[test]
fn init_samples_at_200_hz_into_an_emptied_fifo() {
    let (bus, _mpu) = noiseless_mpu();
    let world = bus.lock();
    let chip = world.mpu();
    assert_eq!(chip.register(reg::SMPLRT_DIV), 4);
    assert_eq!(chip.register(reg::CONFIG), 0x03);
    assert_eq!(chip.register(reg::FIFO_EN), FIFO_ALL_CHANNELS);
    assert_eq!(chip.register(reg::USER_CTRL), user_ctrl::FIFO_EN);
    assert!((chip.sample_period_s() - 0.005).abs() < 1e-12);
    assert_eq!(chip.fifo_len(), 0);
}

#[test]
fn a_read_is_the_mean_of_the_whole_tick_not_its_last_instant() {
    let (bus, mut mpu) = noiseless_mpu();
    mpu.read().expect("first read");
    // Half a tick turning at 1 rad/s, half at 3 rad/s: the tick's mean is 2 rad/s, where the
    // last instant says 3.
    bus.lock().set_body_rate_rad_s([0.0, 0.0, 1.0]);
    bus.lock().advance(0.010);
    bus.lock().set_body_rate_rad_s([0.0, 0.0, 3.0]);
    bus.lock().advance(0.010);
    let sample = mpu.read().expect("read");
    assert_eq!(sample.averaged_samples, 4, "four 200 Hz samples in 20 ms");
    let lsb_rad_s = (1.0f64 / 65.5).to_radians();
    assert!(
        (sample.gyro_rad_s[2] - 2.0).abs() < lsb_rad_s,
        "mean {} rad/s",
        sample.gyro_rad_s[2]
    );
    assert_eq!(bus.lock().mpu().fifo_len(), 0, "the read drains the FIFO");
}

#[test]
fn an_overflowed_fifo_is_emptied_and_the_next_tick_averages_again() {
    let (bus, mut mpu) = noiseless_mpu();
    bus.lock().set_body_rate_rad_s([0.0, 0.0, 0.5]);
    // A 0.5 s stall: 100 samples, 1400 bytes, into 1024.
    bus.lock().advance(0.5);
    assert_eq!(bus.lock().mpu().fifo_len(), 1024);
    let stalled = mpu.read().expect("read after the stall");
    assert_eq!(
        stalled.averaged_samples, 0,
        "the latest sample, not misframed bytes"
    );
    assert!((stalled.gyro_rad_s[2] - 0.5).abs() < 0.01);
    assert_eq!(bus.lock().mpu().fifo_len(), 0);
    bus.lock().advance(0.02);
    let next = mpu.read().expect("read");
    assert_eq!(next.averaged_samples, 4);
    assert!((next.gyro_rad_s[2] - 0.5).abs() < 0.01);
}

#[test]
fn an_empty_fifo_falls_back_to_the_data_registers() {
    let (bus, mut mpu) = noiseless_mpu();
    let first = mpu.read().expect("read straight after init");
    assert_eq!(first.averaged_samples, 0);
    assert!(
        (first.accel_mps2[2] - 9.80665).abs() < 0.01,
        "gravity, not zeros"
    );
    bus.lock().advance(0.004);
    assert_eq!(
        mpu.read().expect("read").averaged_samples,
        0,
        "no sample due yet"
    );
    bus.lock().advance(0.001);
    assert_eq!(mpu.read().expect("read").averaged_samples, 1);
}
