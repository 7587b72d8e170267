//! The PCA9685 servo board, through the `pwm-pca9685` driver.
//!
//! Start-up, mode bits and relax go through `pwm-pca9685`. The per-tick write is one 33-byte
//! auto-increment write from LED0_ON_L covering channels 0 to 7 only: the crate's bulk writes always
//! cover all 16 channels (65 bytes), which would double the bus time every tick (about 3 ms instead
//! of 6 ms at 100 kHz). That write goes through a second handle to the same bus and touches only
//! LED registers, so the crate's cached MODE1/MODE2 stay true.

use embedded_hal::i2c::I2c;
use pwm_pca9685::{Channel, OutputDriver, Pca9685};

use crate::error::{BusErrorClass, Device, HwError};
use crate::readings::JOINT_COUNT;

/// LED0_ON_L, the first channel register.
pub const LED0_ON_L: u8 = 0x06;
/// Bytes of one tick's servo write: register pointer plus ON_L, ON_H, OFF_L, OFF_H per channel.
pub const SERVO_FRAME_BYTES: usize = 1 + 4 * JOINT_COUNT;
/// Largest ON/OFF count (12-bit counter).
pub const MAX_COUNT: u16 = 4095;
/// The oscillator needs 500 µs after leaving sleep before the outputs are valid.
const OSCILLATOR_START_US: u64 = 500;

/// The servo board. Channels 0 to 7 are FL hip, FL knee, FR hip, FR knee, HL hip, HL knee, HR hip,
/// HR knee.
pub struct ServoBoard<I2C> {
    pca: Pca9685<I2C>,
    bus: I2C,
    address: u8,
    frame: [u8; SERVO_FRAME_BYTES],
}

impl<I2C> ServoBoard<I2C>
where
    I2C: I2c + Clone,
    I2C::Error: BusErrorClass,
{
    /// Wraps the board at `address`; nothing is sent until [`ServoBoard::init`].
    pub fn new(i2c: I2C, address: u8) -> Result<Self, HwError> {
        let bus = i2c.clone();
        let pca = Pca9685::new(i2c, address).map_err(|_| HwError::InvalidSetting {
            what: "the servo board address is not a valid PCA9685 address",
        })?;
        let mut frame = [0u8; SERVO_FRAME_BYTES];
        frame[0] = LED0_ON_L;
        Ok(ServoBoard {
            pca,
            bus,
            address,
            frame,
        })
    }

    /// Puts the chip to sleep (PRESCALE is only writable then), sets `prescale`, totem-pole
    /// outputs, auto-increment and all outputs full-off, then wakes the oscillator. The servos stay
    /// limp until the first [`ServoBoard::write_counts`].
    pub fn init(&mut self, prescale: u8) -> Result<(), HwError> {
        let address = self.address;
        let map = |e| map_pca_error(address, e);
        self.pca.disable().map_err(map)?;
        self.pca.set_prescale(prescale).map_err(map)?;
        self.pca
            .set_output_driver(OutputDriver::TotemPole)
            .map_err(map)?;
        self.pca.set_channel_full_off(Channel::All).map_err(map)?;
        self.pca.enable().map_err(map)?;
        std::thread::sleep(std::time::Duration::from_micros(OSCILLATOR_START_US));
        tracing::debug!(address, prescale, "servo board initialised");
        Ok(())
    }

    /// Writes the OFF counts of channels 0 to 7 (ON = 0) in one I2C write transaction. A count above
    /// 4095 is refused before anything is sent.
    pub fn write_counts(&mut self, counts: &[u16; JOINT_COUNT]) -> Result<(), HwError> {
        encode_counts(counts, &mut self.frame)?;
        self.bus
            .write(self.address, &self.frame)
            .map_err(|e| HwError::from_i2c(Device::ServoBoard, self.address, &e))
    }

    /// Full-off on every channel in one transaction (ALL_LED_OFF_H bit 4): the servos go limp.
    /// Used for relax and e-stop; the next [`ServoBoard::write_counts`] clears it per channel.
    pub fn relax(&mut self) -> Result<(), HwError> {
        let address = self.address;
        self.pca
            .set_channel_full_off(Channel::All)
            .map_err(|e| map_pca_error(address, e))
    }
}

/// Fills `frame` (pointer byte already at index 0) with ON = 0 and OFF = count, little-endian.
pub fn encode_counts(
    counts: &[u16; JOINT_COUNT],
    frame: &mut [u8; SERVO_FRAME_BYTES],
) -> Result<(), HwError> {
    for (channel, &count) in counts.iter().enumerate() {
        if count > MAX_COUNT {
            return Err(HwError::InvalidCount {
                channel: channel as u8,
                count,
            });
        }
        let base = 1 + 4 * channel;
        let [low, high] = count.to_le_bytes();
        frame[base..base + 4].copy_from_slice(&[0, 0, low, high]);
    }
    Ok(())
}

fn map_pca_error<E: BusErrorClass>(address: u8, error: pwm_pca9685::Error<E>) -> HwError {
    match error {
        pwm_pca9685::Error::I2C(e) => HwError::from_i2c(Device::ServoBoard, address, &e),
        pwm_pca9685::Error::InvalidInputData => HwError::InvalidSetting {
            what: "the PCA9685 prescale must be 3 to 255",
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn encode_rejects_counts_above_4095_naming_the_channel() {
        let mut frame = [0u8; SERVO_FRAME_BYTES];
        let mut counts = [307u16; JOINT_COUNT];
        counts[5] = 4096;
        assert_eq!(
            encode_counts(&counts, &mut frame),
            Err(HwError::InvalidCount {
                channel: 5,
                count: 4096
            })
        );
    }
}
