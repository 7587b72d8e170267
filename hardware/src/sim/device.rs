//! The byte-level view of a simulated I2C register device.

/// What a register chip sees on the wire during one transaction to its address.
///
/// Every write segment (after a START or repeated START) begins with the register pointer; reads
/// continue from the pointer. Adjacent operations of the same kind form one segment, as
/// embedded-hal 1.0 specifies.
pub(crate) trait RegisterDevice {
    /// The first byte of a write segment.
    fn set_pointer(&mut self, pointer: u8);
    /// A data byte after the pointer.
    fn write_data(&mut self, byte: u8);
    /// One byte read from the current pointer.
    fn read_data(&mut self) -> u8;
    /// The STOP at the end of the transaction.
    fn stop(&mut self) {}
}
