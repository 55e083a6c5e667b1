#!/usr/bin/env bash
# Regenerate the measured table of docs/pcond-compat.md: renders (or reuses) the
# scenes, builds vismatch, compares its --map with pcond -x for each option pair,
# and replaces the text between the TABLE markers.
#
#   tests/scenes/update-compat-doc.sh
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(cd "$here/../.." && pwd)
venv=${VISMATCH_VENV:-$repo/.venv}
mapfile -t pics < <("$here/render.sh")
(cd "$repo" && cargo build --release --quiet)
export PATH="$venv/lib/python3.11/site-packages/pyradiance/bin:$PATH"
export VISMATCH_BIN="$repo/target/release/vismatch"
table=$(python3 "$here/compare_mapping.py" \
	--pair "::--contrast linear" \
	--pair "::--contrast linear --compat pcond" \
	--pair "-s::--contrast human" \
	--pair "-s::--contrast human --compat pcond" \
	"${pics[@]}")
human=$(python3 "$here/compare_mapping.py" --b vismatch-pcond \
	--pair="-h::-h" --pair="-v::-v" --pair="-a::-a" --pair="-c::-c" "${pics[@]}")
pictures=$(python3 "$here/compare_pictures.py" --pair=-h --pair=-v --pair=-a --pair=-c "${pics[@]}")
doc="$repo/docs/pcond-compat.md"
python3 - "$doc" "$table" "$human" "$pictures" <<'PY'
import sys
path = sys.argv[1]
text = open(path).read()
for key, table in zip(["TABLE", "HUMAN TABLE", "PICTURE TABLE"], sys.argv[2:]):
    a, b = f"<!-- {key} START -->", f"<!-- {key} END -->"
    head, rest = text.split(a, 1)
    _, tail = rest.split(b, 1)
    text = head + a + "\n" + table.strip() + "\n" + b + tail
open(path, "w").write(text)
PY
echo "updated $doc" >&2
