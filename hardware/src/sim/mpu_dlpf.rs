//! The MPU-6050 core's digital low-pass filter (register CONFIG, field DLPF_CFG), modelled as a
//! second-order Butterworth at the datasheet's bandwidth.
//!
//! The register map gives each setting's bandwidth and delay but not the filter's shape. A
//! second-order Butterworth at the listed bandwidth has a group delay of 5.1 ms at setting 3
//! (datasheet: 4.9 ms for the accelerometer, 4.8 ms for the gyro), so it is the simplest shape
//! that is right where the driver runs it. What matters for the loop is that the chip filters
//! continuously at 1 kHz, so whatever it reports is a smoothed signal rather than one instant.

/// Accelerometer bandwidth by DLPF_CFG (MPU-6000/MPU-6050 Register Map and Descriptions,
/// rev. 4.2, register 26). Setting 7 is reserved; it is treated as 0.
const ACCEL_BANDWIDTH_HZ: [f64; 8] = [260.0, 184.0, 94.0, 44.0, 21.0, 10.0, 5.0, 260.0];
/// Gyro bandwidth by DLPF_CFG (same table).
const GYRO_BANDWIDTH_HZ: [f64; 8] = [256.0, 188.0, 98.0, 42.0, 20.0, 10.0, 5.0, 256.0];

/// The gyro output rate, which SMPLRT_DIV divides: 8 kHz with the filter off (settings 0 and
/// 7), 1 kHz otherwise.
pub fn gyro_output_rate_hz(dlpf_cfg: u8) -> f64 {
    match dlpf_cfg & 0x07 {
        0 | 7 => 8000.0,
        _ => 1000.0,
    }
}

/// One second-order section, transposed direct form II, on three axes.
#[derive(Clone, Copy, Debug, Default)]
struct Biquad3 {
    state: [[f64; 2]; 3],
    output: [f64; 3],
}

/// Coefficients `[b0, b1, b2, a1, a2]` of a Butterworth low-pass at `cutoff_hz`, discretised at
/// step `dt_s` by the bilinear transform with pre-warping. The cutoff is kept below Nyquist.
fn butterworth(cutoff_hz: f64, dt_s: f64) -> [f64; 5] {
    let nyquist_margin_hz = 0.45 / dt_s;
    let k = (core::f64::consts::PI * cutoff_hz.min(nyquist_margin_hz) * dt_s).tan();
    let sqrt2 = core::f64::consts::SQRT_2;
    let norm = 1.0 / (1.0 + sqrt2 * k + k * k);
    let b0 = k * k * norm;
    [
        b0,
        2.0 * b0,
        b0,
        2.0 * (k * k - 1.0) * norm,
        (1.0 - sqrt2 * k + k * k) * norm,
    ]
}

impl Biquad3 {
    /// Sets the state so that a constant `input` passes unchanged (no start-up transient).
    fn prime(&mut self, input: [f64; 3], c: &[f64; 5]) {
        let [_, b1, b2, a1, a2] = *c;
        for (axis, x) in input.iter().enumerate() {
            let s2 = (b2 - a2) * x;
            self.state[axis] = [(b1 - a1) * x + s2, s2];
        }
        self.output = input;
    }

    fn step(&mut self, input: [f64; 3], c: &[f64; 5]) {
        let [b0, b1, b2, a1, a2] = *c;
        for (axis, x) in input.iter().enumerate() {
            let [s1, s2] = self.state[axis];
            let y = b0 * x + s1;
            self.state[axis] = [b1 * x - a1 * y + s2, b2 * x - a2 * y];
            self.output[axis] = y;
        }
    }
}

/// The accelerometer's and gyro's filters, fed with the true signals every physics substep.
#[derive(Clone, Debug, Default)]
pub struct MpuDlpf {
    accel: Biquad3,
    gyro: Biquad3,
    /// The setting and step the coefficients were made for, and the coefficients.
    designed_for: Option<(u8, u64)>,
    accel_coefficients: [f64; 5],
    gyro_coefficients: [f64; 5],
    primed: bool,
}

