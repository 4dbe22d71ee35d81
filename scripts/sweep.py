#!/usr/bin/env python3
"""One-at-a-time sensitivity runs of the built-in scenario, as used for docs/calibration.md.

Each KEY=VALUE overrides one scalar of the scenario written by `unstuck scenario --write`:
`section.key` for tables (body.k_theta=1.3, detectors.stasis.tau_s=0.002) or
`neuron.NAME.field` for a neuron (neuron.LSI.time_constant=3), `synapse.FROM>TO.weight` for a
synapse (synapse.LMI>RM.weight=0). Several overrides separated by
spaces form one variant; give variants as separate arguments joined with '+' between overrides,
e.g.  scripts/sweep.py body.k_theta=1.3 detectors.cycle.k3=0.01+detectors.cycle.alpha_tau=0.05
The baseline (no override) is always run first. Prints one line per variant.
With --write FILE, writes the one variant given as a scenario file instead, e.g. for
  scripts/check_calibration.py --seeds 21-40 --scenario FILE
"""
import argparse, json, os, re, subprocess, sys, tempfile

def patch(text, overrides):
    lines, section, neuron, done = text.split("\n"), "", None, set()
    source = target = None
    for i, line in enumerate(lines):
        m = re.match(r"^\[\[?([^\[\]]+)\]\]?", line)
        if m:
            section, neuron = m.group(1), None
            continue
        m = re.match(r"^(\w+) = (.*?)(\s+#.*)?$", line)
        if not m:
            continue
        key, value = m.group(1), m.group(2)
        if section == "network.neurons" and key == "name":
            neuron = value.strip('"')
        if section == "network.synapses" and key in ("from", "to"):
            source, target = (value.strip('"'), None) if key == "from" else (source, value.strip('"'))
        full = (f"neuron.{neuron}.{key}" if section == "network.neurons" else
                f"synapse.{source}>{target}.{key}" if section == "network.synapses" else
                f"{section}.{key}")
        if full in overrides:
            lines[i] = f"{key} = {overrides[full]}"
            done.add(full)
    missing = set(overrides) - done
    if missing:
        sys.exit(f"sweep.py: no such scenario key: {', '.join(sorted(missing))}")
    return "\n".join(lines)

def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("variants", nargs="*", help="KEY=VALUE[+KEY=VALUE...]")
    ap.add_argument("--unstuck", default="build/unstuck")
    ap.add_argument("--trials", type=int, default=100)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--max-steps", type=int, default=300000)
    ap.add_argument("--conditions", help="unstuck reproduce --conditions (default: all)")
    ap.add_argument("--write", metavar="FILE",
                    help="write the one variant given as a scenario file (for --scenario) and stop")
    args = ap.parse_args()
    if args.write and len(args.variants) != 1:
        ap.error("--write takes exactly one variant")
    with tempfile.TemporaryDirectory() as tmp:
        base_path = os.path.join(tmp, "base.toml")
        subprocess.run([args.unstuck, "scenario", "--write", base_path], check=True, capture_output=True)
        base = open(base_path).read()
        if args.write:
            overrides = dict(kv.split("=", 1) for kv in args.variants[0].split("+") if kv)
            open(args.write, "w").write(patch(base, overrides))
            return
        for variant in [""] + args.variants:
            overrides = dict(kv.split("=", 1) for kv in variant.split("+") if kv)
            path = os.path.join(tmp, "variant.toml")
            open(path, "w").write(patch(base, overrides))
            out = os.path.join(tmp, "out")
            subprocess.run([args.unstuck, "reproduce", "--scenario", path,
                            "--trials", str(args.trials), "--seed", str(args.seed),
                            "--max-steps", str(args.max_steps), "--out", out]
                           + (["--conditions", args.conditions] if args.conditions else []),
                           check=True, capture_output=True)
            doc = json.load(open(os.path.join(out, "results.json")))
            cells = []
            for c in doc["conditions"]:
                mean = c["mean_steps"]
                fails = ",".join(f"{n}{k[0]}" for k, n in c["failures"].items() if n)
                cells.append(f"{c['name']} {c['found_all']}/{c['trials']} "
                             f"{'-' if mean is None else round(mean)}{' (' + fails + ')' if fails else ''}")
            print(f"{variant or 'baseline'}: " + " | ".join(cells), flush=True)

if __name__ == "__main__":
    main()
