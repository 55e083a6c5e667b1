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
//! **How it runs.** The receivers are the sources, so the tree's leaves are also groups of
//! nearby receivers. Each leaf walks the tree once (Barnes 1990, "A modified tree code: don't
//! laugh; it runs", J. Comput. Phys. 87), testing each group for its worst-placed receiver,
//! and gets three lists: the *near* sources (ranges in tree order, summed pair by pair, eight at
//! a time in f32 from the chord: `Tree::near_sums`), the *far* groups (the term above at each
//! receiver, the four sums in f64 vector lanes), and the *distant* groups, farther than the
//! leaf's radius over 0.6 · opening, summed once into a third-order expansion about the leaf's
//! centre that each receiver evaluates (`Local`). On a 180° fisheye (25 448 samples) at opening
//! 0.25 a receiver sees ≈ 390 near sources and a few dozen far groups, and the distant groups
//! cost it 40 multiplications; measured against the per-receiver walk this replaced: 2.8·10⁹ → 0.91·10⁹
//! instructions (callgrind), about 3× faster, at the same error (docs/accuracy-vs-time.md).
//!
//! **Error bound.** For w ∝ 1/(1 − cos θ) (eq 10; eq 9 behaves alike) the series in
//! ε_j = r · (d_j − m)/(1 − r · m) is geometric, so the remainder of one group's term is at most
//! x³/(1 − x) of it, x = max |ε_j| ≈ α · cot(θ/2) ≤ ≈ 2 · opening; a distant group's expansion
//! about the leaf centre, in the receiver's offset y ≤ ≈ 2 · 0.6 · opening of the same scale,
//! leaves y⁴/(1 − y). The veil, a ratio of two such sums of positive terms, is off by at most
//! about twice their sum: [`error_bound`], 8.0 % at opening 0.15, 22 % at 0.2, 52 % at 0.25.
//! This is the worst case — every group at the limit, its mass at its rim along the gradient (a
//! group straddling 90° is the exception, where w has a kink, but w is continuous and 0 there,
//! so such a far group's whole term is tiny against the near sources'). Measured errors are two
//! orders smaller (0.27 % at 0.25 on a 180° fisheye with point sources; docs/accuracy-vs-time.md;
//! the tests below check the bound on random scenes). Without the second moments (one weight
//! per group) the remainder is second order, x²/(1 − x): the second moments cost a few
//! multiplications per group and allow about twice the opening, and so about a quarter of the
//! groups and of the near pairs, for the same measured error. The near pairs' f32 weights add a
//! few 10⁻⁶.

use glam::DVec3;
use rayon::prelude::*;
use vismatch_core::cast::to_f32;

use wide::{f32x8, f64x4};

use crate::sum::{checked_sources, Sources};
use crate::{GlareError, VeilParams, VeilWeight};

/// Sources per leaf: summed directly.
const LEAF: usize = 16;

/// Near pairs are summed this many at a time (one f32x8 of weights).
const NEAR_PAD: usize = 8;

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
/// 2 · (x³/(1 − x) + y⁴/(1 − y)) with x = 2 · opening for the far groups and
/// y = 2 · 0.6 · opening for the distant groups' expansion (see the module notes); 1 (no bound)
/// from opening ½ on.
#[must_use]
pub fn error_bound(opening: f64) -> f64 {
    let x = 2.0 * opening;
    if x.is_nan() || x >= 1.0 {
        return 1.0;
    }
    let y = 2.0 * LOCAL_RATIO * opening;
    (2.0 * (x * x * x / (1.0 - x) + y * y * y * y / (1.0 - y))).min(1.0)
}

/// A group's aggregate for its four sums (the count, mass 1 each, and each colour channel, mass
/// C_j), each array indexed by the sum so the four evaluate in vector lanes: the total mass
/// Σ μ_j; the mass-weighted mean m = Σ μ_j d_j / Σ μ_j of the members' unit directions (not
/// normalised: r · m is the exact weighted mean of cos θ_j); and the second moments about it,
/// Σ μ_j (d_j − m)(d_j − m)ᵀ, as xx, yy, zz, 2xy, 2xz, 2yz (so rᵀ S r is a dot product with
/// r's products).
#[derive(Clone, Copy)]
struct Far {
    mass: f64x4,
    mean: [f64x4; 3],
    spread: [f64x4; 6],
}

