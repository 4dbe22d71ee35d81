#!/usr/bin/env bash
# Builds the live page's WebAssembly module (src/wasm: the simulation core and the scenario
# reader, with Debian's Emscripten) and checks under Node.js, with no browser, that trials end in
# the same state there as in `unstuck run`, bit for bit (docs/viewer.md, "The live page"; the
# browser tests, tests/python/test_live.py, check it in Chromium and Firefox).
# Needs: apt-get install emscripten (Debian 12: 3.1.6, with Node.js and node-acorn) and
# libtomlplusplus-dev, and a native build's CLI (build/unstuck, or UNSTUCK_BIN). The module's
# build goes to build-wasm/ (UNSTUCK_WASM_DIR), rebuilt where its sources changed.
set -euo pipefail
cd "$(dirname "$0")/.."
bin="${UNSTUCK_BIN:-build/unstuck}"
out="${UNSTUCK_WASM_DIR:-build-wasm}"
command -v emcmake >/dev/null || { echo "wasm-check: no emcmake (apt-get install emscripten)" >&2; exit 2; }
[ -x "$bin" ] || { echo "wasm-check: no $bin (build the CLI first)" >&2; exit 2; }
# Emscripten's JS optimizer needs acorn, which Debian ships in /usr/share/nodejs.
export NODE_PATH=/usr/share/nodejs${NODE_PATH:+:$NODE_PATH}
[ -f "$out/build.ninja" ] || emcmake cmake -S src/wasm -B "$out" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$out"
module="$out/unstuck_live.js"
echo "built $module ($(wc -c <"$module") bytes, the wasm inside)"
status=0
while read -r condition seed trial steps; do
  wasm=$(node src/wasm/final_state.js "$module" "$condition" "$seed" "$trial" "$steps")
  native=$("$bin" run --condition "$condition" --seed "$seed" --trial "$trial" \
    --max-steps "$steps" --trace - 2>/dev/null | tail -n 1)
  if python3 - "$wasm" "$native" <<'PY'; then
import sys
a = sys.argv[1].split(",")[:8]
b = sys.argv[2].split(",")[:8]
sys.exit(0 if len(a) == len(b) == 8 and all(float(x) == float(y) for x, y in zip(a, b)) else 1)
PY
    echo "same bits: $condition seed $seed trial $trial ($steps steps at most): $wasm"
  else
    echo "DIFFERENT: $condition seed $seed trial $trial: wasm $wasm, native $native" >&2
    status=1
  fi
done <<'TRIALS'
stasis+cyclic 1 96 1000000
reactive 1 21 1000000
random 1 0 1000000
stasis 1 4 1000000
stasis+noise 2 3 1000000
stasis+recurrence 1 5 200000
progress+recovery 1 2 200000
reward-timeout 1 7 200000
levy 3 1 200000
avoid-past 1 1 200000
TRIALS
exit "$status"
