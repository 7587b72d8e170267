//! [`Rig`]: the four drivers of one robot over any embedded-hal bus, and the one implementation
//! of [`RobotHardware`]. [`crate::PiHardware`] and [`crate::SimHardware`] are both a `Rig`, on
//! Linux devices and on the simulated bus; what differs beyond the buses is its [`Backend`].

use embedded_hal::i2c::I2c;
use embedded_hal::spi::SpiDevice;

use crate::config::HardwareConfig;
use crate::drivers::{EncoderCalibration, EncoderChain, Imu, LimitSwitches, ServoBoard};
use crate::error::{BusErrorClass, HwError};
use crate::hardware::{HardwareKind, RobotHardware};
use crate::readings::{ReadReport, SensorReadings, JOINT_COUNT};

/// What a backend adds to the drivers: which one it is and, for the simulation, its clock and
/// ground truth. Real hardware moves on its own and knows no ground truth.
pub trait Backend: Send {
    fn kind(&self) -> HardwareKind;

    /// Advances simulated time by `dt_s` (nothing for real hardware).
    fn advance(&mut self, dt_s: f64) {
        let _ = dt_s;
    }

    /// The simulated body's true state, if this is a simulation with one.
    fn ground_truth(&self) -> Option<crate::sim::GroundTruth> {
        None
    }
}

/// The robot's devices. Construction sends nothing; [`Rig::init`] talks to the chips.
pub struct Rig<I2C, SPI, B> {
    servos: ServoBoard<I2C>,
    encoders: EncoderChain<SPI>,
    imu: Imu<I2C>,
    limits: LimitSwitches<I2C>,
    prescale: u8,
    backend: B,
}

impl<I2C, SPI, B> Rig<I2C, SPI, B>
where
    I2C: I2c + Clone,
    I2C::Error: BusErrorClass,
    SPI: SpiDevice,
    B: Backend,
{
    /// Builds the drivers, each with its own clone of the shared I2C handle.
    /// `prescale`: the caller (the robot) computes it from the calibrated oscillator in its
    /// `[control.pwm]` table, `round(osc / (4096 · f)) − 1` (121 for 25 MHz and 50 Hz).
    pub fn on_buses(
        i2c: I2C,
        spi: SPI,
        config: &HardwareConfig,
        prescale: u8,
        backend: B,
    ) -> Result<Self, HwError> {
        let servos = ServoBoard::new(i2c.clone(), config.servo_board.address)?;
        let encoders = EncoderChain::new(spi, EncoderCalibration::from_config(&config.encoders));
        let imu = Imu::new(i2c.clone(), i2c.clone(), &config.imu);
        let limits = LimitSwitches::new(
            [i2c.clone(), i2c],
            config.limit_switches.adc_addresses,
            config.limit_switches.pressed_below_v,
        )?;
        Ok(Rig {
            servos,
            encoders,
            imu,
            limits,
            prescale,
            backend,
        })
    }

    pub fn backend(&self) -> &B {
        &self.backend
    }

    /// Initialises the servo board (outputs full-off) and, best effort, the IMU and the ADCs.
    /// Only a servo board failure is returned: without it the robot cannot move. A missing IMU or
    /// ADC is logged, reported by the reads, and re-initialised when it answers.
    pub fn init(&mut self) -> Result<(), HwError> {
        self.servos.init(self.prescale)?;
        if let Err(error) = self.imu.init() {
            tracing::warn!(%error, "IMU not ready at start-up; will retry every read");
        }
        if let Err(error) = self.limits.init() {
            tracing::warn!(%error, "limit-switch ADCs not ready at start-up; will retry every read");
        }
        Ok(())
    }
}

/// The one implementation of the loop's hardware interface, for every backend.
impl<I2C, SPI, B> RobotHardware for Rig<I2C, SPI, B>
where
    I2C: I2c + Clone + Send,
    I2C::Error: BusErrorClass,
    SPI: SpiDevice + Send,
    B: Backend,
{
    /// Reads encoders, IMU and limit switches; see [`crate::RobotHardware::read_sensors`].
    fn read_sensors(&mut self, dt_s: f64, out: &mut SensorReadings) -> ReadReport {
        let mut report = ReadReport::default();
        report.encoder_bus = self
            .encoders
            .read(&mut out.joints, &mut report.encoders)
            .err();
        (report.imu, report.magnetometer) = self.imu.read(dt_s, &mut out.imu);
        self.limits.poll(&mut out.limits, &mut report.limit_adcs);
        report
    }

    fn write_servo_counts(&mut self, counts: &[u16; JOINT_COUNT]) -> Result<(), HwError> {
        self.servos.write_counts(counts)
    }

    fn relax(&mut self) -> Result<(), HwError> {
        self.servos.relax()
    }

    fn kind(&self) -> HardwareKind {
        self.backend.kind()
    }

    fn advance_simulation(&mut self, dt_s: f64) {
        self.backend.advance(dt_s);
    }

    fn ground_truth(&self) -> Option<crate::sim::GroundTruth> {
        self.backend.ground_truth()
    }
}
