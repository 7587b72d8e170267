//! Eight Bourns EMS22A absolute encoders daisy-chained on one SPI chip select (mode 1, ≤ 1 MHz),
//! read in one 16-byte transfer. Frame `i` (bytes `2i`, `2i+1`, MSB first) is joint `i`.
//!
//! Each 16-bit frame is D9..D0 (angle), OCF, COF, LIN, MagINC, MagDEC, then an even parity bit
//! over the whole frame. A frame is good when its parity holds, OCF (offset compensation finished)
//! is 1 and COF (CORDIC overflow) and LIN (linearity alarm) are 0. A disconnected chain reads all
//! zeros (OCF = 0) or all ones (COF = 1), so both are caught.

use std::f64::consts::TAU;

use embedded_hal::spi::{Error as _, SpiDevice};

use crate::config::{Direction, EncoderConfig};
use crate::error::HwError;
use crate::readings::{wrap_pi, JointReading, JOINT_COUNT};

/// Bytes clocked per read: 16 bits for each of the eight encoders.
pub const CHAIN_BYTES: usize = 2 * JOINT_COUNT;
/// Angle resolution: 10 bits per revolution.
pub const COUNTS_PER_REV: u16 = 1024;

/// Status bits in the 5-bit field (MSB first: OCF COF LIN MagINC MagDEC).
pub mod status {
    pub const OCF: u8 = 0b1_0000;
    pub const COF: u8 = 0b0_1000;
    pub const LIN: u8 = 0b0_0100;
    pub const MAG_INC: u8 = 0b0_0010;
    pub const MAG_DEC: u8 = 0b0_0001;
    /// A healthy encoder: offset compensation done, no alarms.
    pub const HEALTHY: u8 = OCF;
}

/// Why a frame was rejected.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FrameError {
    Parity,
    Status(u8),
}

/// The fields of one frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Ems22aFrame {
    pub counts: u16,
    pub status: u8,
}

/// Builds the frame an EMS22A sends for `counts` (mod 1024) and `status`, with correct parity.
pub fn encode_frame(counts: u16, status_bits: u8) -> u16 {
    let body = ((counts % COUNTS_PER_REV) << 6) | (u16::from(status_bits & 0x1F) << 1);
    body | (body.count_ones() % 2) as u16
}

/// Splits a frame into angle and status without checking it.
pub fn split_frame(word: u16) -> Ems22aFrame {
    Ems22aFrame {
        counts: word >> 6,
        status: ((word >> 1) & 0x1F) as u8,
    }
}

/// Checks parity and status; parity is checked first (a corrupt frame's status means nothing).
pub fn decode_frame(word: u16) -> Result<Ems22aFrame, FrameError> {
    if !word.count_ones().is_multiple_of(2) {
        return Err(FrameError::Parity);
    }
    let frame = split_frame(word);
    let bad = frame.status & (status::COF | status::LIN) != 0;
    if bad || frame.status & status::OCF == 0 {
        return Err(FrameError::Status(frame.status));
    }
    Ok(frame)
}

/// The encoder's shaft angle for `counts`, in [0, 2π).
pub fn counts_to_rad(counts: u16) -> f64 {
    f64::from(counts % COUNTS_PER_REV) * TAU / f64::from(COUNTS_PER_REV)
}

/// Per-joint calibration: `joint = direction * (encoder - offset)`, wrapped to (-π, π].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EncoderCalibration {
    pub offset_rad: [f64; JOINT_COUNT],
    pub direction: [Direction; JOINT_COUNT],
}

impl EncoderCalibration {
    pub fn from_config(config: &EncoderConfig) -> Self {
        EncoderCalibration {
            offset_rad: config.offset_rad,
            direction: config.direction,
        }
    }

    pub fn joint_rad(&self, joint: usize, counts: u16) -> f64 {
        let encoder_rad = counts_to_rad(counts);
        wrap_pi(self.direction[joint].sign() * (encoder_rad - self.offset_rad[joint]))
    }
}

/// The encoder chain on an SPI device.
pub struct EncoderChain<SPI> {
    spi: SPI,
    buffer: [u8; CHAIN_BYTES],
    calibration: EncoderCalibration,
}

