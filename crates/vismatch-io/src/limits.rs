//! Bounds on what a file header may make us allocate.

use crate::error::{IoError, LimitKind};

/// Caps on the size a picture may declare, checked before anything is allocated for it.
///
/// A hostile or corrupt header can declare 100000×100000 pixels in a few bytes; readers compare
/// the declared size with these limits first and return [`IoError::Limits`] instead of trying
/// to allocate.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Limits {
    /// Most pixels a picture may have (default 2²⁸ ≈ 268 million, e.g. 16384×16384).
    pub max_pixels: u64,
    /// Most bytes a reader may allocate for one picture, decoded pixels included
    /// (default 4 GiB).
    pub max_alloc_bytes: u64,
}

impl Default for Limits {
    fn default() -> Self {
        Self { max_pixels: 1 << 28, max_alloc_bytes: 4 << 30 }
    }
}

impl Limits {
    /// No limits at all; only for trusted input.
    pub const UNLIMITED: Self = Self { max_pixels: u64::MAX, max_alloc_bytes: u64::MAX };

    /// Checks a declared `width × height` picture that needs `bytes_per_pixel` bytes of
    /// working memory per pixel; returns the pixel count as `usize` when it fits.
    pub(crate) fn check(
        &self,
        width: u64,
        height: u64,
        bytes_per_pixel: u64,
    ) -> Result<usize, IoError> {
        let over =
            |kind, requested, limit| IoError::Limits { width, height, kind, requested, limit };
        let pixels = width.saturating_mul(height);
        if pixels > self.max_pixels {
            return Err(over(LimitKind::Pixels, pixels, self.max_pixels));
        }
        let bytes = pixels.saturating_mul(bytes_per_pixel);
        if bytes > self.max_alloc_bytes {
            return Err(over(LimitKind::AllocBytes, bytes, self.max_alloc_bytes));
        }
        usize::try_from(bytes)
            .and_then(|_| usize::try_from(pixels))
            .map_err(|_| over(LimitKind::AllocBytes, bytes, usize::MAX as u64))
    }
}

/// A zero-filled buffer of `len` elements whose allocation failure is an error, not an abort.
pub(crate) fn zeroed<T: Clone + Default>(len: usize) -> Result<Vec<T>, IoError> {
    let mut v = Vec::new();
    v.try_reserve_exact(len).map_err(|_| {
        IoError::Io(std::io::Error::new(
            std::io::ErrorKind::OutOfMemory,
            format!("cannot allocate {len} picture elements"),
        ))
    })?;
    v.resize(len, T::default());
    Ok(v)
}

/// Makes room for `additional` more elements in `v`, growing its capacity geometrically but
/// never beyond `total`, the final length that was checked against the limits.
pub(crate) fn reserve<T>(v: &mut Vec<T>, additional: usize, total: usize) -> Result<(), IoError> {
    let needed = v.len() + additional;
    if needed > v.capacity() {
        let target = needed.max(v.capacity().saturating_mul(2)).min(total.max(needed));
        v.try_reserve_exact(target - v.len()).map_err(|_| {
            IoError::Io(std::io::Error::new(
                std::io::ErrorKind::OutOfMemory,
                format!("cannot allocate {target} picture elements"),
            ))
        })?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refuses_huge_declared_sizes() {
        let err = Limits::default().check(100_000, 100_000, 16).unwrap_err();
        assert!(
            matches!(
                err,
                IoError::Limits { kind: LimitKind::Pixels, requested: 10_000_000_000, .. }
            ),
            "got {err}"
        );
        let tight = Limits { max_pixels: 100, max_alloc_bytes: 1000 };
        let err = tight.check(10, 10, 16).unwrap_err();
        assert!(matches!(err, IoError::Limits { kind: LimitKind::AllocBytes, .. }), "got {err}");
        assert_eq!(tight.check(10, 10, 10).ok(), Some(100), "exactly at the limits is fine");
        assert!(Limits::default().check(u64::MAX, u64::MAX, 16).is_err(), "overflow is refused");
    }

    #[test]
    fn limit_message_names_size_and_limit() {
        let msg = Limits::default().check(100_000, 100_000, 16).unwrap_err().to_string();
        assert_eq!(
            msg, "100000x100000 picture needs 10000000000 pixels, over the limit of 268435456",
            "message"
        );
    }
}
