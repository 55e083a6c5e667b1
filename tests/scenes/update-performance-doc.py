#!/usr/bin/env python3
"""Regenerate the measured tables of docs/performance.md.

    tests/scenes/update-performance-doc.py

Renders (or reuses) the office scenes with tests/scenes/render.sh, builds vismatch in release
mode, makes the derived pictures it needs in the scene cache (the office upsampled to
1024..4096 wide with pfilt, fisheyes of narrower field by rewriting the VIEW= header, a
720x360 picture read as a 360x180 panorama), then times whole commands with hyperfine
(installed with apt-get when missing and run as root) side by side with pcond and
`normtiff -h`, reads vismatch's per-stage timings from its --json report, measures peak
memory with /usr/bin/time, and rewrites the text between the TABLES markers of
docs/performance.md. Python 3.11 standard library only.
"""

import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent.parent
DOC = REPO / "docs" / "performance.md"
CACHE = Path(os.environ.get("VISMATCH_SCENE_CACHE", Path.home() / ".cache" / "vismatch-scenes"))
VISMATCH = REPO / "target" / "release" / "vismatch"


def sh(cmd, **kw):
    return subprocess.run(cmd, check=True, text=True, capture_output=True, **kw).stdout


def tools_env():
    venv = Path(os.environ.get("VISMATCH_VENV", REPO / ".venv"))
    pkg = sh([str(venv / "bin" / "python"), "-c", "import os, pyradiance; print(os.path.dirname(pyradiance.__file__))"]).strip()
    env = dict(os.environ, PATH=f"{pkg}/bin{os.pathsep}{os.environ.get('PATH', '')}", RAYPATH=f".:{pkg}/lib")
    return env


def ensure_hyperfine():
    if shutil.which("hyperfine"):
        return
    if os.geteuid() == 0:
        subprocess.run(["apt-get", "install", "-y", "-qq", "hyperfine"], check=True)
    if not shutil.which("hyperfine"):
        sys.exit("update-performance-doc.py: hyperfine not found (apt-get install hyperfine)")


def with_view(src: Path, dst: Path, view: str):
    """A copy of a RADIANCE picture with one more VIEW= line, `view`: RADIANCE readers (pcond
    and vismatch alike) apply VIEW= lines in order, so its options override the render's."""
    data = src.read_bytes()
    head, sep, body = data.partition(b"\n\n")
    dst.write_bytes(head + b"\nVIEW= " + view.encode() + sep + body)


def speedup_table(title, r):
    """Markdown lines: a section `title` and the hyperfine results `r` against `pcond -h`."""
    base = r["pcond -h"][0]
    return [f"### {title}", "", "| command | mean s | ± | speed-up over `pcond -h` |",
            "|---|---:|---:|---:|"] + [
        f"| `{k}` | {m:.3f} | {s:.3f} | {base / m:.1f}× |" for k, (m, s) in r.items()]


def hyperfine(commands, runs, env):
    """{name: (mean s, stddev s)} for [(name, shell command)]."""
    with tempfile.NamedTemporaryFile(suffix=".json") as out:
        args = ["hyperfine", "--style", "none", "--runs", str(runs), "--warmup", "1", "--export-json", out.name]
        for name, cmd in commands:
            args += ["-n", name, cmd]
        subprocess.run(args, check=True, env=env, stdout=subprocess.DEVNULL)
        res = json.load(open(out.name))["results"]
    return {r["command"]: (r["mean"], r["stddev"] or 0.0) for r in res}


def report(cmd_args, env):
    with tempfile.TemporaryDirectory() as tmp:
        j = Path(tmp) / "r.json"
        subprocess.run([str(VISMATCH), *cmd_args, "--json", str(j)], check=True, env=env, capture_output=True)
        return json.load(open(j))


def forced_like(rep):
    """The options that force on exactly the effects an `auto` run (its report `rep`) applied."""
    args = []
    for effect in ("veil", "acuity", "color"):
        applied = rep["effects"].get(effect, {}).get("applied", False)
        args += [f"--{effect}", "on" if applied else "off"]
    return args


def target_row(what, measured, met):
    return f"| {what} | {measured} | {'yes' if met else '**no**'} |"


def peak_kb(cmd, env):
    out = subprocess.run(["/usr/bin/time", "-f", "%M", *cmd], env=env, capture_output=True, text=True, check=True)
    return int(out.stderr.strip().splitlines()[-1])


