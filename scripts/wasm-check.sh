#!/usr/bin/env bash
# Builds the simulation core (src/core) to WebAssembly with Debian's Emscripten and checks that
# trials end in the same state there (run by Node.js) as in `unstuck run`, bit for bit: the
# groundwork of a live page (docs/viewer.md, "Not there yet"). Not part of CI.
# Needs: apt-get install emscripten (Debian 12: 3.1.6, with Node.js and node-acorn), and a
# native build's CLI (build/unstuck, or UNSTUCK_BIN). Output in build-wasm/ (UNSTUCK_WASM_DIR).
set -euo pipefail
cd "$(dirname "$0")/.."
bin="${UNSTUCK_BIN:-build/unstuck}"
out="${UNSTUCK_WASM_DIR:-build-wasm}"
command -v em++ >/dev/null || { echo "wasm-check: no em++ (apt-get install emscripten)" >&2; exit 2; }
[ -x "$bin" ] || { echo "wasm-check: no $bin (build the CLI first)" >&2; exit 2; }
mkdir -p "$out"
# The core but stats.cpp (Boost's distributions: the experiment's tests, not a trial) and the
# x86 instruction-set files (a WebAssembly build has no native lanes; the portable copy is in).
sources=()
for f in src/core/*.cpp; do
  case "$f" in src/core/stats.cpp | src/core/step_avx2.cpp | src/core/step_avx512.cpp) ;;
    *) sources+=("$f") ;; esac
done
# Emscripten's JS optimizer needs acorn, which Debian ships in /usr/share/nodejs.
NODE_PATH=/usr/share/nodejs${NODE_PATH:+:$NODE_PATH} em++ -std=c++20 -O2 -ffp-contract=off \
  -include src/wasm/compat.hpp -Iinclude -Isrc/core "${sources[@]}" src/wasm/final_state.cpp \
  -sSINGLE_FILE=1 -sALLOW_MEMORY_GROWTH=1 -o "$out/final_state.js"
echo "built $out/final_state.js ($(wc -c <"$out/final_state.js") bytes, the wasm inside)"
status=0
while read -r condition seed trial steps; do
  wasm=$(node "$out/final_state.js" "$condition" "$seed" "$trial" "$steps")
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
