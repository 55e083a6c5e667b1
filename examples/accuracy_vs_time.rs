//! What accuracy costs in time: every accuracy knob of vismatch, timed against its most
//! accurate variant on the pictures given, and the tables and plot of docs/accuracy-vs-time.md.
//!
//! ```sh
//! tests/scenes/update-accuracy-doc.sh          # renders the scenes, then runs this
//! cargo run --release --example accuracy_vs_time -- --doc docs/accuracy-vs-time.md PICTURE...
//! ```
//!
//! For each knob, every other setting stays at its default and the effect the knob belongs to
//! is forced on. Times are the whole run (`vismatch::pipeline::run`, decode and encode
//! excluded), the best of [`REPEATS`]; errors compare the 8-bit sRGB output with the
//! reference variant's (code values, p99 and max over all channel values; CIE76 ΔE over
//! pixels, p99 and max) and, for the veil knobs, the foveal veil map itself.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;
use vismatch::glare::{veil_with, VeilParams, VeilSum, VeilWeight};
use vismatch::io::{read_picture, srgb_encode, HdrPicture, Limits};
use vismatch::pipeline::fovea::{foveal_size_at, FoveaRule, FovealImage};
use vismatch::pipeline::{luminance_coefficients, run, Config, Effect, RunOptions, Target};

/// Runs per variant; the fastest counts (the machine is shared and noisy).
const REPEATS: usize = 2;

/// A veil knob's variant as the glare crate sees it: weight, sum, foveal spacing (degrees).
type VeilVariant = fn(&str) -> (VeilWeight, VeilSum, f64);

/// The reference variant's time, output and veil map.
type Reference = (f64, ndarray::Array3<f32>, Option<Vec<[f32; 3]>>);

/// One variant of a knob: its label and how it changes the default configuration.
struct Variant {
    label: &'static str,
    apply: fn(&mut Config),
}

/// A knob: its name, the effect it needs, and its variants, the reference first.
struct Knob {
    name: &'static str,
    base: fn(&mut Config),
    variants: Vec<Variant>,
    /// Foveal veil map variants (weight, sum, spacing) for the veil knobs.
    veil_map: Option<VeilVariant>,
}

fn veil_on(c: &mut Config) {
    c.veil = Effect::On;
}

fn knobs() -> Vec<Knob> {
    vec![
        Knob {
            name: "veil weights",
            base: veil_on,
            variants: vec![
                Variant { label: "exact cos θ/θ²", apply: |c| c.veil_exact = true },
                Variant { label: "eq 10 (default)", apply: |_| {} },
            ],
            veil_map: Some(|l| {
                let w = if l.starts_with("exact") { VeilWeight::Exact } else { VeilWeight::Paper };
                (w, VeilSum::Direct, 1.0)
            }),
        },
        Knob {
            name: "veil sum",
            base: veil_on,
            variants: vec![
                Variant { label: "every pair", apply: |c| c.veil_opening = Some(0.0) },
                Variant { label: "tree 0.05", apply: |c| c.veil_opening = Some(0.05) },
                Variant { label: "tree 0.1", apply: |c| c.veil_opening = Some(0.1) },
                Variant { label: "tree 0.15", apply: |c| c.veil_opening = Some(0.15) },
                Variant { label: "tree 0.2", apply: |c| c.veil_opening = Some(0.2) },
                Variant { label: "tree 0.25 (default)", apply: |c| c.veil_opening = Some(0.25) },
                Variant { label: "tree 0.3", apply: |c| c.veil_opening = Some(0.3) },
                Variant { label: "tree 0.4", apply: |c| c.veil_opening = Some(0.4) },
            ],
            veil_map: Some(|l| {
                let sum = match l.split_whitespace().nth(1).and_then(|v| v.parse().ok()) {
                    Some(opening) => VeilSum::Tree { opening },
                    None => VeilSum::Direct,
                };
                (VeilWeight::Paper, sum, 1.0)
            }),
        },
        Knob {
            name: "foveal grid",
            base: veil_on,
            variants: vec![
                Variant { label: "¼°", apply: |c| c.fovea_deg = 0.25 },
                Variant { label: "½°", apply: |c| c.fovea_deg = 0.5 },
                Variant { label: "1° (default)", apply: |_| {} },
            ],
            veil_map: None,
        },
        Knob {
            name: "histogram bins",
            base: |_| {},
            variants: vec![
                Variant { label: "1000", apply: |c| c.bins = 1000 },
                Variant { label: "100 (default)", apply: |_| {} },
                Variant { label: "50", apply: |c| c.bins = 50 },
            ],
            veil_map: None,
        },
        Knob {
            name: "convergence tolerance",
            base: |_| {},
            variants: vec![
                Variant { label: "0.1%", apply: |c| c.tolerance = 0.001 },
                Variant { label: "2.5% (default)", apply: |_| {} },
            ],
            veil_map: None,
        },
        Knob {
            name: "acuity filter",
            base: |c| c.acuity = Effect::On,
            variants: vec![
                Variant { label: "exact Gaussian", apply: |c| c.acuity_exact = true },
                Variant { label: "mip-map (default)", apply: |_| {} },
            ],
            veil_map: None,
        },
        Knob {
            name: "per-pixel mapping",
            base: |_| {},
            variants: vec![
                Variant { label: "exact", apply: |c| c.map_exact = true },
                Variant { label: "table (default)", apply: |_| {} },
            ],
            veil_map: None,
        },
    ]
}

