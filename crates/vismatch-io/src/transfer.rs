//! HDR signal encodings (docs/hdr-display.md): PQ (SMPTE ST 2084) of absolute display
//! luminance and HLG (ITU-R BT.2100), and the code points that tell a viewer which was used
//! (ITU-T H.273, as PNG's cICP chunk carries them).

use crate::Primaries;

/// How linear display light becomes the stored signal of an 8/16-bit output.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Transfer {
    /// sRGB (IEC 61966-2-1), relative to the display's white: SDR.
    #[default]
    Srgb,
    /// PQ (SMPTE ST 2084): the signal encodes absolute luminance up to 10 000 cd/m².
    Pq,
    /// HLG (ITU-R BT.2100): relative to the display's nominal peak, with its system gamma.
    Hlg,
}

impl Transfer {
    /// The name used on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Self::Srgb => "srgb",
            Self::Pq => "pq",
            Self::Hlg => "hlg",
        }
    }

    /// Its H.273 TransferCharacteristics code point (cICP): 13 sRGB, 16 PQ, 18 HLG.
    pub fn code_point(self) -> u8 {
        match self {
            Self::Srgb => 13,
            Self::Pq => 16,
            Self::Hlg => 18,
        }
    }
}

/// The H.273 ColourPrimaries code point of `p` (cICP): 1 for BT.709/sRGB, 9 for BT.2020, 12 for
/// P3 with a D65 white; `None` for other primaries.
pub fn primaries_code_point(p: Primaries) -> Option<u8> {
    let near = |q: Primaries| {
        let d = |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).abs().max((a[1] - b[1]).abs());
        [d(p.red, q.red), d(p.green, q.green), d(p.blue, q.blue), d(p.white, q.white)]
            .iter()
            .all(|&e| e < 5e-4)
    };
    [(Primaries::SRGB, 1), (Primaries::BT2020, 9), (Primaries::P3_D65, 12)]
        .iter()
        .find(|(q, _)| near(*q))
        .map(|&(_, c)| c)
}

/// PQ's largest luminance, cd/m².
pub const PQ_PEAK: f64 = 10_000.0;
const PQ_M1: f64 = 2610.0 / 16384.0;
const PQ_M2: f64 = 2523.0 / 4096.0 * 128.0;
const PQ_C1: f64 = 3424.0 / 4096.0;
const PQ_C2: f64 = 2413.0 / 4096.0 * 32.0;
const PQ_C3: f64 = 2392.0 / 4096.0 * 32.0;

/// The PQ signal (0 to 1) of absolute luminance `cd` cd/m² (ST 2084's inverse EOTF; 0 for NaN
/// and below, 1 from 10 000 up).
pub fn pq_encode(cd: f64) -> f64 {
    if cd.is_nan() || cd <= 0.0 {
        return 0.0;
    }
    let y = (cd / PQ_PEAK).min(1.0).powf(PQ_M1);
    ((PQ_C1 + PQ_C2 * y) / (1.0 + PQ_C3 * y)).powf(PQ_M2)
}

/// The absolute luminance, cd/m², of PQ signal `n` (ST 2084's EOTF).
pub fn pq_decode(n: f64) -> f64 {
    if n.is_nan() || n <= 0.0 {
        return 0.0;
    }
    let p = n.min(1.0).powf(1.0 / PQ_M2);
    let y = ((p - PQ_C1).max(0.0) / (PQ_C2 - PQ_C3 * p)).powf(1.0 / PQ_M1);
    y * PQ_PEAK
}

/// HLG's OETF constants (BT.2100 Table 5).
pub const HLG_A: f64 = 0.178_832_77;
/// b = 1 − 4a.
pub const HLG_B: f64 = 0.284_668_92;
/// c = 0.5 − a·ln(4a).
pub const HLG_C: f64 = 0.559_910_73;

/// HLG's OETF: scene light `e` (0 to 1) to the signal.
pub fn hlg_oetf(e: f64) -> f64 {
    if e.is_nan() || e <= 0.0 {
        0.0
    } else if e <= 1.0 / 12.0 {
        (3.0 * e).sqrt()
    } else {
        HLG_A * (12.0 * e.min(1.0) - HLG_B).ln() + HLG_C
    }
}

/// The inverse of [`hlg_oetf`].
pub fn hlg_inverse_oetf(v: f64) -> f64 {
    if v.is_nan() || v <= 0.0 {
        0.0
    } else if v <= 0.5 {
        v * v / 3.0
    } else {
        (((v.min(1.0) - HLG_C) / HLG_A).exp() + HLG_B) / 12.0
    }
}

/// HLG's system gamma for a display of nominal peak `peak` cd/m² (BT.2100 note 5f:
/// 1.2 + 0.42·log10(peak/1000), 1.2 at 1 000 cd/m²).
pub fn hlg_gamma(peak: f64) -> f64 {
    1.2 + 0.42 * (peak.max(1.0) / 1000.0).log10()
}

/// An HDR signal: the transfer, the display's peak and black, and the output primaries' own
/// luminance weights (HLG's OOTF works on luminance).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HdrSignal {
    /// PQ or HLG.
    pub transfer: Transfer,
    /// The display's white (its nominal peak), cd/m²: a pixel value of 1.
    pub peak: f64,
    /// The display's black, cd/m²: what a value of 0 shows (PQ encodes it; the mDCV chunk's
    /// minimum).
    pub black: f64,
    /// The output's primaries.
    pub primaries: Primaries,
    /// Their luminance weights (the Y row of RGB → XYZ).
    pub luminance: [f64; 3],
}

