//! View geometry: which direction each point of the picture looks in.
//!
//! The operator needs directions twice: the foveal grid size (one sample per
//! degree, eq 1) and, for the veil (eq 9), the angle between every pair of
//! foveal samples. Both come from a [`View`], parsed from a RADIANCE `VIEW=`
//! header line or built from `--fov`/`--projection`, with one projection
//! RADIANCE lacks: the equirectangular 360°×180° panorama of HDRI captures.

use glam::DVec3;
use std::f64::consts::PI;

/// Foveal sample diameter: one degree, in radians (pcond's `FOVDIA`, paper §4.1).
pub const FOVEAL_DIAMETER: f64 = PI / 180.0;

/// How the picture plane maps to directions.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize), serde(rename_all = "lowercase"))]
pub enum Projection {
    /// RADIANCE `-vtv`: a pinhole camera.
    Perspective,
    /// RADIANCE `-vta`: equal angle per pixel from the view axis.
    Angular,
    /// RADIANCE `-vth`: orthographic projection of the hemisphere (sine law).
    Hemispherical,
    /// RADIANCE `-vtc`: angular horizontally, perspective vertically.
    Cylindrical,
    /// RADIANCE `-vts`: stereographic projection.
    Planisphere,
    /// Latitude/longitude panorama; not a RADIANCE view type.
    Equirect,
}

impl Projection {
    /// Every projection, in the order the command line lists them.
    pub const ALL: [Projection; 6] = [
        Self::Perspective,
        Self::Angular,
        Self::Hemispherical,
        Self::Cylindrical,
        Self::Planisphere,
        Self::Equirect,
    ];

    /// The projection called `name` (see [`Projection::name`]).
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|p| p.name() == name)
    }

    /// The name used on the command line and in reports.
    pub fn name(self) -> &'static str {
        match self {
            Self::Perspective => "perspective",
            Self::Angular => "angular",
            Self::Hemispherical => "hemispherical",
            Self::Cylindrical => "cylindrical",
            Self::Planisphere => "planisphere",
            Self::Equirect => "equirect",
        }
    }
}

/// An error in a view specification.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ViewError {
    /// An option that is not a RADIANCE view option, or is missing its values.
    #[error("bad view option '{0}'")]
    BadOption(String),
    /// A field of view outside what the projection can show.
    #[error("invalid {axis} field of view {value}° for {projection} (expected {range})")]
    BadAngle {
        /// "horizontal" or "vertical".
        axis: &'static str,
        /// The angle given, in degrees.
        value: f64,
        /// The projection's name.
        projection: &'static str,
        /// The allowed range, in words.
        range: &'static str,
    },
    /// View direction of zero length or parallel to the up vector.
    #[error("degenerate view: direction {0:?} with up {1:?}")]
    Degenerate([f64; 3], [f64; 3]),
}

/// A resolved view: projection, orientation and field of view.
#[derive(Clone, Debug, PartialEq)]
pub struct View {
    /// The projection.
    pub projection: Projection,
    /// View direction (need not be unit length).
    pub dir: DVec3,
    /// Up vector.
    pub up: DVec3,
    /// Horizontal field of view, degrees.
    pub horiz: f64,
    /// Vertical field of view, degrees.
    pub vert: f64,
    /// Horizontal view-plane shift, in picture widths (RADIANCE `-vs`).
    pub shift: f64,
    /// Vertical view-plane shift, in picture heights (RADIANCE `-vl`).
    pub lift: f64,
}

/// What a RADIANCE view string said, before defaults and fallbacks.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ViewOptions {
    /// `-vt?` letter, as given.
    pub kind: Option<char>,
    /// `-vd`.
    pub dir: Option<DVec3>,
    /// `-vu`.
    pub up: Option<DVec3>,
    /// `-vh`.
    pub horiz: Option<f64>,
    /// `-vv`.
    pub vert: Option<f64>,
    /// `-vs`.
    pub shift: Option<f64>,
    /// `-vl`.
    pub lift: Option<f64>,
}

