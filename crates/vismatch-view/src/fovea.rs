//! The foveal image (paper §4.1, eq 1): the picture box-filtered down to
//! about one sample per degree, each sample standing for one fixation of a
//! 1° fovea. Its samples are the adaptation luminances the histogram counts
//! and, later, the veil's sources.

use crate::view::{triangle_solid_angle, View, FOVEAL_DIAMETER};
use glam::DVec3;
use ndarray::{Array3, ArrayView3, Axis};
use rayon::prelude::*;
use vismatch_core::cast::{floor_index, to_f32};
use vismatch_core::rgbe::round_trip as rgbe_round_trip;

/// Which rule sets the foveal grid size.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FoveaRule {
    /// One sample per degree at the view centre: `round(plane_extent / 1°)`,
    /// at least 2, at most the picture's own size (upsampling adds no
    /// information, and every pixel still weighs the same).
    Paper,
    /// pcond's `getfovimg`: the same size without the cap at the picture size.
    Pcond,
}

/// Foveal grid size (columns, rows) for a view and picture (eq 1).
pub fn foveal_size(view: &View, width: usize, height: usize, rule: FoveaRule) -> (usize, usize) {
    foveal_size_at(view, width, height, rule, 1.0)
}

/// [`foveal_size`] with samples `sample_deg` degrees apart instead of the fovea's 1° (an
/// accuracy knob: ½° and ¼° grids resolve the veil's and the adaptation's variation more
/// finely, at 4 and 16 times the samples and up to 16 and 256 times the veil's pairs).
pub fn foveal_size_at(
    view: &View,
    width: usize,
    height: usize,
    rule: FoveaRule,
    sample_deg: f64,
) -> (usize, usize) {
    let spacing =
        if sample_deg.is_finite() && sample_deg > 0.0 { sample_deg } else { 1.0 } * FOVEAL_DIAMETER;
    let n = |extent: f64| -> usize {
        let s = (extent / spacing + 0.5).floor();
        // Bounded above: even a 360° view needs only 360 samples.
        if s.is_finite() && s >= 2.0 {
            floor_index(s.min(100_000.0))
        } else {
            2
        }
    };
    let (mut fw, mut fh) = (n(view.plane_width()), n(view.plane_height()));
    if rule == FoveaRule::Paper {
        fw = fw.min(width.max(2));
        fh = fh.min(height.max(2));
    }
    (fw, fh)
}

/// How the picture is filtered down to the foveal grid.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum FoveaFilter {
    /// [`box_filter`]: every pixel weighs in proportion to the area it shares with a cell.
    #[default]
    AreaWeighted,
    /// What pcond gets from `pfilt -1 -b -pa 0 -x W -y H`: [`pfilt_box_filter`], then stored
    /// as RGBE and read back.
    Pfilt,
}

/// The foveal grid: one sample per cell, row 0 at the top like the picture.
#[derive(Clone, Debug)]
pub struct FovealImage {
    /// Columns.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// Mean colour of each cell, shape (rows, columns, 3), raw picture units.
    pub rgb: Array3<f32>,
    /// Luminance of each cell, cd/m², row-major.
    pub luminance: Vec<f64>,
    /// Unit view direction of each cell's centre; `None` outside the
    /// projection's image (fisheye corners). (The cells' solid angles, which nothing in the
    /// operator weighs by, are [`sample_geometry`]'s: four times the directions and eight
    /// spherical triangles per cell, most of this stage's time on a fisheye grid.)
    pub direction: Vec<Option<DVec3>>,
}

/// For one output cell of a 1-D area-weighted box filter, the input indices
/// it overlaps and by how much.
fn box_weights(n_in: usize, n_out: usize) -> Vec<Vec<(usize, f64)>> {
    let scale = n_in as f64 / n_out as f64;
    (0..n_out)
        .map(|j| {
            let (a, b) = (j as f64 * scale, (j + 1) as f64 * scale);
            let first = floor_index(a);
            let last = floor_index(b.ceil()).min(n_in);
            (first..last.max(first + 1).min(n_in))
                .filter_map(|i| {
                    let lo = a.max(i as f64);
                    let hi = b.min(i as f64 + 1.0);
                    let w = (hi - lo) / scale;
                    (w > 0.0).then_some((i, w))
                })
                .collect()
        })
        .collect()
}

