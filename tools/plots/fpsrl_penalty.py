#!/usr/bin/python3
"""Penalty (-F) against complexity for FPSRL runs, model and real side by side
(like the paper's figures 3 and 4).

Input: a JSON-lines file, one object per run as printed by `fuzzyrl fpsrl --json`
plus the fields "plant" and "seed" (tools/plots/fpsrl_runs.py writes it), and
optional baseline lines {"baseline": NAME, "model_fitness": F~, "real_fitness": F}
drawn as horizontal lines. Per complexity the plot shows every run (dots) and the
min / median / max (black crosses, as in the paper).

Run with /usr/bin/python3 (the one with matplotlib):
  /usr/bin/python3 tools/plots/fpsrl_penalty.py RUNS.jsonl OUT.png [--title TEXT] [--reference PENALTY]
"""
import argparse
import json
import statistics
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def load(path):
    runs, baselines = [], []
    try:
        with open(path) as f:
            lines = list(f)
    except OSError as e:
        sys.exit(f"{path}: {e.strerror}")
    for number, line in enumerate(lines, 1):
        line = line.strip()
        if not line:
            continue
        try:
            record = json.loads(line)
        except json.JSONDecodeError as e:
            sys.exit(f"{path}:{number}: not JSON: {e}")
        (baselines if "baseline" in record else runs).append(record)
    if not runs:
        sys.exit(f"{path}: no runs")
    return runs, baselines


def panel(ax, runs, baselines, key, title, reference):
    by_complexity = {}
    for r in runs:
        by_complexity.setdefault(r["complexity"], []).append(-r[key])
    xs = sorted(by_complexity)
    for x in xs:
        values = by_complexity[x]
        ax.plot([x] * len(values), values, "o", color="tab:blue", alpha=0.4, markersize=4)
        marks = [min(values), statistics.median(values), max(values)]
        ax.plot([x] * 3, marks, "kx", markersize=8)
    medians = [statistics.median(by_complexity[x]) for x in xs]
    ax.plot(xs, medians, "-", color="black", linewidth=0.8, label="FPSRL median")
    styles = ["--", ":", "-."]
    for i, b in enumerate(baselines):
        if key in b:
            ax.axhline(-b[key], linestyle=styles[i % 3], color="tab:red", linewidth=1, label=b["baseline"])
    if reference is not None:
        ax.axhline(reference, linestyle="--", color="tab:green", linewidth=1, label=f"paper reference {reference:g}")
    ax.set_title(title)
    ax.set_xlabel("complexity")
    ax.set_ylabel("penalty (-F)")
    ax.set_xticks(xs)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("runs")
    parser.add_argument("out")
    parser.add_argument("--title", default="FPSRL")
    parser.add_argument("--reference", type=float, default=None, help="a penalty level to mark (e.g. 50 or 5700)")
    args = parser.parse_args()
    runs, baselines = load(args.runs)
    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4.2), sharey=False)
    panel(left, runs, baselines, "model_fitness", f"{args.title}: world model (training states)", args.reference)
    panel(right, runs, baselines, "real_fitness", f"{args.title}: real plant (test states)", args.reference)
    fig.tight_layout()
    fig.savefig(args.out, dpi=120)
    print(f"wrote {args.out} ({len(runs)} runs)")


if __name__ == "__main__":
    main()
