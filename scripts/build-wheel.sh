#!/usr/bin/env bash
# A manylinux wheel of the Python package: `pip wheel` builds it on this machine, then
# `auditwheel repair` copies the shared libraries it links that no manylinux policy lets a wheel
# assume (Cairo and what Cairo links, for the env's render_mode="rgb_array") into the wheel and
# tags it with the oldest manylinux policy its symbols allow (glibc 2.36 on Debian 12:
# manylinux_2_36). auditwheel and patchelf come from PyPI into a venv of their own.
#
#   bash scripts/build-wheel.sh [OUT_DIR] [BUILD_DIR] [PYTHON]
#
# OUT_DIR (default dist/) receives the repaired wheel; BUILD_DIR (default build/python/wheel) is
# the extension's build directory, reused by later runs; PYTHON (default: the tools' venv) is
# the interpreter that builds, with the build requirements installed. scripts/test-floors.sh
# passes scripts/test.sh's build directory and venv, so nothing compiles again. Prints the
# wheel's path last.
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-dist}"
build_dir="${2:-build/python/wheel}"
tools="$PWD/build/wheel-tools"
builder="${3:-$tools/bin/python}"
[ -x "$tools/bin/python" ] || python3 -m venv "$tools"
mapfile -t build_requires < <("$tools/bin/python" -c \
  'import tomllib; print("\n".join(tomllib.load(open("pyproject.toml", "rb"))["build-system"]["requires"]))')
"$tools/bin/python" -m pip install -q --disable-pip-version-check "${build_requires[@]}" \
  "auditwheel>=6" patchelf
raw="build/wheel-raw"
rm -rf "$raw"
"$builder" -m pip wheel -q --disable-pip-version-check --no-deps --no-build-isolation \
  -C build-dir="$build_dir" -w "$raw" .
mkdir -p "$out"
rm -f "$out"/unstuck-*.whl
PATH="$tools/bin:$PATH" "$tools/bin/auditwheel" repair -w "$out" "$raw"/unstuck-*.whl >&2  # patchelf: the venv's
wheel=$(ls "$out"/unstuck-*.whl)
"$tools/bin/auditwheel" show "$wheel" >&2
echo "$wheel"
