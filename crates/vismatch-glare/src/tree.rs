//! The veil sum (eq 9) by hierarchical grouping of distant sources, O(n log n).
//!
//! The sources are sorted into a k-d tree over their unit directions. Seen from a receiver r, a
//! group whose angular radius α is small against its distance θ (α < `opening` · θ) and that
//! is not wholly beyond 90° counts as one term per sum (the count and each colour channel):
//! with the sum's masses μ_j (1, or the channel's colour), their mean direction m (not
//! normalised, so r · m is the exact weighted mean of cos θ_j) and second moments S about it,
//!
//! Σ_j μ_j w(r · d_j) ≈ M · w(r · m) + ½ w″(r · m) · rᵀ S r,
//!
//! the Taylor series in r · (d_j − m) to second order; the first-order term vanishes about the
//! mean. Groups beyond 90° are skipped whole; near groups are opened down to leaves, which are
//! summed directly.
//!
//! **Error bound.** For w ∝ 1/(1 − cos θ) (eq 10; eq 9 behaves alike) the series in
//! ε_j = r · (d_j − m)/(1 − r · m) is geometric, so the remainder of one group's term is at most
//! x³/(1 − x) of it, x = max |ε_j| ≈ α · cot(θ/2) ≤ ≈ 2 · opening. The veil, a ratio of two
//! such sums of positive terms, is off by at most about twice that: [`error_bound`], 7.7 % at
//! opening 0.15, 21 % at 0.2, 50 % at 0.25. This is the worst case — every group at the limit,
//! its mass at its rim along the gradient (a group straddling 90° is the exception, where w has
//! a kink, but w is continuous and 0 there, so such a far group's whole term is tiny against
//! the near sources'). Measured errors are two orders smaller (0.3 % at 0.25 on a 180° fisheye
//! with point sources; docs/accuracy-vs-time.md; the tests below check the bound on random
//! scenes). Without the second moments (one weight per group) the remainder is second order,
//! x²/(1 − x): the second moments cost a few multiplications per group and allow about twice
//! the opening, and so about a quarter of the groups and of the near pairs, for the same
//! measured error.

use glam::DVec3;
use rayon::prelude::*;
use vismatch_core::cast::to_f32;

use crate::sum::{checked_sources, Sources};
use crate::{GlareError, VeilParams, VeilWeight};

/// Sources per leaf: summed directly, as in [`crate::veil`].
const LEAF: usize = 16;

/// Deepest tree built: median splits of ≤ 2⁴⁰ sources into leaves of [`LEAF`].
const MAX_DEPTH: usize = 40;

/// How the veil sum of eq 9 is evaluated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum VeilSum {
    /// Every pair, O(n²): the reference.
    Direct,
    /// Hierarchical grouping of distant sources (this module), O(n log n), with the opening
    /// ratio (group radius over distance) in (0, 1); smaller is more accurate and slower.
    Tree {
        /// Largest group radius / distance at which a group counts as one source.
        opening: f64,
    },
}

impl VeilSum {
    /// The accelerated sum at a cautious opening ratio, 0.1 (bound [`error_bound`] 2.1 % on the
    /// veil, measured ≤ 0.03 % on the test scenes; see the module notes).
    pub const TREE: VeilSum = VeilSum::Tree { opening: 0.1 };
}

/// The worst-case relative error of the veil from [`VeilSum::Tree`] at this opening ratio:
/// 2 · x³/(1 − x) with x = 2 · opening (see the module notes); 1 (no bound) from opening ½ on.
#[must_use]
pub fn error_bound(opening: f64) -> f64 {
    let x = 2.0 * opening;
    if x.is_nan() || x >= 1.0 {
        return 1.0;
    }
    (2.0 * x * x * x / (1.0 - x)).min(1.0)
}

/// A node of the tree: sources `start..end` (in tree order) and their aggregate: for the count
/// (mass 1 each) and per colour channel (mass C_j), the total mass, the mass-weighted mean
/// of the members' unit directions d_j and their second moments about it.
struct Node {
    start: usize,
    end: usize,
    /// Children (indices into the node list), or `None` for a leaf.
    children: Option<(usize, usize)>,
    /// Per sum (count, then the three channels): total mass Σ μ_j.
    mass: [f64; 4],
    /// Per sum: the mass-weighted mean direction m = Σ μ_j d_j / Σ μ_j (not normalised: r · m
    /// is the exact weighted mean of cos θ_j).
    mean: [DVec3; 4],
    /// Per sum: second moments about that mean, Σ μ_j (d_j − m)(d_j − m)ᵀ, as xx, yy, zz, 2xy,
    /// 2xz, 2yz (so rᵀ S r is a dot product with r's products).
    spread: [[f64; 6]; 4],
    /// Accept as one source when r · centre < `cos_open` (θ > α / opening).
    cos_open: f64,
    /// Skip when r · centre ≤ −`sin_alpha` (every member at or beyond 90°).
    sin_alpha: f64,
    /// Unit centre direction.
    centre: DVec3,
}

