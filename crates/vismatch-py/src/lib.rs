//! vismatch for Python: the operator and each vision model on numpy arrays (PyO3, numpy).
//!
//! The Python package (`python/vismatch/__init__.py`) wraps this module (`vismatch._vismatch`)
//! and holds the documentation; here every function checks its arrays, releases the GIL for the
//! work, and raises ValueError (bad arguments, with the command line's messages) or OSError
//! (files).

use ndarray::{Array1, Array2, Array3, ArrayView3};
use numpy::{
    IntoPyArray, PyArray1, PyArray2, PyArray3, PyReadonlyArray1, PyReadonlyArray2,
    PyReadonlyArrayDyn,
};
use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;
use vismatch_io::{HdrPicture, PictureFormat, PictureInfo, Primaries};
use vismatch_pipeline::{Compat, Config, Contrast, Effect, Projection, RunOptions, Target};

use vismatch_core::error_chain as chain;

fn value_error(m: impl Into<String>) -> PyErr {
    PyValueError::new_err(m.into())
}

/// A picture as read: its pixels (rows × columns × 3, float32, raw values as stored) and the
/// header facts the operator uses.
#[pyclass(module = "vismatch")]
pub struct Picture {
    pixels: Array3<f32>,
    info: PictureInfo,
}

#[pymethods]
impl Picture {
    /// The pixels, a copy (rows × columns × 3, float32).
    #[getter]
    fn pixels<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray3<f32>> {
        self.pixels.clone().into_pyarray(py)
    }
    /// The `VIEW=` line, if any.
    #[getter]
    fn view(&self) -> Option<String> {
        self.info.view.clone()
    }
    /// The exposure the file records (1 when none).
    #[getter]
    fn exposure(&self) -> f64 {
        self.info.exposure
    }
    /// The primaries (red, green, blue, white chromaticities) when the file names them.
    #[getter]
    fn primaries(&self) -> Option<[[f64; 2]; 4]> {
        self.info.primaries.map(|p| [p.red, p.green, p.blue, p.white])
    }
    /// The format's name.
    #[getter]
    fn format(&self) -> &'static str {
        self.info.format.name()
    }
    /// Rows, columns.
    #[getter]
    fn shape(&self) -> (usize, usize) {
        (self.pixels.dim().0, self.pixels.dim().1)
    }
    fn __repr__(&self) -> String {
        let (h, w, _) = self.pixels.dim();
        format!("<vismatch.Picture {w}x{h} {}>", self.info.format.name())
    }
}

/// Reads a RADIANCE, OpenEXR or PFM picture; `layer` names the layer of a layered OpenEXR
/// file (the CLI's `--layer`).
#[pyfunction]
#[pyo3(signature = (path, layer = None))]
fn read(py: Python<'_>, path: std::path::PathBuf, layer: Option<String>) -> PyResult<Picture> {
    let opts = vismatch_io::ReadOptions { layer, ..vismatch_io::ReadOptions::default() };
    let pic = py
        .detach(|| {
            let file = std::fs::File::open(&path)?;
            vismatch_io::read_picture_from(std::io::BufReader::with_capacity(1 << 20, file), &opts)
        })
        .map_err(|e| PyOSError::new_err(format!("{}: {}", path.display(), chain(&e))))?;
    Ok(Picture { pixels: pic.pixels, info: pic.info })
}

/// An H×W×3 float32 array's view, checked.
fn rgb_view<'a>(a: &'a PyReadonlyArrayDyn<'_, f32>) -> PyResult<ArrayView3<'a, f32>> {
    let v = a.as_array();
    if v.ndim() != 3 || v.shape()[2] != 3 {
        return Err(value_error(format!("expected an H×W×3 array, got shape {:?}", v.shape())));
    }
    v.into_dimensionality::<ndarray::Ix3>().map_err(|e| value_error(e.to_string()))
}

