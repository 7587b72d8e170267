//! The shared metering allocator (stoch-test-support): the largest single allocation per
//! thread, so a test can show that hostile input does not make the decoder allocate huge buffers.

pub use stoch_test_support::alloc::{largest_allocation, MeteringAllocator as Meter};
