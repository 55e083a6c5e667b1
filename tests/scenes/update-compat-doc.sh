#!/usr/bin/env bash
# Regenerate the measured tables of docs/pcond-compat.md: renders (or reuses) the
# scenes, measures the paper mode's mapping against pcond -x and pcond's own
# sampling floor (compare_mapping.py), then runs the conformance test against the
# real pcond with VISMATCH_UPDATE_COMPAT_DOC=1, which writes its tables itself.
#
#   tests/scenes/update-compat-doc.sh
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(cd "$here/../.." && pwd)
venv=${VISMATCH_VENV:-$repo/.venv}
mapfile -t pics < <("$here/render.sh")
(cd "$repo" && cargo build --release --quiet)
bin=$("$venv/bin/python" -c "import os, pyradiance; print(os.path.join(os.path.dirname(pyradiance.__file__), 'bin'))")
export PATH="$bin:$PATH" VISMATCH_RADIANCE_BIN="$bin"
export VISMATCH_BIN="$repo/target/release/vismatch"
# pcond without -h simulates no human effect; vismatch's `auto` would (the paper mode by what it
# would visibly change, the pcond mode by check2do): off, so the rows compare the mappings' rules.
off="--veil off --acuity off --color off"
table=$(python3 "$here/compare_mapping.py" \
	--pair "::--contrast linear $off" \
	--pair "::--contrast linear --compat pcond $off" \
	--pair "-s::--contrast human $off" \
	--pair "-s::--contrast human --compat pcond $off" \
	"${pics[@]}")
sampling=$(python3 "$here/compare_mapping.py" --b pcond-flipped --pair="::" --pair="-s::-s" "${pics[@]}")
doc="$repo/docs/pcond-compat.md"
python3 - "$doc" "$table" "$sampling" <<'PY'
import sys
path = sys.argv[1]
text = open(path).read()
for key, table in zip(["TABLE", "SAMPLING TABLE"], sys.argv[2:]):
    a, b = f"<!-- {key} START -->", f"<!-- {key} END -->"
    head, rest = text.split(a, 1)
    _, tail = rest.split(b, 1)
    text = head + a + "\n" + table.strip() + "\n" + b + tail
open(path, "w").write(text)
PY
(cd "$repo" && VISMATCH_UPDATE_COMPAT_DOC=1 cargo test --release --quiet --test conformance)
echo "updated $doc" >&2
