#!/usr/bin/python3
"""A fuzzy policy drawn as its rules (like the paper's figure 5): one row per rule,
one column per input any rule of that rule base reads, each cell the rule's Gaussian
membership exp(-(x - c)^2 / (2 sigma^2)) over that input (a dotted line at 1 where
the rule does not read the input: membership 1); the rule's output o is written at
the right of its row, and alpha in the rule base's title.

Input: a policy file (format fuzzyrl.policy, e.g. `fuzzyrl fgprl --policy-dir` or
`fuzzyrl fpsrl --out`) or a front file (format fuzzyrl.fgprl_front) with --complexity C
(the member of that complexity) or --index K (default: the best model fitness).

Run with /usr/bin/python3 (the one with matplotlib):
  /usr/bin/python3 tools/plots/policy_rules.py POLICY.json OUT.png [--complexity C | --index K] [--title TEXT]
"""
import argparse
import json
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def load_policy(path, complexity, index):
    try:
        with open(path) as f:
            doc = json.load(f)
    except (OSError, json.JSONDecodeError) as e:
        sys.exit(f"{path}: {e}")
    fmt = doc.get("format")
    if fmt == "fuzzyrl.policy":
        return doc, path
    if fmt != "fuzzyrl.fgprl_front":
        sys.exit(f"{path}: neither a fuzzyrl.policy nor a fuzzyrl.fgprl_front file (format {fmt!r})")
    members = doc.get("members") or []
    if not members:
        sys.exit(f"{path}: the front is empty")
    if complexity is not None:
        chosen = [m for m in members if m["complexity"] == complexity]
        if not chosen:
            sys.exit(f"{path}: no member of complexity {complexity} (have {[m['complexity'] for m in members]})")
        m = chosen[0]
    elif index is not None:
        if not 0 <= index < len(members):
            sys.exit(f"{path}: --index {index} outside 0..{len(members) - 1}")
        m = members[index]
    else:
        m = max(members, key=lambda x: x["model_fitness"])
    label = f"{path}, complexity {m['complexity']}, model F~ {m['model_fitness']:.4g}, real F {m['real_fitness']:.4g}"
    return m["policy"], label


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("policy")
    parser.add_argument("out")
    parser.add_argument("--complexity", type=int, default=None)
    parser.add_argument("--index", type=int, default=None)
    parser.add_argument("--title", default=None)
    args = parser.parse_args()
    if not args.out.endswith(".png"):
        sys.exit(f"{args.out}: the output must be a .png file")
    policy, label = load_policy(args.policy, args.complexity, args.index)
    bases = policy.get("rule_bases") or []
    if not bases:
        sys.exit(f"{args.policy}: no rule bases")

    # Layout: rule bases stacked, each with its own rows (rules) and columns (inputs).
    layouts = []
    for base in bases:
        inputs = []
        for rule in base["rules"]:
            for d in rule["dims"]:
                if d["input"] not in inputs:
                    inputs.append(d["input"])
        layouts.append(inputs if inputs else ["(none)"])
    rows = sum(len(b["rules"]) for b in bases)
    cols = max(len(i) for i in layouts)
    fig, axes = plt.subplots(rows, cols, figsize=(2.6 * cols + 1.0, 1.3 * rows + 1.0), squeeze=False)
    row = 0
    for base, inputs in zip(bases, layouts):
        # Each input's x range covers every centre +- 3 sigma in this rule base.
        span = {}
        for name in inputs:
            lo, hi = math.inf, -math.inf
            for rule in base["rules"]:
                for d in rule["dims"]:
                    if d["input"] == name:
                        lo = min(lo, d["center"] - 3 * d["sigma"])
                        hi = max(hi, d["center"] + 3 * d["sigma"])
            span[name] = (lo, hi) if lo < hi else (-1.0, 1.0)
        for r, rule in enumerate(base["rules"]):
            dims = {d["input"]: d for d in rule["dims"]}
            for c in range(cols):
                ax = axes[row][c]
                if c >= len(inputs):
                    ax.axis("off")
                    continue
                name = inputs[c]
                lo, hi = span[name]
                xs = [lo + (hi - lo) * k / 200 for k in range(201)]
                if name in dims:
                    d = dims[name]
                    ys = [math.exp(-((x - d["center"]) ** 2) / (2 * d["sigma"] ** 2)) for x in xs]
                    ax.plot(xs, ys, color="tab:blue")
                    ax.fill_between(xs, ys, alpha=0.2, color="tab:blue")
                else:
                    ax.plot(xs, [1.0] * len(xs), ":", color="tab:gray")
                ax.set_ylim(0, 1.08)
                ax.set_yticks([])
                ax.tick_params(labelsize=7)
                if r == 0:
                    ax.set_title(f"{base['action']} (alpha {base['alpha']:.3g}): {name}" if c == 0 else name, fontsize=8)
                if c == 0:
                    ax.set_ylabel(f"rule {r + 1}", fontsize=8)
            axes[row][min(len(inputs), cols) - 1].annotate(
                f"o = {rule['output']:+.3f}", xy=(1.02, 0.5), xycoords="axes fraction", fontsize=8, va="center")
            row += 1
    fig.suptitle(args.title or label, fontsize=9)
    fig.tight_layout()
    fig.savefig(args.out, dpi=120)
    print(f"wrote {args.out} ({rows} rules)")


if __name__ == "__main__":
    main()
