#!/usr/bin/env bash
# Regenerate the pictures and tables of docs/hdr-display.md:
#
#   tests/scenes/update-hdr-doc.sh
#
# Maps the sunny office (tests/data/valid/sunny-office.hdr) for the sdr and hdr-pq displays
# into docs/images/hdr-office-*.png (the PQ PNG itself, and its SDR preview made by
# examples/pq_preview.rs), then every rendered scene (render.sh) for sdr, hdr-pq and a sweep of
# display ranges at 1 000 cd/m², and writes the tables between the SCENES and SWEEP markers.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(cd "$here/../.." && pwd)
doc="$repo/docs/hdr-display.md"
mapfile -t pics < <("$here/render.sh")
cd "$repo"
cargo build --release --bin vismatch --example pq_preview >&2
vm=target/release/vismatch
img=docs/images
office=tests/data/valid/sunny-office.hdr
"$vm" "$office" -o "$img/hdr-office-sdr.png"
"$vm" "$office" -o "$img/hdr-office-pq.png" --display hdr-pq
target/release/examples/pq_preview "$img/hdr-office-pq.png" "$img/hdr-office-pq-preview.png"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
runs=()
for pic in "$office" "${pics[@]}"; do
	name=$(basename "$pic" .hdr); name=${name%-*}; [[ $pic == "$office" ]] && name=sunny-office
	"$vm" "$pic" -o "$tmp/o.png" --json "$tmp/$name-sdr.json"
	"$vm" "$pic" -o "$tmp/o.png" --display hdr-pq --json "$tmp/$name-pq.json"
	runs+=("$name")
done
for r in 100 1000 10000 100000 200000; do
	"$vm" "$office" -o "$tmp/o.png" --display hdr-pq --display-range "$r" --json "$tmp/sweep-$r.json"
done
python3 - "$tmp" "${runs[@]}" > "$tmp/scenes.md" <<'PY'
import json, re, sys
d, names = sys.argv[1], sys.argv[2:]
def facts(path):
    r = json.load(open(path))
    c = r["contrast"]
    trimmed = next((m.group(1) for line in r["decisions"]
                    for m in [re.search(r"([0-9.]+)% of the samples trimmed", line)] if m), "0")
    top = r["mapping"][-1][1] if r["mapping"] else 0.0
    return f"{c['operator']}, {c['iterations']} passes, {trimmed}% trimmed, top {top:.0f} cd/m²"
print("| scene | sdr (100 cd/m², 100:1) | hdr-pq (1 000 cd/m², 200 000:1) |")
print("|---|---|---|")
for n in names:
    print(f"| {n} | {facts(f'{d}/{n}-sdr.json')} | {facts(f'{d}/{n}-pq.json')} |")
PY
python3 - "$tmp" > "$tmp/sweep.md" <<'PY'
import json, re, sys
d = sys.argv[1]
print("| display range at 1 000 cd/m² | operator | trimming passes | samples trimmed | mapped range, cd/m² |")
print("|---|---|---|---|---|")
for r in [100, 1000, 10000, 100000, 200000]:
    j = json.load(open(f"{d}/sweep-{r}.json"))
    c = j["contrast"]
    t = next((m.group(1) for line in j["decisions"]
              for m in [re.search(r"([0-9.]+)% of the samples trimmed", line)] if m), "0")
    lo, hi = j["mapping"][0][1], j["mapping"][-1][1]
    print(f"| {r}:1 | {c['operator']} | {c['iterations']} | {t}% | {lo:.3g}-{hi:.0f} |")
PY
python3 "$here/replace_table.py" "$doc" "$tmp/scenes.md" SCENES
python3 "$here/replace_table.py" "$doc" "$tmp/sweep.md" SWEEP
echo "update-hdr-doc.sh: $doc and $img/hdr-office-*.png updated" >&2
