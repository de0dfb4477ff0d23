#!/usr/bin/python3
"""The spread over seeds of several FPSRL set-ups: a markdown table (min / median / max
of the model and real penalty and of the share of test states held, and how many runs
reach a reference penalty on the real plant) and, with --png, a plot of every run.

Inputs, each LABEL=RUNS.jsonl: JSON lines as tools/plots/fpsrl_runs.py writes them (one
`fuzzyrl fpsrl --json` summary per run plus "seed"); baseline lines are skipped. One
file per set-up (optimizer, structure, budget):
  /usr/bin/python3 tools/plots/fpsrl_runs.py --fuzzyrl build/bin/fuzzyrl --plant cartpole \\
      --model cp_equations5.json --data cp.csv --rules 4 --seeds 1-10 --out r4m_pso_1e5.jsonl \\
      -- --mirror --particles 100 --iterations 1000 --evaluations 100000
  /usr/bin/python3 tools/plots/fpsrl_seeds.py "4 mirrored, pso, 1e5=r4m_pso_1e5.jsonl" \\
      "2, pso, 1e5=r2_pso_1e5.jsonl" --reference 50 --png seeds.png
Run with /usr/bin/python3 (the one with matplotlib).
"""
import argparse
import os
import statistics
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import fpsrl_penalty  # noqa: E402  (it selects matplotlib's Agg backend)
import matplotlib.pyplot as plt  # noqa: E402
from search_curves import labelled  # noqa: E402  (LABEL=FILE, split at the last '=')


def load_runs(path):
    runs, _ = fpsrl_penalty.load(path)  # the same JSON-lines reader; baselines skipped
    for record in runs:
        for field in ("model_fitness", "real_fitness", "real_success_rate"):
            if field not in record:
                sys.exit(f"{path}: a run (seed {record.get('seed', '?')}) has no field '{field}'")
    return sorted(runs, key=lambda r: r.get("seed", 0))


def spread(values, unit=""):
    return f"{min(values):.1f}{unit} / {statistics.median(values):.1f}{unit} / {max(values):.1f}{unit}"


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("runs", nargs="+", type=labelled, help="LABEL=RUNS.jsonl, one per set-up")
    p.add_argument("--reference", type=float, default=50.0, help="real penalty counted as reached (default 50)")
    p.add_argument("--png", default="", help="also plot every run's model and real penalty here")
    p.add_argument("--title", default="FPSRL over seeds")
    args = p.parse_args()

    sets = [(label, load_runs(path)) for label, path in args.runs]
    print(f"| set-up | runs (seeds) | model penalty min / median / max | real penalty min / median / max "
          f"| real <= {args.reference:g} | held min / median / max |")
    print("|---|---|---|---|---|---|")
    for label, runs in sets:
        model = [-r["model_fitness"] for r in runs]
        real = [-r["real_fitness"] for r in runs]
        held = [100.0 * r["real_success_rate"] for r in runs]
        seeds = ",".join(str(r.get("seed", "?")) for r in runs)
        reached = sum(v <= args.reference for v in real)
        print(f"| {label} | {len(runs)} ({seeds}) | {spread(model)} | {spread(real)} | {reached} of {len(runs)} "
              f"| {spread(held, ' %')} |")

    if not args.png:
        return
    fig, ax = plt.subplots(figsize=(max(6.0, 1.4 * len(sets) + 2.0), 4.5))
    for k, (label, runs) in enumerate(sets):
        model = [-r["model_fitness"] for r in runs]
        real = [-r["real_fitness"] for r in runs]
        ax.scatter([k - 0.12] * len(model), model, s=18, color="tab:blue", alpha=0.7,
                   label="search's own states" if k == 0 else None)
        ax.scatter([k + 0.12] * len(real), real, s=18, color="tab:red", alpha=0.7,
                   label="real plant, test states" if k == 0 else None)
        ax.plot([k + 0.02, k + 0.22], [statistics.median(real)] * 2, color="black", linewidth=2,
                label="median (real)" if k == 0 else None)
    ax.axhline(args.reference, color="gray", linestyle="--", label=f"reference {args.reference:g}")
    ax.set_xticks(range(len(sets)))
    ax.set_xticklabels([label for label, _ in sets], rotation=15, ha="right")
    ax.set_ylabel("penalty (-F), lower is better")
    ax.set_title(args.title)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(args.png, dpi=120)
    print(f"wrote {args.png}", file=sys.stderr)


if __name__ == "__main__":
    main()
