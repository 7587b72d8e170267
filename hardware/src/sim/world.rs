//! [`SimWorld`]: the simulated robot's chips and physics. It only moves when told to
//! ([`SimWorld::advance`]), so equal seeds and equal call sequences give equal runs.

use nalgebra::{UnitQuaternion, Vector3};

use super::ads1115::Ads1115Model;
use super::bus::I2cLogEntry;
use super::encoders::EncoderChainModel;
use super::faults::{bit, BusFaults, Fault};
use super::imu::{AkModel, MpuModel};
use super::pca9685::Pca9685Model;
use super::plant::{GroundTruth, KinematicPlant, Plant};
use super::rng::NoiseRng;
use super::servo::{switch_pressed_at, target_for_pulse_us};
use crate::config::{HardwareConfig, SimImuConfig, SimServoConfig};
use crate::readings::JOINT_COUNT;

/// Physics runs in steps of at most this much, whatever `advance` is given.
const MAX_SUBSTEP_S: f64 = 0.001;

/// Where each chip answers on the simulated I2C bus (taken from the hardware config, as the
/// address pins of the real board would be wired to match it).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Addresses {
    pub pca: u8,
    pub mpu: u8,
    pub mag: u8,
    pub adcs: [u8; 2],
}

/// The simulated robot.
pub struct SimWorld {
    time_s: f64,
    pub(crate) pca: Pca9685Model,
    /// Each servo's electronics (pulse decoding, range, limit-switch position).
    servo_configs: [SimServoConfig; JOINT_COUNT],
    /// What the servos move: the joints and, for a physics plant, the body.
    plant: Box<dyn Plant>,
    /// Targets decoded this substep (kept here so the substep does not allocate).
    targets_rad: [Option<f64>; JOINT_COUNT],
    /// The plant's specific force (body frame), when it simulates the body.
    specific_force_body_m_s2: Option<Vector3<f64>>,
    pub(crate) encoders: EncoderChainModel,
    pub(crate) mpu: MpuModel,
    pub(crate) ak: AkModel,
    pub(crate) adcs: [Ads1115Model; 2],
    pub(crate) addresses: Addresses,
    pub(crate) faults: BusFaults,
    pub(crate) log: Option<Vec<I2cLogEntry>>,
    attitude: UnitQuaternion<f64>,
    body_rate_rad_s: Vector3<f64>,
    imu: SimImuConfig,
    switch_v: [f64; 2],
    rng: NoiseRng,
}

impl SimWorld {
    /// A robot just powered up on the kinematic plant: chips at their reset values, servos limp
    /// at the initial pose, a fixed body.
    pub fn new(config: &HardwareConfig) -> Self {
        Self::with_plant(config, Box::new(KinematicPlant::new(&config.sim)))
    }

    /// A robot just powered up on `plant` (e.g. the rigid-body plant of `stoch-physics`).
    pub fn with_plant(config: &HardwareConfig, plant: Box<dyn Plant>) -> Self {
        let sim = &config.sim;
        let [roll, pitch, yaw] = sim.imu.attitude_rad;
        let mut world = SimWorld {
            time_s: 0.0,
            pca: Pca9685Model::new(sim.oscillator_hz),
            servo_configs: sim.servos.clone(),
            plant,
            targets_rad: [None; JOINT_COUNT],
            specific_force_body_m_s2: None,
            encoders: EncoderChainModel::new(sim.encoder_offset_rad, sim.encoder_direction),
            mpu: MpuModel::new(),
            ak: AkModel::new(),
            adcs: [Ads1115Model::new(), Ads1115Model::new()],
            addresses: Addresses {
                pca: config.servo_board.address,
                mpu: config.imu.address,
                mag: config.imu.magnetometer_address,
                adcs: config.limit_switches.adc_addresses,
            },
            faults: BusFaults::default(),
            log: None,
            attitude: UnitQuaternion::from_euler_angles(roll, pitch, yaw),
            body_rate_rad_s: Vector3::zeros(),
            imu: sim.imu.clone(),
            switch_v: [sim.switch_released_v, sim.switch_pressed_v],
            rng: NoiseRng::new(sim.seed),
        };
        world.read_body();
        world
    }

