#!/usr/bin/env bash
# Regenerate the pictures and the targets table of docs/visibility.md:
#
#   tests/scenes/update-visibility-doc.sh
#
# Renders the panel scene (render.sh) unless it is cached, maps it with the release binary with
# the visibility maps and the targets of tests/scenes/panel-targets.json, for the paper's
# observer and for observers of 25 and 75, and writes docs/images/panel-*.png and the table
# between the TARGETS markers. Seconds.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(cd "$here/../.." && pwd)
doc="$repo/docs/visibility.md"
pic=$("$here/render.sh" panel)
cd "$repo"
cargo build --release --bin vismatch >&2
vm=target/release/vismatch
img=docs/images
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$vm" "$pic" -o "$img/panel-vismatch.png" --targets "$here/panel-targets.json" \
	--visibility "$img/panel-visibility.png" --visibility-loss "$img/panel-visibility-loss.png" \
	--falsecolor "$img/panel-falsecolor.png" --json "$tmp/paper.json"
for age in 25 75; do
	"$vm" "$pic" -o "$tmp/o.png" --targets "$here/panel-targets.json" --age "$age" \
		--json "$tmp/age$age.json"
	"$vm" "$pic" -o "$tmp/o.png" --targets "$here/panel-targets.json" --age "$age" \
		--veil-model cie --json "$tmp/cie$age.json"
done
"$vm" "$pic" -o "$tmp/o.png" --visibility "$img/panel-visibility-75.png" --age 75
python3 - "$tmp" > "$tmp/table.md" <<'PY'
import json, sys
d = sys.argv[1]
runs = [("the paper's observer", "paper"), ("25, paper veil", "age25"), ("75, paper veil", "age75"),
        ("25, CIE veil", "cie25"), ("75, CIE veil", "cie75")]
reports = {k: json.load(open(f"{d}/{k}.json")) for _, k in runs}
print("| target | luminance, cd/m² | surround | " + " | ".join(n for n, _ in runs) + " |")
print("|---|---|---|" + "---|" * len(runs))
for i, t in enumerate(reports["paper"]["targets"]):
    cells = []
    for _, k in runs:
        r = reports[k]["targets"][i]
        mark = "✓" if r["visible"]["scene"] else "✗"
        cells.append(f"{r['contrast_jnd']:.2f} {mark} (veil {r['veil']:.3f})")
    print(f"| {t['name']} | {t['luminance']:.3g} | {t['surround']:.3g} | " + " | ".join(cells) + " |")
print()
obs = [(n, reports[k]["observer"]) for n, k in runs]
print("| observer | veil fraction (eq 9's 0.087) | threshold factor (Adrian) |")
print("|---|---|---|")
for n, o in obs:
    print(f"| {n} | {o['veil_fraction']:.3f} | {o['threshold_factor']:.2f} |")
PY
python3 "$here/replace_table.py" "$doc" "$tmp/table.md" TARGETS
echo "update-visibility-doc.sh: $doc and $img/panel-*.png updated" >&2