impl Default for Far {
    fn default() -> Self {
        Self { mass: f64x4::ZERO, mean: [f64x4::ZERO; 3], spread: [f64x4::ZERO; 6] }
    }
}

/// A node of the tree: sources `start..end` (in tree order) and their aggregate: for the count
/// (mass 1 each) and per colour channel (mass C_j), the total mass, the mass-weighted mean
/// of the members' unit directions d_j and their second moments about it.
struct Node {
    start: usize,
    end: usize,
    /// Children (indices into the node list), or `None` for a leaf.
    children: Option<(usize, usize)>,
    /// The four sums' aggregates (count, then the three channels), laid out lane by lane.
    far: Far,
    /// Angular radius α: the widest member from the centre.
    alpha: f64,
    /// The angle α / opening beyond which the group counts as one source.
    open_angle: f64,
    /// Sine and cosine of α and of the opening angle: the walk's tests in cosines (no `acos`
    /// per visited node).
    sin_cos_alpha: (f64, f64),
    sin_cos_open: (f64, f64),
    /// Unit centre direction.
    centre: DVec3,
}

impl Node {
    /// A node before [`split`] places it and [`aggregate`] fills it.
    fn empty() -> Self {
        Self {
            start: 0,
            end: 0,
            children: None,
            far: Far::default(),
            alpha: std::f64::consts::PI,
            open_angle: std::f64::consts::PI,
            sin_cos_alpha: (0.0, -1.0),
            sin_cos_open: (0.0, -1.0),
            centre: DVec3::Z,
        }
    }
}

struct Tree {
    nodes: Vec<Node>,
    /// Source indices (into [`Sources`]) in tree order.
    order: Vec<usize>,
    /// The sources in tree order, in structure-of-arrays form: the leaves are summed by the
    /// direct sum's vectorised loop, and the receivers are these same directions.
    sorted: Sources,
    /// The same directions in f32, and the colours, for the near pairs ([`Tree::near_sums`]),
    /// each padded at the end by [`NEAR_PAD`] entries (masked off there).
    near: [Vec<f32>; 3],
    near_rgb: [Vec<f32>; 3],
    /// The power of two that undoes the colours' scaling in `near_rgb`.
    colour_unscale: f64,
    /// The opening ratio the tree was built for.
    opening: f64,
}

impl Tree {
    fn build(src: &Sources, opening: f64) -> Self {
        let n = src.index.len();
        let mut order: Vec<usize> = (0..n).collect();
        let all: Vec<DVec3> = (0..n).map(|k| src.direction(k)).collect();
        let mut nodes: Vec<Node> = Vec::new();
        if n > 0 {
            nodes = (0..node_count(n)).map(|_| Node::empty()).collect();
            split(&mut nodes, 0, &mut order, &all, 0);
        }
        let dirs: Vec<DVec3> = order.iter().map(|&k| all[k]).collect();
        let rgb: Vec<[f64; 3]> =
            order.iter().map(|&k| [src.rgb[0][k], src.rgb[1][k], src.rgb[2][k]]).collect();
        // Each node's aggregate depends only on its members: in parallel, same result.
        nodes.par_iter_mut().for_each(|node| aggregate(node, &dirs, &rgb, opening));
        let sorted = src.permuted(&order);
        let pad = std::iter::repeat_n(0.0, NEAR_PAD);
        let near = [&sorted.x, &sorted.y, &sorted.z]
            .map(|v| v.iter().map(|&a| to_f32(a)).chain(pad.clone().map(to_f32)).collect());
        // The near sums run in f32: scale the colours by a power of two (exact) so that the
        // brightest, times the largest weight (1/(4·2.5·10⁻⁹) < 2²⁷) times a million terms
        // (2²⁰), stays below f32's 2¹²⁸. Only colours beyond 2⁸⁰ (10²⁴) need it.
        let brightest = sorted.rgb.iter().flatten().fold(0.0f64, |m, &c| m.max(c));
        let excess = if brightest > 0.0 { brightest.log2().floor() - 80.0 } else { 0.0 };
        let colour_unscale = if excess > 0.0 { excess.exp2() } else { 1.0 };
        let near_rgb = sorted.rgb.clone().map(|v| {
            v.into_iter()
                .map(|c| to_f32(c / colour_unscale))
                .chain(pad.clone().map(to_f32))
                .collect()
        });
        Self { nodes, order, sorted, near, near_rgb, colour_unscale, opening }
    }

