#!/usr/bin/env python3
"""Run vismatch and RADIANCE's pcond on every case of tests/data/cases.tsv (and on the bad paths
that cannot be committed: a directory, a missing file, unwritable outputs) and rewrite the table
between the markers of docs/robustness.md.

    python3 tests/robustness.py

vismatch is $VISMATCH_BIN, else target/debug/vismatch (built with `cargo build` when missing).
pcond and pvalue come from $VISMATCH_RADIANCE_BIN or PATH (pcond needs pfilt beside it and
RAYPATH; tests/scenes/render.sh installs pyradiance 1.3.1 into .venv, and .ci/run does too).
Only the standard library is used.
"""

import json
import os
import shutil
import struct
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "tests" / "data"
DOC = ROOT / "docs" / "robustness.md"
BEGIN = "<!-- BEGIN robustness table: regenerate with python3 tests/robustness.py -->"
END = "<!-- END robustness table -->"
TIMEOUT = 60


def tool(name):
    bin_dir = os.environ.get("VISMATCH_RADIANCE_BIN")
    if bin_dir and (Path(bin_dir) / name).exists():
        return str(Path(bin_dir) / name)
    found = shutil.which(name)
    if not found:
        sys.exit(f"robustness.py: {name} not found (set VISMATCH_RADIANCE_BIN)")
    return found


def vismatch_bin():
    if os.environ.get("VISMATCH_BIN"):
        return os.environ["VISMATCH_BIN"]
    path = ROOT / "target" / "debug" / "vismatch"
    if not path.exists():
        subprocess.run(["cargo", "build", "--quiet", "--bin", "vismatch"], cwd=ROOT, check=True)
    return str(path)


def cases():
    for line in (DATA / "cases.tsv").read_text().splitlines():
        if not line.strip() or line.startswith("#"):
            continue
        f = line.split("\t")
        words = lambda s: [] if s == "-" else s.split()
        yield {"file": f[0], "exit": int(f[1]), "args": words(f[3]), "pcond": words(f[4]), "what": f[5]}


def run(cmd, stdout=None, env=None):
    try:
        p = subprocess.run(cmd, stdout=stdout or subprocess.DEVNULL, stderr=subprocess.PIPE,
                           timeout=TIMEOUT, env=env, cwd=ROOT)
        return p.returncode, p.stderr.decode(errors="replace").strip()
    except subprocess.TimeoutExpired:
        return None, f"no answer after {TIMEOUT} s"


SCRUB = []  # (text, replacement): temporary paths out of the messages, so the table is stable


def first_line(err):
    for text, repl in SCRUB:
        err = err.replace(text, repl)
    lines = [l for l in err.splitlines() if l.strip()]
    if not lines:
        return ""
    more = f" (+{len(lines) - 1} more lines)" if len(lines) > 1 else ""
    return lines[0] + more


def code(s):
    return "`" + s.replace("|", "\\|").replace("`", "'") + "`"


def pfm_range(path):
    b = path.read_bytes()
    head = b.split(b"\n", 3)
    w, h = map(int, head[1].split())
    vals = struct.unpack(f"<{w * h * 3}f", head[3][: w * h * 12])
    return min(vals), max(vals)


def fmt(x):
    return f"{x:.3g}"


def describe_vismatch(status, err, tmp):
    if status != 0:
        return f"exit {status}: {code(first_line(err))}"
    r = json.loads((tmp / "r.json").read_text())
    c, lum = r["contrast"], r["luminance"]
    op = c["operator"]
    words = {"histogram": f"histogram adjustment ({c['iterations']} passes)",
             "linear": "linear operator" + (" (fallback)" if c["linear_fallback"] else ""),
             "jnd": "JND-preserving curve (fallback: no compression needed)",
             "black": "black: no sample inside the histogram's range"}[op]
    effects = [n for n in ("veil", "acuity", "color") if r["effects"][n]["applied"]]
    parts = [words, "effects: " + (", ".join(effects) or "none")]
    if lum["nonfinite_pixels"] or lum["negative_pixels"]:
        parts.append(f"repaired {lum['nonfinite_pixels']} non-finite, {lum['negative_pixels']} negative")
    lo, hi = pfm_range(tmp / "out.pfm")
    parts.append(f"output {fmt(lo)}…{fmt(hi)}")
    return "exit 0: " + "; ".join(parts)


