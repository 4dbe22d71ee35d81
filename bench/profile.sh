#!/usr/bin/env bash
# Where an agent-step's instructions go, by stage (docs/performance.md, "Where a step's
# instructions go"): callgrind's inclusive counts of the step's stages, which a profiling build
# (-DUNSTUCK_PROFILE_STAGES: every stage and costly kernel a function of its own) keeps apart,
# beside the total of the Release build itself (everything inlined, as shipped).
#   bash bench/profile.sh [STEPS]        default 200000 agent-steps per cell
# Cells: stasis+cyclic, widths 1, 4 (native AVX2) and 8 (portable; the native 8-lane code needs
# AVX-512, which valgrind does not run), the paper arena and seed 1 of each generated family.
# Instruction counts do not depend on the machine's load. UNSTUCK_BUILD_DIR (default build) is
# the Release build; build-prof the profiling one.
set -euo pipefail
cd "$(dirname "$0")/.."
steps="${1:-200000}"
release="${UNSTUCK_BUILD_DIR:-build}"
prof="${UNSTUCK_PROFILE_BUILD_DIR:-build-prof}"
if [ -z "${UNSTUCK_PROFILE_NO_BUILD:-}" ]; then  # set: profile the binaries as they are
  cmake -S . -B "$release" -G Ninja -DCMAKE_BUILD_TYPE=Release -DUNSTUCK_BUILD_BENCH=ON >/dev/null
  cmake --build "$release" --target unstuck_profile >/dev/null
  cmake -S . -B "$prof" -G Ninja -DCMAKE_BUILD_TYPE=Release -DUNSTUCK_BUILD_BENCH=ON \
    "-DCMAKE_CXX_FLAGS=-DUNSTUCK_PROFILE_STAGES" >/dev/null
  cmake --build "$prof" --target unstuck_profile >/dev/null
fi
out="${UNSTUCK_PROFILE_OUT:-}"  # set: keep the callgrind files and listings there
if [ -z "$out" ]; then
  out="$(mktemp -d)"
  trap 'rm -rf "$out"' EXIT
fi
mkdir -p "$out"
count() {  # count BUILD FAMILY LANES [portable] -> callgrind_annotate's inclusive table
  local tag="$(basename "$1")-$2-$3${4:+-$4}"
  valgrind --tool=callgrind --callgrind-out-file="$out/$tag.cg" \
    --toggle-collect='*run_steps*' --toggle-collect='*run_batch_steps*' \
    "$1/bench/unstuck_profile" "$2" "$3" "$steps" stasis+cyclic ${4:-} >/dev/null 2>&1
  callgrind_annotate --inclusive=yes --threshold=100 "$out/$tag.cg" >"$out/$tag.txt"
}
cells=()
for family in paper box-canyon maze clutter rooms; do
  for lanes in 1 4 8; do
    p=""; [ "$lanes" = 8 ] && p=portable
    count "$release" "$family" "$lanes" $p
    count "$prof" "$family" "$lanes" $p
    cells+=("$family-$lanes${p:+-$p}")
  done
done
python3 bench/profile_table.py "$out" "$(basename "$release")" "$(basename "$prof")" "$steps" \
  "${cells[@]}"