/// One measured variant on one picture.
struct Row {
    scene: String,
    knob: &'static str,
    variant: &'static str,
    ms: f64,
    ratio: f64,
    code_p99: u8,
    code_max: u8,
    de_p99: f64,
    de_max: f64,
    veil_err: Option<(f64, f64)>,
}

fn time_run(pic: &HdrPicture, config: &Config) -> (f64, ndarray::Array3<f32>) {
    let mut best = f64::INFINITY;
    let mut out = None;
    for _ in 0..REPEATS {
        let p = pic.clone();
        let t = Instant::now();
        let r = run(p, config, Target::Srgb, RunOptions::default()).expect("run");
        best = best.min(t.elapsed().as_secs_f64() * 1e3);
        out = Some(r.pixels);
    }
    (best, out.expect("ran"))
}

#[expect(clippy::cast_possible_truncation, reason = "rounded and clamped to 0..=255 first")]
#[expect(clippy::cast_sign_loss, reason = "clamped to 0..=255 first")]
fn codes(p: &ndarray::Array3<f32>) -> Vec<u8> {
    p.iter()
        .map(|&v| (srgb_encode(v.clamp(0.0, 1.0)) * 255.0).round().clamp(0.0, 255.0) as u8)
        .collect()
}

/// CIE L*a*b* (D65) of a linear sRGB colour.
fn lab(c: [f32; 3]) -> [f64; 3] {
    let [r, g, b] = c.map(|v| f64::from(v.clamp(0.0, 1.0)));
    let x = (0.4124 * r + 0.3576 * g + 0.1805 * b) / 0.95047;
    let y = 0.2126 * r + 0.7152 * g + 0.0722 * b;
    let z = (0.0193 * r + 0.1192 * g + 0.9505 * b) / 1.08883;
    let f =
        |t: f64| if t > 216.0 / 24389.0 { t.cbrt() } else { (24389.0 / 27.0 * t + 16.0) / 116.0 };
    let (fx, fy, fz) = (f(x), f(y), f(z));
    [116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz)]
}

/// The `per_mille`/1000 quantile by nearest rank.
fn quantile<T: Copy + PartialOrd>(v: &mut [T], per_mille: usize) -> T {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap_or(std::cmp::Ordering::Equal));
    v[((v.len() - 1) * per_mille + 500) / 1000]
}

fn compare(a: &ndarray::Array3<f32>, b: &ndarray::Array3<f32>) -> (u8, u8, f64, f64) {
    let (ca, cb) = (codes(a), codes(b));
    let mut d: Vec<u8> = ca.iter().zip(&cb).map(|(x, y)| x.abs_diff(*y)).collect();
    let code_max = d.iter().copied().max().unwrap_or(0);
    let code_p99 = quantile(&mut d, 990);
    let px = |p: &ndarray::Array3<f32>| -> Vec<[f32; 3]> {
        p.lanes(ndarray::Axis(2)).into_iter().map(|l| [l[0], l[1], l[2]]).collect()
    };
    let mut de: Vec<f64> = px(a)
        .into_iter()
        .zip(px(b))
        .map(|(x, y)| {
            let (p, q) = (lab(x), lab(y));
            ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt()
        })
        .collect();
    let de_max = de.iter().copied().fold(0.0, f64::max);
    (code_p99, code_max, quantile(&mut de, 990), de_max)
}

