#!/usr/bin/env bash
# Render the vismatch test scenes with RADIANCE (pyradiance's binaries).
#
#   tests/scenes/render.sh            render every scene (only those not in the cache)
#   tests/scenes/render.sh office     render the named scene(s) only
#   tests/scenes/render.sh --list     list the scene names
#
# Prints the path of each picture on stdout, one a line, in the order asked;
# progress and each picture's luminance range (cd/m2) go to stderr.
#
# Environment:
#   VISMATCH_VENV         venv holding pyradiance (default <repo>/.venv; made if missing)
#   VISMATCH_SCENE_CACHE  where pictures go (default ~/.cache/vismatch-scenes)
#   VISMATCH_JOBS         scenes rendered at once (default 2)
#
# Pictures are <cache>/<scene>-<hash>.hdr; the hash covers the scene's files (the
# .rad, every file it names, transitively, and the view), the render options, the
# pipeline below and the pyradiance version, so a re-run renders only what changed.
#
# Each render: oconv -f (a frozen octree, holding the whole scene); an overture
# rpict at 1/4 size that fills an ambient cache; the picture at twice the size with
# that cache; pfilt down by 2 (anti-aliasing).
# rpict's default -u- (correlated quasi-Monte Carlo sampling) makes a render
# repeatable: the same inputs give the same picture, byte for byte apart from the
# CAPDATE/GMT header lines (checked here, also with two renders running at once).
#
# Measured time for the whole set from an empty cache (RADIANCE 6.0a from pyradiance
# 1.3.1, VISMATCH_JOBS=2, 2 cores): 2 to 2 1/4 min wall, 3 1/2 min of CPU; 4 min 45 s
# wall while other builds loaded the cores (load average 4-5).  Each office render
# is about 35 s, lamps 15 s, panel 18 s, tiny-sources 29 s.
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(cd "$here/../.." && pwd)
venv=${VISMATCH_VENV:-$repo/.venv}
cache=${VISMATCH_SCENE_CACHE:-$HOME/.cache/vismatch-scenes}
jobs=${VISMATCH_JOBS:-2}
pyradiance_version=1.3.1

# The scenes: name, view file, final size, rpict options.  The .rad is <name>.rad.
scene_table() {
	cat <<'EOF'
office          office.vf          512 384  -ab 2 -ad 512 -as 256 -aa .15 -ar 512 -lw 2e-3
office-dim2     office.vf          512 384  -ab 2 -ad 512 -as 256 -aa .15 -ar 512 -lw 2e-3
office-dim4     office.vf          512 384  -ab 2 -ad 512 -as 256 -aa .15 -ar 512 -lw 2e-3
office-fisheye  office-fisheye.vf  512 512  -ab 2 -ad 512 -as 256 -aa .15 -ar 512 -lw 2e-3
lamps           lamps.vf           512 384  -ab 1 -ad 512 -as 128 -aa .12 -ar 128 -dt .2 -dc .25 -ds 0
panel           panel.vf           512 384  -ab 1 -ad 512 -as 128 -aa .12 -ar 128 -dt .2 -dc .25
tiny-sources    tiny-sources.vf    512 384  -ab 1 -ad 256 -as 64 -aa .15 -ar 256 -dt .2 -dc .25
EOF
}
# Fixed steps, part of the hash: overture size divisor, final oversampling, pixel options.
pipeline="oconv -f; overture/4 final*2 -ps 2 -pt .05 -pj .6 | pfilt -1 -x /2 -y /2 -r .6"

die() { echo "render.sh: $*" >&2; exit 1; }

# ---------------------------------------------------------------- RADIANCE
ensure_venv() {
	if ! "$venv/bin/python" -c "import importlib.metadata as m, sys; sys.exit(m.version('pyradiance') != '$pyradiance_version')" 2>/dev/null; then
		echo "render.sh: installing pyradiance==$pyradiance_version into $venv" >&2
		python3 -m venv "$venv"
		"$venv/bin/pip" install --quiet "pyradiance==$pyradiance_version" >&2
	fi
	local pkg
	pkg=$("$venv/bin/python" -c "import os, pyradiance; print(os.path.dirname(pyradiance.__file__))")
	export PATH="$pkg/bin:$PATH"          # pcond runs pfilt by name
	export RAYPATH=".:$pkg/lib"
}