    /// The interaction lists of the receivers in leaf `leaf` (Barnes 1990, "A modified tree
    /// code: don't laugh; it runs", J. Comput. Phys. 87): one walk of the tree for the whole
    /// leaf, with the acceptance test made for its worst-placed receiver, so each receiver
    /// then sums two flat lists instead of walking the tree itself.
    ///
    /// A group N counts as one source for every receiver of the leaf (centre g, radius β) when
    /// θ(g, N) > α_N / opening + β: then θ(r, N) > α_N / opening for each receiver r, the test
    /// the per-receiver walk would make. It is skipped when θ(g, N) ≥ 90° + α_N + β (every
    /// member beyond 90° from every receiver). The leaf's own members are always near.
    fn interactions(&self, leaf: &Node, lists: &mut Lists, weight: VeilWeight) {
        use std::f64::consts::{FRAC_PI_2, PI};
        lists.far.clear();
        lists.near.clear();
        let (g, beta) = (leaf.centre, leaf.alpha);
        lists.local = Local::about(g);
        let (sin_b, cos_b) = leaf.sin_cos_alpha;
        // cos(x + β) and sin(x + β) from x's sine and cosine: the tests below in cosines.
        let cos_plus = |(s, c): (f64, f64)| c * cos_b - s * sin_b;
        let sin_plus = |(s, c): (f64, f64)| s * cos_b + c * sin_b;
        let distant = beta / (LOCAL_RATIO * self.opening);
        let (sin_d, cos_d) = distant.sin_cos();
        // Depth-first with a fixed stack: each pop pushes at most two children, so the stack
        // never holds more than the tree's depth plus one.
        let mut stack = [0usize; MAX_DEPTH + 2];
        let mut top = 1usize;
        while top > 0 {
            top -= 1;
            let node = &self.nodes[stack[top]];
            let contains = node.start <= leaf.start && leaf.end <= node.end;
            let cos_theta = g.dot(node.centre);
            if !contains {
                // θ ≥ 90° + α + β: every member at or beyond 90° from every receiver.
                if node.alpha + beta < FRAC_PI_2 && cos_theta <= -sin_plus(node.sin_cos_alpha) {
                    continue;
                }
                // θ > α / opening + β: one source for every receiver.
                if node.open_angle + beta < PI && cos_theta < cos_plus(node.sin_cos_open) {
                    // θ > α + β / (LOCAL_RATIO · opening): smooth over the leaf, one expansion.
                    let (sin_a, cos_a) = node.sin_cos_alpha;
                    let far_enough =
                        node.alpha + distant < PI && cos_theta < cos_a * cos_d - sin_a * sin_d;
                    // θ + α + β < 90°: no receiver sees any member at the weight's kink at 90°,
                    // which no polynomial in the offset follows.
                    let inside =
                        node.alpha + beta < FRAC_PI_2 && cos_theta > sin_plus(node.sin_cos_alpha);
                    if far_enough && inside {
                        lists.local.add(&node.far, weight);
                    } else {
                        lists.far.push(node.far);
                    }
                    continue;
                }
            }
            match node.children {
                Some((a, b)) => {
                    stack[top] = b;
                    stack[top + 1] = a;
                    top += 2;
                }
                None => match lists.near.last_mut() {
                    // Adjacent leaves join into one range: longer loops for the direct sum.
                    Some(last) if last.end == node.start => last.end = node.end,
                    _ => lists.near.push(node.start..node.end),
                },
            }
        }
    }

    /// The veil at each receiver of `leaf` (tree order), from the leaf's interaction `lists`,
    /// with the sum of the weights it divided by.
    #[inline(always)]
    fn leaf_veil(
        &self,
        leaf: &Node,
        lists: &Lists,
        weight: VeilWeight,
        fraction: f64,
    ) -> Vec<([f32; 3], f64)> {
        (leaf.start..leaf.end)
            .map(|p| {
                let s = self.sums(p, lists, weight);
                if !(s[0] > 0.0 && s[0].is_finite()) {
                    return ([0.0; 3], 0.0);
                }
                let scale = fraction / s[0];
                ([1, 2, 3].map(|c| to_f32(s[c] * scale)), s[0])
            })
            .collect()
    }

