#!/usr/bin/python3
"""Runs `fuzzyrl fpsrl --json` over structures and seeds and appends one JSON line
per run (plus "plant", "seed", "structure") to a JSON-lines file that
tools/plots/fpsrl_penalty.py plots. Progress of each run goes to stderr.

Cart-pole, rules 2 and 4, seeds 1..3:
  /usr/bin/python3 tools/plots/fpsrl_runs.py --fuzzyrl build/bin/fuzzyrl --plant cartpole \
      --model cp_model.json --data cp.csv --rules 2,4 --seeds 1-3 --out runs.jsonl
IB, the four structures from a feature file (top 1..4, two rules):
  /usr/bin/python3 tools/plots/fpsrl_runs.py --fuzzyrl build/bin/fuzzyrl --plant ib \
      --model ib_model.json --data ib.csv --features features.json --tops 1,2,3,4 --seeds 1-3 \
      --out ib_runs.jsonl -- --particles 50 --iterations 60
Arguments after "--" are passed to every fpsrl call. The baselines of the first
run (if it was given --baselines N) are written as extra "baseline" lines.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile


def seeds(text):
    if "-" in text:
        lo, hi = text.split("-")
        return list(range(int(lo), int(hi) + 1))
    return [int(s) for s in text.split(",")]


def main():
    argv = sys.argv[1:]
    extra = []
    if "--" in argv:
        extra = argv[argv.index("--") + 1:]
        argv = argv[:argv.index("--")]
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--fuzzyrl", required=True)
    p.add_argument("--plant", required=True)
    p.add_argument("--model", required=True)
    p.add_argument("--data", default="")
    p.add_argument("--rules", default="2", help="comma list of rules per rule base")
    p.add_argument("--features", default="")
    p.add_argument("--tops", default="", help="comma list of --top values (with --features)")
    p.add_argument("--seeds", default="1")
    p.add_argument("--out", required=True)
    args = p.parse_args(argv)

    structures = []
    for rules in args.rules.split(","):
        if args.features:
            for top in args.tops.split(","):
                structures.append((f"rules={rules},top={top}", ["--rules", rules, "--features", args.features, "--top", top]))
        else:
            structures.append((f"rules={rules}", ["--rules", rules]))
    workdir = tempfile.mkdtemp(prefix="fpsrl_runs_")
    wrote_baselines = False
    with open(args.out, "a") as out:
        for name, structure in structures:
            for seed in seeds(args.seeds):
                policy = os.path.join(workdir, f"{args.plant}_{name.replace(',', '_').replace('=', '')}_s{seed}.json")
                cmd = [args.fuzzyrl, "fpsrl", "--plant", args.plant, "--model", args.model, "--seed", str(seed),
                       "--out", policy, "--json"] + structure + extra
                if args.data:
                    cmd += ["--data", args.data]
                print("+", " ".join(cmd), file=sys.stderr, flush=True)
                done = subprocess.run(cmd, stdout=subprocess.PIPE, text=True)
                if done.returncode != 0:
                    sys.exit(f"fpsrl failed with exit code {done.returncode}: {' '.join(cmd)}")
                record = json.loads(done.stdout)
                record.update({"plant": args.plant, "seed": seed, "structure": name})
                baselines = record.pop("baselines", None)
                out.write(json.dumps(record) + "\n")
                if baselines and not wrote_baselines:
                    for key, label in (("zero_action", "zero action"), ("random_mean", "mean of random policies")):
                        b = baselines[key]
                        out.write(json.dumps({"baseline": label, "model_fitness": b["model_fitness"],
                                              "real_fitness": b["real_fitness"]}) + "\n")
                    wrote_baselines = True
                out.flush()
                print(json.dumps(record), file=sys.stderr, flush=True)


if __name__ == "__main__":
    main()
