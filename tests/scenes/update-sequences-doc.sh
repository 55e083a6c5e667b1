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
mkdir -p "$tmp/in" "$tmp/out"
for ((i = 0; i < frames; i++)); do
	src=a; (( (i / 50) % 2 == 1 )) && src=b
	ln -s "$tmp/$src.hdr" "$(printf '%s/in/f%05d.hdr' "$tmp" "$i")"
done
vm="$repo/target/release/vismatch"
first() { ls "$tmp"/in/*.hdr | head -n "$1"; }
# One run: seconds and peak resident memory (MiB) of `vismatch ARGS...`.
measure() {
	/usr/bin/time -f '%e %M' -o "$tmp/time" "$vm" "$@" --quiet --force
	read -r secs kib < "$tmp/time"
	echo "$secs $((kib / 1024))"
}
read -r seq100 mem100 < <(measure $(first 100) --out-dir "$tmp/out" --sequence)
read -r own100 _ < <(measure $(first 100) --out-dir "$tmp/out")
read -r seq4 mem4 < <(measure $(first 100) --out-dir "$tmp/out" --sequence --jobs 4)
start=$(date +%s.%N)
for f in $(first 100); do "$vm" "$f" -o "$tmp/out/one.png"; done
one100=$(printf '%.2f' "$(echo "$(date +%s.%N) - $start" | bc)")
read -r _ mem10 < <(measure $(first 10) --out-dir "$tmp/out" --sequence)
read -r seqn memn < <(measure $(first "$frames") --out-dir "$tmp/out" --sequence)
fps() { echo "scale=1; $1 / $2" | bc; }
cpu=$(grep -m1 'model name' /proc/cpuinfo | sed 's/.*: //')
cat > "$tmp/scale.md" <<MD
Measured by \`tests/scenes/update-sequences-doc.sh\` on $(nproc) cores ($cpu), release build,
1024×768 frames to 8-bit PNG, default options (\`--jobs 2\`):

| run | frames | time | frames a second | peak memory |
|---|---|---|---|---|
| \`vismatch IN... --out-dir DIR --sequence\` | 100 | ${seq100} s | $(fps 100 "$seq100") | ${mem100} MiB |
| \`vismatch IN... --out-dir DIR\` (each frame on its own) | 100 | ${own100} s | $(fps 100 "$own100") | |
| \`vismatch IN -o OUT\`, one process a frame | 100 | ${one100} s | $(fps 100 "$one100") | |
| \`--sequence --jobs 4\` | 100 | ${seq4} s | $(fps 100 "$seq4") | ${mem4} MiB |
| \`--sequence\` | 10 | | | ${mem10} MiB |
| \`--sequence\` | $frames | ${seqn} s | $(fps "$frames" "$seqn") | ${memn} MiB |

Memory stays flat: two frames are in flight whatever the length (four with \`--jobs 4\`), and
the state carried from frame to frame is the foveal levels and a histogram (kilobytes). Half
the frames are the dimmed office, where the blur and the colour loss apply.
MD
python3 "$here/replace_table.py" "$doc" "$tmp/scale.md" SCALE
echo "update-sequences-doc.sh: $doc updated" >&2