/// The foveal veil map of `pic` for a weight, sum and spacing.
fn veil_map(
    pic: &HdrPicture,
    view: &vismatch::pipeline::View,
    w: VeilWeight,
    sum: VeilSum,
    deg: f64,
) -> (Vec<[f32; 3]>, f64) {
    let coef = luminance_coefficients(&pic.info, &Config::default());
    let size = foveal_size_at(view, pic.width(), pic.height(), FoveaRule::Paper, deg);
    let f = FovealImage::new(pic.pixels.view(), view, size, coef);
    let params = VeilParams { weight: w, ..VeilParams::PAPER };
    let t = Instant::now();
    let v = veil_with(&f.direction, &f.colors(), &params, sum).expect("veil");
    (v, t.elapsed().as_secs_f64() * 1e3)
}

fn veil_error(reference: &[[f32; 3]], v: &[[f32; 3]]) -> (f64, f64) {
    let (mut worst, mut sum2, mut n) = (0.0f64, 0.0f64, 0usize);
    for (a, b) in reference.iter().zip(v) {
        for c in 0..3 {
            if a[c] > 0.0 {
                let e = f64::from((b[c] - a[c]) / a[c]).abs();
                worst = worst.max(e);
                sum2 += e * e;
                n += 1;
            }
        }
    }
    (worst, if n > 0 { (sum2 / n as f64).sqrt() } else { 0.0 })
}

fn scene_name(p: &Path) -> String {
    let stem = p.file_stem().and_then(|s| s.to_str()).unwrap_or("?");
    match stem.rsplit_once('-') {
        Some((n, h)) if h.len() == 12 && h.chars().all(|c| c.is_ascii_hexdigit()) => n.to_string(),
        _ => stem.to_string(),
    }
}

fn measure(path: &Path) -> Vec<Row> {
    let pic = read_picture(path, &Limits::default()).expect("picture");
    let scene = scene_name(path);
    let view = run(pic.clone(), &Config::default(), Target::Srgb, RunOptions::default())
        .expect("run")
        .view;
    let mut rows = Vec::new();
    for knob in knobs() {
        let mut reference: Option<Reference> = None;
        for v in &knob.variants {
            let mut c = Config::default();
            (knob.base)(&mut c);
            (v.apply)(&mut c);
            let (ms, out) = time_run(&pic, &c);
            let map = knob.veil_map.map(|f| {
                let (w, s, d) = f(v.label);
                veil_map(&pic, &view, w, s, d).0
            });
            match &reference {
                None => {
                    rows.push(Row {
                        scene: scene.clone(),
                        knob: knob.name,
                        variant: v.label,
                        ms,
                        ratio: 1.0,
                        code_p99: 0,
                        code_max: 0,
                        de_p99: 0.0,
                        de_max: 0.0,
                        veil_err: map.as_ref().map(|_| (0.0, 0.0)),
                    });
                    reference = Some((ms, out, map));
                }
                Some((ref_ms, ref_out, ref_map)) => {
                    let (code_p99, code_max, de_p99, de_max) = compare(ref_out, &out);
                    let veil_err = match (ref_map, &map) {
                        (Some(a), Some(b)) => Some(veil_error(a, b)),
                        _ => None,
                    };
                    rows.push(Row {
                        scene: scene.clone(),
                        knob: knob.name,
                        variant: v.label,
                        ms,
                        ratio: ms / ref_ms,
                        code_p99,
                        code_max,
                        de_p99,
                        de_max,
                        veil_err,
                    });
                }
            }
        }
        eprintln!("accuracy_vs_time: {scene}: {} done", knob.name);
    }
    rows
}

