//! The protocol crate's integration tests (one binary; one module per concern).

mod alloc_meter;
mod commands;
mod docs;
mod encodings;
mod golden;
mod golden_samples;
mod hostile;
mod keys;
mod roundtrip;
mod strategies;
mod velocity;

#[global_allocator]
static METER: alloc_meter::Meter = alloc_meter::Meter;
