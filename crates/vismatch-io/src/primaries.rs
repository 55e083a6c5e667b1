//! RGB colour spaces given by their CIE xy chromaticities: the type is the workspace's one
//! [`vismatch_core::Primaries`], which the readers fill from `PRIMARIES=` lines and OpenEXR's
//! `chromaticities` attribute.

pub use vismatch_core::Primaries;