/// The time/error front as an SVG scatter: per knob and variant, the geometric mean over the
/// scenes of the time against the reference (x, log) and the largest p99 ΔE (y).
/// Hand-written: a dozen points need no plotting crate and its font stack.
fn plot(rows: &[Row]) -> String {
    let (w, h, m) = (640.0, 400.0, 60.0);
    let mut points: Vec<(String, f64, f64)> = Vec::new();
    for knob in knobs() {
        for v in &knob.variants {
            let sel: Vec<&Row> =
                rows.iter().filter(|r| r.knob == knob.name && r.variant == v.label).collect();
            if sel.is_empty() {
                continue;
            }
            let ratio = (sel.iter().map(|r| r.ratio.ln()).sum::<f64>() / sel.len() as f64).exp();
            let de = sel.iter().map(|r| r.de_p99).fold(0.0, f64::max);
            points.push((format!("{}: {}", knob.name, v.label), ratio, de));
        }
    }
    let (xmin, xmax) = (
        points.iter().map(|p| p.1).fold(f64::INFINITY, f64::min).min(0.5),
        points.iter().map(|p| p.1).fold(0.0, f64::max).max(2.0),
    );
    let ymax = points.iter().map(|p| p.2).fold(0.0, f64::max).max(0.5) * 1.1;
    let x = |r: f64| m + (r.ln() - xmin.ln()) / (xmax.ln() - xmin.ln()) * (w - 2.0 * m);
    let y = |d: f64| h - m - d / ymax * (h - 2.0 * m);
    let mut s = format!(
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" font-family="sans-serif" font-size="10">"#
    );
    let _ = write!(
        s,
        r#"<rect width="{w}" height="{h}" fill="white"/><line x1="{m}" y1="{}" x2="{}" y2="{}" stroke="black"/><line x1="{m}" y1="{m}" x2="{m}" y2="{}" stroke="black"/>"#,
        h - m,
        w - m,
        h - m,
        h - m
    );
    let _ = write!(
        s,
        r#"<text x="{}" y="{}" text-anchor="middle">time against the most accurate variant (log scale; geometric mean over scenes)</text>"#,
        w / 2.0,
        h - 15.0
    );
    let _ = write!(
        s,
        r#"<text x="15" y="{}" transform="rotate(-90 15 {})" text-anchor="middle">p99 ΔE (worst scene)</text>"#,
        h / 2.0,
        h / 2.0
    );
    for r in [0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0] {
        if r >= xmin && r <= xmax {
            let _ = write!(
                s,
                r#"<text x="{:.1}" y="{}" text-anchor="middle">{r}×</text>"#,
                x(r),
                h - m + 14.0
            );
        }
    }
    let _ = write!(
        s,
        r#"<text x="{}" y="{:.1}" text-anchor="end">{ymax:.2}</text><text x="{}" y="{}" text-anchor="end">0</text>"#,
        m - 4.0,
        y(ymax) + 4.0,
        m - 4.0,
        h - m
    );
    for (i, (label, r, d)) in points.iter().enumerate() {
        let _ = write!(
            s,
            r##"<circle cx="{:.1}" cy="{:.1}" r="3" fill="#1f5fa8"/><text x="{:.1}" y="{:.1}">{}</text>"##,
            x(*r),
            y(*d),
            x(*r) + 5.0,
            y(*d) - 3.0 - (i % 3) as f64 * 9.0,
            label.replace('&', "&amp;").replace('<', "&lt;")
        );
    }
    s.push_str("</svg>\n");
    s
}

fn table(rows: &[Row]) -> String {
    let mut t = String::new();
    for knob in knobs() {
        let _ = writeln!(t, "\n### {}\n", knob.name);
        let veil = knob.veil_map.is_some();
        let _ = writeln!(
            t,
            "| scene | variant | time ms | × reference |{} 8-bit p99 / max | ΔE p99 / max |",
            if veil { " veil map max / RMS rel. error |" } else { "" }
        );
        let _ = writeln!(t, "|---|---|---:|---:|{}---:|---:|", if veil { "---:|" } else { "" });
        for r in rows.iter().filter(|r| r.knob == knob.name) {
            let ve = match r.veil_err {
                Some((m, rms)) if veil => format!(" {m:.2e} / {rms:.2e} |"),
                _ if veil => " |".to_string(),
                _ => String::new(),
            };
            let _ = writeln!(
                t,
                "| {} | {} | {:.0} | {:.2} |{ve} {} / {} | {:.3} / {:.3} |",
                r.scene, r.variant, r.ms, r.ratio, r.code_p99, r.code_max, r.de_p99, r.de_max
            );
        }
    }
    t
}

fn main() {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let doc = args.iter().position(|a| a == "--doc").map(|i| {
        let p = PathBuf::from(args.get(i + 1).expect("--doc PATH"));
        args.drain(i..=i + 1);
        p
    });
    let rows: Vec<Row> = args.iter().flat_map(|p| measure(Path::new(p))).collect();
    let tables = table(&rows);
    let svg = plot(&rows);
    match doc {
        None => print!("{tables}"),
        Some(path) => {
            let text = std::fs::read_to_string(&path).expect("doc");
            let (a, b) = ("<!-- TABLES START -->", "<!-- TABLES END -->");
            let (head, rest) = text.split_once(a).expect("start marker");
            let (_, tail) = rest.split_once(b).expect("end marker");
            std::fs::write(&path, format!("{head}{a}\n{}\n{b}{tail}", tables.trim()))
                .expect("write doc");
            std::fs::write(path.with_extension("svg"), svg).expect("write plot");
            eprintln!("accuracy_vs_time: updated {} and its .svg", path.display());
        }
    }
}
