//! The figures compared for one case: mapping, pictures, headers.

use crate::oracle::Run;
use std::io::{BufRead, BufReader};
use std::path::Path;
use vismatch::io::{read_radiance, Limits, Primaries};
use vismatch::pipeline::display::{rgb_to_xyz, RADIANCE_BRIGHT};

/// RADIANCE's white efficacy: pcond's `-x` in linear mode is off by this over Ldmax.
const WHITE_EFFICACY: f64 = 179.0;

/// Pixels darker than this fraction of display white in both pictures are left out of the
/// log-luminance figures (RGBE keeps 8 bits, so a near-black value's log is noise).
pub(crate) const LUMINANCE_FLOOR: f64 = 1.0 / 255.0;

/// Pixels must be at least this bright in both pictures to count in the chromaticity
/// figures: below, a channel a few steps of the shared exponent small moves u'v' visibly.
pub(crate) const CHROMA_FLOOR: f64 = 0.01;

/// What one case measured.
#[derive(Clone, Debug, Default)]
pub(crate) struct Measured {
    /// pcond used its linear operator (its header has EXPOSURE=), so its `-x` values were
    /// corrected by Ldmax/179 before comparing (see docs/pcond-compat.md).
    pub(crate) linear: bool,
    /// Mapping points compared, and max / RMS of |Δlog10 Ld|.
    pub(crate) map_points: usize,
    pub(crate) map_max: f64,
    pub(crate) map_rms: f64,
    /// Pixels in the log-luminance figures, and the median, p99 and max of |Δlog10 L|.
    pub(crate) pixels: usize,
    pub(crate) dlog_p50: f64,
    pub(crate) dlog_p99: f64,
    pub(crate) dlog_max: f64,
    /// RADIANCE's radcompare measure over every colour value: RMS and max.
    pub(crate) rad_rms: f64,
    pub(crate) rad_max: f64,
    /// Δu'v' (CIE 1976) between the two pictures' colours: p99 and max.
    pub(crate) duv_p99: f64,
    pub(crate) duv_max: f64,
    /// Header lines one tool wrote and the other did not (command lines aside).
    pub(crate) header_diffs: Vec<String>,
}

/// `(Lw, Ld)` pairs of a `-x` file.
fn read_mapping(path: &Path) -> Result<Vec<(f64, f64)>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut pairs = Vec::new();
    for line in text.lines().filter(|l| !l.trim().is_empty()) {
        let v: Vec<f64> = line.split_whitespace().filter_map(|t| t.parse().ok()).collect();
        match v[..] {
            [w, d] if w > 0.0 && d > 0.0 => pairs.push((w, d)),
            _ => return Err(format!("{}: bad line {line:?}", path.display())),
        }
    }
    pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
    Ok(pairs)
}

/// log10 Ld of `b` at log10 Lw `x`, interpolated linearly in log-log; `None` outside.
fn interpolate(b: &[(f64, f64)], x: f64) -> Option<f64> {
    let i = b.partition_point(|p| p.0.log10() < x);
    let at = |k: usize| (b[k].0.log10(), b[k].1.log10());
    match i {
        0 => (b.first().map(|p| p.0.log10()) == Some(x)).then(|| at(0).1),
        n if n >= b.len() => None,
        _ => {
            let ((x0, y0), (x1, y1)) = (at(i - 1), at(i));
            Some(if x1 == x0 { y1 } else { y0 + (y1 - y0) * (x - x0) / (x1 - x0) })
        }
    }
}