    /// Σ w, Σ w·R, Σ w·G, Σ w·B seen from the source at tree position `p`, leaving it out,
    /// from its leaf's interaction `lists`.
    #[inline(always)]
    fn sums(&self, p: usize, lists: &Lists, weight: VeilWeight) -> [f64; 4] {
        let r = self.sorted.direction(p);
        let mut far = lists.local.at(r - lists.local.centre);
        let products = [r.x * r.x, r.y * r.y, r.z * r.z, r.x * r.y, r.x * r.z, r.y * r.z];
        for group in &lists.far {
            group.add(r, &products, weight, &mut far);
        }
        let mut near = [f32x8::ZERO; 4];
        let r = r.to_array().map(to_f32);
        for range in &lists.near {
            self.near_sums(r, range.clone(), p, weight, &mut near);
        }
        let far = far.to_array();
        let unscale = [1.0, self.colour_unscale, self.colour_unscale, self.colour_unscale];
        [0, 1, 2, 3].map(|k| far[k] + f64::from(near[k].reduce_add()) * unscale[k])
    }
}

/// Lane numbers 0..8, for the masks of [`Tree::near_sums`].
const LANE_INDEX: f32x8 = f32x8::from_array([0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0]);

impl Tree {
    /// Adds Σ w, Σ w·R, Σ w·G, Σ w·B over the sources in `range` (tree order) but `skip`, seen
    /// from unit direction `r`, to `acc`: the near pairs, eight sources at a time in f32 (the
    /// weights from the chord, [`VeilWeight::chord_lanes`], relative error a few 10⁻⁶; the
    /// colours pre-scaled by a power of two so that no sum can overflow). A chunk may run past
    /// `range` (the arrays are padded at the end by [`NEAR_PAD`]): the lanes outside it, and
    /// `skip`'s, are masked to weight 0.
    #[inline(always)]
    fn near_sums(
        &self,
        r: [f32; 3],
        range: std::ops::Range<usize>,
        skip: usize,
        weight: VeilWeight,
        acc: &mut [f32x8; 4],
    ) {
        let rv = r.map(f32x8::splat);
        for at in range.clone().step_by(NEAR_PAD) {
            let load = |v: &[f32]| {
                let mut a = [0.0f32; NEAR_PAD];
                a.copy_from_slice(&v[at..at + NEAR_PAD]);
                f32x8::from_array(a)
            };
            let [x, y, z] = &self.near;
            let (dx, dy, dz) = (load(x) - rv[0], load(y) - rv[1], load(z) - rv[2]);
            let h = (dx * dx + dy * dy + dz * dz) * f32x8::splat(0.25);
            // Lanes at or past the range's end, and the receiver itself, weigh nothing.
            let end = f32x8::splat(small_offset(range.end, at));
            let own = f32x8::splat(if (at..at + NEAR_PAD).contains(&skip) {
                small_offset(skip, at)
            } else {
                -1.0
            });
            let keep = LANE_INDEX.simd_lt(end) & LANE_INDEX.simd_ne(own);
            let w = keep.select(weight.chord_lanes(h), f32x8::ZERO);
            acc[0] += w;
            for (a, v) in acc[1..].iter_mut().zip(&self.near_rgb) {
                *a += w * load(v);
            }
        }
    }
}

/// `index − at` as f32 for a lane mask, capped at the chunk width: exact, whatever the size.
#[inline(always)]
fn small_offset(index: usize, at: usize) -> f32 {
    let offset = index.saturating_sub(at).min(NEAR_PAD);
    // At most NEAR_PAD (8): exact in f32.
    #[expect(clippy::cast_precision_loss, reason = "a value of at most 8")]
    let offset = offset as f32;
    offset
}

/// One receiver leaf's interaction lists: the far groups' aggregates (copied, so the receivers
/// read them from one contiguous array) and the near sources as ranges in tree order. Reused
/// from leaf to leaf by each worker.
#[derive(Default)]
struct Lists {
    far: Vec<Far>,
    near: Vec<std::ops::Range<usize>>,
    /// The distant groups, summed into one expansion about the leaf's centre.
    local: Local,
}

/// Groups whose nearest member is farther from the receiver leaf's centre than its radius
/// over this times the opening ratio are summed into the leaf's [`Local`] expansion; nearer
/// far groups are evaluated at each receiver. Measured on a 180° fisheye of 25 448 samples
/// with point sources (`examples/veil_sums.rs`'s scene) at opening 0.25, as instructions
/// (callgrind) and the largest relative error of the veil: 0.6 → 0.91·10⁹, 2.7·10⁻³ (the
/// grouped sum without these expansions: 1.8·10⁹, 2.7·10⁻³); 0.8 → 0.77·10⁹, 7.7·10⁻³;
/// 1.0 → 0.70·10⁹, 3.2·10⁻².
const LOCAL_RATIO: f64 = 0.6;

