"""The Python package against the command line and the Rust crates' own reference values."""

import glob
import math
import os
import pathlib
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import vismatch

REPO = pathlib.Path(__file__).resolve().parents[3]
CAPTURE = REPO / "tests" / "data" / "valid" / "sunny-office.hdr"


def cli():
    """The vismatch binary the Rust tests built (VISMATCH_BIN overrides)."""
    env = os.environ.get("VISMATCH_BIN")
    if env:
        return env
    for profile in ("release", "debug"):
        exe = REPO / "target" / profile / "vismatch"
        if exe.exists():
            return str(exe)
    pytest.fail("no vismatch binary: run cargo build first (or set VISMATCH_BIN)")


def scenes():
    """The capture and every rendered scene in the cache (.ci/run renders them first)."""
    cache = os.environ.get("VISMATCH_SCENE_CACHE", os.path.expanduser("~/.cache/vismatch-scenes"))
    return [CAPTURE] + sorted(pathlib.Path(p) for p in glob.glob(os.path.join(cache, "*.hdr")))


def png_pixels(path):
    from PIL import Image

    return np.asarray(Image.open(path).convert("RGB"))


@pytest.mark.parametrize("scene", scenes(), ids=lambda p: p.stem)
def test_tonemap_gives_the_command_lines_bytes(scene, tmp_path):
    out_png = tmp_path / "out.png"
    subprocess.run([cli(), str(scene), "-o", str(out_png)], check=True)
    pixels, report = vismatch.tonemap(vismatch.read(scene))
    assert pixels.dtype == np.uint8 and pixels.shape == png_pixels(out_png).shape
    assert np.array_equal(pixels, png_pixels(out_png)), "the same 8-bit pixels as the CLI"
    cli_report = tmp_path / "r.json"
    subprocess.run([cli(), str(scene), "-o", str(out_png), "--json", str(cli_report)], check=True)
    import json

    want = json.loads(cli_report.read_text())
    for key in ("contrast", "effects", "mapping", "fovea", "display"):
        assert report[key] == want[key], key


def test_arrays_work_like_pictures_and_outputs_have_their_forms():
    rng = np.random.default_rng(1)
    rgb = (10.0 ** rng.uniform(-1, 3, size=(48, 64, 3)) / 179.0).astype(np.float32)
    out, report = vismatch.tonemap(rgb, fov=60)
    assert out.shape == (48, 64, 3) and out.dtype == np.uint8
    assert report["input"]["fov_deg"][0] == pytest.approx(60.0)
    lin, _ = vismatch.tonemap(rgb, fov=60, output="linear")
    assert lin.dtype == np.float32 and float(lin.max()) <= 1.0
    # Any strides: a transposed view gives the transposed picture's result.
    t = np.transpose(rgb, (1, 0, 2))
    a, _ = vismatch.tonemap(t, fov=60)
    b, _ = vismatch.tonemap(np.ascontiguousarray(t), fov=60)
    assert np.array_equal(a, b)


def test_the_vision_models_match_the_crates_reference_values():
    # Table 1 (vismatch-tvi's doc test): at 0.01 cd/m² the rods' branch.
    la = np.array([0.01, 100.0])
    th = vismatch.threshold(la)
    assert math.isclose(math.log10(th[0]), 0.79**2.18 - 2.86, abs_tol=1e-12)
    assert vismatch.threshold(np.array([0.0]))[0] == 10**-2.86
    assert vismatch.threshold(la, model="pcond").shape == (2,)
    # Eq 15 at 100 cd/m² (vismatch-acuity's doc test).
    assert math.isclose(vismatch.acuity(np.array([100.0]))[0], 17.25 * math.atan(3.15) + 25.72, rel_tol=1e-9)
    # The mesopic ramp: none below 0.0056 cd/m², all above 5.6.
    assert list(vismatch.mesopic_fraction(np.array([0.001, 5.6, 100.0]))) == [0.0, 1.0, 1.0]
    assert vismatch.scotopic(np.array([[0.0, 0.0, 0.0]]))[0] == 0.0
    # The veil of a uniform field is eq 9's 0.087 of it, with either weight and sum.
    yaw = np.radians(np.linspace(-40, 40, 17))
    d = np.array([[math.sin(a) * math.cos(b), math.sin(b), math.cos(a) * math.cos(b)] for a in yaw for b in yaw])
    for weight in ("exact", "paper"):
        for opening in (0.0, 0.25):
            v = vismatch.veil(d, np.full(len(d), 50.0), weight=weight, opening=opening)
            assert np.allclose(v, 0.087 * 50.0, rtol=2e-3), (weight, opening)
    # A constant picture's foveal image is that constant.
    f = vismatch.foveal_image(np.full((40, 60, 3), 1.0, np.float32), (60.0, None))
    assert np.allclose(f, 179.0, rtol=1e-6) and f.ndim == 2
    # The histogram adjustment of a log ramp: monotonic, within the display.
    table, kind = vismatch.adjust(10.0 ** np.linspace(-1, 4, 5000))
    assert kind == "histogram"
    assert np.all(np.diff(table[:, 1]) >= 0) and table[:, 1].min() >= 1.0 - 1e-9 and table[:, 1].max() <= 100.0 + 1e-9