/// Area-weighted box filter of a (rows, columns, 3) picture to `fw`×`fh`.
///
/// Every input pixel contributes in proportion to the area it shares with an
/// output cell, so sizes need not divide and every pixel weighs the same
/// overall. Sums are in f64; rows are filtered in parallel, each by one
/// thread, so the result does not depend on the thread count.
pub fn box_filter(pixels: ArrayView3<f32>, fw: usize, fh: usize) -> Array3<f32> {
    let (h, w, _) = pixels.dim();
    let xw = box_weights(w, fw);
    let yw = box_weights(h, fh);
    // Horizontal pass: every input row to fw columns.
    let rows: Vec<Vec<[f64; 3]>> = pixels
        .axis_iter(Axis(0))
        .into_par_iter()
        .map(|row| {
            xw.iter()
                .map(|taps| {
                    let mut s = [0.0f64; 3];
                    for &(i, wt) in taps {
                        for (c, sc) in s.iter_mut().enumerate() {
                            *sc += f64::from(row[[i, c]]) * wt;
                        }
                    }
                    s
                })
                .collect()
        })
        .collect();
    // Vertical pass.
    let mut out = Array3::<f32>::zeros((fh, fw, 3));
    out.axis_iter_mut(Axis(0)).into_par_iter().zip(yw.par_iter()).for_each(|(mut orow, taps)| {
        for x in 0..fw {
            let mut s = [0.0f64; 3];
            for &(j, wt) in taps {
                for (c, sc) in s.iter_mut().enumerate() {
                    *sc += rows[j][x][c] * wt;
                }
            }
            for (c, sc) in s.iter().enumerate() {
                orow[[x, c]] = to_f32(*sc);
            }
        }
    });
    out
}

/// `pfilt`'s one-pass box filter (`dobox` in pf3.c), for reproducing pcond's foveal image.
///
/// Each input pixel belongs wholly to one output cell, the one its left (top) edge falls in:
/// column `x` goes to cell `floor(x · fw / w)`, so cells hold whole pixels in unequal counts
/// (8 or 9 for 512 → 60) and a pixel is never split as [`box_filter`] splits it. Sums run in
/// f32 in pfilt's order (rows, then columns) and are scaled by 1/count in f64, as pfilt does.
pub fn pfilt_box_filter(pixels: ArrayView3<f32>, fw: usize, fh: usize) -> Array3<f32> {
    let (h, w, _) = pixels.dim();
    // The input range of each cell along one axis: pfilt keeps `x` when
    // -0.5 <= (n_out / n_in)·x - (cell + 0.5) < 0.5.
    let ranges = |n_in: usize, n_out: usize| -> Vec<std::ops::Range<usize>> {
        let ratio = n_out as f64 / n_in as f64;
        let cell_of = |i: usize| {
            let c = floor_index(ratio * i as f64).min(n_out.saturating_sub(1));
            // Guard the float edge the way pfilt's test decides it.
            if ratio * i as f64 - (c as f64 + 0.5) >= 0.5 {
                c + 1
            } else {
                c
            }
        };
        let mut start = 0;
        (0..n_out)
            .map(|c| {
                let mut end = start;
                while end < n_in && cell_of(end) == c {
                    end += 1;
                }
                let range = start..end;
                start = end;
                range
            })
            .collect()
    };
    let (xr, yr) = (ranges(w, fw), ranges(h, fh));
    let mut out = Array3::<f32>::zeros((fh, fw, 3));
    out.axis_iter_mut(Axis(0)).into_par_iter().zip(yr.par_iter()).for_each(|(mut orow, ys)| {
        for (x, xs) in xr.iter().enumerate() {
            let mut s = [0.0f32; 3];
            for y in ys.clone() {
                for i in xs.clone() {
                    for (c, sc) in s.iter_mut().enumerate() {
                        *sc += pixels[[y, i, c]];
                    }
                }
            }
            let count = ys.len() * xs.len();
            let scale = if count > 1 { 1.0 / count as f64 } else { 1.0 };
            for (c, sc) in s.iter().enumerate() {
                orow[[x, c]] = to_f32(f64::from(*sc) * scale);
            }
        }
    });
    out
}