/// The four sums of the distant groups as a third-order expansion in the receiver's offset
/// δ = r − g from the leaf centre g (lanes: the count and three channels): the far field is
/// smooth over the leaf, so one expansion made once per leaf stands for those groups at every
/// receiver. Per group, with s = g · m: value M w(s) + ½ w″(s) gᵀSg (the group's own
/// second-order term), gradient M w′(s) m and Hessian M w″(s) m mᵀ (the monopole's; the
/// second-order term's variation over the leaf is left out). Its error is third order in the
/// leaf's radius over the group's distance (see [`error_bound`]; measured far below:
/// docs/accuracy-vs-time.md).
#[derive(Clone, Copy)]
struct Local {
    centre: DVec3,
    value: f64x4,
    gradient: [f64x4; 3],
    /// xx, yy, zz, xy, xz, yz.
    hessian: [f64x4; 6],
    /// The third derivatives, as [`THIRD`] lists them.
    third: [f64x4; 10],
}

/// The ten distinct third-order products of three axes, and how often each occurs among the 27.
const THIRD: [([usize; 3], f64); 10] = [
    ([0, 0, 0], 1.0),
    ([1, 1, 1], 1.0),
    ([2, 2, 2], 1.0),
    ([0, 0, 1], 3.0),
    ([0, 0, 2], 3.0),
    ([0, 1, 1], 3.0),
    ([1, 1, 2], 3.0),
    ([0, 2, 2], 3.0),
    ([1, 2, 2], 3.0),
    ([0, 1, 2], 6.0),
];

impl Default for Local {
    fn default() -> Self {
        Self::about(DVec3::Z)
    }
}

impl Local {
    /// An empty expansion about the leaf centre `centre`.
    fn about(centre: DVec3) -> Self {
        Self {
            centre,
            value: f64x4::ZERO,
            gradient: [f64x4::ZERO; 3],
            hessian: [f64x4::ZERO; 6],
            third: [f64x4::ZERO; 10],
        }
    }

    /// Adds group `far`'s terms seen from the leaf centre.
    fn add(&mut self, far: &Far, weight: VeilWeight) {
        let g = self.centre;
        let s = far.mean[0] * g.x + far.mean[1] * g.y + far.mean[2] * g.z;
        let products = [g.x * g.x, g.y * g.y, g.z * g.z, g.x * g.y, g.x * g.z, g.y * g.z];
        let mut second = f64x4::ZERO;
        for (row, &p) in far.spread.iter().zip(&products) {
            second += *row * p;
        }
        let (w, w1, w2) = weight.taylor_lanes(s);
        // w‴ from w″ as the eq-10 weight relates them (w‴/w″ = 6/(2 − 2s)): exact for it, and
        // within O(θ²) for the exact weight, in terms that are themselves corrections.
        let w3 = w2 * f64x4::splat(6.0) / (f64x4::splat(2.0) - f64x4::splat(2.0) * s);
        let value = far.mass * w + f64x4::splat(0.5) * w2 * second;
        self.value += value.simd_gt(f64x4::ZERO).select(value, f64x4::ZERO);
        let (mw1, mw2, mw3) = (far.mass * w1, far.mass * w2, far.mass * w3);
        let m = far.mean;
        // The second-order term's gradient: w″ S g + ½ w‴ (gᵀSg) m (S's off-diagonal rows
        // hold twice the moment).
        let sp = far.spread;
        let half = f64x4::splat(0.5);
        let sg = [
            sp[0] * g.x + half * (sp[3] * g.y + sp[4] * g.z),
            sp[1] * g.y + half * (sp[3] * g.x + sp[5] * g.z),
            sp[2] * g.z + half * (sp[4] * g.x + sp[5] * g.y),
        ];
        for axis in 0..3 {
            self.gradient[axis] += mw1 * m[axis] + w2 * sg[axis] + half * w3 * second * m[axis];
        }
        let pairs = [(0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)];
        for (h, (i, j)) in self.hessian.iter_mut().zip(pairs) {
            *h += mw2 * m[i] * m[j];
        }
        for (t, ([i, j, k], _)) in self.third.iter_mut().zip(THIRD) {
            *t += mw3 * m[i] * m[j] * m[k];
        }
    }