def main():
    ensure_hyperfine()
    env = tools_env()
    pics = sh(["bash", str(HERE / "render.sh"), "office", "office-fisheye"], env=env).split()
    office, fisheye = Path(pics[0]), Path(pics[1])
    subprocess.run(["cargo", "build", "--release", "--quiet"], cwd=REPO, check=True)
    derived = CACHE / "derived"
    derived.mkdir(parents=True, exist_ok=True)
    sizes = {}
    for w in (1024, 2048, 4096):
        p = derived / f"{office.stem}-{w}.hdr"
        if not p.exists():
            with open(p, "wb") as f:
                subprocess.run(["pfilt", "-x", str(w), "-y", str(w * 3 // 4), "-r", ".6", str(office)], env=env, stdout=f, check=True)
        sizes[w] = p
    sizes[512] = office
    fovs = {}
    for deg in (45, 90):
        p = derived / f"{fisheye.stem}-{deg}.hdr"
        with_view(fisheye, p, f"-vh {deg} -vv {deg}")
        fovs[deg] = p
    fovs[180] = fisheye
    pano = derived / f"{fisheye.stem}-pano.hdr"
    if not pano.exists():
        with open(pano, "wb") as f:
            subprocess.run(["pfilt", "-1", "-x", "720", "-y", "360", str(fisheye)], env=env, stdout=f, check=True)
    load_start = os.getloadavg()[0]
    out = tempfile.mkdtemp()
    o = lambda ext: f"{out}/o.{ext}"
    vm = str(VISMATCH)
    lines = []

    # 1. The fisheye: the full human operator.
    targets = []
    r = hyperfine([
        ("pcond -h", f"pcond -h {fisheye} > {o('hdr')}"),
        ("vismatch pcond -h", f"{vm} pcond -h {fisheye} {o('hdr')}"),
        ("vismatch pcond -h --veil-opening 0", f"{vm} pcond --veil-opening 0 -h {fisheye} {o('hdr')}"),
        ("vismatch (defaults)", f"{vm} {fisheye} -o {o('hdr')}"),
        ("vismatch --veil on --acuity on --color on", f"{vm} {fisheye} -o {o('png')} --veil on --acuity on --color on"),
    ], 5, env)
    lines += speedup_table("A 180° angular fisheye, 512 × 512 (foveal grid 180 × 180)", r)
    base = r["pcond -h"][0]
    for name, goal in (("vismatch (defaults)", 50), ("vismatch --veil on --acuity on --color on", 50),
                       ("vismatch pcond -h", 25)):
        x = base / r[name][0]
        targets.append(target_row(f"180° fisheye: `{name}` ≥ {goal}× `pcond -h`", f"{x:.1f}×", x >= goal))
    rep = report([str(fisheye), "-o", o("hdr"), "--veil", "on", "--acuity", "on", "--color", "on"], env)
    lines += ["", "Stages of `vismatch --veil on --acuity on --color on` (ms, from `--json`): " +
              ", ".join(f"{k} {v:.0f}" for k, v in rep["timings_ms"].items()), ""]

    # 2. The 4096 x 3072 render.
    big = sizes[4096]
    r = hyperfine([
        ("pcond -h", f"pcond -h {big} > {o('hdr')}"),
        ("normtiff -h", f"normtiff -h {big} {o('tif')}"),
        ("vismatch pcond -h", f"{vm} pcond -h {big} {o('hdr')}"),
        ("vismatch → PNG", f"{vm} {big} -o {o('png')}"),
        ("vismatch → HDR", f"{vm} {big} -o {o('hdr')}"),
        ("vismatch --veil off --acuity off --color on → PNG", f"{vm} {big} -o {o('png')} --veil off --acuity off --color on"),
    ], 3, env)
    lines += speedup_table("The office at 4096 × 3072", r)
    x = r["pcond -h"][0] / r["vismatch → PNG"][0]
    targets.append(target_row("4096 × 3072: `vismatch → PNG` ≥ 10× `pcond -h`", f"{x:.1f}×", x >= 10))
    x = r["normtiff -h"][0] / r["vismatch --veil off --acuity off --color on → PNG"][0]
    targets.append(target_row("4096 × 3072: faster than `normtiff -h` on the same job (`--veil off --acuity off --color on`)",
                              f"{x:.2f}× normtiff's speed", x > 1))
    for target in ("png", "hdr"):
        rep = report([str(big), "-o", o(target)], env)
        t = rep["timings_ms"]
        io = t.get("read", 0) + t.get("write", 0)
        lines += ["", f"Stages to {target.upper()} (ms): " + ", ".join(f"{k} {v:.0f}" for k, v in t.items()) +
                  f". Total over decode + encode: {t['total'] / io:.2f}×."]
        if target == "png":
            x = t["total"] / io
            targets.append(target_row("4096 × 3072 → PNG: the whole run ≤ 1.5× reading plus writing (stages of `--json`)",
                                      f"{x:.2f}×", x <= 1.5))
    decoded_mb = 4096 * 3072 * 3 * 4 / 2**20
    kb = peak_kb([vm, str(big), "-o", o("png")], env)
    x = kb / 1024 / decoded_mb
    targets.append(target_row("4096 × 3072: peak memory ≤ 2× the decoded picture", f"{x:.2f}×", x <= 2))
    lines += ["", f"Peak memory (max RSS, `/usr/bin/time -f %M`) of `vismatch` to PNG: {kb / 1024:.0f} MiB, "
              f"{kb / 1024 / decoded_mb:.2f}× the decoded float picture ({decoded_mb:.0f} MiB).", ""]

    # 3. Growth with picture size.
    cmds = []
    for w in sorted(sizes):
        cmds.append((f"vismatch {w}", f"{vm} {sizes[w]} -o {o('png')}"))
        if w <= 2048:
            cmds.append((f"pcond -h {w}", f"pcond -h {sizes[w]} > {o('hdr')}"))
    r = hyperfine(cmds, 2, env)
    lines += ["### Growth with picture size (the office, 4:3)", "",
              "| width | vismatch s | pcond -h s |", "|---:|---:|---:|"]
    for w in sorted(sizes):
        p = r.get(f"pcond -h {w}")
        lines.append(f"| {w} | {r[f'vismatch {w}'][0]:.3f} | {p[0]:.3f} |" if p else f"| {w} | {r[f'vismatch {w}'][0]:.3f} | |")

    # 4. Growth with field of view (foveal grid and veil).
    cmds = []
    for deg, p in sorted(fovs.items()):
        cmds.append((f"vismatch {deg}", f"{vm} {p} -o {o('png')} --veil on"))
        cmds.append((f"pcond -h {deg}", f"pcond -h {p} > {o('hdr')}"))
    cmds.append(("vismatch 360", f"{vm} {pano} -o {o('png')} --veil on --projection equirect --fov 360x180"))
    r = hyperfine(cmds, 2, env)
    lines += ["", "### Growth with field of view (angular fisheye 512 × 512; a 720 × 360 panorama)", "",
              "| field of view | foveal grid | vismatch `--veil on` s | veil ms | pcond -h s |", "|---|---|---:|---:|---:|"]
    for deg, p in sorted(fovs.items()):
        rep = report([str(p), "-o", o("png"), "--veil", "on"], env)
        f = rep["fovea"]
        lines.append(f"| {deg}° | {f['width']} × {f['height']} | {r[f'vismatch {deg}'][0]:.3f} | "
                     f"{rep['timings_ms'].get('veil', 0):.0f} | {r[f'pcond -h {deg}'][0]:.3f} |")
    rep = report([str(pano), "-o", o("png"), "--veil", "on", "--projection", "equirect", "--fov", "360x180"], env)
    f = rep["fovea"]
    lines.append(f"| 360° × 180° | {f['width']} × {f['height']} | {r['vismatch 360'][0]:.3f} | "
                 f"{rep['timings_ms'].get('veil', 0):.0f} | (pcond has no equirectangular view) |")

    # 5. The panorama with the defaults (auto), against the same effects forced on.
    pano_args = [str(pano), "-o", o("png"), "--projection", "equirect", "--fov", "360x180"]
    forced = forced_like(report(pano_args, env))
    r = hyperfine([
        ("vismatch (defaults)", " ".join([vm, *pano_args])),
        ("vismatch " + " ".join(forced), " ".join([vm, *pano_args, *forced])),
    ], 5, env)
    (auto_s, auto_sd), (forced_s, forced_sd) = r["vismatch (defaults)"], r["vismatch " + " ".join(forced)]
    lines += ["", "### A 360° × 180° panorama (720 × 360, `--projection equirect --fov 360x180`)", "",
              "| command | mean s | ± |", "|---|---:|---:|",
              f"| `vismatch` (defaults: `auto`) | {auto_s:.3f} | {auto_sd:.3f} |",
              f"| `vismatch {' '.join(forced)}` (what `auto` chose, forced) | {forced_s:.3f} | {forced_sd:.3f} |"]
    targets.append(target_row("360° panorama: the default run under 0.25 s", f"{auto_s:.3f} s", auto_s < 0.25))
    targets.append(target_row("360° panorama: `auto` ≤ 1.1× the same effects forced on", f"{auto_s / forced_s:.2f}×",
                              auto_s <= 1.1 * forced_s))

    lines = ["### The targets of issue 13, measured in this run", "",
             "| target | measured | met? |", "|---|---|---|", *targets, ""] + lines
    lines += ["", f"Load average (1 min) when the measurements started: {load_start:.1f}; when they ended: "
              f"{os.getloadavg()[0]:.1f} (2 cores; above 2, other work competed for them)."]
    text = DOC.read_text()
    a, b = "<!-- TABLES START -->", "<!-- TABLES END -->"
    head, rest = text.split(a, 1)
    _, tail = rest.split(b, 1)
    DOC.write_text(head + a + "\n" + "\n".join(lines).strip() + "\n" + b + tail)
    shutil.rmtree(out, ignore_errors=True)
    print(f"updated {DOC}", file=sys.stderr)


if __name__ == "__main__":
    main()
