#!/usr/bin/env bash
# A/B of the whole benchmark's CPU time, builds interleaved (every repetition runs each build
# once, in turn), with its rows compared (docs/performance.md, "A/B").
#   bash bench/ab_benchmark.sh REPS BUILD_DIR...    e.g. bash bench/ab_benchmark.sh 3 /work/wt/base/build build
# Each BUILD_DIR holds a Release build of unstuck. Per build and repetition: `unstuck benchmark
# --families box-canyon,maze,clutter,rooms --arenas 4 --trials 64 --max-steps 200000`, every
# condition, on all cores; user + system CPU time and wall time (s). Prints one line a run, then
# each build's median CPU time and ratio to the first build's, and whether its benchmark.json rows
# and statistics equal the first build's on the fields both write (the output directory and the
# timings left out; a newer build records more, such as each row's settings).
# UNSTUCK_AB_ARGS replaces the benchmark's size flags (a quick check: "--arenas 1 --trials 4
# --max-steps 20000").
set -euo pipefail
reps="$1"
shift
builds=("$@")
size=${UNSTUCK_AB_ARGS:---arenas 4 --trials 64 --max-steps 200000}
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
for ((r = 1; r <= reps; ++r)); do
  for i in "${!builds[@]}"; do
    out="$tmp/$i-$r"
    # A fresh copy of the binary each run (bench/ab.sh says why).
    rm -f "$tmp/unstuck"
    cp "${builds[$i]}/unstuck" "$tmp/unstuck"
    # shellcheck disable=SC2086  # the size flags are words
    /usr/bin/time -f "%e %U %S" -o "$tmp/time" "$tmp/unstuck" benchmark \
      --families box-canyon,maze,clutter,rooms $size --out "$out" >/dev/null
    read -r wall user sys <"$tmp/time"
    cpu=$(python3 -c "print(round($user + $sys, 2))")
    echo "${builds[$i]} $r $cpu $wall" >>"$tmp/log"
    echo "${builds[$i]} repetition $r: CPU $cpu s, wall $wall s, load $(cut -d' ' -f1-3 /proc/loadavg)"
  done
done
python3 - "$tmp" "$reps" "${builds[@]}" <<'PY'
import json, statistics, sys
tmp, reps, builds = sys.argv[1], int(sys.argv[2]), sys.argv[3:]
cpu = {}
for line in open(f"{tmp}/log"):
    b, _, c, _ = line.split()
    cpu.setdefault(b, []).append(float(c))
skip = {"command", "wall_seconds"}
def load(i, r):
    return json.load(open(f"{tmp}/{i}-{r}/benchmark.json"))
def same(a, b):
    """Equal on the fields both builds write (a newer build may record more: its settings)."""
    for k in (a.keys() & b.keys()) - skip:
        if k == "rows":
            if len(a[k]) != len(b[k]):
                return False
            for x, y in zip(a[k], b[k]):
                if any(x[f] != y[f] for f in (x.keys() & y.keys()) - skip):
                    return False
        elif a[k] != b[k]:
            return False
    return True
first = load(0, 1)
print("| build | CPU s, median (runs) | ratio | rows and statistics as the first build's |")
print("| --- | ---: | ---: | --- |")
base = statistics.median(cpu[builds[0]])
for i, b in enumerate(builds):
    equal = all(same(load(i, r), first) for r in range(1, reps + 1))
    runs = ", ".join(f"{c:g}" for c in cpu[b])
    m = statistics.median(cpu[b])
    print(f"| {b} | {m:g} ({runs}) | {m / base:.3f} | {'yes' if equal else 'NO'} |")
PY