impl ViewOptions {
    /// Parse RADIANCE view options (`-vtv -vp x y z -vd x y z -vu x y z -vh a -vv a
    /// -vo d -va d -vs s -vl l`), as in a `VIEW=` header line or `--view`.
    ///
    /// Later options override earlier ones, as RADIANCE's `sscanview` does, so
    /// several `VIEW=` lines can simply be concatenated. Position, fore and aft
    /// clipping do not affect tone mapping and are parsed only for validation.
    /// Tokens that are not view options (RADIANCE puts the program name in
    /// front) are skipped.
    pub fn parse(text: &str) -> Result<Self, ViewError> {
        let mut o = self::ViewOptions::default();
        o.merge(text)?;
        Ok(o)
    }

    /// Apply more view options on top of these (RADIANCE override semantics).
    pub fn merge(&mut self, text: &str) -> Result<(), ViewError> {
        let toks: Vec<&str> = text.split_whitespace().collect();
        let mut i = 0;
        let num = |i: usize, tok: &str| -> Result<f64, ViewError> {
            toks.get(i)
                .and_then(|t| t.parse::<f64>().ok())
                .filter(|v| v.is_finite())
                .ok_or_else(|| ViewError::BadOption(tok.to_string()))
        };
        while i < toks.len() {
            let tok = toks[i];
            let Some(opt) = tok.strip_prefix("-v") else {
                i += 1;
                continue;
            };
            let mut chars = opt.chars();
            match (chars.next(), chars.next()) {
                (Some('t'), Some(k)) if chars.next().is_none() => {
                    if !"vlcahs".contains(k) {
                        return Err(ViewError::BadOption(tok.to_string()));
                    }
                    self.kind = Some(k);
                    i += 1;
                }
                (Some(c @ ('p' | 'd' | 'u')), None) => {
                    let v = DVec3::new(num(i + 1, tok)?, num(i + 2, tok)?, num(i + 3, tok)?);
                    match c {
                        'd' => self.dir = Some(v),
                        'u' => self.up = Some(v),
                        _ => {}
                    }
                    i += 4;
                }
                (Some(c @ ('h' | 'v' | 'o' | 'a' | 's' | 'l')), None) => {
                    let v = num(i + 1, tok)?;
                    match c {
                        'h' => self.horiz = Some(v),
                        'v' => self.vert = Some(v),
                        's' => self.shift = Some(v),
                        'l' => self.lift = Some(v),
                        _ => {}
                    }
                    i += 2;
                }
                // -vf names a view file: not something a header can point us to.
                _ => return Err(ViewError::BadOption(tok.to_string())),
            }
        }
        Ok(())
    }
}

/// How the view of a picture was arrived at, for the report and `--explain`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize), serde(rename_all = "kebab-case"))]
pub enum ViewSource {
    /// From the picture's `VIEW=` header and/or `--view`, `--fov`, `--projection`.
    Given,
    /// No usable view: pcond's rule, a 40° perspective view along the longer side.
    Default40,
}

/// pcond's fallback for pictures without a usable view: a perspective view
/// 40° across the longer side, the shorter side in proportion
/// (`getahead` in pcond.c; 0.3639702 = tan 20°).
pub fn default_view(width: usize, height: usize, pixel_aspect: f64) -> View {
    let (w, h) = (width.max(1) as f64, height.max(1) as f64 * pixel_aspect);
    let t20 = (20.0f64).to_radians().tan();
    let (horiz, vert) = if h < w {
        (40.0, 2.0 * (t20 * h / w).atan().to_degrees())
    } else {
        (2.0 * (t20 * w / h).atan().to_degrees(), 40.0)
    };
    View {
        projection: Projection::Perspective,
        horiz,
        vert,
        ..View::forward(Projection::Perspective)
    }
}

impl View {
    /// A view along +Y with +Z up (RADIANCE's defaults), 45° square.
    pub fn forward(projection: Projection) -> Self {
        View {
            projection,
            dir: DVec3::Y,
            up: DVec3::Z,
            horiz: 45.0,
            vert: 45.0,
            shift: 0.0,
            lift: 0.0,
        }
    }