def test_bad_inputs_raise_clear_exceptions(tmp_path):
    with pytest.raises(ValueError, match="H×W×3"):
        vismatch.tonemap(np.zeros((4, 4, 4), np.float32))
    with pytest.raises(ValueError, match="float32"):
        vismatch.tonemap(np.zeros((4, 4, 3)))
    nan = np.full((8, 8, 3), 0.5, np.float32)
    nan[2, 2, 1] = np.nan
    with pytest.raises(ValueError, match="non-finite"):
        vismatch.tonemap(nan, strict=True)
    out, report = vismatch.tonemap(nan)
    assert report["luminance"]["nonfinite_pixels"] == 1 and np.isfinite(out).all()
    with pytest.raises(ValueError, match="display range"):
        vismatch.tonemap(nan, display_range=0.5)
    with pytest.raises(ValueError, match="contrast"):
        vismatch.tonemap(nan, contrast="loud")
    with pytest.raises(OSError, match="no-such.hdr"):
        vismatch.read(tmp_path / "no-such.hdr")
    bad = tmp_path / "bad.hdr"
    bad.write_bytes(b"not a picture")
    with pytest.raises(OSError, match="bad.hdr"):
        vismatch.read(bad)
    with pytest.raises(ValueError, match="unknown output format"):
        vismatch.write(tmp_path / "x.gif", np.zeros((2, 2, 3), np.float32))


def test_write_round_trips(tmp_path):
    rgb = (np.arange(2 * 3 * 3, dtype=np.float32).reshape(2, 3, 3) + 1) / 10
    vismatch.write(tmp_path / "x.pfm", rgb)
    assert np.array_equal(vismatch.read(tmp_path / "x.pfm").pixels, rgb)
    with pytest.raises(OSError, match="has no layers"):
        vismatch.read(tmp_path / "x.pfm", layer="beauty")
    out, _ = vismatch.tonemap(vismatch.read(CAPTURE))
    vismatch.write(tmp_path / "o.png", out)
    assert np.array_equal(png_pixels(tmp_path / "o.png"), out), "uint8 written with the same codes"


def test_the_gil_is_released_while_it_works():
    # Work of about a second: the veil of 12 000 samples, every pair summed.
    rng = np.random.default_rng(2)
    d = rng.normal(size=(12_000, 3))
    d[:, 2] = np.abs(d[:, 2]) + 2.0
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    lum = 10.0 ** rng.uniform(-1, 4, size=12_000)
    done = threading.Event()
    result = {}

    def work():
        t = time.perf_counter()
        result["veil"] = vismatch.veil(d, lum, opening=0.0)
        result["seconds"] = time.perf_counter() - t
        done.set()

    thread = threading.Thread(target=work)
    thread.start()
    ticks = 0
    while not done.is_set():
        ticks += 1  # Python work in this thread while the other computes
        time.sleep(0)
    thread.join()
    assert result["veil"].shape == (12_000, 3)
    # With the GIL held this loop could not run while the veil is summed; released, it runs
    # thousands of times a second.
    rate = ticks / max(result["seconds"], 1e-9)
    assert ticks > 100 and rate > 1000, (ticks, result["seconds"])


def test_the_example_runs(tmp_path):
    pytest.importorskip("matplotlib")
    out = tmp_path / "example.png"
    subprocess.run([sys.executable, str(REPO / "examples" / "python" / "map_scene.py"), str(CAPTURE), str(out)], check=True)
    assert out.stat().st_size > 10_000
