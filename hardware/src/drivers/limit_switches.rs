//! Eight limit switches on two ADS1115 (four single-ended inputs each), through `ads1x1x`.
//!
//! A one-shot conversion takes 1.2 ms at 860 samples/s, longer than we may block a tick, so the
//! inputs are sampled round-robin without waiting: each poll collects the finished conversion of
//! each chip (if any) and starts the next input's. At 50 Hz every switch is refreshed every 4 ticks
//! (80 ms). The switches pull their input down when pressed; ±4.096 V covers the 3.3 V pull-up.

use ads1x1x::channel::{SingleA0, SingleA1, SingleA2, SingleA3};
use ads1x1x::{ic, mode, Ads1x1x, DataRate16Bit, FullScaleRange, TargetAddr};
use embedded_hal::i2c::I2c;

use crate::error::{BusErrorClass, Device, HwError};
use crate::readings::{LimitReading, JOINT_COUNT};

/// Inputs per ADS1115.
pub const INPUTS_PER_ADC: usize = 4;
/// Volts per count at ±4.096 V full scale.
pub const VOLTS_PER_LSB: f64 = 4.096 / 32768.0;

type Adc<I2C> = Ads1x1x<I2C, ic::Ads1115, ic::Resolution16Bit, mode::OneShot>;

/// The ADS1115 address for a configured 7-bit address (0x48 to 0x4B).
pub fn target_addr(address: u8) -> Result<TargetAddr, HwError> {
    match address {
        0x48 => Ok(TargetAddr::Gnd),
        0x49 => Ok(TargetAddr::Vdd),
        0x4A => Ok(TargetAddr::Sda),
        0x4B => Ok(TargetAddr::Scl),
        _ => Err(HwError::InvalidSetting {
            what: "an ADS1115 address must be 0x48 to 0x4b",
        }),
    }
}

/// The eight switches.
pub struct LimitSwitches<I2C> {
    adcs: [Adc<I2C>; 2],
    addresses: [u8; 2],
    next_input: [usize; 2],
    needs_init: [bool; 2],
    pressed_below_v: f64,
}

impl<I2C> LimitSwitches<I2C>
where
    I2C: I2c,
    I2C::Error: BusErrorClass,
{
    /// Two ADCs on their buses (usually clones of one shared bus handle).
    pub fn new(i2c: [I2C; 2], addresses: [u8; 2], pressed_below_v: f64) -> Result<Self, HwError> {
        let [first, second] = i2c;
        let adcs = [
            Ads1x1x::new_ads1115(first, target_addr(addresses[0])?),
            Ads1x1x::new_ads1115(second, target_addr(addresses[1])?),
        ];
        Ok(LimitSwitches {
            adcs,
            addresses,
            next_input: [0; 2],
            needs_init: [true; 2],
            pressed_below_v,
        })
    }

    /// Sets ±4.096 V and 860 samples/s on both chips. A chip that fails is retried by every poll.
    pub fn init(&mut self) -> Result<(), HwError> {
        let results = [self.init_adc(0), self.init_adc(1)];
        results.into_iter().collect()
    }

    /// Collects finished conversions into `out` and starts the next ones. A chip that fails puts
    /// its error in `errors[index]`, marks its four switches invalid until they are re-measured and
    /// is re-initialised on the next poll; the other chip carries on.
    pub fn poll(
        &mut self,
        out: &mut [LimitReading; JOINT_COUNT],
        errors: &mut [Option<HwError>; 2],
    ) {
        for index in 0..2 {
            let result = if self.needs_init[index] {
                self.init_adc(index)
            } else {
                Ok(())
            };
            errors[index] = result.and_then(|()| self.poll_adc(index, out)).err();
            if errors[index].is_some() {
                self.needs_init[index] = true;
                let inputs = &mut out[index * INPUTS_PER_ADC..(index + 1) * INPUTS_PER_ADC];
                inputs.iter_mut().for_each(|input| input.valid = false);
            }
        }
    }

    fn init_adc(&mut self, index: usize) -> Result<(), HwError> {
        let adc = &mut self.adcs[index];
        let result = adc
            .set_full_scale_range(FullScaleRange::Within4_096V)
            .and_then(|()| adc.set_data_rate(DataRate16Bit::Sps860));
        result.map_err(|e| self.map_error(index, e))?;
        self.needs_init[index] = false;
        Ok(())
    }

    fn poll_adc(
        &mut self,
        index: usize,
        out: &mut [LimitReading; JOINT_COUNT],
    ) -> Result<(), HwError> {
        let input = self.next_input[index];
        let raw = match self.read_input(index, input) {
            Ok(raw) => raw,
            Err(nb::Error::WouldBlock) => return Ok(()),
            Err(nb::Error::Other(e)) => return Err(self.map_error(index, e)),
        };
        let voltage_v = f64::from(raw) * VOLTS_PER_LSB;
        out[index * INPUTS_PER_ADC + input] = LimitReading {
            pressed: voltage_v < self.pressed_below_v,
            voltage_v,
            valid: true,
        };
        let next = (input + 1) % INPUTS_PER_ADC;
        self.next_input[index] = next;
        // Starts the next conversion; it normally answers WouldBlock.
        match self.read_input(index, next) {
            Err(nb::Error::Other(e)) => Err(self.map_error(index, e)),
            _ => Ok(()),
        }
    }

    fn read_input(
        &mut self,
        index: usize,
        input: usize,
    ) -> nb::Result<i16, ads1x1x::Error<I2C::Error>> {
        let adc = &mut self.adcs[index];
        match input {
            0 => adc.read(SingleA0),
            1 => adc.read(SingleA1),
            2 => adc.read(SingleA2),
            _ => adc.read(SingleA3),
        }
    }

    fn map_error(&self, index: usize, error: ads1x1x::Error<I2C::Error>) -> HwError {
        match error {
            ads1x1x::Error::I2C(e) => HwError::from_i2c(
                Device::LimitAdc { index: index as u8 },
                self.addresses[index],
                &e,
            ),
            ads1x1x::Error::InvalidInputData => HwError::InvalidSetting {
                what: "the ADS1115 driver refused a setting",
            },
        }
    }
}