impl MpuDlpf {
    /// Forgets the history: the next input passes unchanged (the body was moved by hand).
    pub fn reset(&mut self) {
        self.primed = false;
    }

    /// Filters `dt_s` worth of the true specific force and rate at filter setting `dlpf_cfg`.
    pub fn step(&mut self, dlpf_cfg: u8, dt_s: f64, accel_mps2: [f64; 3], gyro_rad_s: [f64; 3]) {
        self.design(dlpf_cfg & 0x07, dt_s);
        if self.primed {
            self.accel.step(accel_mps2, &self.accel_coefficients);
            self.gyro.step(gyro_rad_s, &self.gyro_coefficients);
        } else {
            self.prime(accel_mps2, gyro_rad_s);
        }
    }

    /// Makes the filters pass these values as if they had been steady.
    pub fn prime(&mut self, accel_mps2: [f64; 3], gyro_rad_s: [f64; 3]) {
        self.accel.prime(accel_mps2, &self.accel_coefficients);
        self.gyro.prime(gyro_rad_s, &self.gyro_coefficients);
        self.primed = true;
    }

    /// The filtered accelerometer and gyro signals now.
    pub fn output(&self) -> ([f64; 3], [f64; 3]) {
        (self.accel.output, self.gyro.output)
    }

    fn design(&mut self, dlpf_cfg: u8, dt_s: f64) {
        let key = (dlpf_cfg, dt_s.to_bits());
        if self.designed_for == Some(key) {
            return;
        }
        let index = usize::from(dlpf_cfg);
        self.accel_coefficients = butterworth(ACCEL_BANDWIDTH_HZ[index], dt_s);
        self.gyro_coefficients = butterworth(GYRO_BANDWIDTH_HZ[index], dt_s);
        self.designed_for = Some(key);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DT_S: f64 = 0.001;

    fn run_sine(dlpf_cfg: u8, frequency_hz: f64) -> f64 {
        let mut filter = MpuDlpf::default();
        let mut peak = 0.0f64;
        for step in 0..4000 {
            let t = step as f64 * DT_S;
            let x = (core::f64::consts::TAU * frequency_hz * t).sin();
            filter.step(dlpf_cfg, DT_S, [x, 0.0, 0.0], [0.0, 0.0, x]);
            if step > 2000 {
                peak = peak.max(filter.output().0[0].abs());
            }
        }
        peak
    }

    #[test]
    fn a_constant_passes_unchanged_from_the_first_step() {
        let mut filter = MpuDlpf::default();
        for _ in 0..10 {
            filter.step(3, DT_S, [0.0, 0.0, 9.8], [0.1, 0.0, -0.2]);
            let (accel, gyro) = filter.output();
            assert!((accel[2] - 9.8).abs() < 1e-12 && (gyro[2] + 0.2).abs() < 1e-12);
        }
    }

    #[test]
    fn the_gain_is_minus_three_db_at_the_datasheet_bandwidth_and_falls_above_it() {
        let at_bandwidth = run_sine(3, 44.0);
        assert!((at_bandwidth - core::f64::consts::FRAC_1_SQRT_2).abs() < 0.02);
        assert!(run_sine(3, 5.0) > 0.98, "passband");
        assert!(
            run_sine(3, 200.0) < 0.06,
            "a 200 Hz ripple is cut to a twentieth"
        );
        assert!(
            run_sine(5, 44.0) < run_sine(3, 44.0),
            "setting 5 is narrower"
        );
    }

    #[test]
    fn filter_off_runs_the_gyro_at_8_khz() {
        assert_eq!(gyro_output_rate_hz(0), 8000.0);
        assert_eq!(gyro_output_rate_hz(3), 1000.0);
        assert_eq!(gyro_output_rate_hz(7), 8000.0);
    }
}
