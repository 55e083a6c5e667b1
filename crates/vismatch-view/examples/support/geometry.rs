//! What the vision-model examples need of a picture's geometry, written once: its view and its
//! foveal image (paper §4.1, eq 1), with vismatch-view alone. Included after the picture
//! helpers (`crates/vismatch-io/examples/support/picture.rs`) with
//! `#[path = "../../vismatch-view/examples/support/geometry.rs"] mod geometry;`.

#![allow(dead_code, reason = "each example uses a part of this file")]

use vismatch_io::HdrPicture;
use vismatch_view::fovea::{foveal_size, FoveaRule, FovealImage};
use vismatch_view::view::{default_view, ViewSource};
use vismatch_view::{View, ViewOptions};

/// The picture's view: its `VIEW=` header resolved as RADIANCE reads it, or `pcond`'s
/// fallback (a 40° perspective view across the longer side) when it has none, a parallel one,
/// or one RADIANCE could not parse.
pub(crate) fn view_of(picture: &HdrPicture) -> (View, ViewSource) {
    let info = &picture.info;
    let (w, h) = (picture.width(), picture.height());
    let aspect = if info.pixel_aspect.is_finite() && info.pixel_aspect > 0.0 {
        info.pixel_aspect
    } else {
        1.0
    };
    let opts = info.view.as_deref().and_then(|v| ViewOptions::parse(v).ok()).unwrap_or_default();
    match View::resolve(&opts, None, None, w, h, aspect) {
        Ok(Some(view)) => (view, ViewSource::Given),
        // Angles the projection cannot show are no view either, as for pcond.
        Ok(None) | Err(_) => (default_view(w, h, aspect), ViewSource::Default40),
    }
}

/// The foveal image of the paper's rule: about one sample per degree (eq 1), each the
/// area-weighted mean of its pixels, with its luminance (`coef` in cd/m² per raw unit) and
/// view direction.
pub(crate) fn fovea_of(picture: &HdrPicture, view: &View, coef: [f64; 3]) -> FovealImage {
    let size = foveal_size(view, picture.width(), picture.height(), FoveaRule::Paper);
    FovealImage::new(picture.pixels.view(), view, size, coef)
}

/// One line describing a view: projection, angles and where it comes from.
pub(crate) fn describe(view: &View, source: ViewSource) -> String {
    let from = match source {
        ViewSource::Given => "from the VIEW= header",
        ViewSource::Default40 => "no usable VIEW=: pcond's 40° rule",
    };
    format!("{} {:.1}° × {:.1}° ({from})", view.projection.name(), view.horiz, view.vert)
}