def describe_pcond(status, err, out, pvalue):
    if status is None:
        return err
    size = out.stat().st_size if out.exists() else 0
    text = f"killed by signal {-status}" if status < 0 else f"exit {status}"
    if err:
        text += f": {code(first_line(err))}"
    if status != 0:
        return text + (f"; {size} bytes on stdout" if size else "; nothing on stdout")
    p = subprocess.run([pvalue, "-h", "-H", "-b", "-d", str(out)], capture_output=True, timeout=TIMEOUT)
    vals = [v for v in p.stdout.decode().split()]
    nums = []
    for v in vals:
        try:
            nums.append(float(v))
        except ValueError:
            pass
    if not nums:
        return text + f"; {size}-byte output pvalue cannot read"
    bad = sum(1 for v in nums if v != v or v in (float("inf"), float("-inf")))
    return text + f"; output {fmt(min(nums))}…{fmt(max(nums))}" + (f", {bad} non-finite" if bad else "")


def main():
    vm, pcond, pvalue = vismatch_bin(), tool("pcond"), tool("pvalue")
    env = dict(os.environ)
    env["PATH"] = str(Path(pcond).parent) + os.pathsep + env.get("PATH", "")
    if "RAYPATH" not in env:
        env["RAYPATH"] = ".:" + str(Path(pcond).parent.parent / "lib")
    rows = []
    with tempfile.TemporaryDirectory() as t:
        tmp = Path(t)
        SCRUB.append((str(tmp), "$TMP"))
        for c in cases():
            src = (DATA / c["file"]).relative_to(ROOT)
            for p in tmp.iterdir():
                p.unlink()
            status, err = run([vm, str(src), "-o", str(tmp / "out.pfm"), "--json", str(tmp / "r.json"), *c["args"]])
            ours = describe_vismatch(status, err, tmp)
            with open(tmp / "pc.hdr", "wb") as out:
                pstatus, perr = run([pcond, *c["pcond"], str(src)], stdout=out, env=env)
            theirs = describe_pcond(pstatus, perr, tmp / "pc.hdr", pvalue)
            args = " ".join(c["args"]) or "—"
            rows.append((c["what"], f"`{c['file']}`", code(args) if c["args"] else args, code(" ".join(c["pcond"])), ours, theirs))
        good = (DATA / "valid" / "constant.hdr").relative_to(ROOT)
        for what, inp, out, pout in [
            ("A directory as input", "tests/data", str(tmp / "o.pfm"), None),
            ("A missing input", str(tmp / "missing.hdr"), str(tmp / "o.pfm"), None),
            ("Output in a missing directory", str(good), str(tmp / "no" / "o.pfm"), None),
            ("Output in a directory that takes no files (/proc)", str(good), "/proc/o.pfm", "/proc/o.hdr"),
        ]:
            status, err = run([vm, inp, "-o", out])
            ours = describe_vismatch(status, err, tmp) if status else "exit 0"
            if pout:
                # pcond writes to standard output; the shell opens the file, so pcond never runs.
                try:
                    open(pout, "wb").close()
                    theirs = "the shell opened it"
                except OSError as e:
                    theirs = f"the shell cannot open {pout} ({e.strerror}): pcond never runs"
            else:
                with open(tmp / "pc.hdr", "wb") as o:
                    pstatus, perr = run([pcond, "-h", inp], stdout=o, env=env)
                theirs = describe_pcond(pstatus, perr, tmp / "pc.hdr", pvalue)
                if out.endswith("no/o.pfm"):
                    theirs = "pcond writes to standard output; the shell refuses the redirection before pcond runs"
            rows.append((what, "—", "—", "`-h`", ours, theirs))
    table = ["| case | file | vismatch args | pcond args | vismatch | pcond |", "|---|---|---|---|---|---|"]
    table += ["| " + " | ".join(r) + " |" for r in rows]
    doc = DOC.read_text()
    if BEGIN not in doc or END not in doc:
        sys.exit(f"robustness.py: {DOC} has no table markers")
    head, rest = doc.split(BEGIN, 1)
    _, tail = rest.split(END, 1)
    DOC.write_text(head + BEGIN + "\n" + "\n".join(table) + "\n" + END + tail)
    print(f"robustness.py: {len(rows)} cases written to {DOC.relative_to(ROOT)}")


if __name__ == "__main__":
    main()
