#!/usr/bin/env bash
# The test job: install, build (Release, warnings as errors) and run every test with ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
build="${UNSTUCK_BUILD_DIR:-build-test}"
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DUNSTUCK_WERROR=ON \
  -DUNSTUCK_BUILD_TESTS=ON "$@" >/dev/null
cmake --build "$build"
ctest --test-dir "$build" --output-on-failure -j2