    /// The four sums at offset `d` from the centre.
    #[inline(always)]
    fn at(&self, d: DVec3) -> f64x4 {
        let g = self.gradient;
        let h = self.hessian;
        let linear = g[0] * d.x + g[1] * d.y + g[2] * d.z;
        let quadratic = h[0] * (d.x * d.x)
            + h[1] * (d.y * d.y)
            + h[2] * (d.z * d.z)
            + f64x4::splat(2.0) * (h[3] * (d.x * d.y) + h[4] * (d.x * d.z) + h[5] * (d.y * d.z));
        let d = d.to_array();
        let mut cubic = f64x4::ZERO;
        for (t, ([i, j, k], times)) in self.third.iter().zip(THIRD) {
            cubic += *t * (times * d[i] * d[j] * d[k]);
        }
        self.value + linear + f64x4::splat(0.5) * quadratic + f64x4::splat(1.0 / 6.0) * cubic
    }
}

impl Far {
    /// Adds this far group's four sums seen from `r` (`products`: r's xx, yy, zz, xy, xz, yz):
    /// Σ_j μ_j w(r · d_j) ≈ M w(s) + ½ w″(s) rᵀ S r with s = r · m, the Taylor series in
    /// r · (d_j − m) to second order (the first-order term vanishes about the mean). Each sum
    /// is expanded about its own mean: a lamp among dim members pulls its channel's mean onto
    /// itself, where its spread is small (about the count's mean the error would be 30× larger
    /// on a scene with point sources, measured). A group that straddles 90°, where w has a
    /// kink, is still counted this way: w is continuous and zero there, so its term is tiny;
    /// each term is kept non-negative, as the exact one is.
    #[inline(always)]
    fn add(&self, r: DVec3, products: &[f64; 6], weight: VeilWeight, acc: &mut f64x4) {
        // Lane k is sum k (a sum of zero mass has zero spread and adds 0).
        let c = self.mean[0] * r.x + self.mean[1] * r.y + self.mean[2] * r.z;
        let mut second = f64x4::ZERO;
        for (row, &p) in self.spread.iter().zip(products) {
            second += *row * p;
        }
        let (w, _, w2) = weight.taylor_lanes(c);
        let term = self.mass * w + f64x4::splat(0.5) * w2 * second;
        // Each term non-negative, as the exact one is (a select, so NaN would go to 0).
        *acc += term.simd_gt(f64x4::ZERO).select(term, f64x4::ZERO);
    }
}

/// How many nodes the tree of `n` sources has: its shape depends on `n` alone (median splits
/// down to leaves of at most [`LEAF`]), so each subtree's place in the preorder node list is
/// known before it is built, and subtrees build in parallel into their own slices.
fn node_count(n: usize) -> usize {
    if n <= LEAF {
        1
    } else {
        1 + node_count(n / 2) + node_count(n - n / 2)
    }
}

/// Subtrees of at least this many sources split their two halves in parallel.
const PARALLEL_SPLIT: usize = 2048;