    /// Takes the attitude, rate and specific force from a plant that moves the body; false if
    /// the plant has no body of its own.
    fn read_body(&mut self) -> bool {
        let Some(body) = self.plant.body() else {
            return false;
        };
        let [w, i, j, k] = body.attitude_wxyz;
        self.attitude = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(w, i, j, k));
        self.body_rate_rad_s = Vector3::from(body.rate_body_rad_s);
        self.specific_force_body_m_s2 = Some(Vector3::from(body.specific_force_body_m_s2));
        true
    }

    pub fn time_s(&self) -> f64 {
        self.time_s
    }

    /// Steps the servos, the body, the IMU's filter and sample clock, and the ADC and
    /// magnetometer timers by `dt_s`. Non-positive or non-finite steps do nothing.
    pub fn advance(&mut self, dt_s: f64) {
        if !(dt_s.is_finite() && dt_s > 0.0) {
            return;
        }
        let steps = (dt_s / MAX_SUBSTEP_S).ceil().max(1.0);
        let step_s = dt_s / steps;
        for _ in 0..steps as usize {
            self.substep(step_s);
        }
    }

    fn substep(&mut self, dt_s: f64) {
        for (channel, target) in self.targets_rad.iter_mut().enumerate() {
            *target = self
                .pca
                .pulse_us(channel)
                .and_then(|pulse| target_for_pulse_us(&self.servo_configs[channel], pulse));
        }
        self.plant.step(dt_s, &self.targets_rad);
        if !self.read_body() {
            let turn = UnitQuaternion::from_scaled_axis(self.body_rate_rad_s * dt_s);
            self.attitude *= turn;
        }
        let (accel, gyro) = self.true_imu_signals();
        if self.mpu.sense(dt_s, accel, gyro) {
            let (accel, gyro) = self.noisy_imu_sample();
            self.mpu.record_sample(accel, gyro, self.imu.temperature_c);
        }
        for index in 0..2 {
            let inputs = core::array::from_fn(|input| self.switch_voltage(4 * index + input));
            self.adcs[index].advance(dt_s, inputs);
        }
        if self.ak.measuring() {
            let field = self.field_ak_frame();
            self.ak.advance(dt_s, field);
        }
        self.time_s += dt_s;
    }

    /// What the MPU's sensing elements feel before its filter: the specific force and rate
    /// (sensor frame) plus the configured biases.
    fn true_imu_signals(&self) -> ([f64; 3], [f64; 3]) {
        let gravity = Vector3::new(0.0, 0.0, self.imu.gravity_mps2);
        let specific_force = self
            .specific_force_body_m_s2
            .unwrap_or_else(|| self.attitude.inverse_transform_vector(&gravity));
        let accel = core::array::from_fn(|i| specific_force[i] + self.imu.accel_bias_mps2[i]);
        let gyro = core::array::from_fn(|i| self.body_rate_rad_s[i] + self.imu.gyro_bias_rad_s[i]);
        (accel, gyro)
    }

    /// Latches the first sample of a chip that just woke (the data registers only), so a read
    /// straight after init sees the body rather than zeros.
    pub(crate) fn latch_first_imu_sample(&mut self) {
        let (accel_true, gyro_true) = self.true_imu_signals();
        self.mpu.prime_filter(accel_true, gyro_true);
        let (accel, gyro) = self.noisy_imu_sample();
        self.mpu.set_sample(accel, gyro, self.imu.temperature_c);
    }

    /// The MPU's filter output with white noise added (the configured noise is that of a
    /// reported sample).
    fn noisy_imu_sample(&mut self) -> ([f64; 3], [f64; 3]) {
        let (accel_filtered, gyro_filtered) = self.mpu.filtered();
        let accel_noise = self.rng.gaussian3(self.imu.accel_noise_mps2);
        let gyro_noise = self.rng.gaussian3(self.imu.gyro_noise_rad_s);
        (
            core::array::from_fn(|i| accel_filtered[i] + accel_noise[i]),
            core::array::from_fn(|i| gyro_filtered[i] + gyro_noise[i]),
        )
    }

    /// The field in the AK8975's axes (the body's y, x, -z), with noise.
    fn field_ak_frame(&mut self) -> [f64; 3] {
        let body = self
            .attitude
            .inverse_transform_vector(&Vector3::from(self.imu.mag_field_ut));
        let noise = self.rng.gaussian3(self.imu.mag_noise_ut);
        [body.y + noise[0], body.x + noise[1], -body.z + noise[2]]
    }

    fn switch_voltage(&self, joint: usize) -> f64 {
        let pressed = switch_pressed_at(
            &self.servo_configs[joint],
            self.plant.joint_angle_rad(joint),
        );
        self.switch_v[usize::from(pressed)]
    }

    /// The true joint angles.
    pub fn joint_angles_rad(&self) -> [f64; JOINT_COUNT] {
        core::array::from_fn(|joint| self.plant.joint_angle_rad(joint))
    }

    /// A joint's current speed (0 for an unknown joint).
    pub fn joint_velocity_rad_s(&self, joint: usize) -> f64 {
        if joint < JOINT_COUNT {
            self.plant.joint_velocity_rad_s(joint)
        } else {
            0.0
        }
    }

    /// Moves a joint at once (test set-up); a stuck joint stays where it is.
    pub fn set_joint_angle_rad(&mut self, joint: usize, angle_rad: f64) {
        if joint < JOINT_COUNT {
            self.plant.set_joint_angle_rad(joint, angle_rad);
        }
    }

    /// Whether a joint's limit switch is closed right now.
    pub fn limit_pressed(&self, joint: usize) -> bool {
        self.servo_configs
            .get(joint)
            .is_some_and(|config| switch_pressed_at(config, self.plant.joint_angle_rad(joint)))
    }

    /// The pulse the PCA9685 currently sends on `channel`, in µs (by its true oscillator).
    pub fn pulse_us(&self, channel: usize) -> Option<f64> {
        self.pca.pulse_us(channel)
    }

    /// The joint angle the servo on `channel` is being commanded to, if it receives pulses.
    pub fn commanded_angle_rad(&self, channel: usize) -> Option<f64> {
        let pulse = self.pca.pulse_us(channel)?;
        target_for_pulse_us(self.servo_configs.get(channel)?, pulse)
    }

    pub fn pca(&self) -> &Pca9685Model {
        &self.pca
    }

    pub fn mpu(&self) -> &MpuModel {
        &self.mpu
    }

    /// The encoder count joint `joint` would report now.
    pub fn encoder_counts(&self, joint: usize) -> u16 {
        self.encoders
            .counts_for(joint, self.plant.joint_angle_rad(joint))
    }

    /// Sets the body's attitude (roll, pitch, yaw in radians).
    pub fn set_attitude_rad(&mut self, roll: f64, pitch: f64, yaw: f64) {
        self.attitude = UnitQuaternion::from_euler_angles(roll, pitch, yaw);
        self.mpu.reset_filter();
    }

    /// The body's attitude (roll, pitch, yaw).
    pub fn attitude_rad(&self) -> [f64; 3] {
        let (roll, pitch, yaw) = self.attitude.euler_angles();
        [roll, pitch, yaw]
    }

    /// Spins the body at a constant body-frame rate (the gyro reports it).
    pub fn set_body_rate_rad_s(&mut self, rate_rad_s: [f64; 3]) {
        self.body_rate_rad_s = Vector3::from(rate_rad_s);
        self.mpu.reset_filter();
    }

    /// Ground truth of the body, when the plant simulates one (the physics plant).
    pub fn ground_truth(&self) -> Option<GroundTruth> {
        self.plant.ground_truth()
    }

    /// Injects a fault; see [`Fault`] for the reactions.
    pub fn inject(&mut self, fault: Fault) {
        tracing::info!(?fault, "simulated fault injected");
        self.set_fault(fault, true);
    }

    /// Removes a fault (for `StuckJoint` the angle is ignored: the joint is freed).
    pub fn clear(&mut self, fault: Fault) {
        tracing::info!(?fault, "simulated fault cleared");
        self.set_fault(fault, false);
    }

    /// Removes every fault.
    pub fn clear_all_faults(&mut self) {
        self.faults = BusFaults::default();
        self.encoders.parity_fault = [false; JOINT_COUNT];
        self.encoders.status_override = [None; JOINT_COUNT];
        (0..JOINT_COUNT).for_each(|joint| self.plant.set_stuck(joint, None));
    }

    fn set_fault(&mut self, fault: Fault, on: bool) {
        let set = |mask: &mut u128, address: u8| {
            if on {
                *mask |= bit(address)
            } else {
                *mask &= !bit(address)
            }
        };
        match fault {
            Fault::I2cNack { address } => set(&mut self.faults.nack, address),
            Fault::I2cTimeout { address } => set(&mut self.faults.timeout, address),
            Fault::SpiFailure => self.faults.spi_failure = on,
            Fault::ImuLoss => self.faults.imu_lost = on,
            Fault::EncoderParity { joint } if joint < JOINT_COUNT => {
                self.encoders.parity_fault[joint] = on;
            }
            Fault::EncoderStatus { joint, status_bits } if joint < JOINT_COUNT => {
                self.encoders.status_override[joint] = on.then_some(status_bits);
            }
            Fault::StuckJoint { joint, angle_rad } if joint < JOINT_COUNT => {
                self.plant.set_stuck(joint, on.then_some(angle_rad));
            }
            _ => tracing::warn!(?fault, "fault names a joint that does not exist; ignored"),
        }
    }

    /// Starts (or stops) recording every I2C transaction; starting clears the old record.
    pub fn set_i2c_log(&mut self, enabled: bool) {
        self.log = enabled.then(Vec::new);
    }

    /// Takes the transactions recorded so far (the record keeps running).
    pub fn take_i2c_log(&mut self) -> Vec<I2cLogEntry> {
        self.log.as_mut().map(std::mem::take).unwrap_or_default()
    }
}
