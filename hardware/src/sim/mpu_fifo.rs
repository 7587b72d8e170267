//! The MPU-6050 core's 1024-byte FIFO, as the register map describes it: samples are appended
//! in register order at the sample rate, a full FIFO drops its oldest bytes (so a reader that
//! let it overflow loses the frame boundaries), and reading an empty FIFO repeats the last byte.

/// FIFO size in bytes (register map rev. 4.2, section 4.17): the driver's own figure.
pub use crate::drivers::mpu9150::FIFO_CAPACITY_BYTES as FIFO_CAPACITY;

/// A fixed ring buffer, so sampling never allocates.
#[derive(Clone, Debug)]
pub struct MpuFifo {
    bytes: [u8; FIFO_CAPACITY],
    start: usize,
    len: usize,
    last_read: u8,
    overflowed: bool,
}

impl MpuFifo {
    pub fn new() -> Self {
        MpuFifo {
            bytes: [0; FIFO_CAPACITY],
            start: 0,
            len: 0,
            last_read: 0,
            overflowed: false,
        }
    }

    /// Bytes waiting (FIFO_COUNT).
    pub fn len(&self) -> usize {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Whether bytes were dropped since the last [`MpuFifo::take_overflow`] (INT_STATUS bit 4).
    pub fn take_overflow(&mut self) -> bool {
        core::mem::take(&mut self.overflowed)
    }

    pub fn clear(&mut self) {
        self.start = 0;
        self.len = 0;
    }

    /// Appends `frame`; when full, the oldest bytes make room.
    pub fn push(&mut self, frame: &[u8]) {
        for &byte in frame {
            if self.len == FIFO_CAPACITY {
                self.start = (self.start + 1) % FIFO_CAPACITY;
                self.len -= 1;
                self.overflowed = true;
            }
            self.bytes[(self.start + self.len) % FIFO_CAPACITY] = byte;
            self.len += 1;
        }
    }

    /// The oldest byte (FIFO_R_W); an empty FIFO repeats the last byte it gave.
    pub fn pop(&mut self) -> u8 {
        if self.len > 0 {
            self.last_read = self.bytes[self.start];
            self.start = (self.start + 1) % FIFO_CAPACITY;
            self.len -= 1;
        }
        self.last_read
    }
}

impl Default for MpuFifo {
    fn default() -> Self {
        Self::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bytes_come_out_in_order_and_an_empty_fifo_repeats_the_last() {
        let mut fifo = MpuFifo::new();
        fifo.push(&[1, 2, 3]);
        assert_eq!(fifo.len(), 3);
        assert_eq!(
            [fifo.pop(), fifo.pop(), fifo.pop(), fifo.pop()],
            [1, 2, 3, 3]
        );
        assert!(fifo.is_empty());
    }

    #[test]
    fn a_full_fifo_drops_its_oldest_bytes_and_says_so() {
        let mut fifo = MpuFifo::new();
        let frame = [7u8; 14];
        for _ in 0..73 {
            fifo.push(&frame);
        }
        assert_eq!(fifo.len(), 1022);
        assert!(!fifo.take_overflow());
        fifo.push(&[1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14]);
        assert_eq!(fifo.len(), FIFO_CAPACITY);
        assert!(fifo.take_overflow() && !fifo.take_overflow());
        let mut last = 0;
        for _ in 0..FIFO_CAPACITY {
            last = fifo.pop();
        }
        assert_eq!(last, 14, "the newest byte survives");
    }
}
