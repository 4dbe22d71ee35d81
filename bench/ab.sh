#!/usr/bin/env bash
# A/B timing of builds in one run on this machine, interleaved (every repetition runs each build
# once, in turn), medians over the repetitions (docs/performance.md, "A/B").
#   bash bench/ab.sh REPS BUILD_DIR...     e.g. bash bench/ab.sh 5 /work/wt/ab/build build
# Each BUILD_DIR holds a Release build of unstuck and bench/unstuck_bench. Per build and
# repetition: the stasis+cyclic agent-step in 4 lanes and at width 1 (CPU time, ns), `unstuck
# reproduce` with the defaults (process wall time and the simulation's wall_seconds, s), and
# `unstuck benchmark --families box-canyon,maze,clutter,rooms --arenas 2 --trials 16
# --max-steps 50000` (user + system CPU time, s). Prints one line per measurement and a table of
# medians with each build's ratio to the first.
set -euo pipefail
reps="$1"
shift
builds=("$@")
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
log="$tmp/log"
: >"$log"
for ((r = 1; r <= reps; ++r)); do
  for b in "${builds[@]}"; do
    # Fresh copies of the binaries each repetition: on this machine the same bytes run up to
    # 10 % apart from one file to another (where their pages fall), so a build's median is taken
    # over several files, not one.
    bin="$tmp/bin"
    rm -rf "$bin"
    mkdir -p "$bin/bench"
    cp "$b/unstuck" "$bin/unstuck"
    cp "$b/bench/unstuck_bench" "$bin/bench/unstuck_bench"
    "$bin/bench/unstuck_bench" --benchmark_format=json --benchmark_min_time=1 \
      --benchmark_filter='^BM_(AgentStep_stasis_cyclic|BatchAgentStep_stasis_cyclic<4>)$' \
      >"$tmp/bench.json" 2>/dev/null
    python3 - "$tmp/bench.json" "$b" >>"$log" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
for x in d["benchmarks"]:
    if x["name"] == "BM_AgentStep_stasis_cyclic":
        print(sys.argv[2], "step1_ns", x["cpu_time"])
    else:
        print(sys.argv[2], "step4_ns", x["per_agent_step"] * 1e9)
PY
    rm -rf "$tmp/rep"
    /usr/bin/time -f "%e %U %S" -o "$tmp/time" "$bin/unstuck" reproduce --out "$tmp/rep" >/dev/null
    read -r wall user sys <"$tmp/time"
    sim=$(python3 -c "import json; print(json.load(open('$tmp/rep/results.json'))['wall_seconds'])")
    echo "$b reproduce_wall_s $wall" >>"$log"
    echo "$b reproduce_sim_s $sim" >>"$log"
    echo "$b reproduce_cpu_s $(python3 -c "print($user + $sys)")" >>"$log"
    rm -rf "$tmp/bm"
    /usr/bin/time -f "%e %U %S" -o "$tmp/time" "$bin/unstuck" benchmark \
      --families box-canyon,maze,clutter,rooms --arenas 2 --trials 16 --max-steps 50000 \
      --out "$tmp/bm" >/dev/null
    read -r wall user sys <"$tmp/time"
    echo "$b benchmark_cpu_s $(python3 -c "print($user + $sys)")" >>"$log"
    echo "$b benchmark_wall_s $wall" >>"$log"
    tail -n 7 "$log"
  done
  echo "repetition $r done, load $(cut -d' ' -f1-3 /proc/loadavg)"
done
python3 - "$log" "${builds[@]}" <<'PY'
import statistics, sys
log, builds = sys.argv[1], sys.argv[2:]
values = {}
for line in open(log):
    b, key, v = line.split()
    values.setdefault(key, {}).setdefault(b, []).append(float(v))
print("| measurement | " + " | ".join(builds) + " | " +
      " | ".join(f"ratio {b} / {builds[0]}" for b in builds[1:]) + " |")
print("| --- |" + " ---: |" * (2 * len(builds) - 1))
for key, per in values.items():
    med = [statistics.median(per[b]) for b in builds]
    print(f"| {key} | " + " | ".join(f"{m:.4g}" for m in med) + " | " +
          " | ".join(f"{m / med[0]:.3f}" for m in med[1:]) + " |")
PY
