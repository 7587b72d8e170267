//! [`PiSpi`]: rppal's SPI as an embedded-hal 1.0 `SpiDevice`, without allocating per transfer.
//!
//! rppal's own `SimpleHalSpiDevice` collects its segments into a `Vec` on every transaction. The
//! encoder read is a single operation, so that case is one stack segment here; anything longer
//! falls back to a `Vec` (never on the tick path). Chip select is driven by the kernel for the
//! whole transaction.

use embedded_hal::spi::{ErrorType, Operation, SpiDevice};
use rppal::spi::{Bus, Error, Mode, Segment, SlaveSelect, Spi};

use crate::config::EncoderConfig;
use crate::error::InitError;

/// The encoder chain's SPI device (mode 1).
pub struct PiSpi {
    spi: Spi,
}

impl PiSpi {
    /// Opens `/dev/spidevB.S` in mode 1 at the configured clock.
    pub fn open(config: &EncoderConfig) -> Result<Self, InitError> {
        let path = format!("/dev/spidev{}.{}", config.spi_bus, config.slave_select);
        let open_error = |reason: String| InitError::Open {
            what: "the encoder SPI device",
            path: path.clone(),
            reason,
            hint: "enable SPI (raspi-config, or dtparam=spi=on) and run as a user in the spi group",
        };
        let bus = bus(config.spi_bus).ok_or_else(|| open_error("no such SPI bus".into()))?;
        let ss = slave_select(config.slave_select)
            .ok_or_else(|| open_error("no such chip select".into()))?;
        let spi = Spi::new(bus, ss, config.clock_hz, Mode::Mode1)
            .map_err(|e| open_error(e.to_string()))?;
        Ok(PiSpi { spi })
    }
}

fn bus(index: u8) -> Option<Bus> {
    const BUSES: [Bus; 7] = [
        Bus::Spi0,
        Bus::Spi1,
        Bus::Spi2,
        Bus::Spi3,
        Bus::Spi4,
        Bus::Spi5,
        Bus::Spi6,
    ];
    BUSES.get(usize::from(index)).copied()
}

fn slave_select(index: u8) -> Option<SlaveSelect> {
    const SELECTS: [SlaveSelect; 3] = [SlaveSelect::Ss0, SlaveSelect::Ss1, SlaveSelect::Ss2];
    SELECTS.get(usize::from(index)).copied()
}

impl ErrorType for PiSpi {
    type Error = Error;
}

impl SpiDevice for PiSpi {
    fn transaction(&mut self, ops: &mut [Operation<'_, u8>]) -> Result<(), Error> {
        match ops {
            [Operation::Read(buf)] => self.spi.transfer_segments(&[Segment::with_read(buf)]),
            [Operation::Write(bytes)] => self.spi.transfer_segments(&[Segment::with_write(bytes)]),
            [Operation::Transfer(read, write)] => {
                self.spi.transfer_segments(&[Segment::new(read, write)])
            }
            _ => self.transaction_slow(ops),
        }
    }
}

impl PiSpi {
    /// Any sequence of operations, chip select held throughout (allocates).
    fn transaction_slow(&mut self, ops: &mut [Operation<'_, u8>]) -> Result<(), Error> {
        let outgoing: Vec<Vec<u8>> = ops
            .iter()
            .map(|op| match op {
                Operation::TransferInPlace(buf) => buf.to_vec(),
                _ => Vec::new(),
            })
            .collect();
        let clock_hz = self.spi.clock_speed()?;
        let segments: Vec<Segment<'_, '_>> = ops
            .iter_mut()
            .zip(&outgoing)
            .map(|(op, out)| match op {
                Operation::Read(buf) => Segment::with_read(buf),
                Operation::Write(bytes) => Segment::with_write(bytes),
                Operation::Transfer(read, write) => Segment::new(read, write),
                Operation::TransferInPlace(buf) => Segment::new(buf, out),
                Operation::DelayNs(ns) => {
                    let delay_us = u16::try_from(ns.div_ceil(1000)).unwrap_or(u16::MAX);
                    Segment::with_settings(None, None, clock_hz, delay_us, 8, false)
                }
            })
            .collect();
        self.spi.transfer_segments(&segments)
    }
}
