//! End-to-end tests live in `tests/` of this crate (see issue 6).