/// A float32 array from any object numpy can read, with a clear error for other dtypes.
fn float32<'py>(obj: &Bound<'py, PyAny>) -> PyResult<PyReadonlyArrayDyn<'py, f32>> {
    obj.extract::<PyReadonlyArrayDyn<'py, f32>>().map_err(|_| {
        let dtype =
            obj.getattr("dtype").map(|d| d.to_string()).unwrap_or_else(|_| "not an array".into());
        value_error(format!("expected a float32 array (numpy.float32), got {dtype}"))
    })
}

/// Writes `array` (H×W×3 float32: display values for .png/.jpg/.tif, any values for
/// .hdr/.exr/.pfm) in the format its extension names.
#[pyfunction]
#[pyo3(signature = (path, array, depth=None))]
fn write(
    py: Python<'_>,
    path: std::path::PathBuf,
    array: &Bound<'_, PyAny>,
    depth: Option<u8>,
) -> PyResult<()> {
    let a = float32(array)?;
    let view = rgb_view(&a)?;
    let format = vismatch_io::OutputFormat::from_path(&path).ok_or_else(|| {
        value_error(format!(
            "{}: unknown output format (expected .png .jpg .jpeg .tif .tiff .hdr .pic .exr .pfm)",
            path.display()
        ))
    })?;
    let opts = vismatch_io::WriteOptions { depth, ..vismatch_io::WriteOptions::default() };
    py.detach(|| vismatch_io::write_picture(&path, view, format, &opts))
        .map_err(|e| PyOSError::new_err(format!("{}: {}", path.display(), chain(&e))))
}

fn effect(name: &str, what: &str) -> PyResult<Effect> {
    match name {
        "auto" => Ok(Effect::Auto),
        "on" => Ok(Effect::On),
        "off" => Ok(Effect::Off),
        _ => Err(value_error(format!("{what} must be 'auto', 'on' or 'off', not {name:?}"))),
    }
}

/// The operator: maps a picture (a `Picture` or an H×W×3 float32 array of raw RADIANCE values)
/// and returns the output and the report as JSON text.
#[pyfunction]
#[pyo3(signature = (
    picture, *, luminance_scale=None, fov=None, projection=None, view=None, contrast="human",
    veil="auto", acuity="auto", color="auto", display_max=100.0, display_range=100.0,
    compat="paper", output="srgb8", strict=false
))]
#[allow(clippy::too_many_arguments, reason = "the Python keyword arguments")]
fn tonemap<'py>(
    py: Python<'py>,
    picture: &Bound<'py, PyAny>,
    luminance_scale: Option<f64>,
    fov: Option<(f64, Option<f64>)>,
    projection: Option<String>,
    view: Option<String>,
    contrast: &str,
    veil: &str,
    acuity: &str,
    color: &str,
    display_max: f64,
    display_range: f64,
    compat: &str,
    output: &str,
    strict: bool,
) -> PyResult<(Bound<'py, PyAny>, String)> {
    let (pixels, info) = match picture.cast::<Picture>() {
        Ok(p) => {
            let p = p.borrow();
            (p.pixels.clone(), p.info.clone())
        }
        Err(_) => {
            let a = float32(picture)?;
            // The pipeline maps its own buffer in place: one copy of the caller's array.
            (rgb_view(&a)?.to_owned(), PictureInfo::new(PictureFormat::RadianceRgbe))
        }
    };
    let config = Config {
        compat: match compat {
            "paper" => Compat::Paper,
            "pcond" => Compat::Pcond,
            _ => {
                return Err(value_error(format!(
                    "compat must be 'paper' or 'pcond', not {compat:?}"
                )))
            }
        },
        contrast: match contrast {
            "human" => Contrast::Human,
            "linear" => Contrast::Linear,
            "none" => Contrast::None,
            _ => {
                return Err(value_error(format!(
                    "contrast must be 'human', 'linear' or 'none', not {contrast:?}"
                )))
            }
        },
        veil: effect(veil, "veil")?,
        acuity: effect(acuity, "acuity")?,
        color: effect(color, "color")?,
        display_max,
        display_range,
        luminance_scale,
        fov,
        projection: match projection.as_deref() {
            None => None,
            Some(p) => Some(
                Projection::from_name(p)
                    .ok_or_else(|| value_error(format!("'{p}' is not a projection")))?,
            ),
        },
        view,
        ..Config::default()
    };
    config.validate().map_err(|e| value_error(e.to_string()))?;
    if let Some(v) = &config.view {
        vismatch_pipeline::ViewOptions::parse(v).map_err(|e| value_error(format!("view: {e}")))?;
    }
    let (target, srgb8) = match output {
        "srgb8" => (Target::Srgb, true),
        "linear" => (Target::Srgb, false),
        "native" => (Target::Native, false),
        _ => {
            return Err(value_error(format!(
                "output must be 'srgb8', 'linear' or 'native', not {output:?}"
            )))
        }
    };
    let pic = HdrPicture { pixels, info };
    let rendered = py
        .detach(|| vismatch_pipeline::run(pic, &config, target, RunOptions { strict }))
        .map_err(|e| value_error(chain(&e)))?;
    let json = serde_json::to_string(&rendered.report).map_err(|e| value_error(e.to_string()))?;
    let out: Bound<'py, PyAny> = if srgb8 {
        let (h, w, _) = rendered.pixels.dim();
        let flat = rendered.pixels.as_standard_layout();
        let codes = vismatch_io::srgb8_codes(flat.as_slice().unwrap_or(&[]));
        Array3::from_shape_vec((h, w, 3), codes)
            .map_err(|e| value_error(e.to_string()))?
            .into_pyarray(py)
            .into_any()
    } else {
        rendered.pixels.into_pyarray(py).into_any()
    };
    Ok((out, json))
}

