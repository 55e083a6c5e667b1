#!/usr/bin/env bash
# Regenerate the table of docs/auto-effects.md (between its TABLE markers):
#
#   tests/scenes/update-auto-doc.sh
#
# Renders the scenes of tests/scenes with RADIANCE (pyradiance) into the cache unless they are
# there (render.sh), builds vismatch and the table program in release mode, and runs
# examples/auto_effects.rs on the synthetic scenes of tests/auto_scenes.rs and the rendered
# pictures. Each timed configuration runs 5 times; the table shows the shortest total.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(cd "$here/../.." && pwd)
doc="$repo/docs/auto-effects.md"
mapfile -t pics < <("$here/render.sh")
cd "$repo"
cargo build --release --bin vismatch --example auto_effects >&2
table=$(mktemp)
trap 'rm -f "$table"' EXIT
before=$(cut -d' ' -f1-3 /proc/loadavg)
target/release/examples/auto_effects "${pics[@]}" > "$table"
python3 "$here/replace_table.py" "$doc" "$table"
"$here/stamp.sh" "$doc" "$before" tests/scenes/update-auto-doc.sh
echo "update-auto-doc.sh: $doc updated" >&2
