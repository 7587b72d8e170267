//! Fuzzes every decoder of stoch-protocol on arbitrary key, encoding and payload bytes.
//! It must never panic, hang, or allocate without bound. Run from `protocol/`:
//!
//! ```sh
//! cargo +nightly fuzz run decode
//! ```
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    stoch_protocol::codec::fuzz_decode(data);
});
