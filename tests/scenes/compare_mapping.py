#!/usr/bin/env python3
"""Compare vismatch's tone mapping with pcond's on rendered scenes.

    tests/scenes/compare_mapping.py [options] [PICTURE.hdr ...]

With no pictures, runs tests/scenes/render.sh and uses the pictures it prints.
For each picture and each --pair "PCOND_OPTS::VISMATCH_OPTS" it runs

    pcond -x MAP_A PCOND_OPTS PICTURE > /dev/null
    $VISMATCH_BIN PICTURE -o TMP.png VISMATCH_OPTS --map MAP_B

and compares the two mappings.  Both files hold one "world_cd_m2 display_cd_m2"
pair a line.  pcond -x writes HISTRES = 100 lines, printf "%e %e", at the centres
of its histogram bins (equal steps in ln Lw from its bwmin to bwmax, bottom bin
included); the display value is in cd/m2, between Ldmin and Ldmax (1..100 by
default); with -l (or when the scene fits the display) the line is the linear
scale clamped to that range.

The comparison is in log10 display luminance: B is interpolated (linearly in
log10 Lw, log10 Ld) at each of A's points inside the world-luminance range both
cover, and the table gives the number of such points and the max and RMS of
|log10 Ld_A - log10 Ld_B|.  Output: a Markdown table on stdout.

--b chooses what B is:
  vismatch         (default) $VISMATCH_BIN as above (DESIGN.md section 3)
  vismatch-pcond   $VISMATCH_BIN pcond -x MAP_B VISMATCH_OPTS PICTURE /dev/null
                   (the pcond-compatible mode, pcond's option syntax)
  pcond            pcond again, with VISMATCH_OPTS as pcond options (tests this
                   script, and measures what one pcond option changes)
  pcond-flipped    pcond with PCOND_OPTS on the picture mirrored left-right: the
                   foveal image is the same but pcond's random point samples land
                   on other pixels, so this measures their effect on the mapping

Environment: VISMATCH_BIN (default <repo>/target/release/vismatch); pcond and
pfilt from PATH, else from the pyradiance venv ${VISMATCH_VENV:-<repo>/.venv}.
Python 3.11 standard library only.
"""

import argparse
import math
import os
import re
import shlex
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent.parent
DEFAULT_PAIRS = ["::--contrast linear"]


def radiance_env():
    """Environment whose PATH has pcond and pfilt (pcond runs pfilt by name)."""
    env = dict(os.environ)
    if shutil.which("pcond") and shutil.which("pfilt"):
        return env
    venv = Path(os.environ.get("VISMATCH_VENV", REPO / ".venv"))
    py = venv / "bin" / "python"
    if py.exists():
        pkg = subprocess.run(
            [py, "-c", "import os, pyradiance; print(os.path.dirname(pyradiance.__file__))"],
            capture_output=True, text=True).stdout.strip()
        if pkg:
            env["PATH"] = f"{pkg}/bin{os.pathsep}{env.get('PATH', '')}"
            return env
    sys.exit("compare_mapping.py: pcond not found (run tests/scenes/render.sh once to make the venv)")


def read_mapping(path):
    """[(Lw, Ld)] from a 'world display' file; blank and '#' lines are skipped."""
    pairs = []
    for n, line in enumerate(Path(path).read_text().splitlines(), 1):
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        fields = line.split()
        if len(fields) != 2:
            raise ValueError(f"{path}:{n}: expected 2 numbers, got {line!r}")
        lw, ld = float(fields[0]), float(fields[1])
        if lw > 0 and ld > 0 and math.isfinite(lw) and math.isfinite(ld):
            pairs.append((lw, ld))
    if len(pairs) < 2:
        raise ValueError(f"{path}: fewer than 2 usable points")
    return sorted(pairs)


def compare(a, b):
    """(points, max, rms) of |log10 Ld_a - log10 Ld_b(Lw_a)| over the common range."""
    lb = [(math.log10(w), math.log10(d)) for w, d in b]
    lo, hi = lb[0][0], lb[-1][0]
    diffs, j = [], 0
    for w, d in a:
        x = math.log10(w)
        if x < lo or x > hi:
            continue
        while j < len(lb) - 2 and lb[j + 1][0] < x:
            j += 1
        (x0, y0), (x1, y1) = lb[j], lb[j + 1]
        y = y0 if x1 == x0 else y0 + (y1 - y0) * (x - x0) / (x1 - x0)
        diffs.append(abs(math.log10(d) - y))
    if not diffs:
        return 0, math.nan, math.nan
    return len(diffs), max(diffs), math.sqrt(sum(e * e for e in diffs) / len(diffs))