/// Applies `f` to every element of a float64 array of any shape, without the GIL.
fn elementwise<'py>(
    py: Python<'py>,
    a: PyReadonlyArrayDyn<'py, f64>,
    f: impl Fn(f64) -> f64 + Send + Sync,
) -> Bound<'py, PyAny> {
    let v = a.as_array();
    let out = py.detach(|| v.mapv(&f));
    out.into_pyarray(py).into_any()
}

/// ΔLt(La), cd/m²: Table 1 (`model="paper"`, Ferwerda et al. 1996) or pcond's (`"pcond"`).
#[pyfunction]
#[pyo3(signature = (la, model="paper"))]
fn threshold<'py>(
    py: Python<'py>,
    la: PyReadonlyArrayDyn<'py, f64>,
    model: &str,
) -> PyResult<Bound<'py, PyAny>> {
    use vismatch_tvi::ThresholdModel;
    match model {
        "paper" => Ok(elementwise(py, la, vismatch_tvi::threshold)),
        "pcond" => Ok(elementwise(py, la, |l| vismatch_tvi::PcondThreshold.threshold(l))),
        _ => Err(value_error(format!("model must be 'paper' or 'pcond', not {model:?}"))),
    }
}

/// Acuity at adaptation luminance `la`, cycles per degree (eq 15, with its floor).
#[pyfunction]
fn acuity<'py>(py: Python<'py>, la: PyReadonlyArrayDyn<'py, f64>) -> Bound<'py, PyAny> {
    elementwise(py, la, |l| vismatch_acuity::acuity(l).get())
}

/// The share of colour kept at luminance `l` (the mesopic ramp of §5.2; the paper's 0.0056-5.6
/// cd/m², or pcond's with `compat="pcond"`).
#[pyfunction]
#[pyo3(signature = (l, compat="paper"))]
fn mesopic_fraction<'py>(
    py: Python<'py>,
    l: PyReadonlyArrayDyn<'py, f64>,
    compat: &str,
) -> PyResult<Bound<'py, PyAny>> {
    let m = match compat {
        "paper" => vismatch_color::Mesopic::paper(),
        "pcond" => vismatch_color::Mesopic::pcond(),
        _ => return Err(value_error(format!("compat must be 'paper' or 'pcond', not {compat:?}"))),
    };
    Ok(elementwise(py, l, move |x| vismatch_color::color_fraction(x, m.bottom, m.top)))
}

