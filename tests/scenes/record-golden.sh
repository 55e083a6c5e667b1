#!/usr/bin/env bash
# Record tests/data/golden/hashes.tsv: the hash of every output the `vismatch` binary makes for
# the test corpus and the rendered scenes (tests/conformance/golden.rs says which).
#
#   tests/scenes/record-golden.sh
#
# Use it ONLY when a change is *meant* to change outputs (a fix, a new default, a new corpus
# picture or option set), and say so in the commit message, with why. A refactor must not
# re-record: `cargo test --test conformance golden` failing on it is the point (issue 12).
#
# RADIANCE (pyradiance 1.3.1) is found or installed as .ci/run does, so the scene cases are
# recorded too: the venv is $VISMATCH_VENV (default <repo>/.venv). The scenes are rendered, or
# reused from ~/.cache/vismatch-scenes, by tests/scenes/render.sh. After recording, the test
# runs again in checking mode with one worker thread, so a table that depended on the thread
# count (or on anything else that changes between runs) is caught before it is committed.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/../.."
venv=${VISMATCH_VENV:-$PWD/.venv}
if ! "$venv/bin/python" -c "import pyradiance" 2>/dev/null; then
	python3 -m venv "$venv"
	"$venv/bin/pip" install --quiet pyradiance==1.3.1
fi
pyrad=$("$venv/bin/python" -c "import os, pyradiance; print(os.path.dirname(pyradiance.__file__))")
export VISMATCH_VENV=$venv
export VISMATCH_RADIANCE_BIN="$pyrad/bin"
export PATH="$VISMATCH_RADIANCE_BIN:$PATH"
export RAYPATH=".:$pyrad/lib"
REGENERATE=1 cargo test --test conformance golden -- --nocapture
RAYON_NUM_THREADS=1 cargo test --test conformance golden -- --nocapture
git diff --stat -- tests/data/golden/hashes.tsv
