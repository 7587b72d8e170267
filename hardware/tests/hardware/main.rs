//! The hardware layer on the simulated bus: exact bytes, one full tick, the chip models, every
//! injected fault's reaction, determinism and allocation-free ticks.

mod encoders;
mod imu;
mod imu_fifo;
mod limit_switches;
mod pca9685;
mod sim_bus;
mod startup;
mod support;
mod tick;

// Allocation counting (per thread, so parallel tests do not disturb each other): see
// `support::allocations`.
#[global_allocator]
static GLOBAL: stoch_test_support::alloc::MeteringAllocator =
    stoch_test_support::alloc::MeteringAllocator;
