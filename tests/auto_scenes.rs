//! The synthetic scenes of the `auto` effects, in absolute cd/m², shared by the tests
//! (`tests/auto_effects.rs`) and the table of `docs/auto-effects.md`
//! (`examples/auto_effects.rs`, which includes this file by path).

use ndarray::Array3;

/// RADIANCE's white efficacy: raw value = cd/m² / 179.
const K: f32 = 179.0;

/// A scene: a picture, its view, and what it is built to show.
pub(crate) struct Scene {
    /// Short name (file names, table rows).
    pub(crate) name: &'static str,
    /// Raw RADIANCE RGB, (rows, columns, 3).
    pub(crate) pixels: Array3<f32>,
    /// RADIANCE view options for the picture's VIEW= line.
    pub(crate) view: &'static str,
    /// What the scene is for, in a few words.
    pub(crate) about: &'static str,
}

/// A grey picture from a luminance function of (x, y), cd/m².
fn grey(w: usize, h: usize, f: impl Fn(usize, usize) -> f32) -> Array3<f32> {
    Array3::from_shape_fn((h, w, 3), |(y, x, _)| f(x, y) / K)
}

/// ±10% checks of 4 pixels.
fn texture(x: usize, y: usize) -> f32 {
    if (x / 4 + y / 4).is_multiple_of(2) {
        1.1
    } else {
        0.9
    }
}

/// A wall at about 2 cd/m² with a 120 cd/m² panel: 60:1, under pcond's 90:1 veil threshold,
/// yet the panel's glare visibly lifts the wall around it. Grey, so pcond's colour rule (its
/// 5th percentile is mesopic) simulates a colour loss that changes nothing.
pub(crate) fn panel() -> Scene {
    let pixels = grey(160, 120, |x, y| {
        if x > 60 && x < 100 && y > 30 && y < 70 {
            120.0
        } else {
            2.0 * texture(x, y) * (0.8 + 0.4 * x as f32 / 160.0)
        }
    });
    Scene {
        name: "panel-60to1",
        pixels,
        view: "-vtv -vh 40 -vv 30",
        about: "60:1 wall and bright panel, grey",
    }
}

/// A smooth 100:1 ramp across a 170° view: over pcond's 90:1, but the veil of a ramp raises
/// every sample by nearly the same fraction, which the histogram adjustment maps away; the
/// predicted change sits just under the threshold.
pub(crate) fn ramp() -> Scene {
    let (w, h) = (340, 40);
    let pixels = grey(w, h, |x, _| 10.0 * 100f32.powf(x as f32 / (w - 1) as f32));
    Scene {
        name: "ramp-100to1",
        pixels,
        view: "-vta -vh 170 -vv 20",
        about: "smooth 100:1 ramp, 170°",
    }
}

/// A dark 1000:1 ramp (10⁻⁴ to 0.1 cd/m²) at 4.4 pixels/°: pcond blurs because the eye's
/// acuity at its 5th percentile is under the picture's pixels per degree, but the eye still
/// resolves the picture's Nyquist limit (2.2 cycles/°) everywhere, so the paper's filter would
/// not touch a pixel. Grey, so no colour loss shows either.
pub(crate) fn night() -> Scene {
    let pixels = grey(160, 120, |x, y| texture(x, y) * 1e-4 * 1000f32.powf(x as f32 / 160.0));
    Scene { name: "night-ramp", pixels, view: "-vtv -vh 40 -vv 30", about: "dark grey 1000:1 ramp" }
}

/// A bright grey room (27-33 cd/m²) with a small dark corner (4% of the view) of saturated red
/// and blue stripes at 0.4 cd/m²: pcond's 5th percentile is photopic, so it keeps the colour;
/// the eye adapted to that corner is mesopic and loses most of it.
pub(crate) fn corner() -> Scene {
    let (w, h) = (160usize, 120usize);
    let red = [1.0f32, 0.15, 0.1];
    let blue = [0.1f32, 0.2, 1.0];
    let pixels = Array3::from_shape_fn((h, w, 3), |(y, x, c)| {
        if x < 32 && y >= h - 24 {
            let col = if (x / 4).is_multiple_of(2) { red } else { blue };
            let lum = 0.265 * col[0] + 0.670 * col[1] + 0.065 * col[2];
            0.4 * col[c] / lum / K
        } else {
            30.0 * texture(x, y) / K
        }
    });
    Scene {
        name: "dark-corner",
        pixels,
        view: "-vtv -vh 40 -vv 30",
        about: "bright room, 4% dark coloured corner",
    }
}

/// A 1-pixel checkerboard at 20 pixels/° in a 0.0015-0.0045 cd/m² room, with contrast ±`k`:
/// the eye resolves about 3 cycles/° there, so the checks merge.
fn dark_checker(k: f32) -> Array3<f32> {
    grey(240, 160, |x, y| {
        let c = if (x + y).is_multiple_of(2) { 1.0 + k } else { 1.0 - k };
        0.003 * c * (0.5 + x as f32 / 240.0)
    })
}

/// [`dark_checker`] at ±60%: the blur is plainly visible.
pub(crate) fn checker() -> Scene {
    Scene {
        name: "dark-checker",
        pixels: dark_checker(0.6),
        view: "-vtv -vh 12 -vv 8",
        about: "1-px checks ±60% at 0.003 cd/m²",
    }
}

/// [`dark_checker`] at ±4%: the blur's change sits just under the threshold.
pub(crate) fn faint() -> Scene {
    Scene {
        name: "faint-checker",
        pixels: dark_checker(0.04),
        view: "-vtv -vh 12 -vv 8",
        about: "1-px checks ±4% at 0.003 cd/m²",
    }
}

/// A dim (0.5-1.5 cd/m², mesopic) wall with a faint warm tint (R and B ±2%): the colour loss
/// sits just under the threshold.
pub(crate) fn tint() -> Scene {
    let pixels = Array3::from_shape_fn((120, 160, 3), |(_, x, c)| {
        let tint = [1.02f32, 1.0, 0.98][c];
        tint * (0.5 + x as f32 / 160.0) / K
    });
    Scene {
        name: "faint-tint",
        pixels,
        view: "-vtv -vh 40 -vv 30",
        about: "mesopic wall, ±2% tint",
    }
}

/// A smooth `ratio`:1 ramp seen through a 130° fisheye at one pixel per degree: a 130×130
/// foveal grid, large enough for the veil to be decided from the estimate first.
fn wide_ramp(ratio: f32) -> Array3<f32> {
    grey(130, 130, |x, _| 10.0 * ratio.powf(x as f32 / 129.0))
}

/// [`wide_ramp`] at 3:1: the estimated veil is plainly invisible, so the exact sum is never
/// computed.
pub(crate) fn wide3() -> Scene {
    Scene {
        name: "wide-ramp-3to1",
        pixels: wide_ramp(3.0),
        view: "-vta -vh 130 -vv 130",
        about: "3:1 ramp, 130° fisheye (estimate decides)",
    }
}

/// [`wide_ramp`] at 10:1: the estimate cannot decide, the exact sum does, just under the
/// threshold.
pub(crate) fn wide10() -> Scene {
    Scene {
        name: "wide-ramp-10to1",
        pixels: wide_ramp(10.0),
        view: "-vta -vh 130 -vv 130",
        about: "10:1 ramp, 130° fisheye (exact sum decides)",
    }
}

/// Every scene, in the order of the table.
#[allow(dead_code, reason = "the tests use the scenes one by one, the table all of them")]
pub(crate) fn all() -> Vec<Scene> {
    vec![panel(), ramp(), wide3(), wide10(), night(), corner(), checker(), faint(), tint()]
}
