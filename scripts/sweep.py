#!/usr/bin/env python3
"""One-at-a-time sensitivity runs of the built-in scenario, as used for docs/calibration.md.

Each variant is a set of overrides KEY=VALUE joined with '+', run as
`unstuck reproduce --set KEY=VALUE ...`. KEY is a scenario key as `--set` takes it
(body.k_theta=1.3, detectors.stasis.tau_s=0.002, arena.patches[0].size=2), or one of two
shorthands for the network's lists: neuron.NAME.field for the neuron named NAME
(neuron.LSI.time_constant=3) and synapse.FROM>TO.field for the synapses from FROM to TO
(synapse.LMI>RM.weight=0). For example
  scripts/sweep.py body.k_theta=1.3 detectors.cycle.k3=0.01+detectors.cycle.alpha_tau=0.05
The baseline (no override) is always run first. Prints one line per variant.
With --write FILE, writes the one variant given as a scenario file instead
(`unstuck scenario --write FILE --set ...`), e.g. for
  scripts/check_calibration.py --seeds 21-40 --scenario FILE
"""
import argparse, json, os, subprocess, sys, tempfile, tomllib


def run(args, what):
    """Runs unstuck; on failure, stops with its message (exit status 2 for bad input)."""
    r = subprocess.run(args, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"sweep.py: {what}: {r.stderr.strip() or 'exit status ' + str(r.returncode)}")
    return r.stdout


def settings(variant, scenario):
    """The --set arguments of a variant, its shorthands resolved against the scenario (a dict)."""
    out = []
    for kv in filter(None, variant.split("+")):
        key, eq, value = kv.partition("=")
        if not eq:
            sys.exit(f"sweep.py: {kv}: expected KEY=VALUE")
        head, _, rest = key.partition(".")
        name, _, field = rest.rpartition(".")
        if head == "neuron" and name:
            found = [i for i, n in enumerate(scenario["network"]["neurons"]) if n["name"] == name]
            if not found:
                sys.exit(f"sweep.py: {kv}: no neuron named {name}")
            keys = [f"network.neurons[{i}].{field}" for i in found]
        elif head == "synapse" and ">" in name:
            source, _, target = name.partition(">")
            found = [i for i, s in enumerate(scenario["network"]["synapses"])
                     if s["from"] == source and s["to"] == target]
            if not found:
                sys.exit(f"sweep.py: {kv}: no synapse from {source} to {target}")
            keys = [f"network.synapses[{i}].{field}" for i in found]
        else:
            keys = [key]
        for k in keys:
            out += ["--set", f"{k}={value}"]
    return out


def cell(c):
    """A condition of results.json as the sweep prints it: found all, mean steps, failures."""
    mean = c["mean_steps"]
    fails = ",".join(f"{n}{k[0]}" for k, n in c["failures"].items() if n)
    return (f"{c['name']} {c['found_all']}/{c['trials']} "
            f"{'-' if mean is None else round(mean)}{' (' + fails + ')' if fails else ''}")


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
        # The built-in scenario, read only to resolve the neuron and synapse names.
        base_path = os.path.join(tmp, "base.toml")
        run([args.unstuck, "scenario", "--write", base_path], "unstuck scenario --write")
        with open(base_path, "rb") as f:
            base = tomllib.load(f)
        if args.write:
            run([args.unstuck, "scenario", "--write", args.write] + settings(args.variants[0], base),
                args.variants[0])
            return
        for variant in [""] + args.variants:
            out = os.path.join(tmp, "out")
            run([args.unstuck, "reproduce",
                 "--trials", str(args.trials), "--seed", str(args.seed),
                 "--max-steps", str(args.max_steps), "--out", out]
                + (["--conditions", args.conditions] if args.conditions else [])
                + settings(variant, base),
                variant or "baseline")
            with open(os.path.join(out, "results.json")) as f:
                doc = json.load(f)
            print(f"{variant or 'baseline'}: " + " | ".join(map(cell, doc["conditions"])), flush=True)


if __name__ == "__main__":
    main()
