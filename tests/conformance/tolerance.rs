//! How close vismatch must come to pcond, case by case, and why.
//!
//! The default is RADIANCE's own test of pcond (`radcompare -h -rms 0.03 -rel 0.007 -max
//! 0.2`) for the pictures, plus bounds on the mapping and colours set from what vismatch's
//! pcond mode measures now that it reproduces pcond's histogram exactly (its `drand48`
//! point samples and pfilt's fovea): the mapping agrees to the precision pcond prints
//! (`%e`, 7 digits) and RGBE's 8-bit mantissa rounds the pictures. Exceptions are listed in
//! [`EXCEPTIONS`] with the reason measured for each; none is there to make a test pass
//! without one.

use crate::measure::Measured;

/// Bounds for one case.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Tolerance {
    /// Max |Δlog10 Ld| over the mapping.
    pub(crate) map_max: f64,
    /// p99 of |Δlog10 L| over the pictures' pixels.
    pub(crate) dlog_p99: f64,
    /// radcompare's RMS and max.
    pub(crate) rad_rms: f64,
    pub(crate) rad_max: f64,
    /// When set, `rad_max` holds away from the border ([`crate::measure::BORDER_BAND`])
    /// and this bounds the whole picture.
    pub(crate) rad_max_border: Option<f64>,
    /// Max Δu'v'.
    pub(crate) duv_max: f64,
    /// Why this case has its own bounds (empty for the default).
    pub(crate) why: &'static str,
}

/// The default: RADIANCE's bar for the pictures; the mapping to 10⁻³ decades (measured
/// ≤ 10⁻⁴: `%e` output and the float order of sums); p99 of the log difference to 0.005
/// decades (RGBE's half-step is 0.0017 decades at the largest channel, so two roundings
/// of differently computed values may differ by one step); Δu'v' to 0.01 (a channel one
/// RGBE step apart at 1% of white moves u'v' by up to that).
pub(crate) const DEFAULT: Tolerance = Tolerance {
    map_max: 1e-3,
    dlog_p99: 5e-3,
    rad_rms: 0.03,
    rad_max: 0.2,
    rad_max_border: None,
    duv_max: 0.01,
    why: "",
};

/// pcond's acuity pyramid (`ascanval`) differs from vismatch's at the picture's edges: it
/// drops an odd last row or column at each level and extrapolates the bilinear interpolation
/// within half a pyramid cell of the edge, where vismatch clamps (vismatch's pcond mode does
/// reproduce pcond's veil extrapolation, `addveil`). Measured: every radcompare value above
/// 0.2 lies within [`crate::measure::BORDER_BAND`] pixels of an edge (the max inside is
/// ≤ 0.071 in every case); the overall max reaches 0.34 (office-dim4 `-h`) to 1.96 (a street
/// lamp at the top edge of tiny-sources, `-a`).
const EDGE: Tolerance = Tolerance { rad_max_border: Some(2.0), ..DEFAULT };

/// Cases with their own bounds: (scene, options, tolerance).
pub(crate) const EXCEPTIONS: &[(&str, &str, Tolerance)] = &[
    ("office-dim4", "-h", Tolerance { why: "acuity pyramid extrapolated at the edges by pcond (-h includes -a in this scotopic scene); measured overall max 0.344", ..EDGE }),
    ("office-dim4", "-a", Tolerance { why: "acuity pyramid extrapolated at the edges by pcond; measured overall max 0.910", ..EDGE }),
    ("panel", "-a", Tolerance { why: "acuity pyramid extrapolated at the edges by pcond; measured overall max 0.589", ..EDGE }),
    (
        "tiny-sources",
        "-a",
        Tolerance {
            duv_max: 0.04,
            why: "acuity pyramid extrapolated at the edges by pcond around two street lamps on the top edge; measured overall max 1.957, Δu'v' 0.032",
            ..EDGE
        },
    ),
];

/// The bounds for a scene and option set.
pub(crate) fn for_case(scene: &str, opts: &str) -> Tolerance {
    EXCEPTIONS.iter().find(|(s, o, _)| *s == scene && *o == opts).map_or(DEFAULT, |(_, _, t)| *t)
}

impl Tolerance {
    /// The figures of `m` beyond these bounds, in words; empty when all hold.
    pub(crate) fn check(&self, m: &Measured) -> Vec<String> {
        let mut out = Vec::new();
        let mut over = |what: &str, value: f64, bound: f64| {
            if value.is_nan() || value > bound {
                out.push(format!("{what} {value:.4} > {bound}"));
            }
        };
        over("mapping max Δlog10", m.map_max, self.map_max);
        over("picture p99 Δlog10", m.dlog_p99, self.dlog_p99);
        over("radcompare RMS", m.rad_rms, self.rad_rms);
        match self.rad_max_border {
            None => over("radcompare max", m.rad_max, self.rad_max),
            Some(whole) => {
                over("radcompare max away from the border", m.rad_max_inner, self.rad_max);
                over("radcompare max", m.rad_max, whole);
            }
        }
        over("max Δu'v'", m.duv_max, self.duv_max);
        if m.map_points < 10 {
            out.push(format!("only {} mapping points compared", m.map_points));
        }
        out.extend(m.header_diffs.iter().map(|d| format!("header: {d}")));
        out
    }
}
