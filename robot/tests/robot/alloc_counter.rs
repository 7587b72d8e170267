//! The shared metering allocator (stoch-test-support): allocations made by the current thread,
//! so a test can prove a code path allocates nothing while other tests run in parallel.

pub use stoch_test_support::alloc::{allocations_on_this_thread, MeteringAllocator};
