//! Integration tests for vismatch-io: one binary, one module per concern.

mod atomic;
mod bad_input;
mod common;
mod exr;
mod ldr;
mod pfm;
mod props;
mod radiance;
mod radiance_xcheck;
mod threads;