/// Recursively splits `order` (the sources `start..start + order.len()` in tree order) at the
/// median of its widest axis, writing the subtree in preorder into `nodes` (exactly
/// [`node_count`] slots), whose first slot has id `id`.
fn split(nodes: &mut [Node], id: usize, order: &mut [usize], dirs: &[DVec3], start: usize) {
    let (node, rest) = nodes.split_first_mut().expect("node_count gives every subtree a slot");
    node.start = start;
    node.end = start + order.len();
    if order.len() <= LEAF {
        return;
    }
    let (lo, hi) = order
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
    let mid = order.len() / 2;
    // Ties broken by index, so the tree depends only on the input.
    order.select_nth_unstable_by(mid, |&a, &b| {
        dirs[a][axis].total_cmp(&dirs[b][axis]).then(a.cmp(&b))
    });
    let left_nodes = node_count(mid);
    node.children = Some((id + 1, id + 1 + left_nodes));
    let (left, right) = rest.split_at_mut(left_nodes);
    let parallel = order.len() >= PARALLEL_SPLIT;
    let (first, second) = order.split_at_mut(mid);
    let right_id = id + 1 + left_nodes;
    if parallel {
        rayon::join(
            || split(left, id + 1, first, dirs, start),
            || split(right, right_id, second, dirs, start + mid),
        );
    } else {
        split(left, id + 1, first, dirs, start);
        split(right, right_id, second, dirs, start + mid);
    }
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
    node.far = Far {
        mass: f64x4::from_array(mass),
        mean: [0, 1, 2].map(|axis| f64x4::from_array(mean.map(|m| m[axis]))),
        spread: [0, 1, 2, 3, 4, 5].map(|row| f64x4::from_array(spread.map(|s| s[row]))),
    };
    node.centre = sum.try_normalize().unwrap_or(DVec3::Z);
    // Angular radius: the widest member from the centre (acos guarded to [−1, 1]).
    let min_cos = dirs.iter().map(|d| d.dot(node.centre)).fold(1.0f64, f64::min);
    let alpha = min_cos.clamp(-1.0, 1.0).acos();
    node.alpha = alpha;
    node.open_angle = alpha / opening;
    node.sin_cos_alpha = alpha.sin_cos();
    node.sin_cos_open = node.open_angle.sin_cos();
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
    let (src, received) = received_with(directions, colors, params, sum)?;
    let received = received.into_iter().map(|(v, _)| v).collect();
    Ok(src.scatter(received, directions.len()))
}

/// Eq 9 at one source, with the sum of the weights it divided by.
pub(crate) type Received = ([f32; 3], f64);

/// The checked sources and eq 9 at each of them (in their order), evaluated as `sum` says,
/// with the sum of the weights each was divided by.
pub(crate) fn received_with(
    directions: &[Option<DVec3>],
    colors: &[[f32; 3]],
    params: &VeilParams,
    sum: VeilSum,
) -> Result<(Sources, Vec<Received>), GlareError> {
    let opening = match (sum, params.weight) {
        (VeilSum::Tree { opening }, w) if !matches!(w, VeilWeight::Cie(_)) => Some(opening),
        // The CIE weight has no grouped sum: summed directly.
        _ => None,
    };
    let Some(opening) = opening else {
        let src = checked_sources(directions, colors, params)?;
        let received = crate::sum::direct_received(&src, params);
        return Ok((src, received));
    };
    if !(opening > 0.0 && opening < 1.0) {
        return Err(GlareError::InvalidOpening { value: opening });
    }
    let src = checked_sources(directions, colors, params)?;
    let tree = Tree::build(&src, opening);
    let (weight, fraction) = (params.weight, params.veil_fraction);
    // The leaves partition the tree order; each is a group of receivers with one pair of
    // interaction lists, and the groups run in parallel (each receiver's sum depends only on
    // its own lists: the same result for any thread count).
    let mut leaves: Vec<&Node> = tree.nodes.iter().filter(|n| n.children.is_none()).collect();
    leaves.sort_by_key(|n| n.start);
    let by_leaf: Vec<Vec<([f32; 3], f64)>> = leaves
        .par_iter()
        .map_init(Lists::default, |lists, leaf| {
            tree.interactions(leaf, lists, weight);
            // One copy of the receivers' loop per weight, so the weight is a constant in it.
            match weight {
                VeilWeight::Exact => tree.leaf_veil(leaf, lists, VeilWeight::Exact, fraction),
                VeilWeight::Paper => tree.leaf_veil(leaf, lists, VeilWeight::Paper, fraction),
                w @ VeilWeight::Cie(_) => tree.leaf_veil(leaf, lists, w, fraction),
            }
        })
        .collect();
    // Back from tree order to the sources' order.
    let mut received = vec![([0.0f32; 3], 0.0); tree.order.len()];
    for (&k, v) in tree.order.iter().zip(by_leaf.into_iter().flatten()) {
        received[k] = v;
    }
    Ok((src, received))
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
        // Fewer sources than a leaf: every pair is summed directly (in f32: within 10⁻⁵).
        let d = &dirs[..LEAF];
        let c = &colors[..LEAF];
        let direct = veil(d, c, &VeilParams::PCOND).expect("direct");
        let tree = veil_with(d, c, &VeilParams::PCOND, VeilSum::TREE).expect("tree");
        for (x, y) in direct.iter().zip(&tree) {
            for ch in 0..3 {
                assert!((x[ch] - y[ch]).abs() <= 1e-5 * x[ch].abs(), "{x:?} vs {y:?}");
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
