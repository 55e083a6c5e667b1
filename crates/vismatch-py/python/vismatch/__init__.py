"""vismatch: visibility-matching tone reproduction (Ward Larson, Rushmeier & Piatko 1997) and
its vision models, on numpy arrays.

    import vismatch
    pic = vismatch.read("office.hdr")
    out, report = vismatch.tonemap(pic)          # uint8 H×W×3, the CLI's PNG pixels
    vismatch.write("office.png", out / 255.0)    # or keep the array

Every function takes numpy arrays, releases the GIL while it works, and raises ValueError for
bad arguments (the command line's messages) and OSError for files.
"""

import json as _json

import numpy as _np

from . import _vismatch
from ._vismatch import Picture, acuity, adjust, foveal_image, mesopic_fraction, read, scotopic, threshold, veil

__all__ = [
    "Picture",
    "read",
    "write",
    "tonemap",
    "threshold",
    "acuity",
    "mesopic_fraction",
    "scotopic",
    "veil",
    "foveal_image",
    "adjust",
]


def _rgb(array):
    """An H×W×3 float32 array (numpy's own conversion for other float dtypes is refused: the
    operator works on float32 pixels, and a silent cast could lose a picture's range)."""
    a = _np.asarray(array)
    if a.dtype != _np.float32:
        raise ValueError(f"expected a float32 array (numpy.float32), got {a.dtype}")
    return a


def tonemap(
    picture,
    *,
    luminance_scale=None,
    fov=None,
    projection=None,
    view=None,
    contrast="human",
    veil="auto",
    acuity="auto",
    color="auto",
    display_max=100.0,
    display_range=100.0,
    compat="paper",
    output="srgb8",
    strict=False,
):
    """Map a picture to a display so that what a person could see in the scene is what they can
    see on the screen.

    ``picture`` is a :class:`Picture` from :func:`read` (its view, exposure and primaries are
    used, so ``tonemap(read(p))`` gives the pixels of ``vismatch p -o out.png``) or an H×W×3
    float32 array of raw RADIANCE values (cd/m² = 179 × luminance unless ``luminance_scale``).
    ``fov`` is degrees, H or (H, V). ``output`` is ``"srgb8"`` (uint8 sRGB codes, as the CLI's
    PNG), ``"linear"`` (float32 display values, linear sRGB, 1 = display white) or ``"native"``
    (float32 in the picture's primaries, as the CLI's .hdr/.exr). Returns ``(pixels, report)``,
    the report the dict the CLI writes with ``--json``.
    """
    if not isinstance(picture, Picture):
        picture = _rgb(picture)
    if fov is not None and not isinstance(fov, tuple):
        fov = (float(fov), None)
    pixels, report = _vismatch.tonemap(
        picture,
        luminance_scale=luminance_scale,
        fov=fov,
        projection=projection,
        view=view,
        contrast=contrast,
        veil=veil,
        acuity=acuity,
        color=color,
        display_max=display_max,
        display_range=display_range,
        compat=compat,
        output=output,
        strict=strict,
    )
    return pixels, _json.loads(report)


def write(path, array, depth=None):
    """Write an H×W×3 array in the format the extension names: display values (0 to 1, linear)
    for .png/.jpg/.tif, any values for .hdr/.exr/.pfm. uint8 arrays (``tonemap``'s ``"srgb8"``)
    are decoded from sRGB first, so they are written with the same codes."""
    a = _np.asarray(array)
    if a.dtype == _np.uint8:
        v = a.astype(_np.float64) / 255.0
        a = _np.where(v <= 0.04045, v / 12.92, ((v + 0.055) / 1.055) ** 2.4).astype(_np.float32)
    _vismatch.write(str(path), _rgb(a), depth)
