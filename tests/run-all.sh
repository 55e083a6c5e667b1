#!/usr/bin/env bash
# Every test of vismatch, on a machine with the Rust toolchain, Python 3 and (for the rest) apt:
# installs what the tests need, then runs them all.
#   - RADIANCE (pyradiance 1.3.1 from PyPI, into .venv): the conformance suite against the real
#     pcond, the auto-effects scenes, pcond -x and the other checks against RADIANCE's tools;
#   - GNU parallel, Chromium, Slurm (slurm-wlm, munge) from apt: the farm recipes of
#     docs/sequences.md under parallel and on a real one-node Slurm, the HTML report in a browser;
#   - the Python package (crates/vismatch-py) with pytest, pillow and matplotlib, into .venv.
# Then `cargo test --workspace` and the Python tests. What cannot be installed here (no root for
# apt, no network) is named with the tests it leaves out, and the rest still runs; under CI
# (CI set) a part that cannot be installed fails the run instead.
# `cargo test --workspace` alone is the quick path: README.md says what it leaves out.
set -euo pipefail
cd "$(dirname "$0")/.."

skipped=()
# A part that cannot be set up: named, with the tests it costs; fatal under CI.
skip() {
	echo "run-all: cannot $1, so $2 will not run" >&2
	if [[ -n ${CI:-} ]]; then
		echo "run-all: CI must run every test" >&2
		exit 1
	fi
	skipped+=("$2")
}

venv=${VISMATCH_VENV:-$PWD/.venv}
export VISMATCH_VENV=$venv
if ! "$venv/bin/python" -c "import pyradiance" 2>/dev/null; then
	if ! { python3 -m venv "$venv" && "$venv/bin/pip" install --quiet pyradiance==1.3.1; }; then
		skip "install pyradiance 1.3.1 from PyPI into $venv" \
			"the checks against RADIANCE's pcond (tests/conformance, pcond -x, the auto-effects scenes)"
	fi
fi

# Debian's packages, each for the tests it serves.
declare -A serves=(
	[parallel]="the GNU parallel farm recipe (tests/sequences.rs)"
	[chromium]="the HTML report in a browser (tests/report.rs)"
	[slurmctld]="the Slurm recipe on a real Slurm (tests/sequences.rs)"
	[munged]="the Slurm recipe on a real Slurm (tests/sequences.rs)"
	[man]="the man page's rendering (tests/cli.rs)"
)
declare -A package=([parallel]=parallel [chromium]=chromium [slurmctld]=slurm-wlm [munged]=munge
	[man]=man-db)
missing=()
for cmd in parallel chromium slurmctld munged man; do
	command -v "$cmd" >/dev/null || PATH=$PATH:/usr/sbin:/sbin command -v "$cmd" >/dev/null ||
		missing+=("$cmd")
done
if ((${#missing[@]})); then
	packages=()
	for cmd in "${missing[@]}"; do packages+=("${package[$cmd]}"); done
	sudo=() why=""
	if ! command -v apt-get >/dev/null; then
		why="no apt-get on this machine"
	elif [[ $(id -u) != 0 ]]; then
		sudo=(sudo -n)
		sudo -n true 2>/dev/null || why="apt-get needs root or password-less sudo"
	fi
	if [[ -z $why ]] && ! { "${sudo[@]}" apt-get update -qq >/dev/null &&
		DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -qq \
			"${packages[@]}" >/dev/null; }; then
		why="apt-get failed (no network?)"
	fi
	if [[ -n $why ]]; then
		for cmd in "${missing[@]}"; do
			skip "install ${package[$cmd]}: $why" "${serves[$cmd]}"
		done
	fi
fi

if "$venv/bin/python" -c "import pyradiance" 2>/dev/null; then
	pyrad=$("$venv/bin/python" -c "import os, pyradiance; print(os.path.dirname(pyradiance.__file__))")
	export VISMATCH_RADIANCE_BIN="$pyrad/bin"
	export PATH="$VISMATCH_RADIANCE_BIN:$PATH"
	export RAYPATH=".:$pyrad/lib"
fi

cargo test --workspace

# The Python package, built into the same venv, and its tests.
if "$venv/bin/pip" install --quiet ./crates/vismatch-py pytest pillow matplotlib; then
	"$venv/bin/python" -m pytest crates/vismatch-py/tests -q
else
	skip "build the Python package into $venv" "the Python tests (crates/vismatch-py/tests)"
fi

if ((${#skipped[@]})); then
	echo "run-all: passed, but these did not run:" >&2
	printf '  - %s\n' "${skipped[@]}" | sort -u >&2
fi
