#!/usr/bin/env bash
# Runs one libFuzzer target: run_fuzzer.sh BINARY SEEDS WORK, for FUZZ_SECONDS seconds
# (default 3). Every committed seed in SEEDS runs first, so a seed that once crashed stays a
# regression test. Inputs the fuzzer finds go to WORK/corpus (the build folder), never into
# the repository; a crashing, leaking or slow input is written to WORK/ and fails the run.
set -euo pipefail
binary=$1
seeds=$2
work=$3
seconds=${FUZZ_SECONDS:-3}
mkdir -p "$work/corpus"

# -timeout: one input taking 30 s is a hang. The parsers take milliseconds; the margin is for a
# loaded machine, where ASan's allocator once stalled a 1,000-byte input for 13 s.
# -rss_limit_mb: a reader holding 2 GB is a finding.
# Debian's llvm-14 installs the symbolizer under a versioned name only.
symbolizer=/usr/lib/llvm-14/bin/llvm-symbolizer
[ -x "$symbolizer" ] && export ASAN_SYMBOLIZER_PATH=${ASAN_SYMBOLIZER_PATH:-$symbolizer}
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
exec "$binary" -max_total_time="$seconds" -timeout=30 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$work/" "$work/corpus" "$seeds"
