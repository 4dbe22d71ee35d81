#!/usr/bin/env bash
# The test job: install, build (Release, warnings as errors) and run every test with ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
# The figure tests also load report.html in a browser and check SVGs with xmllint; with
# UNSTUCK_REQUIRE_CHROMIUM set they fail rather than skip if the browser is missing.
# python3 runs the calibration scripts' test (tests/calibration_scripts_test.py).
bash scripts/install-deps.sh chromium libxml2-utils python3
export UNSTUCK_REQUIRE_CHROMIUM=1
build="${UNSTUCK_BUILD_DIR:-build-test}"
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DUNSTUCK_WERROR=ON \
  -DUNSTUCK_BUILD_TESTS=ON "$@" >/dev/null
cmake --build "$build"
ctest --test-dir "$build" --output-on-failure -j2
