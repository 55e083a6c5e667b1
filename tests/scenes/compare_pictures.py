#!/usr/bin/env python3
"""Compare vismatch's pictures with pcond's, pixel by pixel.

    tests/scenes/compare_pictures.py [--pair=OPTS ...] PICTURE.hdr ...

For each picture and each pcond option string OPTS it runs

    pcond OPTS PICTURE > A.hdr
    $VISMATCH_BIN pcond OPTS PICTURE B.hdr

reads both with `pvalue -h -H -d -b` (the stored display values' luminance,
white = 1) and reports, over pixels where either is at least 1/255 of white,
the distribution of |log10 A - log10 B| (median, p99, max) and RADIANCE's
radcompare measure |a - b| / max(0.007, (|a| + |b|)/2) on luminance (RMS and
max). Output: a Markdown table on stdout. Python standard library only;
pcond, pfilt and pvalue from PATH or the pyradiance venv.
"""

import argparse
import math
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))


def tools_path():
    venv = os.environ.get("VISMATCH_VENV", os.path.join(REPO, ".venv"))
    for root, dirs, _ in os.walk(os.path.join(venv, "lib")):
        if os.path.basename(root) == "pyradiance" and "bin" in dirs:
            return os.path.join(root, "bin") + os.pathsep + os.environ.get("PATH", "")
    return os.environ.get("PATH", "")


def lum(path, env):
    out = subprocess.run(["pvalue", "-h", "-H", "-d", "-b", path], env=env,
                         check=True, capture_output=True, text=True).stdout
    return [float(t) for t in out.split()]


def compare(pic, opts, vismatch, env, tmp):
    a, b = os.path.join(tmp, "a.hdr"), os.path.join(tmp, "b.hdr")
    with open(a, "wb") as f:
        subprocess.run(["pcond", *opts.split(), pic], env=env, check=True, stdout=f)
    subprocess.run([vismatch, "pcond", *opts.split(), pic, b], env=env, check=True)
    la, lb = lum(a, env), lum(b, env)
    if len(la) != len(lb):
        raise SystemExit(f"{pic}: sizes differ ({len(la)} vs {len(lb)})")
    d, rel = [], []
    for x, y in zip(la, lb):
        if max(x, y) < 1 / 255:
            continue
        d.append(abs(math.log10(max(x, 1e-9)) - math.log10(max(y, 1e-9))))
        rel.append(abs(x - y) / max(0.007, (abs(x) + abs(y)) / 2))
    d.sort()
    n = len(d)
    q = lambda p: d[min(n - 1, int(p * n))] if n else float("nan")
    rms = math.sqrt(sum(r * r for r in rel) / n) if n else float("nan")
    return n, q(0.5), q(0.99), d[-1] if n else float("nan"), rms, max(rel) if n else float("nan")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--pair", action="append", default=None, help="pcond options, e.g. -h")
    ap.add_argument("pictures", nargs="+")
    args = ap.parse_args()
    pairs = args.pair or ["-h"]
    vismatch = os.environ.get("VISMATCH_BIN", os.path.join(REPO, "target", "release", "vismatch"))
    env = dict(os.environ, PATH=tools_path())
    print("| scene | options | pixels | median Δlog10 | p99 Δlog10 | max Δlog10 | radcompare RMS | radcompare max |")
    print("|---|---|---:|---:|---:|---:|---:|---:|")
    with tempfile.TemporaryDirectory() as tmp:
        for pic in args.pictures:
            name = os.path.basename(pic).rsplit("-", 1)[0]
            for opts in pairs:
                n, med, p99, mx, rms, rmax = compare(pic, opts, vismatch, env, tmp)
                print(f"| {name} | `{opts}` | {n} | {med:.4f} | {p99:.4f} | {mx:.4f} | {rms:.4f} | {rmax:.3f} |")
                sys.stdout.flush()


if __name__ == "__main__":
    main()
