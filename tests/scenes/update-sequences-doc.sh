#!/usr/bin/env bash
# Regenerate the figures of docs/sequences.md (between its NOISE, LAMP, STEP and SCALE markers)
# and its step-response plot docs/sequences-step.svg:
#
#   tests/scenes/update-sequences-doc.sh [FRAMES]      (default 1000 frames for the memory run)
#
# The flicker and step figures come from examples/sequences.rs (synthetic scenes, seconds).
# The scale figures map a 1024x768 sequence: the rendered office and office-dim4 (render.sh)
# enlarged to 1024x768 with pfilt, 50 frames of each in turn (symbolic links, so 1 000 frames
# take no disk), with the release binary: frames a second for --sequence against the same
# frames mapped independently in one command and one process a frame, and the peak memory
# (GNU time's maximum resident set) of --sequence over 10, 100 and FRAMES frames.
# Needs GNU time (/usr/bin/time) and about 2 minutes on 2 cores.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(cd "$here/../.." && pwd)
doc="$repo/docs/sequences.md"
frames=${1:-1000}
mapfile -t pics < <("$here/render.sh" office office-dim4)
venv=${VISMATCH_VENV:-$repo/.venv}
bin=$(echo "$venv"/lib/python*/site-packages/pyradiance/bin)
cd "$repo"
cargo build --release --bin vismatch --example sequences >&2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
before=$(cut -d' ' -f1-3 /proc/loadavg)
target/release/examples/sequences docs > "$tmp/tables.md"
for key in NOISE LAMP STEP; do
	python3 - "$tmp/tables.md" "$key" > "$tmp/$key.md" <<'PY'
import sys
text, key = open(sys.argv[1]).read(), sys.argv[2]
start, end = f"<!-- {key} START -->", f"<!-- {key} END -->"
print(text[text.index(start) + len(start):text.index(end)].strip())
PY
	python3 "$here/replace_table.py" "$doc" "$tmp/$key.md" "$key"
done

# Scale.
"$bin/pfilt" -x 1024 -y 768 -1 "${pics[0]}" > "$tmp/a.hdr"
"$bin/pfilt" -x 1024 -y 768 -1 "${pics[1]}" > "$tmp/b.hdr"
mkdir -p "$tmp/bright" "$tmp/dim" "$tmp/long" "$tmp/out"
for ((i = 0; i < 100; i++)); do
	ln -s "$tmp/a.hdr" "$(printf '%s/bright/f%05d.hdr' "$tmp" "$i")"
	ln -s "$tmp/b.hdr" "$(printf '%s/dim/f%05d.hdr' "$tmp" "$i")"
done
for ((i = 0; i < frames; i++)); do
	src=a; (( (i / 250) % 2 == 1 )) && src=b
	ln -s "$tmp/$src.hdr" "$(printf '%s/long/f%05d.hdr' "$tmp" "$i")"
done
vm="$repo/target/release/vismatch"
# One run: seconds and peak resident memory (MiB) of `vismatch ARGS...`.
measure() {
	/usr/bin/time -f '%e %M' -o "$tmp/time" "$vm" "$@" --quiet --force
	read -r secs kib < "$tmp/time"
	echo "$secs $((kib / 1024))"
}
fps() { echo "scale=1; $1 / $2" | bc; }
rows=""
for set in bright dim; do
	name="the office"; [[ $set == dim ]] && name="the office dimmed (blur and colour loss apply)"
	read -r seq mem < <(measure "$tmp/$set"/*.hdr --out-dir "$tmp/out" --sequence)
	read -r own _ < <(measure "$tmp/$set"/*.hdr --out-dir "$tmp/out")
	read -r seq4 mem4 < <(measure "$tmp/$set"/*.hdr --out-dir "$tmp/out" --sequence --jobs 4)
	start=$(date +%s.%N)
	for f in "$tmp/$set"/*.hdr; do "$vm" "$f" -o "$tmp/out/one.png"; done
	one=$(printf '%.2f' "$(echo "$(date +%s.%N) - $start" | bc)")
	rows+="| $name | \`IN... --out-dir DIR --sequence\` | 100 | ${seq} s | $(fps 100 "$seq") | ${mem} MiB |"$'\n'
	rows+="| | \`IN... --out-dir DIR\` (each frame on its own) | 100 | ${own} s | $(fps 100 "$own") | |"$'\n'
	rows+="| | \`IN -o OUT\`, one process a frame | 100 | ${one} s | $(fps 100 "$one") | |"$'\n'
	rows+="| | \`--sequence --jobs 4\` | 100 | ${seq4} s | $(fps 100 "$seq4") | ${mem4} MiB |"$'\n'
done
read -r _ mem10 < <(measure $(ls "$tmp"/long/*.hdr | head -n 10) --out-dir "$tmp/out" --sequence)
read -r seqn memn < <(measure "$tmp"/long/*.hdr --out-dir "$tmp/out" --sequence)
rows+="| both, in turns of 250 frames | \`--sequence\` | 10 | | | ${mem10} MiB |"$'\n'
rows+="| | \`--sequence\` | $frames | ${seqn} s | $(fps "$frames" "$seqn") | ${memn} MiB |"
cat > "$tmp/scale.md" <<MD
Release build, 1024×768 frames to 8-bit PNG, default options (\`--jobs 2\`):

| frames | run | count | time | frames a second | peak memory |
|---|---|---|---|---|---|
$rows

Memory stays flat: two frames are in flight whatever the length (four with \`--jobs 4\`), and
the state carried from frame to frame is the foveal levels and a histogram (kilobytes). One
command beats a process a frame by overlapping one frame's reading and writing with another's
stages; a sequence costs no more than its frames on their own (the middle step takes well under
a millisecond a frame).
MD
python3 "$here/replace_table.py" "$doc" "$tmp/scale.md" SCALE
"$here/stamp.sh" "$doc" "$before" tests/scenes/update-sequences-doc.sh
echo "update-sequences-doc.sh: $doc updated" >&2
