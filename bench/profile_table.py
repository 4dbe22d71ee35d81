"""The stage table of bench/profile.sh from callgrind_annotate's inclusive listings.

Each stage is the inclusive count of its function(s) in the profiling build, per agent-step;
"other" parts are a stage's count less the kernels named beside it; bookkeeping is the stepping
loop's count less the five stages (the step's own selects and masks, the batch's call, the
driver's restarts). "release" is the stepping loop's count in the Release build, as shipped.
"""
import re
import sys
from pathlib import Path


def inclusive(path):
    counts = {}
    for line in Path(path).read_text().splitlines():
        # "N (p%)  file:function [object]"; a function inlined from several files is listed
        # once per file, so its parts are summed.
        m = re.match(r"\s*([\d,]+)\s+\([\s\d.]+%\)\s+[^\s:]+:(.*?)(?: \[[^\]]*\])?$", line)
        if m:
            name = m.group(2)
            counts[name] = counts.get(name, 0) + int(m.group(1).replace(",", ""))
    return counts


def stage(name):
    """A stage template's instances (a return type, if any, then the name)."""
    return r"^(?:\S+ )?unstuck::lanes_\w+::" + name + r"<\d"


def total(counts, pattern):
    rx = re.compile(pattern)
    return sum(v for k, v in counts.items() if rx.search(k))


def main():
    out, release, prof, steps = sys.argv[1:5]
    steps = int(steps)
    cells = sys.argv[5:]
    rows = [
        ("sense: field sum", "field"), ("sense: patch tests, eating", "patches"),
        ("network: log1p", "log1p"), ("network: synapses", "synapses"),
        ("network: Euler, currents", "network_other"), ("detect", "detect"),
        ("drive: sin_cos", "sin_cos"), ("drive: broad phase", "broad"),
        ("drive: collision", "collide"), ("drive: other", "drive_other"), ("guard", "guard"),
        ("strategies' stage", "strategies"), ("lane bookkeeping", "bookkeeping"),
        ("**all (profiling build)**", "all"), ("**all (Release, as shipped)**", "release"),
    ]
    table = {}
    for cell in cells:
        # FAMILY-LANES[-portable]; a family's name may hold a hyphen (box-canyon).
        r = inclusive(f"{out}/{release}-{cell}.txt")
        p = inclusive(f"{out}/{prof}-{cell}.txt")
        loop = r"\brun_(batch_)?steps\b"
        f = {k: total(p, rx) for k, rx in {
            "all": loop,
            "sense": stage("sense_and_eat"), "field": stage("field_at"),
            "network": stage("network"), "log1p": r"^unstuck::lanes_\w+::Ops<\d+>::log1p\(",
            "synapses": stage("ctrnn_synapses"), "euler": stage("ctrnn_euler"),
            "detect": stage("detect"), "drive": stage("drive"),
            "sin_cos": r"^unstuck::lanes_\w+::Ops<\d+>::sin_cos\(",
            "broad": stage("list_segments"),
            "collide": stage("move_discs_(?:listed|in_rounds|gathered)"),
            "guard": stage("guard"),
            "strat_network": r"strategy_stage<[^(]*::network<",
            "strat_detect": r"strategy_stage<[^(]*::detect<",
            "strat_drive": r"strategy_stage<[^(]*::drive<",
        }.items()}
        v = {
            "field": f["field"], "patches": f["sense"] - f["field"], "log1p": f["log1p"],
            "synapses": f["synapses"],
            "network_other": f["network"] - f["log1p"] - f["synapses"] - f["strat_network"],
            "detect": f["detect"] - f["strat_detect"], "sin_cos": f["sin_cos"],
            "broad": f["broad"], "collide": f["collide"],
            "drive_other": f["drive"] - f["sin_cos"] - f["broad"] - f["collide"] - f["strat_drive"],
            "guard": f["guard"],
            "strategies": f["strat_network"] + f["strat_detect"] + f["strat_drive"],
            "bookkeeping": f["all"] - f["sense"] - f["network"] - f["detect"] - f["drive"]
            - f["guard"],
            "all": f["all"], "release": total(r, loop),
        }
        table[cell] = {k: x / steps for k, x in v.items()}
    heads = [c.replace("-portable", " portable") for c in cells]
    print("| instructions per agent-step | " + " | ".join(heads) + " |")
    print("| --- |" + " ---: |" * len(cells))
    for label, key in rows:
        print(f"| {label} | " + " | ".join(f"{table[c][key]:,.0f}" for c in cells) + " |")


main()
