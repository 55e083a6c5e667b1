#!/usr/bin/env bash
# Build one fuzz target with libFuzzer's coverage instrumentation and run it for a bounded time:
#   fuzz/run.sh radiance|pfm|pipeline SECONDS [extra libFuzzer options, e.g. -runs=10000000]
# Inputs are at most 4096 bytes (-max_len; later options override it): the seeds include a
# 587 KB picture, and libFuzzer would otherwise mutate inputs of that size, each a large decode.
# A run that stops itself prints its totals (-print_final_stats=1).
# Works on stable (the sanitizer-coverage flags are stable rustc options); cargo-fuzz with
# nightly (`cargo +nightly fuzz run TARGET -- -max_total_time=SECONDS`) is the usual way.
set -euo pipefail
cd "$(dirname "$0")"
target=${1:?usage: fuzz/run.sh TARGET SECONDS}
seconds=${2:-60}
shift $(( $# >= 2 ? 2 : $# ))
export RUSTFLAGS="--cfg fuzzing -Cpasses=sancov-module -Cllvm-args=-sanitizer-coverage-level=4 \
-Cllvm-args=-sanitizer-coverage-inline-8bit-counters -Cllvm-args=-sanitizer-coverage-pc-table \
-Cllvm-args=-sanitizer-coverage-trace-compares -Cdebug-assertions -Coverflow-checks"
# An explicit --target keeps RUSTFLAGS off build scripts and proc macros (as cargo-fuzz does).
triple=$(rustc -vV | sed -n 's/^host: //p')
cargo build --release --target "$triple" --bin "$target"
corpus="corpus/$target"
mkdir -p "$corpus" "artifacts/$target"
# Seed the readers with the committed corpus (valid and invalid files of their format).
case "$target" in
	radiance) find ../tests/data -name '*.hdr' -exec cp -n {} "$corpus/" \; ;;
	pfm) find ../tests/data -name '*.pfm' -exec cp -n {} "$corpus/" \; ;;
esac
exec "target/$triple/release/$target" -max_total_time="$seconds" -max_len=4096 -print_final_stats=1 \
	-artifact_prefix="artifacts/$target/" "$@" "$corpus"
