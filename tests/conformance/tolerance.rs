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
    duv_max: 0.01,
    why: "",
};

/// Cases with their own bounds: (scene, options, tolerance). None at present: every case meets
/// the default over the whole picture since vismatch's pcond mode builds and reads the acuity
/// pyramid as pcond does up to the borders (`PyramidEdges::Pcond`; before, pcond -a on
/// office-dim4, panel and tiny-sources differed by up to 1.96 within 16 pixels of an edge).
pub(crate) const EXCEPTIONS: &[(&str, &str, Tolerance)] = &[];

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
        over("radcompare max", m.rad_max, self.rad_max);
        over("max Δu'v'", m.duv_max, self.duv_max);
        if m.map_points < 10 {
            out.push(format!("only {} mapping points compared", m.map_points));
        }
        out.extend(m.header_diffs.iter().map(|d| format!("header: {d}")));
        out
    }
}
