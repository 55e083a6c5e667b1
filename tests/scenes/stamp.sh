#!/usr/bin/env bash
# Writes when, where and at which commit a document's figures were measured into the document,
# between its `<!-- MEASURED START -->` and `<!-- MEASURED END -->` markers, so a figure never
# outlives the record of the state it was taken in. Called by the update-*-doc.sh scripts at the
# end of their measurements:
#
#   tests/scenes/stamp.sh DOC "LOAD AVERAGE BEFORE" SCRIPT
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
doc=$1 before=$2 script=$3
# The commit, and whether anything but the documents (which the scripts rewrite) differs from it.
commit=$(git -C "$here" rev-parse --short HEAD 2>/dev/null || echo unknown)
if ! git -C "$here/../.." diff --quiet HEAD -- . ':(exclude)docs' 2>/dev/null; then
	commit="$commit with uncommitted changes"
fi
cpu=$(grep -m1 'model name' /proc/cpuinfo | sed 's/.*: //; s/  */ /g')
mem=$(awk '/MemTotal/ { printf "%.0f", $2 / 1048576 }' /proc/meminfo)
after=$(cut -d' ' -f1-3 /proc/loadavg)
block=$(mktemp)
trap 'rm -f "$block"' EXIT
cat > "$block" <<MD
Measured by \`$script\` at commit \`$commit\` on $(date -u '+%Y-%m-%d %H:%M') UTC:
$(nproc) cores ($cpu, $mem GiB), load average (1, 5, 15 min) $before when it started and
$after when it ended. Compare ratios within a table, not absolute times.
MD
python3 "$here/replace_table.py" "$doc" "$block" MEASURED