# ---------------------------------------------------------------- hashing
# Files a scene depends on: the given files and every existing file they name
# (tokens ending in .rad .cal .fmt .dat), transitively; paths relative to $here.
deps() {
	local -A seen=()
	local queue=("$@") f t
	while ((${#queue[@]})); do
		f=${queue[0]}; queue=("${queue[@]:1}")
		[[ -n ${seen[$f]:-} || ! -f $here/$f ]] && continue
		seen[$f]=1
		echo "$f"
		while read -r t; do queue+=("$t"); done < <(grep -oE '[A-Za-z0-9_./-]+\.(rad|cal|fmt|dat)' "$here/$f" || true)
	done
}

scene_hash() { # name vf w h opts
	local name=$1 vf=$2 w=$3 h=$4 opts=$5 f
	{
		echo "pyradiance $pyradiance_version"
		echo "size $w $h"; echo "options $opts"; echo "pipeline $pipeline"
		for f in $(deps "$name.rad" "$vf" | sort); do echo "== $f"; cat "$here/$f"; done
	} | sha256sum | cut -c1-12
}

# ---------------------------------------------------------------- rendering
render_one() { # name vf w h opts out
	local name=$1 vf=$2 w=$3 h=$4 opts=$5 out=$6
	local tmp; tmp=$(mktemp -d "${TMPDIR:-/tmp}/vismatch-render.XXXXXX")
	local t0=$SECONDS
	# oconv runs here (the .rad files name their parts relative to this directory);
	# rpict runs in $tmp, finding .cal files through RAYPATH, so that the picture's
	# header names no temporary path and is the same from run to run.
	(
		cd "$here" && oconv -f "$name.rad" > "$tmp/scene.oct" && cp "$vf" "$tmp/" && cd "$tmp"
		export RAYPATH="$here:$RAYPATH"
		# shellcheck disable=SC2086  # $opts is a list of options
		rpict -vf "$vf" -x $((w / 4)) -y $((h / 4)) $opts -af scene.amb scene.oct > /dev/null
		# shellcheck disable=SC2086
		rpict -vf "$vf" -x $((w * 2)) -y $((h * 2)) $opts -ps 2 -pt .05 -pj .6 -af scene.amb scene.oct \
			| pfilt -1 -x /2 -y /2 -r .6 > pic.hdr
	) 2> "$tmp/log" || { cat "$tmp/log" >&2; rm -rf "$tmp"; die "$name: render failed"; }
	mv "$tmp/pic.hdr" "$out"
	rm -rf "$tmp"
	echo "render.sh: $name rendered in $((SECONDS - t0)) s" >&2
}

# min, 1st percentile, median, 99th percentile, max of 179*(.265R+.670G+.065B)
lum_range() {
	pvalue -h -H -b -d "$1" | awk '{print 179*$1}' | sort -g | awk '
		{ v[NR] = $1 }
		END { printf "min %.3g  p01 %.3g  median %.3g  p99 %.3g  max %.3g cd/m2 (%d px)\n",
			v[1], v[int(NR*.01)+1], v[int(NR*.5)+1], v[int(NR*.99)+1], v[NR], NR }'
}

main() {
	if [[ ${1:-} == --list ]]; then scene_table | awk '{print $1}'; return; fi
	local wanted=("$@")
	((${#wanted[@]})) || mapfile -t wanted < <(scene_table | awk '{print $1}')
	ensure_venv
	mkdir -p "$cache"
	local t0=$SECONDS name vf w h opts line hash out outs=() running=0
	for name in "${wanted[@]}"; do
		line=$(scene_table | awk -v n="$name" '$1 == n') || true
		[[ -n $line ]] || die "unknown scene '$name' (try --list)"
		read -r _ vf w h opts <<< "$line"
		hash=$(scene_hash "$name" "$vf" "$w" "$h" "$opts")
		out="$cache/$name-$hash.hdr"
		outs+=("$out")
		[[ -s $out ]] && continue
		echo "render.sh: rendering $name -> $out" >&2
		render_one "$name" "$vf" "$w" "$h" "$opts" "$out" &
		if ((++running >= jobs)); then wait -n || die "a render failed"; ((running--)); fi
	done
	while ((running > 0)); do wait -n || die "a render failed"; ((running--)); done
	echo "render.sh: done in $((SECONDS - t0)) s" >&2
	for out in "${outs[@]}"; do
		echo "render.sh: $(basename "$out"): $(lum_range "$out")" >&2
		echo "$out"
	done
}

main "$@"