def run(cmd, env):
    r = subprocess.run(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"{shlex.join(map(str, cmd))}: exit {r.returncode}: {r.stderr.strip()}")


def mapping_b(kind, pic, pcond_opts, b_opts, out, tmp, env, vismatch):
    if kind == "vismatch":
        run([vismatch, pic, "-o", tmp / "x.png", *b_opts, "--map", out], env)
    elif kind == "vismatch-pcond":
        run([vismatch, "pcond", "-x", out, *b_opts, pic, os.devnull], env)
    elif kind == "pcond":
        run(["pcond", "-x", out, *b_opts, pic], env)
    elif kind == "pcond-flipped":
        flipped = tmp / "flipped.hdr"
        with open(flipped, "wb") as f:
            subprocess.run(["pflip", "-h", pic], env=env, stdout=f, check=True)
        run(["pcond", "-x", out, *pcond_opts, flipped], env)
    else:
        raise ValueError(kind)


def show(opts):
    return f"`{shlex.join(opts)}`" if opts else "(defaults)"


def scene_name(pic):
    return re.sub(r"-[0-9a-f]{12}$", "", Path(pic).stem)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("pictures", nargs="*", help="RADIANCE pictures (default: render.sh's)")
    ap.add_argument("--pair", action="append", metavar="PCOND_OPTS::B_OPTS",
                    help="options for pcond and for B, split by '::'; write --pair='-h::--contrast human' "
                         f"(repeatable; default {DEFAULT_PAIRS})")
    ap.add_argument("--b", default="vismatch", choices=["vismatch", "vismatch-pcond", "pcond", "pcond-flipped"],
                    help="what the second mapping comes from (default vismatch)")
    ap.add_argument("--keep", metavar="DIR", help="keep the mapping files in DIR")
    args = ap.parse_args()

    env = radiance_env()
    vismatch = os.environ.get("VISMATCH_BIN", str(REPO / "target" / "release" / "vismatch"))
    if args.b.startswith("vismatch") and not Path(vismatch).exists() and not shutil.which(vismatch):
        sys.exit(f"compare_mapping.py: no vismatch binary at {vismatch} (set VISMATCH_BIN)")
    pictures = args.pictures or subprocess.run(
        [HERE / "render.sh"], check=True, stdout=subprocess.PIPE, text=True).stdout.split()
    pairs = [p.split("::", 1) if "::" in p else [p, ""] for p in (args.pair or DEFAULT_PAIRS)]

    b_label = {"vismatch": "vismatch options", "vismatch-pcond": "vismatch pcond options",
               "pcond": "pcond (B) options", "pcond-flipped": "pcond, mirrored picture"}[args.b]
    print(f"| scene | pcond options | {b_label} | points | max Δlog10 Ld | RMS Δlog10 Ld |")
    print("|---|---|---|---:|---:|---:|")
    failed = False
    with tempfile.TemporaryDirectory(prefix="vismatch-compare.") as t:
        tmp = Path(t)
        keep = Path(args.keep) if args.keep else tmp
        keep.mkdir(parents=True, exist_ok=True)
        for pic in pictures:
            for k, (a_opts, b_opts) in enumerate(pairs):
                a_opts, b_opts = shlex.split(a_opts), shlex.split(b_opts)
                base = f"{scene_name(pic)}.{k}"
                map_a, map_b = keep / f"{base}.a-pcond.map", keep / f"{base}.b-{args.b}.map"
                b_shown = show(a_opts if args.b == "pcond-flipped" else b_opts)
                try:
                    run(["pcond", "-x", map_a, *a_opts, pic], env)
                    mapping_b(args.b, pic, a_opts, b_opts, map_b, tmp, env, vismatch)
                    n, emax, erms = compare(read_mapping(map_a), read_mapping(map_b))
                    row = f"{n} | {emax:.4f} | {erms:.4f}"
                except (RuntimeError, ValueError, subprocess.CalledProcessError) as e:
                    print(f"compare_mapping.py: {e}", file=sys.stderr)
                    row, failed = "error | | ", True
                print(f"| {scene_name(pic)} | {show(a_opts)} | {b_shown} | {row} |")
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