impl FovealImage {
    /// Build the foveal image of `pixels` for `view`: box filter, luminance
    /// (`lum_coef` · rgb, in cd/m² per raw unit), directions and solid angles.
    ///
    /// ```
    /// use ndarray::Array3;
    /// use vismatch_view::fovea::{foveal_size, FoveaRule};
    /// use vismatch_view::{FovealImage, View, ViewOptions};
    ///
    /// // 40 × 20 pixels of a 20° × 10° view: 2·tan(10°)/1° = 20.2 by 2·tan(5°)/1° = 10.0 cells.
    /// let opts = ViewOptions::parse("-vtv -vh 20 -vv 10")?;
    /// let view = View::resolve(&opts, None, None, 40, 20, 1.0)?.expect("a view");
    /// let size = foveal_size(&view, 40, 20, FoveaRule::Paper);
    /// assert_eq!(size, (20, 10));
    /// // The left half 1, the right half 3 (raw units); luminance weights in cd/m² per unit.
    /// let pixels = Array3::from_shape_fn((20, 40, 3), |(_, x, _)| if x < 20 { 1.0 } else { 3.0 });
    /// let fovea = FovealImage::new(pixels.view(), &view, size, [0.25, 0.5, 0.25]);
    /// // Each sample is the mean of its 2 × 2 pixels.
    /// assert_eq!((fovea.luminance[0], fovea.luminance[19]), (1.0, 3.0));
    /// assert!(fovea.direction.iter().all(Option::is_some));
    /// # Ok::<(), vismatch_view::ViewError>(())
    /// ```
    pub fn new(
        pixels: ArrayView3<f32>,
        view: &View,
        size: (usize, usize),
        lum_coef: [f64; 3],
    ) -> Self {
        Self::with_filter(pixels, view, size, lum_coef, FoveaFilter::AreaWeighted)
    }

    /// [`FovealImage::new`] with the filter chosen.
    pub fn with_filter(
        pixels: ArrayView3<f32>,
        view: &View,
        size: (usize, usize),
        lum_coef: [f64; 3],
        filter: FoveaFilter,
    ) -> Self {
        let (fw, fh) = size;
        let rgb = match filter {
            FoveaFilter::AreaWeighted => box_filter(pixels, fw, fh),
            FoveaFilter::Pfilt => {
                let mut rgb = pfilt_box_filter(pixels, fw, fh);
                for mut p in rgb.lanes_mut(Axis(2)) {
                    let q = rgbe_round_trip([p[0], p[1], p[2]]);
                    p.iter_mut().zip(q).for_each(|(v, q)| *v = q);
                }
                rgb
            }
        };
        let direction = sample_directions(view, fw, fh);
        let mut f = FovealImage { width: fw, height: fh, rgb, luminance: Vec::new(), direction };
        f.luminance = f.colors().into_iter().map(|c| cell_luminance(lum_coef, c)).collect();
        f
    }

    /// The cells' colours as a flat list, row-major.
    pub fn colors(&self) -> Vec<[f32; 3]> {
        self.rgb
            .outer_iter()
            .flat_map(|row| row.outer_iter().map(|p| [p[0], p[1], p[2]]).collect::<Vec<_>>())
            .collect()
    }

    /// Replace the cells' colours (e.g. with the veiled adaptation, eq 12)
    /// and recompute their luminances.
    pub fn set_colors(&mut self, colors: &[[f32; 3]], lum_coef: [f64; 3]) {
        for (k, c) in colors.iter().enumerate().take(self.width * self.height) {
            let (y, x) = (k / self.width, k % self.width);
            for (ch, v) in c.iter().enumerate() {
                self.rgb[[y, x, ch]] = *v;
            }
            self.luminance[k] = cell_luminance(lum_coef, *c);
        }
    }
}

/// A cell's luminance, cd/m²: `lum_coef` · rgb, never negative or non-finite.
fn cell_luminance(lum_coef: [f64; 3], c: [f32; 3]) -> f64 {
    let l = lum_coef[0] * f64::from(c[0])
        + lum_coef[1] * f64::from(c[1])
        + lum_coef[2] * f64::from(c[2]);
    if l.is_finite() {
        l.max(0.0)
    } else {
        0.0
    }
}

/// Centre directions of a `fw`×`fh` grid over `view`, row-major from the top row: the same
/// values as [`sample_geometry`]'s (each centre computed from the same quotient), without the
/// solid angles.
pub fn sample_directions(view: &View, fw: usize, fh: usize) -> Vec<Option<DVec3>> {
    (0..fw * fh)
        .into_par_iter()
        .map(|k| {
            let (i, j) = (k % fw, k / fw);
            let (x, y) =
                ((2 * i + 1) as f64 / (2 * fw) as f64, (2 * j + 1) as f64 / (2 * fh) as f64);
            view.direction(x, 1.0 - y)
        })
        .collect()
}

