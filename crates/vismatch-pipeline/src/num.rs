//! The narrowing conversions the pipeline makes: the workspace's own, from `vismatch-core`,
//! under the names the pipeline's modules import.

pub(crate) use vismatch_core::cast::{floor_index, to_f32};