/// Scotopic luminance (eq 13) of CIE XYZ values, an N×3 float64 array.
#[pyfunction]
fn scotopic<'py>(
    py: Python<'py>,
    xyz: PyReadonlyArray2<'py, f64>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let v = xyz.as_array();
    if v.ncols() != 3 {
        return Err(value_error(format!("expected N×3 XYZ values, got shape {:?}", v.shape())));
    }
    let out: Array1<f64> = py.detach(|| {
        v.outer_iter().map(|r| vismatch_color::scotopic_from_xyz([r[0], r[1], r[2]])).collect()
    });
    Ok(out.into_pyarray(py))
}

/// The veiling luminance at each of N samples (eq 9): `directions` N×3 unit vectors,
/// `luminances` N×3 colours (or N); `weight` "exact" (cos θ/θ²) or "paper" (eq 10);
/// `opening` 0 for every pair, or 0 < R < 1 for the grouped sum. Returns N×3.
#[pyfunction]
#[pyo3(signature = (directions, luminances, weight="exact", opening=0.25, fraction=0.087))]
fn veil<'py>(
    py: Python<'py>,
    directions: PyReadonlyArray2<'py, f64>,
    luminances: &Bound<'py, PyAny>,
    weight: &str,
    opening: f64,
    fraction: f64,
) -> PyResult<Bound<'py, PyArray2<f32>>> {
    let d = directions.as_array();
    if d.ncols() != 3 {
        return Err(value_error(format!("expected N×3 directions, got shape {:?}", d.shape())));
    }
    let colours: Vec<[f32; 3]> = if let Ok(l) = luminances.extract::<PyReadonlyArray1<'py, f64>>() {
        l.as_array().iter().map(|&v| [vismatch_core::cast::to_f32(v); 3]).collect()
    } else {
        let l = luminances
            .extract::<PyReadonlyArray2<'py, f64>>()
            .map_err(|_| value_error("luminances must be a float64 array of N or N×3 values"))?;
        let l = l.as_array();
        if l.ncols() != 3 {
            return Err(value_error(format!("expected N×3 luminances, got shape {:?}", l.shape())));
        }
        l.outer_iter().map(|r| [0, 1, 2].map(|k| vismatch_core::cast::to_f32(r[k]))).collect()
    };
    if colours.len() != d.nrows() {
        return Err(value_error(format!(
            "{} directions against {} luminances",
            d.nrows(),
            colours.len()
        )));
    }
    let dirs: Vec<Option<glam::DVec3>> = d
        .outer_iter()
        .map(|r| {
            let v = glam::DVec3::new(r[0], r[1], r[2]);
            (v.is_finite() && v.length() > 0.0).then(|| v.normalize())
        })
        .collect();
    let params = vismatch_glare::VeilParams {
        weight: match weight {
            "exact" => vismatch_glare::VeilWeight::Exact,
            "paper" => vismatch_glare::VeilWeight::Paper,
            _ => {
                return Err(value_error(format!(
                    "weight must be 'exact' or 'paper', not {weight:?}"
                )))
            }
        },
        veil_fraction: fraction,
        direct_fraction: 1.0 - fraction,
    };
    let sum = if opening > 0.0 {
        vismatch_glare::VeilSum::Tree { opening }
    } else {
        vismatch_glare::VeilSum::Direct
    };
    let out = py
        .detach(|| vismatch_glare::veil_with(&dirs, &colours, &params, sum))
        .map_err(|e| value_error(chain(&e)))?;
    let n = out.len();
    let flat: Vec<f32> = out.into_iter().flatten().collect();
    let arr = Array2::from_shape_vec((n, 3), flat).map_err(|e| value_error(e.to_string()))?;
    Ok(arr.into_pyarray(py))
}

