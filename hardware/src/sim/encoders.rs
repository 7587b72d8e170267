//! The simulated EMS22A chain: each joint's true angle through its encoder's mounting, as the
//! 16-bit frames the real chain clocks out (frame 0 first), with injectable parity and status
//! faults. Bytes clocked past the eighth frame read 0, as from a first encoder whose input is
//! tied low.

use std::f64::consts::TAU;

use crate::config::Direction;
use crate::drivers::encoders::{encode_frame, status, CHAIN_BYTES, COUNTS_PER_REV};
use crate::readings::JOINT_COUNT;

/// The chain's mounting and its injected faults.
#[derive(Clone, Debug)]
pub struct EncoderChainModel {
    offset_rad: [f64; JOINT_COUNT],
    direction: [Direction; JOINT_COUNT],
    pub(crate) parity_fault: [bool; JOINT_COUNT],
    pub(crate) status_override: [Option<u8>; JOINT_COUNT],
}

impl EncoderChainModel {
    pub fn new(offset_rad: [f64; JOINT_COUNT], direction: [Direction; JOINT_COUNT]) -> Self {
        EncoderChainModel {
            offset_rad,
            direction,
            parity_fault: [false; JOINT_COUNT],
            status_override: [None; JOINT_COUNT],
        }
    }

    /// The count encoder `joint` reads for a joint angle (rounded to the nearest count).
    pub fn counts_for(&self, joint: usize, joint_rad: f64) -> u16 {
        let shaft = self.direction[joint].sign() * joint_rad + self.offset_rad[joint];
        let counts = (shaft.rem_euclid(TAU) / TAU * f64::from(COUNTS_PER_REV)).round();
        (counts as u16) % COUNTS_PER_REV
    }

    /// The bytes of one transfer for these joint angles.
    pub fn chain_bytes(&self, joint_rad: &[f64; JOINT_COUNT]) -> [u8; CHAIN_BYTES] {
        let mut bytes = [0u8; CHAIN_BYTES];
        for joint in 0..JOINT_COUNT {
            let bits = self.status_override[joint].unwrap_or(status::HEALTHY);
            let mut frame = encode_frame(self.counts_for(joint, joint_rad[joint]), bits);
            if self.parity_fault[joint] {
                frame ^= 1;
            }
            bytes[2 * joint..2 * joint + 2].copy_from_slice(&frame.to_be_bytes());
        }
        bytes
    }
}
