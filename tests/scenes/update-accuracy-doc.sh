#!/usr/bin/env bash
# Regenerate the measured tables and the plot of docs/accuracy-vs-time.md: renders (or
# reuses) the test scenes, then times every accuracy knob against its most accurate
# variant on them and on tests/data/valid/sunny-office.hdr.
#
#   tests/scenes/update-accuracy-doc.sh
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(cd "$here/../.." && pwd)
mapfile -t pics < <("$here/render.sh" office-fisheye lamps office-dim4 tiny-sources)
cd "$repo"
cargo build --release --quiet --example accuracy_vs_time
before=$(cut -d' ' -f1-3 /proc/loadavg)
target/release/examples/accuracy_vs_time --doc docs/accuracy-vs-time.md \
	tests/data/valid/sunny-office.hdr "${pics[@]}"
"$here/stamp.sh" docs/accuracy-vs-time.md "$before" tests/scenes/update-accuracy-doc.sh