impl HdrSignal {
    /// The signal (0 to 1 each) of a pixel of display-relative linear light `rgb` (1 = the
    /// display's white, `peak`).
    pub fn encode(&self, rgb: [f32; 3]) -> [f64; 3] {
        let v = rgb.map(|c| if c.is_finite() { f64::from(c).max(0.0) } else { 0.0 });
        match self.transfer {
            Transfer::Srgb => v.map(|c| f64::from(crate::ldr::srgb_encode(to32(c)))),
            // The display shows its black at 0 and its peak at 1: the absolute luminance.
            Transfer::Pq => v.map(|c| pq_encode(self.black + c * (self.peak - self.black))),
            Transfer::Hlg => {
                // Display light Fd/Lw = v; Yd/Lw = Ys^γ, so scene light Es = v / Ys^(γ−1).
                let g = hlg_gamma(self.peak);
                let yd: f64 = (0..3).map(|k| self.luminance[k] * v[k]).sum();
                if yd <= 0.0 {
                    return [0.0; 3];
                }
                let ys = yd.powf(1.0 / g);
                let scale = ys.powf(1.0 - g);
                v.map(|c| hlg_oetf(c * scale))
            }
        }
    }

    /// The display-relative linear light of signal `s` ([`HdrSignal::encode`]'s inverse).
    pub fn decode(&self, s: [f64; 3]) -> [f64; 3] {
        match self.transfer {
            Transfer::Srgb => s.map(crate::ldr::srgb_decode),
            Transfer::Pq => s.map(|c| (pq_decode(c) - self.black) / (self.peak - self.black)),
            Transfer::Hlg => {
                let g = hlg_gamma(self.peak);
                let e = s.map(hlg_inverse_oetf);
                let ys: f64 = (0..3).map(|k| self.luminance[k] * e[k]).sum();
                let scale = if ys > 0.0 { ys.powf(g - 1.0) } else { 0.0 };
                e.map(|c| c * scale)
            }
        }
    }
}

fn to32(v: f64) -> f32 {
    vismatch_core::cast::to_f32(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pq_matches_st_2084s_published_values() {
        for (cd, n) in [(100.0, 0.508_078), (1000.0, 0.751_827), (10_000.0, 1.0)] {
            assert!((pq_encode(cd) - n).abs() < 5e-7, "{cd} cd/m²: {}", pq_encode(cd));
            assert!((pq_decode(n) / cd - 1.0).abs() < 1e-5, "{n}: {}", pq_decode(n));
        }
        assert!(pq_encode(0.0) < 1e-6 && pq_encode(f64::NAN) == 0.0, "black");
        for k in 0..=40 {
            let cd = 10f64.powf(-4.0 + 0.2 * f64::from(k));
            let back = pq_decode(pq_encode(cd));
            assert!((back / cd - 1.0).abs() < 1e-9, "round trip at {cd}: {back}");
        }
    }

    #[test]
    fn hlg_constants_and_round_trips() {
        assert!((HLG_B - (1.0 - 4.0 * HLG_A)).abs() < 1e-8, "b = 1 - 4a");
        assert!((HLG_C - (0.5 - HLG_A * (4.0 * HLG_A).ln())).abs() < 1e-8, "c = 0.5 - a ln 4a");
        assert!((hlg_oetf(1.0 / 12.0) - 0.5).abs() < 1e-12, "the knee at 1/12 is 0.5");
        assert!((hlg_oetf(1.0) - 1.0).abs() < 1e-7, "1 is 1: {}", hlg_oetf(1.0));
        for k in 1..=100 {
            let e = f64::from(k) / 100.0;
            assert!((hlg_inverse_oetf(hlg_oetf(e)) - e).abs() < 1e-12, "{e}");
        }
        assert!((hlg_gamma(1000.0) - 1.2).abs() < 1e-12, "γ = 1.2 at 1000 cd/m²");
        let s = HdrSignal {
            transfer: Transfer::Hlg,
            peak: 1000.0,
            black: 0.005,
            primaries: Primaries::BT2020,
            luminance: [0.2627, 0.6780, 0.0593],
        };
        // Peak white is signal 1; BT.2408's reference white, 203 cd/m², is about 0.75.
        let white = s.encode([1.0; 3]);
        assert!(white.iter().all(|c| (c - 1.0).abs() < 1e-7), "{white:?}");
        let reference = s.encode([0.203f32; 3])[0];
        assert!((reference - 0.75).abs() < 0.005, "203 cd/m²: {reference}");
        // Saturated colours near the peak lie outside HLG's range (scene light above 1) and
        // clip; these are inside it.
        for rgb in [[0.5f32, 0.2, 0.05], [0.01, 0.02, 0.03], [0.5, 0.0, 0.0]] {
            let back = s.decode(s.encode(rgb));
            for k in 0..3 {
                assert!((back[k] - f64::from(rgb[k])).abs() < 1e-6, "{rgb:?} -> {back:?}");
            }
        }
    }

    #[test]
    fn code_points_name_the_primaries_and_transfers() {
        assert_eq!(primaries_code_point(Primaries::BT2020), Some(9), "BT.2020");
        assert_eq!(primaries_code_point(Primaries::SRGB), Some(1), "BT.709");
        assert_eq!(primaries_code_point(Primaries::P3_D65), Some(12), "P3-D65");
        assert_eq!(primaries_code_point(Primaries::RADIANCE), None, "RADIANCE's own");
        assert_eq!(
            [Transfer::Srgb, Transfer::Pq, Transfer::Hlg].map(Transfer::code_point),
            [13, 16, 18],
            "TCs"
        );
    }
}
