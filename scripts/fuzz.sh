#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (ASan + UBSan, in build-fuzz) and runs each one from
# its committed seed corpus for SECONDS seconds (default 60). New inputs go to build-fuzz/work/,
# crashes to build-fuzz/crash-*; a crash fails the script. See docs/robustness.md.
#   scripts/fuzz.sh [SECONDS] [TARGET...]     TARGET: scenario_toml, detect_log (default: both)
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-60}"
shift || true
targets=("$@")
((${#targets[@]})) || targets=(scenario_toml detect_log)
build="${UNSTUCK_FUZZ_BUILD_DIR:-build-fuzz}"
bash scripts/install-deps.sh clang libclang-rt-14-dev
CC=clang CXX=clang++ cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DUNSTUCK_BUILD_FUZZ=ON -DUNSTUCK_BUILD_TESTS=OFF >/dev/null
for target in "${targets[@]}"; do
  cmake --build "$build" --target "${target}_fuzz"
done
for target in "${targets[@]}"; do
  work="$build/work/$target"
  mkdir -p "$work"
  echo "== fuzzing $target for $seconds s"
  log="$build/fuzz-$target.log"
  if ! "$build/fuzz/${target}_fuzz" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
      -dict="fuzz/$target.dict" -print_final_stats=1 -artifact_prefix="$build/" \
      "$work" "fuzz/corpus/$target" >"$log" 2>&1; then
    grep -v -E '^#[0-9]+' "$log" | tail -40
    echo "fuzzing $target failed: the input is in $build/crash-* (log: $log)"
    exit 1
  fi
  grep -E '^(Done|stat::number_of_executed_units|stat::average_exec_per_sec)' "$log"
done