/// The header lines of a RADIANCE picture, between the magic line and the blank line.
fn header(path: &Path) -> Result<Vec<String>, String> {
    let f = std::fs::File::open(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut lines = Vec::new();
    for line in BufReader::new(f).split(b'\n') {
        let line = line.map_err(|e| e.to_string())?;
        let text = String::from_utf8_lossy(&line).trim_end_matches('\r').to_string();
        if text.is_empty() {
            break;
        }
        if !text.starts_with("#?") {
            lines.push(text);
        }
    }
    Ok(lines)
}

fn exposure(lines: &[String]) -> Option<f64> {
    lines.iter().find_map(|l| l.strip_prefix("EXPOSURE=")).and_then(|v| v.trim().parse().ok())
}

/// Header lines in one and not the other, ignoring each tool's own command line and
/// comparing EXPOSURE= values to pcond's printed precision.
fn header_diffs(run: &Run, a: &[String], b: &[String]) -> Vec<String> {
    let keep = |l: &&String, program: &str| !l.starts_with(program) && !l.starts_with("EXPOSURE=");
    let mut a: Vec<&String> = a.iter().filter(|l| keep(l, &run.pcond_program)).collect();
    let mut b: Vec<&String> = b.iter().filter(|l| keep(l, &run.vismatch_program)).collect();
    a.sort();
    b.sort();
    let mut diffs: Vec<String> = a
        .iter()
        .filter(|l| !b.contains(l))
        .map(|l| format!("only pcond: {l}"))
        .chain(b.iter().filter(|l| !a.contains(l)).map(|l| format!("only vismatch: {l}")))
        .collect();
    diffs.sort();
    diffs
}

/// The `per_mille`/1000 quantile of sorted values, by nearest rank.
fn quantile(sorted: &[f64], per_mille: usize) -> f64 {
    if sorted.is_empty() {
        return 0.0;
    }
    sorted[((sorted.len() - 1) * per_mille.min(1000) + 500) / 1000]
}

fn uv(xyz: [f64; 3]) -> [f64; 2] {
    let d = xyz[0] + 15.0 * xyz[1] + 3.0 * xyz[2];
    if d > 0.0 {
        [4.0 * xyz[0] / d, 9.0 * xyz[1] / d]
    } else {
        [0.0, 0.0]
    }
}

/// Compare everything one case produced.
pub(crate) fn compare(run: &Run) -> Result<Measured, String> {
    let mut m = Measured::default();
    let (ha, hb) = (header(&run.pcond_pic)?, header(&run.vismatch_pic)?);
    m.linear = exposure(&ha).is_some();
    m.header_diffs = header_diffs(run, &ha, &hb);
    match (exposure(&ha), exposure(&hb)) {
        // pcond prints 5 significant digits (`%.4e`).
        (Some(x), Some(y)) if ((x - y) / x).abs() > 1e-4 => {
            m.header_diffs.push(format!("EXPOSURE= {x:e} (pcond) vs {y:e}"));
        }
        (Some(_), None) => m.header_diffs.push("only pcond: EXPOSURE=".into()),
        (None, Some(_)) => m.header_diffs.push("only vismatch: EXPOSURE=".into()),
        _ => {}
    }

    // Mapping, in log10 display luminance over pcond's bin centres.
    let (a, b) = (read_mapping(&run.pcond_map)?, read_mapping(&run.vismatch_map)?);
    let inside = |d: f64| d > run.ld_min * (1.0 + 1e-6) && d < run.ld_max * (1.0 - 1e-6);
    let diffs: Vec<f64> = a
        .iter()
        .filter_map(|&(w, d)| {
            let d = if m.linear {
                // pcond's putmapping scales by WHTEFFICACY once too often in linear mode
                // and clamps the wrong value: compare only points it did not clamp.
                if !inside(d) {
                    return None;
                }
                d * run.ld_max / WHITE_EFFICACY
            } else {
                d
            };
            let y = interpolate(&b, w.log10())?;
            (!m.linear || inside(10f64.powf(y))).then(|| (d.log10() - y).abs())
        })
        .collect();
    m.map_points = diffs.len();
    m.map_max = diffs.iter().copied().fold(0.0, f64::max);
    m.map_rms = if diffs.is_empty() {
        0.0
    } else {
        (diffs.iter().map(|d| d * d).sum::<f64>() / diffs.len() as f64).sqrt()
    };

    pictures(&run.pcond_pic, &run.vismatch_pic, &mut m)?;
    Ok(m)
}

/// The picture figures of [`Measured`] (log luminance, radcompare, Δu'v'), `a` the reference.
pub(crate) fn pictures(a: &Path, b: &Path, m: &mut Measured) -> Result<(), String> {
    let read = |p: &Path| {
        let f = std::fs::File::open(p).map_err(|e| format!("{}: {e}", p.display()))?;
        read_radiance(BufReader::new(f), &Limits::default())
            .map_err(|e| format!("{}: {e}", p.display()))
    };
    let (pa, pb) = (read(a)?, read(b)?);
    if pa.pixels.dim() != pb.pixels.dim() {
        return Err(format!("sizes differ: {:?} vs {:?}", pa.pixels.dim(), pb.pixels.dim()));
    }
    let to_xyz = rgb_to_xyz(Primaries::RADIANCE).map_err(|e| e.to_string())?;
    let (mut dlog, mut duv) = (Vec::new(), Vec::new());
    let (mut sum2, mut count, mut rad_max) = (0.0f64, 0usize, 0.0f64);
    let lanes =
        pa.pixels.lanes(ndarray::Axis(2)).into_iter().zip(pb.pixels.lanes(ndarray::Axis(2)));
    for (ca, cb) in lanes {
        let ca = [ca[0], ca[1], ca[2]].map(f64::from);
        let cb = [cb[0], cb[1], cb[2]].map(f64::from);
        for (x, y) in ca.iter().zip(&cb) {
            let r = (x - y).abs() / (0.007f64).max((x.abs() + y.abs()) / 2.0);
            sum2 += r * r;
            count += 1;
            rad_max = rad_max.max(r);
        }
        let lum = |c: [f64; 3]| (0..3).map(|i| f64::from(RADIANCE_BRIGHT[i]) * c[i]).sum::<f64>();
        let (la, lb) = (lum(ca), lum(cb));
        if la.max(lb) >= LUMINANCE_FLOOR {
            dlog.push((la.max(1e-9).log10() - lb.max(1e-9).log10()).abs());
        }
        if la.min(lb) >= CHROMA_FLOOR {
            let xyz = |c: [f64; 3]| to_xyz.map(|row| row[0] * c[0] + row[1] * c[1] + row[2] * c[2]);
            let (ua, ub) = (uv(xyz(ca)), uv(xyz(cb)));
            duv.push(((ua[0] - ub[0]).powi(2) + (ua[1] - ub[1]).powi(2)).sqrt());
        }
    }
    dlog.sort_by(f64::total_cmp);
    duv.sort_by(f64::total_cmp);
    m.pixels = dlog.len();
    m.dlog_p50 = quantile(&dlog, 500);
    m.dlog_p99 = quantile(&dlog, 990);
    m.dlog_max = dlog.last().copied().unwrap_or(0.0);
    m.rad_rms = if count > 0 { (sum2 / count as f64).sqrt() } else { 0.0 };
    m.rad_max = rad_max;
    m.duv_p99 = quantile(&duv, 990);
    m.duv_max = duv.last().copied().unwrap_or(0.0);
    Ok(())
}