/// The foveal image (eq 1) of an H×W×3 float32 picture: each sample's luminance (cd/m², at
/// `luminance_scale` per raw unit) on the grid of 1° samples of the view `fov` (degrees, H or
/// (H, V)) in `projection`. Returns the grid (rows × columns).
#[pyfunction]
#[pyo3(signature = (picture, fov, projection="perspective", luminance_scale=179.0, spacing=1.0))]
fn foveal_image<'py>(
    py: Python<'py>,
    picture: &Bound<'py, PyAny>,
    fov: (f64, Option<f64>),
    projection: &str,
    luminance_scale: f64,
    spacing: f64,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let a = float32(picture)?;
    let v = rgb_view(&a)?;
    let (h, w, _) = v.dim();
    let proj = Projection::from_name(projection)
        .ok_or_else(|| value_error(format!("'{projection}' is not a projection")))?;
    let view = vismatch_pipeline::View::resolve(
        &vismatch_pipeline::ViewOptions::default(),
        Some(proj),
        Some(fov),
        w,
        h,
        1.0,
    )
    .map_err(|e| value_error(e.to_string()))?
    .ok_or_else(|| value_error("no view"))?;
    let size = vismatch_view::fovea::foveal_size_at(
        &view,
        w,
        h,
        vismatch_view::fovea::FoveaRule::Paper,
        spacing,
    );
    let coef = vismatch_pipeline::display::luminance_weights(Primaries::RADIANCE)
        .unwrap_or([0.265, 0.670, 0.065])
        .map(|c| c * luminance_scale);
    let f = py.detach(|| vismatch_view::fovea::FovealImage::new(v, &view, size, coef));
    let grid = Array2::from_shape_vec((f.height, f.width), f.luminance)
        .map_err(|e| value_error(e.to_string()))?;
    Ok(grid.into_pyarray(py))
}

/// Histogram adjustment (§4) of adaptation luminances `la` (cd/m²) for a display: the tone
/// curve as (world, display) luminances at the histogram's bin centres, and the operator used.
#[pyfunction]
#[pyo3(signature = (la, contrast="human", display_max=100.0, display_range=100.0, bins=100))]
fn adjust<'py>(
    py: Python<'py>,
    la: PyReadonlyArray1<'py, f64>,
    contrast: &str,
    display_max: f64,
    display_range: f64,
    bins: usize,
) -> PyResult<(Bound<'py, PyArray2<f64>>, String)> {
    let contrast = match contrast {
        "human" => Contrast::Human,
        "linear" => Contrast::Linear,
        "none" => Contrast::None,
        _ => {
            return Err(value_error(format!(
                "contrast must be 'human', 'linear' or 'none', not {contrast:?}"
            )))
        }
    };
    let config = Config { contrast, display_max, display_range, bins, ..Config::default() };
    config.validate().map_err(|e| value_error(e.to_string()))?;
    let samples = la.as_array().to_vec();
    let (table, kind) = py
        .detach(|| -> Result<_, String> {
            let rules = vismatch_pipeline::Rules::new(&config).map_err(|e| e.to_string())?;
            let hist = vismatch_histogram::LogHistogram::from_samples(&samples, &rules.histogram)
                .map_err(|e| chain(&e))?;
            let display = vismatch_histogram::DisplayRange::new(display_max, display_range)
                .map_err(|e| chain(&e))?;
            let choice =
                vismatch_pipeline::mapping::choose(&hist, &config, &rules, &display, 179.0, None)
                    .map_err(|e| chain(&e))?;
            Ok((choice.mapping.table(&hist), choice.mapping.kind().name()))
        })
        .map_err(value_error)?;
    let n = table.len();
    let arr = Array2::from_shape_vec((n, 2), table.into_iter().flatten().collect())
        .map_err(|e| value_error(e.to_string()))?;
    Ok((arr.into_pyarray(py), kind.to_string()))
}

#[pymodule]
fn _vismatch(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Picture>()?;
    for f in [
        wrap_pyfunction!(read, m)?,
        wrap_pyfunction!(write, m)?,
        wrap_pyfunction!(tonemap, m)?,
        wrap_pyfunction!(threshold, m)?,
        wrap_pyfunction!(acuity, m)?,
        wrap_pyfunction!(mesopic_fraction, m)?,
        wrap_pyfunction!(scotopic, m)?,
        wrap_pyfunction!(veil, m)?,
        wrap_pyfunction!(foveal_image, m)?,
        wrap_pyfunction!(adjust, m)?,
    ] {
        m.add_function(f)?;
    }
    Ok(())
}