    /// Resolve parsed RADIANCE options (with optional overrides of projection
    /// and field of view) into a view, or `None` when pcond's 40° fallback
    /// applies (no view, a parallel view, or a header angle of 5° or less).
    ///
    /// An explicit `fov` is taken as given, however narrow: pcond's rule is
    /// about views a picture's header may get wrong, not about what the
    /// caller asked for (`--fov 0.5` is half a degree, never 40°).
    ///
    /// ```
    /// use vismatch_view::{Projection, View, ViewOptions};
    ///
    /// // The sunny office's VIEW= line, on its 512 × 384 pixels.
    /// let opts = ViewOptions::parse("-vtv -vd -0.08 -1 -0.07 -vu 0 0 1 -vh 72 -vv 57.17")?;
    /// let view = View::resolve(&opts, None, None, 512, 384, 1.0)?.expect("a usable view");
    /// assert_eq!(view.projection, Projection::Perspective);
    /// assert_eq!((view.horiz, view.vert), (72.0, 57.17));
    /// // A field of view given by the caller wins; the vertical angle follows the picture's shape.
    /// let wide = View::resolve(&opts, None, Some((90.0, None)), 512, 384, 1.0)?.expect("a view");
    /// assert!((wide.vert - 2.0 * 0.75f64.atan().to_degrees()).abs() < 1e-9);
    /// // No view at all: `None`, and the caller takes pcond's 40° rule (`view::default_view`).
    /// assert_eq!(View::resolve(&ViewOptions::default(), None, None, 512, 384, 1.0)?, None);
    /// # Ok::<(), vismatch_view::ViewError>(())
    /// ```
    pub fn resolve(
        opts: &ViewOptions,
        projection: Option<Projection>,
        fov: Option<(f64, Option<f64>)>,
        width: usize,
        height: usize,
        pixel_aspect: f64,
    ) -> Result<Option<View>, ViewError> {
        let projection = match (projection, opts.kind) {
            (Some(p), _) => p,
            (None, Some('v')) => Projection::Perspective,
            (None, Some('a')) => Projection::Angular,
            (None, Some('h')) => Projection::Hemispherical,
            (None, Some('c')) => Projection::Cylindrical,
            (None, Some('s')) => Projection::Planisphere,
            (None, Some('l')) => return Ok(None),
            (None, _) if opts == &ViewOptions::default() && fov.is_none() => return Ok(None),
            (None, _) => Projection::Perspective,
        };
        let mut v = View::forward(projection);
        if projection == Projection::Equirect {
            v.horiz = 360.0;
            v.vert = 180.0;
        }
        if let Some(d) = opts.dir {
            v.dir = d;
        }
        if let Some(u) = opts.up {
            v.up = u;
        }
        v.horiz = opts.horiz.unwrap_or(v.horiz);
        v.vert = opts.vert.unwrap_or(v.vert);
        v.shift = opts.shift.unwrap_or(0.0);
        v.lift = opts.lift.unwrap_or(0.0);
        if let Some((h, vv)) = fov {
            v.horiz = h;
            v.vert = match vv {
                Some(vv) => vv,
                None => v.matching_vertical(h, width, height, pixel_aspect),
            };
        }
        if fov.is_none() && (v.horiz <= 5.0 || v.vert <= 5.0) {
            // pcond treats such views as unusable and falls back to 40°.
            return Ok(None);
        }
        v.validate()?;
        Ok(Some(v))
    }

    /// The vertical angle that gives square pixels for horizontal angle `h`.
    fn matching_vertical(&self, h: f64, width: usize, height: usize, aspect: f64) -> f64 {
        let ratio = height.max(1) as f64 * aspect / width.max(1) as f64;
        match self.projection {
            Projection::Perspective | Projection::Cylindrical => {
                let hh = if self.projection == Projection::Cylindrical {
                    h.to_radians() / 2.0
                } else {
                    (h.to_radians() / 2.0).tan()
                };
                2.0 * (hh * ratio).atan().to_degrees()
            }
            Projection::Hemispherical => {
                2.0 * ((h.to_radians() / 2.0).sin() * ratio).clamp(-1.0, 1.0).asin().to_degrees()
            }
            Projection::Planisphere => {
                4.0 * ((h.to_radians() / 4.0).tan() * ratio).atan().to_degrees()
            }
            Projection::Angular | Projection::Equirect => h * ratio,
        }
    }

