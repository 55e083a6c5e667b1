//! The foveal grid's layout, as every stage that interpolates it reads it: `g` samples across
//! a picture of `n` pixels, sample `i` centred at (i + ½)/g of it (DESIGN §1.4).

/// Where a pixel falls between two sample centres along one axis of the grid.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tap {
    /// The sample centre at or before the pixel.
    pub lo: usize,
    /// The one after it (`lo` itself at the last centre).
    pub hi: usize,
    /// The weight of `hi`, in [0, 1).
    pub t: f64,
}

impl Tap {
    /// Pixel `p` of `n` against `g` ≥ 1 sample centres, clamped to the outermost centres: the
    /// edge values hold beyond them, never extrapolated.
    #[inline]
    #[must_use]
    pub fn new(p: usize, n: usize, g: usize) -> Self {
        let last = g - 1;
        let pos = ((p as f64 + 0.5) / n as f64 * g as f64 - 0.5).clamp(0.0, last as f64);
        let lo = crate::cast::floor_index(pos).min(last);
        Self { lo, hi: (lo + 1).min(last), t: pos - lo as f64 }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn taps_hit_centres_and_clamp_at_the_edges() {
        // 8 pixels over 2 samples: centres at pixel positions 1.5 and 5.5.
        let taps: Vec<Tap> = (0..8).map(|k| Tap::new(k, 8, 2)).collect();
        assert_eq!(taps[0], Tap { lo: 0, hi: 1, t: 0.0 }, "clamped left of the first centre");
        assert_eq!(taps[1], Tap { lo: 0, hi: 1, t: 0.0 }, "left of the first centre");
        assert_eq!(taps[2], Tap { lo: 0, hi: 1, t: 0.125 }, "just past the first centre");
        assert_eq!(taps[7], Tap { lo: 1, hi: 1, t: 0.0 }, "clamped at the last centre");
        // 3 pixels over 3 samples: each pixel is a centre.
        for k in 0..3 {
            let tap = Tap::new(k, 3, 3);
            assert_eq!((tap.lo, tap.t), (k, 0.0), "pixel {k} is sample {k}'s centre");
        }
    }
}