impl<SPI: SpiDevice> EncoderChain<SPI> {
    pub fn new(spi: SPI, calibration: EncoderCalibration) -> Self {
        EncoderChain {
            spi,
            buffer: [0; CHAIN_BYTES],
            calibration,
        }
    }

    /// Reads all eight encoders in one transfer. A failed transfer returns `Err` and leaves every
    /// joint invalid; otherwise each joint's frame error (if any) goes into `errors[joint]` and the
    /// other joints keep their fresh angles. Invalid joints keep their last good `angle_rad`.
    pub fn read(
        &mut self,
        out: &mut [JointReading; JOINT_COUNT],
        errors: &mut [Option<HwError>; JOINT_COUNT],
    ) -> Result<(), HwError> {
        if let Err(e) = self.spi.read(&mut self.buffer) {
            out.iter_mut().for_each(|joint| joint.valid = false);
            return Err(HwError::Spi { kind: e.kind() });
        }
        for joint in 0..JOINT_COUNT {
            let word = u16::from_be_bytes([self.buffer[2 * joint], self.buffer[2 * joint + 1]]);
            errors[joint] = self.decode_joint(joint, word, &mut out[joint]);
        }
        Ok(())
    }

    fn decode_joint(&self, joint: usize, word: u16, out: &mut JointReading) -> Option<HwError> {
        let raw = split_frame(word);
        out.raw_counts = raw.counts;
        out.status_bits = raw.status;
        match decode_frame(word) {
            Ok(frame) => {
                out.angle_rad = self.calibration.joint_rad(joint, frame.counts);
                out.valid = true;
                None
            }
            Err(FrameError::Parity) => {
                out.valid = false;
                Some(HwError::EncoderParity { joint })
            }
            Err(FrameError::Status(bits)) => {
                out.valid = false;
                Some(HwError::EncoderStatus { joint, bits })
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_frames_decode() {
        // 512 counts (π), OCF only: 0b1000000000_10000_p; body has two ones, so p = 0.
        assert_eq!(encode_frame(512, status::HEALTHY), 0x8020);
        let frame = decode_frame(0x8020).expect("healthy frame");
        assert_eq!(frame.counts, 512);
        assert!((counts_to_rad(frame.counts) - std::f64::consts::PI).abs() < 1e-12);
        // 3 counts with OCF: three ones in the body, so the parity bit is set.
        assert_eq!(encode_frame(3, status::HEALTHY), 0x00E1);
        assert_eq!(decode_frame(0x00E1).map(|f| f.counts), Ok(3));
    }

    #[test]
    fn parity_and_status_errors_are_told_apart() {
        assert_eq!(decode_frame(0x8021), Err(FrameError::Parity));
        let lin = encode_frame(100, status::OCF | status::LIN);
        assert_eq!(
            decode_frame(lin),
            Err(FrameError::Status(status::OCF | status::LIN))
        );
        // Offset compensation not finished yet.
        assert_eq!(
            decode_frame(encode_frame(100, 0)),
            Err(FrameError::Status(0))
        );
        // Floating MISO: all zeros and all ones have even parity but bad status.
        assert_eq!(decode_frame(0x0000), Err(FrameError::Status(0)));
        assert_eq!(decode_frame(0xFFFF), Err(FrameError::Status(0x1F)));
        // Magnet drifting (MagINC) alone is a warning, not an error.
        assert!(decode_frame(encode_frame(3, status::OCF | status::MAG_INC)).is_ok());
    }

    #[test]
    fn calibration_applies_offset_and_direction() {
        let mut calibration = EncoderCalibration {
            offset_rad: [0.0; JOINT_COUNT],
            direction: [Direction::Forward; JOINT_COUNT],
        };
        calibration.offset_rad[2] = counts_to_rad(100);
        calibration.direction[2] = Direction::Reversed;
        let angle = calibration.joint_rad(2, 164);
        assert!((angle + counts_to_rad(64)).abs() < 1e-12, "{angle}");
        // Wraps into (-π, π].
        assert!((calibration.joint_rad(0, 1000) + counts_to_rad(24)).abs() < 1e-12);
    }
}
