#!/usr/bin/python3
"""FGPRL Pareto fronts: penalty (-F) against complexity, world model and real plant
side by side (like the paper's figures 3 and 4).

Input: one or more front files written by `fuzzyrl fgprl --out FRONT.json` (one per
seed). Each front is drawn as a thin step line (model: the tuned front, dashed the
front before PSO tuning; real: the same policies scored on the real plant over the
test states). With several fronts, the median front (per complexity, the median over
the fronts of each front's best penalty at that complexity or lower) is drawn bold,
as the paper's green lines. Optional FPSRL points (JSON lines as printed by
`fuzzyrl fpsrl --json`, e.g. from tools/plots/fpsrl_runs.py) are drawn per complexity
as dots with min / median / max crosses.

Run with /usr/bin/python3 (the one with matplotlib):
  /usr/bin/python3 tools/plots/fgprl_front.py FRONT.json [FRONT2.json ...] OUT.png
      [--fpsrl RUNS.jsonl] [--title TEXT] [--reference PENALTY] [--log]
"""
import argparse
import json
import os
import statistics
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import fpsrl_penalty  # noqa: E402


def load_front(path):
    try:
        with open(path) as f:
            front = json.load(f)
    except (OSError, json.JSONDecodeError) as e:
        sys.exit(f"{path}: {e}")
    if front.get("format") != "fuzzyrl.fgprl_front":
        sys.exit(f"{path}: not a fuzzyrl.fgprl_front file (format {front.get('format')!r})")
    if not front.get("members"):
        sys.exit(f"{path}: the front is empty")
    return front


def load_fpsrl(path):
    runs, _ = fpsrl_penalty.load(path)  # the JSON-lines reader of fpsrl_runs.py's files
    return [r for r in runs if "complexity" in r]


def best_at(points, x):
    """Lowest penalty among points of complexity <= x (None if none)."""
    values = [p for c, p in points if c <= x]
    return min(values) if values else None


def panel(ax, fronts, fpsrl, key, title, reference, log):
    all_x = sorted({m["complexity"] for fr in fronts for m in fr["members"]})
    for i, fr in enumerate(fronts):
        pts = [(m["complexity"], -m[key]) for m in fr["members"]]
        xs, ys = zip(*pts)
        label = "FGPRL fronts" if i == 0 else None
        if key == "model_fitness":
            ax.step(xs, ys, where="post", color="tab:green", alpha=0.45, linewidth=1, label=label)
            untuned = fr.get("untuned_front") or []
            if untuned and len(fronts) == 1:
                ux = [u["complexity"] for u in untuned]
                uy = [-u["model_fitness"] for u in untuned]
                ax.step(ux, uy, where="post", color="tab:gray", linestyle="--", linewidth=1, label="before PSO tuning")
        else:
            ax.plot(xs, ys, "-", color="tab:green", alpha=0.45, linewidth=1, label=label)
        ax.plot(xs, ys, "o", color="tab:green", markersize=3, alpha=0.7)
    if len(fronts) > 1:
        med = []
        for x in all_x:
            vals = [best_at([(m["complexity"], -m[key]) for m in fr["members"]], x) for fr in fronts]
            vals = [v for v in vals if v is not None]
            med.append(statistics.median(vals) if vals else float("nan"))
        ax.step(all_x, med, where="post", color="darkgreen", linewidth=2.2, label=f"median of {len(fronts)} fronts")
    if fpsrl:
        by_c = {}
        for r in fpsrl:
            if key in r:
                by_c.setdefault(r["complexity"], []).append(-r[key])
        for j, (x, values) in enumerate(sorted(by_c.items())):
            ax.plot([x] * len(values), values, "o", color="tab:blue", alpha=0.4, markersize=4,
                    label="FPSRL runs" if j == 0 else None)
            ax.plot([x] * 3, [min(values), statistics.median(values), max(values)], "kx", markersize=8,
                    label="FPSRL min/median/max" if j == 0 else None)
    if reference is not None:
        ax.axhline(reference, linestyle="--", color="tab:red", linewidth=1, label=f"reference {reference:g}")
    if log:
        ax.set_yscale("log")
    ax.set_title(title)
    ax.set_xlabel("complexity")
    ax.set_ylabel("penalty (-F)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("paths", nargs="+", help="FRONT.json files, then OUT.png")
    parser.add_argument("--fpsrl", default=None, help="FPSRL runs as JSON lines (fuzzyrl fpsrl --json)")
    parser.add_argument("--title", default="FGPRL")
    parser.add_argument("--reference", type=float, default=None, help="a penalty level to mark (e.g. 50 or 5635)")
    parser.add_argument("--log", action="store_true", help="logarithmic penalty axis")
    args = parser.parse_args()
    if len(args.paths) < 2:
        sys.exit("need at least one FRONT.json and the output OUT.png")
    *front_paths, out = args.paths
    if not out.endswith(".png"):
        sys.exit(f"{out}: the output must be a .png file")
    fronts = [load_front(p) for p in front_paths]
    fpsrl = load_fpsrl(args.fpsrl) if args.fpsrl else []
    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4.2))
    panel(left, fronts, fpsrl, "model_fitness", f"{args.title}: world model (training states)", args.reference, args.log)
    panel(right, fronts, fpsrl, "real_fitness", f"{args.title}: real plant (test states)", args.reference, args.log)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    print(f"wrote {out} ({len(fronts)} fronts, {len(fpsrl)} FPSRL runs)")


if __name__ == "__main__":
    main()