/// Centre directions and solid angles of a `fw`×`fh` grid over `view`.
///
/// Each cell's solid angle is summed over 2×2 sub-cells, each split into two
/// spherical triangles; sub-cells with a corner outside the image (fisheye
/// rim) are left out, so rim cells count only their visible part.
pub fn sample_geometry(view: &View, fw: usize, fh: usize) -> (Vec<Option<DVec3>>, Vec<f64>) {
    const SUB: usize = 2;
    let dir_at = |x: f64, y_from_top: f64| view.direction(x, 1.0 - y_from_top);
    // The sub-cell corners form one lattice shared by neighbouring cells, with the cell centres
    // on it: each direction is computed once (a fifth of the work of computing every cell's
    // corners and centre itself).
    let (lw, lh) = (SUB * fw + 1, SUB * fh + 1);
    let lattice: Vec<Option<DVec3>> = (0..lw * lh)
        .into_par_iter()
        .map(|k| dir_at((k % lw) as f64 / (SUB * fw) as f64, (k / lw) as f64 / (SUB * fh) as f64))
        .collect();
    let corner = |x: usize, y: usize| lattice[y * lw + x];
    let cells: Vec<(Option<DVec3>, f64)> = (0..fw * fh)
        .into_par_iter()
        .map(|k| {
            let (i, j) = (k % fw, k / fw);
            // The centre is a lattice point too (SUB is even): (2i + 1)/(2·fw) is the same
            // correctly rounded quotient as (i + ½)/fw.
            let centre = corner(SUB * i + SUB / 2, SUB * j + SUB / 2);
            let mut omega = 0.0;
            for sj in 0..SUB {
                for si in 0..SUB {
                    let (x0, y0) = (SUB * i + si, SUB * j + sj);
                    if let (Some(a), Some(b), Some(c), Some(d)) = (
                        corner(x0, y0),
                        corner(x0 + 1, y0),
                        corner(x0 + 1, y0 + 1),
                        corner(x0, y0 + 1),
                    ) {
                        omega += triangle_solid_angle(a, b, c) + triangle_solid_angle(a, c, d);
                    }
                }
            }
            (centre, omega)
        })
        .collect();
    cells.into_iter().unzip()
}