struct Tree {
    nodes: Vec<Node>,
    /// Source indices (into [`Sources`]) in tree order.
    order: Vec<usize>,
    /// The sources in tree order, in structure-of-arrays form: the leaves are summed by the
    /// direct sum's vectorised loop, and the receivers are these same directions.
    sorted: Sources,
}

impl Tree {
    fn build(src: &Sources, opening: f64) -> Self {
        let n = src.index.len();
        let mut order: Vec<usize> = (0..n).collect();
        let all: Vec<DVec3> = (0..n).map(|k| src.direction(k)).collect();
        let mut nodes = Vec::new();
        if n > 0 {
            split(&mut nodes, &mut order, &all, 0, n);
        }
        let dirs: Vec<DVec3> = order.iter().map(|&k| all[k]).collect();
        let rgb: Vec<[f64; 3]> =
            order.iter().map(|&k| [src.rgb[0][k], src.rgb[1][k], src.rgb[2][k]]).collect();
        // Each node's aggregate depends only on its members: in parallel, same result.
        nodes.par_iter_mut().for_each(|node| aggregate(node, &dirs, &rgb, opening));
        let sorted = src.permuted(&order);
        Self { nodes, order, sorted }
    }

    /// Σ w, Σ w·R, Σ w·G, Σ w·B seen from `r`, leaving out the source at tree position `skip`.
    fn sums(&self, r: DVec3, skip: usize, weight: VeilWeight) -> [f64; 4] {
        let mut acc = [0.0f64; 4];
        let products = [r.x * r.x, r.y * r.y, r.z * r.z, r.x * r.y, r.x * r.z, r.y * r.z];
        // Depth-first with a fixed stack (no allocation per receiver): each pop pushes at most
        // two children, so the stack never holds more than the tree's depth plus one.
        let mut stack = [0usize; MAX_DEPTH + 2];
        let mut top = 1usize;
        while top > 0 {
            top -= 1;
            let node = &self.nodes[stack[top]];
            let c = r.dot(node.centre);
            if c <= -node.sin_alpha {
                continue; // every member at or beyond 90°
            }
            let contains = (node.start..node.end).contains(&skip);
            if !contains && c < node.cos_open {
                node.add_far(r, &products, weight, &mut acc);
                continue;
            }
            match node.children {
                Some((a, b)) => {
                    stack[top] = b;
                    stack[top + 1] = a;
                    top += 2;
                }
                None => {
                    let r = r.to_array();
                    let (below, above) = if contains {
                        (node.start..skip, skip + 1..node.end)
                    } else {
                        (node.start..node.end, node.end..node.end)
                    };
                    for range in [below, above] {
                        let s = self.sorted.sums(r, range, weight);
                        for (a, b) in acc.iter_mut().zip(s) {
                            *a += b;
                        }
                    }
                }
            }
        }
        acc
    }
}

impl Node {
    /// Adds this far group's four sums seen from `r` (`products`: r's xx, yy, zz, xy, xz, yz):
    /// Σ_j μ_j w(r · d_j) ≈ M w(s) + ½ w″(s) rᵀ S r with s = r · m, the Taylor series in
    /// r · (d_j − m) to second order (the first-order term vanishes about the mean). Each sum
    /// is expanded about its own mean: a lamp among dim members pulls its channel's mean onto
    /// itself, where its spread is small (about the count's mean the error would be 30× larger
    /// on a scene with point sources, measured). A group that straddles 90°, where w has a
    /// kink, is still counted this way: w is continuous and zero there, so its term is tiny;
    /// each term is kept non-negative, as the exact one is.
    #[inline(always)]
    fn add_far(&self, r: DVec3, products: &[f64; 6], weight: VeilWeight, acc: &mut [f64; 4]) {
        // Branch-free over the four sums (a sum of zero mass has zero spread and adds 0), so
        // the compiler can keep them in vector lanes.
        for (k, sum) in acc.iter_mut().enumerate() {
            let [w, _, w2] = weight.taylor(r.dot(self.mean[k]));
            let second: f64 = self.spread[k].iter().zip(products).map(|(a, b)| a * b).sum();
            *sum += (self.mass[k] * w + 0.5 * w2 * second).max(0.0);
        }
    }
}

