#!/usr/bin/env bash
# Regenerate docs/ceilings.md's table (between its TABLE markers), its chart and its pictures:
#
#   tests/scenes/update-ceilings-doc.sh
#
# Renders the dim scenes of tests/scenes (the emergency-lit panel, the office at 10^-4 and
# 10^-2 of daylight) with RADIANCE into the cache unless they are there (render.sh), builds
# vismatch and examples/ceilings.rs in release mode, measures how far each scene's mapping runs
# above the JND ceiling under --ceiling-rule paper and strict (the examples's docs say how),
# draws the panel's two curves into docs/images/ceilings-panel.svg and maps the panel with
# both rules (effects off) into docs/images/ceilings-panel-{paper,strict}.png.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(cd "$here/../.." && pwd)
doc="$repo/docs/ceilings.md"
mapfile -t pics < <("$here/render.sh" panel office-dim4 office-dim2)
cd "$repo"
cargo build --release --bin vismatch --example ceilings >&2
table=$(mktemp)
trap 'rm -f "$table"' EXIT
target/release/examples/ceilings docs/images/ceilings-panel.svg \
	"panel=${pics[0]}" "office-dim4=${pics[1]}" "office-dim2=${pics[2]}" > "$table"
for rule in paper strict; do
	target/release/vismatch "${pics[0]}" -o "docs/images/ceilings-panel-$rule.png" \
		--veil off --acuity off --color off --ceiling-rule "$rule"
done
python3 "$here/replace_table.py" "$doc" "$table"
echo "update-ceilings-doc.sh: $doc updated" >&2