/// Pixels per degree at each foveal cell of a `fw` × `fh` grid over a `w` × `h` picture, row-major:
/// what the acuity filter (eq 15) compares the eye's resolution with. From the angle between the
/// directions of neighbouring pixels there (mean of both axes); cells outside
/// the projection take the mean of the others.
///
/// ```
/// use vismatch_view::fovea::pixels_per_degree;
/// use vismatch_view::{View, ViewOptions};
///
/// // 180 pixels across a 90° perspective view: the view plane is 2 units wide, so a pixel at the
/// // centre spans 2/180 rad and there are 180/114.6 = π/2 pixels per degree; more off axis.
/// let opts = ViewOptions::parse("-vtv -vh 90 -vv 90")?;
/// let view = View::resolve(&opts, None, None, 180, 180, 1.0)?.expect("a view");
/// let ppd = pixels_per_degree(&view, 180, 180, 3, 3);
/// assert!((ppd[4] - std::f64::consts::FRAC_PI_2).abs() < 1e-3);
/// assert!(ppd[0] > 1.5 * ppd[4]);
/// # Ok::<(), vismatch_view::ViewError>(())
/// ```
pub fn pixels_per_degree(view: &View, w: usize, h: usize, fw: usize, fh: usize) -> Vec<f64> {
    let (dx, dy) = (0.5 / w.max(1) as f64, 0.5 / h.max(1) as f64);
    let angle = |a: Option<DVec3>, b: Option<DVec3>| -> Option<f64> {
        Some(a?.dot(b?).clamp(-1.0, 1.0).acos().to_degrees())
    };
    let ppd: Vec<Option<f64>> = (0..fw * fh)
        .into_par_iter()
        .map(|k| {
            let x = ((k % fw) as f64 + 0.5) / fw as f64;
            let y = 1.0 - ((k / fw) as f64 + 0.5) / fh as f64;
            let ah = angle(view.direction(x - dx, y), view.direction(x + dx, y))?;
            let av = angle(view.direction(x, y - dy), view.direction(x, y + dy))?;
            let mean = 0.5 * (ah + av);
            (mean > 0.0).then(|| 1.0 / mean)
        })
        .collect();
    let known: Vec<f64> = ppd.iter().flatten().copied().collect();
    let fallback = if known.is_empty() {
        w.max(h) as f64 / view.horiz.max(1e-9)
    } else {
        known.iter().sum::<f64>() / known.len() as f64
    };
    ppd.into_iter().map(|p| p.unwrap_or(fallback)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::view::{Projection, ViewOptions};
    use ndarray::Array3;

    #[test]
    fn box_weights_cover_every_input_equally() {
        for (n_in, n_out) in [(10, 3), (7, 7), (3, 10), (1, 2), (4000, 36)] {
            let w = box_weights(n_in, n_out);
            let mut per_input = vec![0.0; n_in];
            for taps in &w {
                let s: f64 = taps.iter().map(|t| t.1).sum();
                assert!((s - 1.0).abs() < 1e-12, "cell weights sum to 1 ({n_in}->{n_out}): {s}");
                for &(i, wt) in taps {
                    per_input[i] += wt;
                }
            }
            let expect = n_out as f64 / n_in as f64;
            for (i, p) in per_input.iter().enumerate() {
                assert!((p - expect).abs() < 1e-9, "input {i} weight {p} vs {expect}");
            }
        }
    }

    #[test]
    fn box_filter_preserves_mean_and_worked_example() {
        // 3 columns to 2: cell 0 = p0 + p1/2 over 1.5, cell 1 = p1/2 + p2 over 1.5.
        let mut p = Array3::<f32>::zeros((1, 3, 3));
        for (x, v) in [3.0f32, 6.0, 9.0].iter().enumerate() {
            for c in 0..3 {
                p[[0, x, c]] = *v;
            }
        }
        let f = box_filter(p.view(), 2, 1);
        assert!((f[[0, 0, 0]] - 4.0).abs() < 1e-6, "left {}", f[[0, 0, 0]]);
        assert!((f[[0, 1, 1]] - 8.0).abs() < 1e-6, "right {}", f[[0, 1, 1]]);
    }

    #[test]
    fn pfilt_box_gives_each_pixel_wholly_to_one_cell() {
        // 10 columns into 3 cells: pfilt's rule floor(x · 3 / 10) gives 4, 3, 3 pixels.
        let mut p = Array3::<f32>::zeros((1, 10, 3));
        for x in 0..10 {
            p[[0, x, 0]] = x as f32;
        }
        let out = pfilt_box_filter(p.view(), 3, 1);
        let means = [out[[0, 0, 0]], out[[0, 1, 0]], out[[0, 2, 0]]];
        assert_eq!(means, [1.5, 5.0, 8.0], "cells hold columns 0-3, 4-6, 7-9");
    }

    #[test]
    fn pcond_size_rule() {
        let o = ViewOptions::parse("-vtv -vh 40 -vv 30").unwrap();
        let v = View::resolve(&o, None, None, 400, 300, 1.0).unwrap().unwrap();
        let expect_w = (2.0 * (20.0f64).to_radians().tan() / FOVEAL_DIAMETER + 0.5).floor();
        let (w, _) = foveal_size(&v, 400, 300, FoveaRule::Pcond);
        assert_eq!(w as f64, expect_w, "2 tan(20°)/1° rounded");
        let o = ViewOptions::parse("-vta -vh 180 -vv 180").unwrap();
        let v = View::resolve(&o, None, None, 512, 512, 1.0).unwrap().unwrap();
        assert_eq!(foveal_size(&v, 512, 512, FoveaRule::Paper), (180, 180), "fisheye 1/deg");
        let v = View::resolve(&ViewOptions::default(), Some(Projection::Equirect), None, 4, 2, 1.0)
            .unwrap()
            .unwrap();
        assert_eq!(foveal_size(&v, 4, 2, FoveaRule::Paper), (4, 2), "capped at picture");
        assert_eq!(foveal_size(&v, 4, 2, FoveaRule::Pcond), (360, 180), "pcond uncapped");
        assert_eq!(foveal_size(&v, 1, 1, FoveaRule::Paper), (2, 2), "at least 2x2");
    }

    #[test]
    fn fisheye_solid_angles_sum_to_sphere() {
        // A 360° angular fisheye shows the whole sphere inside its circle.
        let o = ViewOptions::parse("-vta -vh 360 -vv 360").unwrap();
        let v = View::resolve(&o, None, None, 90, 90, 1.0).unwrap().unwrap();
        let (dirs, omega) = sample_geometry(&v, 90, 90);
        let total: f64 = omega.iter().sum();
        let sphere = 4.0 * std::f64::consts::PI;
        // Rim cells lose the sub-cells that cross the circle: a little under 4π.
        assert!(total < sphere, "at most the sphere: {total}");
        assert!(total > 0.97 * sphere, "nearly the sphere: {total}");
        assert!(dirs[0].is_none(), "corner outside the circle");
        assert_eq!(sample_directions(&v, 90, 90), dirs, "the same centres without the angles");
        let p = View::resolve(
            &ViewOptions::parse("-vtv -vh 60 -vv 40").unwrap(),
            None,
            None,
            30,
            20,
            1.0,
        )
        .unwrap()
        .unwrap();
        assert_eq!(sample_directions(&p, 37, 23), sample_geometry(&p, 37, 23).0, "odd sizes");
        assert!(dirs[45 * 90 + 45].is_some(), "centre inside");
    }
}