/// Recursively splits `order[start..end]` at the median of its widest axis; returns the node.
fn split(
    nodes: &mut Vec<Node>,
    order: &mut [usize],
    dirs: &[DVec3],
    start: usize,
    end: usize,
) -> usize {
    let id = nodes.len();
    nodes.push(Node {
        start,
        end,
        children: None,
        mass: [0.0; 4],
        mean: [DVec3::ZERO; 4],
        spread: [[0.0; 6]; 4],
        cos_open: -1.0,
        sin_alpha: 1.0,
        centre: DVec3::Z,
    });
    if end - start <= LEAF {
        return id;
    }
    let slice = &mut order[start..end];
    let (lo, hi) = slice
        .iter()
        .fold((DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)), |(lo, hi), &k| {
            (lo.min(dirs[k]), hi.max(dirs[k]))
        });
    let extent = hi - lo;
    let axis = if extent.x >= extent.y && extent.x >= extent.z {
        0
    } else if extent.y >= extent.z {
        1
    } else {
        2
    };
    let mid = slice.len() / 2;
    // Ties broken by index, so the tree depends only on the input.
    slice.select_nth_unstable_by(mid, |&a, &b| {
        dirs[a][axis].total_cmp(&dirs[b][axis]).then(a.cmp(&b))
    });
    let a = split(nodes, order, dirs, start, start + mid);
    let b = split(nodes, order, dirs, start + mid, end);
    nodes[id].children = Some((a, b));
    id
}

/// Fills a node's aggregate from its members (in tree order).
fn aggregate(node: &mut Node, dirs: &[DVec3], rgb: &[[f64; 3]], opening: f64) {
    let members = node.start..node.end;
    let (dirs, rgb) = (&dirs[members.clone()], &rgb[members]);
    let masses = |c: &[f64; 3]| [1.0, c[0], c[1], c[2]];
    // Two passes over the members: masses and first moments, then second moments about the
    // means.
    let (mut mass, mut moment) = ([0.0f64; 4], [DVec3::ZERO; 4]);
    for (d, c) in dirs.iter().zip(rgb) {
        for (k, mu) in masses(c).into_iter().enumerate() {
            mass[k] += mu;
            moment[k] += *d * mu;
        }
    }
    let sum = moment[0];
    let mean =
        [0, 1, 2, 3].map(|k| if mass[k] > 0.0 { moment[k] / mass[k] } else { sum / mass[0] });
    let mut spread = [[0.0f64; 6]; 4];
    for (d, c) in dirs.iter().zip(rgb) {
        for (k, mu) in masses(c).into_iter().enumerate() {
            let e = *d - mean[k];
            let outer = [
                e.x * e.x,
                e.y * e.y,
                e.z * e.z,
                2.0 * e.x * e.y,
                2.0 * e.x * e.z,
                2.0 * e.y * e.z,
            ];
            for (a, b) in spread[k].iter_mut().zip(outer) {
                *a += mu * b;
            }
        }
    }
    (node.mass, node.mean, node.spread) = (mass, mean, spread);
    node.centre = sum.try_normalize().unwrap_or(DVec3::Z);
    // Angular radius: the widest member from the centre (acos guarded to [−1, 1]).
    let min_cos = dirs.iter().map(|d| d.dot(node.centre)).fold(1.0f64, f64::min);
    let alpha = min_cos.clamp(-1.0, 1.0).acos();
    node.sin_alpha = if alpha >= std::f64::consts::FRAC_PI_2 { 1.0 } else { alpha.sin() };
    let open_angle = alpha / opening;
    node.cos_open = if open_angle >= std::f64::consts::PI { -1.0 } else { open_angle.cos() };
}

