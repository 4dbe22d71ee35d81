#!/usr/bin/env bash
# The main job: install, build (Release), and reproduce the paper's Table 1 and figures into
# results/ (or the directory given as $1). Extra arguments go to `unstuck reproduce`.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DUNSTUCK_BUILD_TESTS=OFF >/dev/null
cmake --build build --target unstuck
out="${1:-results}"
shift || true
./build/unstuck reproduce --out "$out" "$@"