    /// Check angles against what the projection can represent.
    pub fn validate(&self) -> Result<(), ViewError> {
        let name = self.projection.name();
        let check = |axis, value: f64, max: f64, inclusive: bool, range| {
            let ok = value.is_finite() && value > 0.0 && (value < max || inclusive && value <= max);
            if ok {
                Ok(())
            } else {
                Err(ViewError::BadAngle { axis, value, projection: name, range })
            }
        };
        match self.projection {
            Projection::Perspective => {
                check("horizontal", self.horiz, 180.0, false, "0 < angle < 180")?;
                check("vertical", self.vert, 180.0, false, "0 < angle < 180")?;
            }
            Projection::Cylindrical => {
                check("horizontal", self.horiz, 360.0, true, "0 < angle <= 360")?;
                check("vertical", self.vert, 180.0, false, "0 < angle < 180")?;
            }
            Projection::Angular | Projection::Planisphere => {
                check("horizontal", self.horiz, 360.0, true, "0 < angle <= 360")?;
                check("vertical", self.vert, 360.0, true, "0 < angle <= 360")?;
            }
            Projection::Hemispherical => {
                check("horizontal", self.horiz, 180.0, true, "0 < angle <= 180")?;
                check("vertical", self.vert, 180.0, true, "0 < angle <= 180")?;
            }
            Projection::Equirect => {
                check("horizontal", self.horiz, 360.0, true, "0 < angle <= 360")?;
                check("vertical", self.vert, 180.0, true, "0 < angle <= 180")?;
            }
        }
        let f = self.dir.normalize_or_zero();
        let right = f.cross(self.up);
        if f == DVec3::ZERO || right.length_squared() < 1e-12 {
            return Err(ViewError::Degenerate(self.dir.to_array(), self.up.to_array()));
        }
        Ok(())
    }

    /// Length of the view's horizontal image extent in RADIANCE's view-plane
    /// units (`sqrt(hn2)` in RADIANCE's `setview`): 2·tan(h/2) for a
    /// perspective view, the angle in radians for angular and cylindrical
    /// views, and so on. Divided by [`FOVEAL_DIAMETER`] it is the number of
    /// one-degree samples across the view at its centre (eq 1).
    pub fn plane_width(&self) -> f64 {
        Self::plane_extent(self.projection, self.horiz, true)
    }

    /// As [`View::plane_width`], vertically.
    pub fn plane_height(&self) -> f64 {
        Self::plane_extent(self.projection, self.vert, false)
    }

    fn plane_extent(p: Projection, deg: f64, horizontal: bool) -> f64 {
        let a = deg.to_radians();
        match p {
            Projection::Perspective => 2.0 * (a / 2.0).tan(),
            Projection::Cylindrical if horizontal => a,
            Projection::Cylindrical => 2.0 * (a / 2.0).tan(),
            Projection::Angular | Projection::Equirect => a,
            Projection::Hemispherical => 2.0 * (a / 2.0).sin(),
            Projection::Planisphere => 2.0 * (a / 4.0).tan(),
        }
    }

    /// Orthonormal frame (forward, right, up) of the view.
    pub fn frame(&self) -> (DVec3, DVec3, DVec3) {
        let f = self.dir.normalize_or(DVec3::Y);
        let r = f.cross(self.up).normalize_or(DVec3::X);
        let u = r.cross(f);
        (f, r, u)
    }