/// The veiling luminance at every sample (eq 9), evaluated as `sum` says; see [`crate::veil`]
/// for the meaning of the arguments, which is the same.
///
/// # Errors
/// As [`crate::veil`], and [`GlareError::InvalidOpening`] for an opening ratio outside (0, 1).
pub fn veil_with(
    directions: &[Option<DVec3>],
    colors: &[[f32; 3]],
    params: &VeilParams,
    sum: VeilSum,
) -> Result<Vec<[f32; 3]>, GlareError> {
    let opening = match sum {
        VeilSum::Direct => return crate::veil(directions, colors, params),
        VeilSum::Tree { opening } => opening,
    };
    if !(opening > 0.0 && opening < 1.0) {
        return Err(GlareError::InvalidOpening { value: opening });
    }
    let src = checked_sources(directions, colors, params)?;
    let tree = Tree::build(&src, opening);
    // Tree position of each source.
    let mut position = vec![0usize; tree.order.len()];
    for (p, &k) in tree.order.iter().enumerate() {
        position[k] = p;
    }
    let (weight, fraction) = (params.weight, params.veil_fraction);
    let received: Vec<[f32; 3]> = (0..src.index.len())
        .into_par_iter()
        .map(|k| {
            let p = position[k];
            let s = tree.sums(tree.sorted.direction(p), p, weight);
            if !(s[0] > 0.0 && s[0].is_finite()) {
                return [0.0; 3];
            }
            let scale = fraction / s[0];
            [1, 2, 3].map(|c| to_f32(s[c] * scale))
        })
        .collect();
    Ok(src.scatter(received, directions.len()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::veil;

    /// A 60×40 perspective-like grid of directions over ±50°×±35°, with a few bright sources.
    fn scene(seed: u64) -> (Vec<Option<DVec3>>, Vec<[f32; 3]>) {
        let (w, h) = (60, 40);
        let mut dirs = Vec::new();
        let mut colors = Vec::new();
        let mut s = seed;
        let mut next = || {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        for j in 0..h {
            for i in 0..w {
                let (a, b) = (
                    ((i as f64 + 0.5) / w as f64 - 0.5) * 1.7,
                    ((j as f64 + 0.5) / h as f64 - 0.5) * 1.2,
                );
                dirs.push(Some(DVec3::new(a.tan(), b.tan(), 1.0).normalize()));
                let base = 1.0 + 10.0 * next();
                let lamp = if next() < 0.01 { 1e4 * next() } else { 0.0 };
                colors.push([to_f32(base + lamp), to_f32(base * 0.8 + lamp), to_f32(base * 0.6)]);
            }
        }
        (dirs, colors)
    }

    #[test]
    fn tree_stays_within_its_error_bound_and_far_below_it() {
        for seed in 1..4 {
            let (dirs, colors) = scene(seed);
            let exact = veil(&dirs, &colors, &VeilParams::PAPER).expect("direct");
            for opening in [0.05, 0.1, 0.2, 0.25, 0.3] {
                let fast = veil_with(&dirs, &colors, &VeilParams::PAPER, VeilSum::Tree { opening })
                    .expect("tree");
                let worst = exact
                    .iter()
                    .zip(&fast)
                    .flat_map(|(a, b)| (0..3).map(move |c| ((b[c] - a[c]) / a[c]).abs()))
                    .fold(0.0f32, f32::max);
                let bound = error_bound(opening);
                eprintln!("seed {seed} opening {opening}: worst {worst:.2e}, bound {bound:.2e}");
                assert!(
                    f64::from(worst) <= bound,
                    "seed {seed} opening {opening}: {worst} > {bound}"
                );
                // Far below, and below what the first-order grouping (one weight per group,
                // no second moments) guarantees, 4 · opening².
                assert!(
                    f64::from(worst) <= (bound / 4.0).min(4.0 * opening * opening / 4.0),
                    "seed {seed} opening {opening}: {worst} not far below the bound"
                );
            }
        }
    }

    #[test]
    fn tree_is_deterministic_and_matches_direct_on_small_inputs() {
        let (dirs, colors) = scene(7);
        let a = veil_with(&dirs, &colors, &VeilParams::PCOND, VeilSum::TREE).expect("a");
        let b = veil_with(&dirs, &colors, &VeilParams::PCOND, VeilSum::TREE).expect("b");
        assert_eq!(a, b, "same input, same veil");
        // Fewer sources than a leaf: every pair is summed directly.
        let d = &dirs[..LEAF];
        let c = &colors[..LEAF];
        let direct = veil(d, c, &VeilParams::PCOND).expect("direct");
        let tree = veil_with(d, c, &VeilParams::PCOND, VeilSum::TREE).expect("tree");
        for (x, y) in direct.iter().zip(&tree) {
            for ch in 0..3 {
                assert!((x[ch] - y[ch]).abs() <= 1e-6 * x[ch].abs(), "{x:?} vs {y:?}");
            }
        }
    }

    #[test]
    fn bad_opening_is_refused() {
        let (dirs, colors) = scene(1);
        for opening in [0.0, 1.0, f64::NAN, -0.5] {
            let r = veil_with(&dirs, &colors, &VeilParams::PAPER, VeilSum::Tree { opening });
            assert!(matches!(r, Err(GlareError::InvalidOpening { .. })), "opening {opening}");
        }
    }
}
