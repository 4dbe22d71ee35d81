#!/usr/bin/env bash
# Builds the Google Benchmark suite (Release) and runs it.
#   bash bench/run.sh            full run: 5 repetitions, medians (docs/performance.md)
#   bash bench/run.sh --smoke    CI smoke run: every benchmark once, briefly (a few seconds)
# Extra arguments go to the benchmark binary, e.g. --benchmark_filter=AgentStep.
# UNSTUCK_BUILD_DIR picks the build directory (default build-test, the one scripts/test.sh
# uses, so CI compiles only the benchmark itself).
set -euo pipefail
cd "$(dirname "$0")/.."
build="${UNSTUCK_BUILD_DIR:-build-test}"
smoke=0
if [ "${1:-}" = "--smoke" ]; then smoke=1; shift; fi
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DUNSTUCK_WERROR=ON \
  -DUNSTUCK_BUILD_BENCH=ON >/dev/null
cmake --build "$build" --target unstuck_bench
if ((smoke)); then
  "$build/bench/unstuck_bench" --benchmark_min_time=0.01 "$@"
else
  "$build/bench/unstuck_bench" --benchmark_repetitions=5 --benchmark_report_aggregates_only=true \
    "$@"
fi
