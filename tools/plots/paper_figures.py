#!/usr/bin/python3
"""The paper's figures 3 and 4 from a `fuzzyrl paper` report: penalty (-F) against
complexity, world model on the left and real plant on the right. FGPRL: the median
front over the runs (at each complexity, each run's best penalty at that complexity
or lower) as a green step line with its min-max band; FPSRL: each structure's runs
as dots with black crosses at min / median / max. The paper's own figures (on its
model) are marked as red stars on the model panel; the cart-pole's success level
(penalty 50) as a dashed line.

Run with /usr/bin/python3 (the one with matplotlib):
  /usr/bin/python3 tools/plots/paper_figures.py DIR/report.json OUT.png
"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def panel(ax, report, key, title):
    fgprl = report.get("fgprl")
    if fgprl and fgprl.get("median_front"):
        xs, med, lo, hi = [], [], [], []
        for level in fgprl["median_front"]:
            s = level.get(key)
            if not s:
                continue
            xs.append(level["complexity"])
            med.append(s["median"])
            lo.append(s["min"])
            hi.append(s["max"])
        if xs:
            runs = len(fgprl["runs"])
            ax.fill_between(xs, lo, hi, step="post", color="tab:green", alpha=0.2, label="FGPRL min-max")
            ax.step(xs, med, where="post", color="darkgreen", linewidth=2, label=f"FGPRL median front ({runs} runs)")
    first = True
    for entry in report.get("fpsrl") or []:
        values = [run[key] for run in entry["runs"]]
        if not values:
            continue
        c = entry["complexity"]
        ax.plot([c] * len(values), values, "o", color="tab:blue", alpha=0.35, markersize=4,
                label="FPSRL runs" if first else None)
        s = entry[key]
        ax.plot([c] * 3, [s["min"], s["median"], s["max"]], "kx", markersize=9, mew=2,
                label="FPSRL min / median / max" if first else None)
        first = False
    paper = report.get("paper") or {}
    if key == "model_penalty":
        for method, marker in (("fpsrl", "*"), ("fgprl", "P")):
            ref = paper.get(method)
            if ref:
                ax.plot([ref["complexity"]], [ref["model_penalty"]], marker, color="tab:red", markersize=12,
                        label=f"paper {method.upper()} ({ref['model_penalty']:g})")
    if paper.get("success_penalty"):
        ax.axhline(paper["success_penalty"], linestyle="--", color="tab:red", linewidth=1,
                   label=f"success level {paper['success_penalty']:g}")
    ax.set_title(title)
    ax.set_xlabel("complexity")
    ax.set_ylabel("penalty (-F)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)


def main():
    if len(sys.argv) != 3 or not sys.argv[2].endswith(".png"):
        sys.exit("usage: paper_figures.py REPORT.json OUT.png")
    try:
        with open(sys.argv[1]) as f:
            report = json.load(f)
    except (OSError, json.JSONDecodeError) as e:
        sys.exit(f"{sys.argv[1]}: {e}")
    if report.get("format") != "fuzzyrl.paper_report":
        sys.exit(f"{sys.argv[1]}: not a fuzzyrl.paper_report (format {report.get('format')!r})")
    plant = "cart-pole" if report["plant"] == "cartpole" else "Industrial Benchmark"
    budget = f"{report['budget']:,} evaluations per search"
    fig, (left, right) = plt.subplots(1, 2, figsize=(12, 4.6), sharey=True)
    panel(left, report, "model_penalty", f"{plant}: world model (training states)")
    panel(right, report, "real_penalty", f"{plant}: real plant (test states)")
    fig.suptitle(f"The paper's protocol, {plant}: {report['searches_done']} of {report['searches']} searches, {budget}",
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=120)
    print(f"wrote {sys.argv[2]}")


if __name__ == "__main__":
    main()