    /// The unit direction seen at picture coordinates (`x`, `y`) in [0, 1],
    /// `x` from the left edge and `y` from the BOTTOM edge (RADIANCE's
    /// convention), or `None` outside the projection's image (the corners
    /// of a fisheye).
    ///
    /// ```
    /// use vismatch_view::{View, ViewOptions};
    ///
    /// let fisheye = ViewOptions::parse("-vta -vh 180 -vv 180")?; // angular: equal angle per pixel
    /// let view = View::resolve(&fisheye, None, None, 64, 64, 1.0)?.expect("a view");
    /// let centre = view.direction(0.5, 0.5).expect("inside");
    /// let right = view.direction(1.0, 0.5).expect("inside");
    /// assert!((centre.dot(right).acos().to_degrees() - 90.0).abs() < 1e-9);
    /// // A 360° fisheye fills a circle: its corners look nowhere.
    /// let all = ViewOptions::parse("-vta -vh 360 -vv 360")?;
    /// let all = View::resolve(&all, None, None, 64, 64, 1.0)?.expect("a view");
    /// assert_eq!(all.direction(0.0, 0.0), None);
    /// # Ok::<(), vismatch_view::ViewError>(())
    /// ```
    pub fn direction(&self, x: f64, y: f64) -> Option<DVec3> {
        let (f, r, u) = self.frame();
        let sx = x - 0.5 + self.shift;
        let sy = y - 0.5 + self.lift;
        let (pw, ph) = (self.plane_width(), self.plane_height());
        let d = match self.projection {
            Projection::Perspective => f + r * (sx * pw) + u * (sy * ph),
            Projection::Cylindrical => {
                let az = sx * pw;
                f * az.cos() + r * az.sin() + u * (sy * ph)
            }
            Projection::Angular => {
                let (ax, ay) = (sx * pw, sy * ph);
                let t = (ax * ax + ay * ay).sqrt();
                if t > PI {
                    return None;
                }
                if t < 1e-12 {
                    f
                } else {
                    f * t.cos() + (r * ax + u * ay) * (t.sin() / t)
                }
            }
            Projection::Hemispherical => {
                let (ax, ay) = (sx * pw, sy * ph);
                let z2 = 1.0 - ax * ax - ay * ay;
                if z2 < 0.0 {
                    return None;
                }
                f * z2.sqrt() + r * ax + u * ay
            }
            Projection::Planisphere => {
                let (ax, ay) = (sx * pw, sy * ph);
                let d2 = ax * ax + ay * ay;
                let z = (1.0 - d2) / (1.0 + d2);
                f * z + (r * ax + u * ay) * (1.0 + z)
            }
            Projection::Equirect => {
                let lon = sx * pw;
                let lat = sy * ph;
                if lat.abs() > PI / 2.0 + 1e-12 {
                    return None;
                }
                (f * lon.cos() + r * lon.sin()) * lat.cos() + u * lat.sin()
            }
        };
        let d = d.normalize_or_zero();
        (d != DVec3::ZERO).then_some(d)
    }

    /// The RADIANCE view string for this view (for output headers).
    /// Equirectangular views have no RADIANCE type and return `None`.
    pub fn to_radiance(&self) -> Option<String> {
        let t = match self.projection {
            Projection::Perspective => 'v',
            Projection::Angular => 'a',
            Projection::Hemispherical => 'h',
            Projection::Cylindrical => 'c',
            Projection::Planisphere => 's',
            Projection::Equirect => return None,
        };
        Some(format!(
            "-vt{t} -vd {} {} {} -vu {} {} {} -vh {} -vv {} -vs {} -vl {}",
            self.dir.x,
            self.dir.y,
            self.dir.z,
            self.up.x,
            self.up.y,
            self.up.z,
            self.horiz,
            self.vert,
            self.shift,
            self.lift
        ))
    }
}

