#!/usr/bin/env bash
# The test job: install, build (Release, warnings as errors) and run every test with ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
# The figure tests also load report.html in a browser and check SVGs with xmllint; with
# UNSTUCK_REQUIRE_CHROMIUM set they fail rather than skip if the browser is missing.
# python3, python3-venv and python3-dev build the Python package into a venv (below); its tests
# include the sweeps' (Dask, SALib, pyarrow, pandas: the package's test extra) and the
# calibration commands' (python tools/calibration.py).
# The live page (`unstuck view --live`, docs/viewer.md) needs the core built to WebAssembly by
# Emscripten (Debian's emscripten package): on unless UNSTUCK_WASM=OFF, and then its browser
# tests (tests/python/test_live.py) fail rather than skip if anything is missing.
wasm="${UNSTUCK_WASM:-ON}"
extra=(chromium libxml2-utils python3 python3-venv python3-dev)
[ "$wasm" = ON ] && extra+=(emscripten)
bash scripts/install-deps.sh "${extra[@]}"
export UNSTUCK_REQUIRE_CHROMIUM=1
if [ "$wasm" = ON ]; then export UNSTUCK_REQUIRE_WASM=1; else unset UNSTUCK_REQUIRE_WASM; fi
build="${UNSTUCK_BUILD_DIR:-build-test}"
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DUNSTUCK_WERROR=ON \
  -DUNSTUCK_BUILD_TESTS=ON -DUNSTUCK_WASM="$wasm" "$@" >/dev/null
cmake --build "$build"
# UNSTUCK_CTEST_EXCLUDE: a regex of tests to leave out (ctest -E), for CI's sanitizer job.
ctest_args=()
[[ -n "${UNSTUCK_CTEST_EXCLUDE:-}" ]] && ctest_args=(-E "$UNSTUCK_CTEST_EXCLUDE")
ctest --test-dir "$build" --output-on-failure -j2 "${ctest_args[@]}"
# UNSTUCK_SKIP_PYTHON=1 stops here: CI's sanitizer job, whose Python extension pip would build
# without the sanitizers, so that its tests would run the code the Release job's already ran.
if [[ -n "${UNSTUCK_SKIP_PYTHON:-}" ]]; then
  echo "tests/python skipped (UNSTUCK_SKIP_PYTHON)"
  exit 0
fi

# The Python package (pyproject.toml, docs/python.md): built with pip into a venv kept in the
# build directory (reused by later runs, its build incremental in $build/python; pip's cache
# keeps what it fetched from PyPI), then tests/python with that venv's pytest. The bit-equality
# tests run this build's CLI (UNSTUCK_BIN; with UNSTUCK_REQUIRE_BIN they fail rather than skip).
venv="$build/venv"
[ -x "$venv/bin/python" ] || python3 -m venv "$venv"
mapfile -t build_requires < <("$venv/bin/python" -c \
  'import tomllib; print("\n".join(tomllib.load(open("pyproject.toml", "rb"))["build-system"]["requires"]))')
"$venv/bin/python" -m pip install -q --disable-pip-version-check "${build_requires[@]}"
"$venv/bin/python" -m pip install -q --disable-pip-version-check --no-build-isolation \
  -C build-dir="$build/python" ".[test]"
status=0
UNSTUCK_BIN="$(cd "$build" && pwd)/unstuck" UNSTUCK_REQUIRE_BIN=1 \
  "$venv/bin/python" -m pytest tests/python -q -p no:cacheprovider || status=$?
if ((status != 0)); then
  echo "tests/python failed (pytest exit status $status)" >&2
  exit "$status"
fi