/// Solid angle of the spherical triangle (a, b, c) of unit vectors
/// (Van Oosterom & Strackee 1983), steradians.
pub fn triangle_solid_angle(a: DVec3, b: DVec3, c: DVec3) -> f64 {
    let num = a.dot(b.cross(c)).abs();
    let den = 1.0 + a.dot(b) + b.dot(c) + c.dot(a);
    2.0 * num.atan2(den)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn approx(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol
    }

    #[test]
    fn parses_rpict_view_line() {
        let o = ViewOptions::parse(
            "rpict -vtv -vp 2 1 1.5 -vd 0 1 0 -vu 0 0 1 -vh 60 -vv 45 -vo 0 -va 0 -vs 0 -vl 0",
        )
        .unwrap();
        assert_eq!(o.kind, Some('v'), "type");
        assert_eq!(o.horiz, Some(60.0), "horiz");
        assert_eq!(o.vert, Some(45.0), "vert");
        assert_eq!(o.dir, Some(DVec3::Y), "dir");
    }

    #[test]
    fn narrow_header_views_fall_back_but_an_explicit_fov_is_kept() {
        // pcond's 5° rule is for header views; an explicit `--fov 0.5` means half a degree.
        let o = ViewOptions::parse("-vtv -vh 0.5 -vv 0.375").unwrap();
        assert_eq!(View::resolve(&o, None, None, 4, 3, 1.0), Ok(None), "header: pcond's 40°");
        let v = View::resolve(&o, None, Some((0.5, Some(0.375))), 4, 3, 1.0).unwrap().unwrap();
        assert_eq!((v.horiz, v.vert), (0.5, 0.375), "explicit angles kept");
        let v = View::resolve(&ViewOptions::default(), None, Some((2.0, None)), 4, 3, 1.0)
            .unwrap()
            .unwrap();
        assert!(approx(v.vert, 1.5, 1e-3), "vertical from the shape: {}", v.vert);
    }

    #[test]
    fn later_options_override() {
        let mut o = ViewOptions::parse("-vta -vh 180 -vv 180").unwrap();
        o.merge("-vh 120").unwrap();
        assert_eq!(o.horiz, Some(120.0), "override");
        assert_eq!(o.kind, Some('a'), "kept");
    }

    #[test]
    fn bad_options_are_errors() {
        assert!(ViewOptions::parse("-vtx").is_err(), "bad type");
        assert!(ViewOptions::parse("-vh").is_err(), "missing value");
        assert!(ViewOptions::parse("-vd 1 2").is_err(), "short vector");
        assert!(ViewOptions::parse("-vh nan").is_err(), "nan");
    }

    #[test]
    fn pcond_default_view_is_40_degrees_on_long_side() {
        let v = default_view(400, 300, 1.0);
        assert_eq!(v.horiz, 40.0, "long side");
        let expect = 2.0 * ((20.0f64).to_radians().tan() * 0.75).atan().to_degrees();
        assert!(approx(v.vert, expect, 1e-12), "short side {}", v.vert);
        let v = default_view(300, 400, 1.0);
        assert_eq!(v.vert, 40.0, "portrait");
    }

    #[test]
    fn parallel_and_narrow_views_fall_back() {
        let o = ViewOptions::parse("-vtl -vh 10 -vv 10").unwrap();
        assert_eq!(View::resolve(&o, None, None, 10, 10, 1.0).unwrap(), None, "parallel");
        let o = ViewOptions::parse("-vtv -vh 4 -vv 30").unwrap();
        assert_eq!(View::resolve(&o, None, None, 10, 10, 1.0).unwrap(), None, "narrow");
        let o = ViewOptions::default();
        assert_eq!(View::resolve(&o, None, None, 10, 10, 1.0).unwrap(), None, "missing");
    }

    #[test]
    fn perspective_edges_are_half_angle_off_axis() {
        let o = ViewOptions::parse("-vtv -vh 90 -vv 60").unwrap();
        let v = View::resolve(&o, None, None, 100, 100, 1.0).unwrap().unwrap();
        let c = v.direction(0.5, 0.5).unwrap();
        assert!(approx(c.dot(DVec3::Y), 1.0, 1e-12), "centre looks forward");
        let e = v.direction(1.0, 0.5).unwrap();
        assert!(approx(e.dot(DVec3::Y).acos().to_degrees(), 45.0, 1e-9), "right edge 45°");
        assert!(e.x > 0.0, "right is +X for -vd 0 1 0 -vu 0 0 1");
        let t = v.direction(0.5, 1.0).unwrap();
        assert!(approx(t.dot(DVec3::Y).acos().to_degrees(), 30.0, 1e-9), "top edge 30°");
        assert!(t.z > 0.0, "top is up");
    }

    #[test]
    fn angular_fisheye_is_equal_angle_and_clips_corners() {
        let o = ViewOptions::parse("-vta -vh 180 -vv 180").unwrap();
        let v = View::resolve(&o, None, None, 100, 100, 1.0).unwrap().unwrap();
        for k in 0..=10 {
            let x = 0.5 + 0.05 * k as f64;
            let d = v.direction(x, 0.5).unwrap();
            let ang = d.dot(DVec3::Y).clamp(-1.0, 1.0).acos().to_degrees();
            assert!(approx(ang, 9.0 * k as f64, 1e-9), "angle at x={x}: {ang}");
        }
        // RADIANCE renders a 180° fisheye's corners (127° off axis); only past
        // 180° is there nothing, as in the corners of a 360° fisheye.
        let corner = v.direction(0.0, 0.0).unwrap();
        assert!(
            approx(corner.dot(DVec3::Y).acos().to_degrees(), 90.0 * 2f64.sqrt(), 1e-9),
            "corner"
        );
        let o = ViewOptions::parse("-vta -vh 360 -vv 360").unwrap();
        let v = View::resolve(&o, None, None, 100, 100, 1.0).unwrap().unwrap();
        assert_eq!(v.direction(0.0, 0.0), None, "corner outside");
    }

    #[test]
    fn hemispherical_is_sine_law() {
        let o = ViewOptions::parse("-vth -vh 180 -vv 180").unwrap();
        let v = View::resolve(&o, None, None, 100, 100, 1.0).unwrap().unwrap();
        let d = v.direction(0.75, 0.5).unwrap();
        let ang = d.dot(DVec3::Y).acos();
        assert!(approx(ang.sin(), 0.5, 1e-12), "radius = sin θ");
        assert_eq!(v.direction(0.0, 0.0), None, "corner outside");
    }

    #[test]
    fn planisphere_is_stereographic() {
        let o = ViewOptions::parse("-vts -vh 180 -vv 180").unwrap();
        let v = View::resolve(&o, None, None, 100, 100, 1.0).unwrap().unwrap();
        let d = v.direction(1.0, 0.5).unwrap();
        assert!(approx(d.dot(DVec3::Y).acos().to_degrees(), 90.0, 1e-9), "edge at 90°");
    }

    #[test]
    fn equirect_covers_the_sphere() {
        let v =
            View::resolve(&ViewOptions::default(), Some(Projection::Equirect), None, 360, 180, 1.0)
                .unwrap()
                .unwrap();
        assert_eq!((v.horiz, v.vert), (360.0, 180.0), "default panorama");
        let top = v.direction(0.3, 1.0).unwrap();
        assert!(approx(top.z, 1.0, 1e-12), "top row is the zenith");
        let left = v.direction(0.0, 0.5).unwrap();
        let right = v.direction(1.0, 0.5).unwrap();
        assert!((left - right).length() < 1e-9, "seam is continuous");
        assert!(approx(left.y, -1.0, 1e-12), "seam looks backwards");
        // Solid angle over the whole grid adds to 4π.
        let n = 90;
        let mut total = 0.0;
        for j in 0..n / 2 {
            for i in 0..n {
                let p = |a: usize, b: usize| {
                    v.direction(a as f64 / n as f64, b as f64 / (n / 2) as f64).unwrap()
                };
                let (a, b, c, d) = (p(i, j), p(i + 1, j), p(i + 1, j + 1), p(i, j + 1));
                total += triangle_solid_angle(a, b, c) + triangle_solid_angle(a, c, d);
            }
        }
        assert!(approx(total, 4.0 * PI, 1e-2), "sphere {total}");
    }

    #[test]
    fn fov_override_derives_vertical_for_square_pixels() {
        let v = View::resolve(&ViewOptions::default(), None, Some((90.0, None)), 200, 100, 1.0)
            .unwrap()
            .unwrap();
        let expect = 2.0 * (0.5f64).atan().to_degrees();
        assert!(approx(v.vert, expect, 1e-9), "vertical {}", v.vert);
        let v = View::resolve(
            &ViewOptions::default(),
            Some(Projection::Angular),
            Some((180.0, None)),
            200,
            100,
            1.0,
        )
        .unwrap()
        .unwrap();
        assert_eq!(v.vert, 90.0, "angular proportional");
    }

    #[test]
    fn impossible_angles_are_rejected() {
        let o = ViewOptions::parse("-vtv -vh 180 -vv 40").unwrap();
        let e = View::resolve(&o, None, None, 10, 10, 1.0).unwrap_err();
        assert!(e.to_string().contains("expected 0 < angle < 180"), "{e}");
        let o = ViewOptions::parse("-vtv -vd 0 0 1 -vu 0 0 1").unwrap();
        assert!(View::resolve(&o, None, None, 10, 10, 1.0).is_err(), "degenerate");
    }
}
