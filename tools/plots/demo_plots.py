#!/usr/bin/python3
"""Plots of one `fuzzyrl demo` run folder (run with /usr/bin/python3: it has matplotlib).

  demo_plots.py RUN_DIR

Writes into RUN_DIR:
  live_penalty.png    live penalty per plant episode over plant time, one colour per
                      policy version, the swaps marked
  learning_curve.png  the trainer's best model fitness over evaluations (curve.csv)
  swingup.png         cart-pole: theta and rho over the best complete episode of the final policy
                      that swings up (starts outside the goal, ends in it), else its best one
  trajectory.png      IB: consumption c and fatigue f over that episode
  rules.png           the final policy's membership functions, one panel per input
"""
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

PERIOD = 0.02


# Per plant: the two recorded observations drawn for the best episode.
TRACES = {"cartpole": (("obs_theta", "theta [rad]"), ("obs_rho", "rho [m]")),
          "ib": (("obs_c", "consumption c"), ("obs_f", "fatigue f"))}


def load_steps(path):
    """Step rows of the plant recording: (episode, version, reward, trace 1, trace 2), and the plant."""
    rows = []
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        plant = "cartpole" if "obs_theta" in (reader.fieldnames or []) else "ib"
        (a, _), (b, _) = TRACES[plant]
        for r in reader:
            if r["kind"] != "step":
                continue
            rows.append((int(r["episode"]), int(r["policy_version"]), float(r["reward"]), float(r[a]), float(r[b])))
    return rows, plant


def data_ranges(path, columns):
    """{column: (min, max)} over a data set CSV for the wanted columns; {} if absent."""
    if not os.path.exists(path):
        return {}
    lo, hi = {}, {}
    with open(path) as f:
        for row in csv.DictReader(f):
            for c in columns:
                if c in row and row[c] != "":
                    v = float(row[c])
                    lo[c] = min(lo.get(c, v), v)
                    hi[c] = max(hi.get(c, v), v)
    return {c: (lo[c], hi[c]) for c in lo if hi[c] > lo[c]}


def main(run):
    # The demo runs this before it writes report.json: the figures come from the
    # trainer's summary and the recording itself.
    summary_path = os.path.join(run, "trainer", "summary.json")
    summary = json.load(open(summary_path)) if os.path.exists(summary_path) else {}
    report = {"exploration_version": summary.get("exploration_version"),
              "trainer": {"published": summary.get("published", [])}}
    final = summary.get("active_version") or 0
    steps, plant = load_steps(os.path.join(run, "plant_record.csv"))
    cartpole = plant == "cartpole"
    # Episode length: the most common number of steps per episode.
    counts = {}
    for ep, *_ in steps:
        counts[ep] = counts.get(ep, 0) + 1
    lengths = {}
    for n in counts.values():
        lengths[n] = lengths.get(n, 0) + 1
    steps_per_episode = max(lengths, key=lambda n: (lengths[n], n)) if lengths else 1

    # Episodes and swaps from the recording.
    episodes = []  # (end_time, episode, version, penalty, mixed)
    swaps = []     # (time, version)
    cur = None
    last_version = None
    for i, (ep, v, rew, a, b) in enumerate(steps):
        t = (i + 1) * PERIOD
        if last_version is not None and v != last_version:
            swaps.append((t, v))
        last_version = v
        if cur is None or cur["ep"] != ep:
            cur = {"ep": ep, "v": v, "n": 0, "pen": 0, "mixed": False, "trace_a": [], "trace_b": []}
        if cur["n"] > 0 and v != cur["v"]:
            cur["mixed"] = True
        cur["v"] = v
        cur["n"] += 1
        cur["pen"] -= rew  # cart-pole: the steps outside the goal; IB: the cost
        cur["trace_a"].append(a)
        cur["trace_b"].append(b)
        if cur["n"] == steps_per_episode:
            episodes.append((t, ep, v, cur["pen"], cur["mixed"], cur["trace_a"], cur["trace_b"]))
            cur = None

    fig, ax = plt.subplots(figsize=(9, 4.5))
    versions = sorted({e[2] for e in episodes})
    cmap = plt.get_cmap("viridis", max(2, len(versions)))
    for k, v in enumerate(versions):
        pts = [(e[0], e[3]) for e in episodes if e[2] == v and not e[4]]
        if pts:
            x, y = zip(*pts)
            role = "exploration" if v == report.get("exploration_version") else ("hold" if v == 0 else "")
            ax.plot(x, y, "o", color=cmap(k), label=f"v{v} {role}".strip())
    mixed = [(e[0], e[3]) for e in episodes if e[4]]
    if mixed:
        x, y = zip(*mixed)
        ax.plot(x, y, "x", color="grey", label="swap during episode")
    top = steps_per_episode if cartpole else max([e[3] for e in episodes] or [1.0])
    for t, v in swaps:
        ax.axvline(t, color="red", lw=0.8, ls="--")
        ax.text(t, top * 1.01, f"v{v}", color="red", fontsize=8, ha="center")
    ax.set_xlabel("plant time [s]" if cartpole else "wall time of the plant node [s]")
    if cartpole:
        ax.set_ylabel(f"live penalty [steps outside the goal of {steps_per_episode}]")
    else:
        ax.set_ylabel(f"live cost per episode [sum of c + 3f over {steps_per_episode} steps]")
    ax.set_ylim(0, top * 1.08)
    ax.set_title("Live penalty per episode; red: policy swaps")
    ax.legend(fontsize=8, loc="lower left")
    fig.tight_layout()
    fig.savefig(os.path.join(run, "live_penalty.png"), dpi=110)
    plt.close(fig)

    curve_path = os.path.join(run, "trainer", "curve.csv")
    if os.path.exists(curve_path):
        ev, best, mean = [], [], []
        with open(curve_path, newline="") as f:
            for r in csv.DictReader(f):
                ev.append(int(r["evaluations"]))
                best.append(float(r["best"]))
                mean.append(float(r["mean"]))
        fig, ax = plt.subplots(figsize=(7, 4))
        ax.plot(ev, best, label="best so far")
        if any(m == m for m in mean):  # FGPRL writes no population mean (nan)
            # Positions that could not beat their particle's best are not scored in full
            # (pruned), so this is the mean of the ones that were.
            ax.plot(ev, mean, alpha=0.5, label="swarm mean (fully scored)")
        for p in report.get("trainer", {}).get("published", []):
            if "evaluations" in p and "model_fitness" in p:
                ax.plot(p["evaluations"], p["model_fitness"], "r*", ms=10)
        ax.set_xlabel("policy evaluations")
        ax.set_ylabel("model fitness F~")
        methods = {p.get("method") for p in report.get("trainer", {}).get("published", [])} - {"exploration", None}
        ax.set_title(f"{'/'.join(sorted(methods)).upper() or 'Search'} learning curve (stars: published)")
        ax.legend()
        fig.tight_layout()
        fig.savefig(os.path.join(run, "learning_curve.png"), dpi=110)
        plt.close(fig)

    cands = [e for e in episodes if e[2] == final and not e[4]] or [e for e in episodes if not e[4]]
    if cartpole:
        # A swing-up, not an episode that happened to start in the goal: the best of the
        # ones that start outside it and end inside it, if there are any.
        swings = [e for e in cands if abs(e[5][0]) >= 0.5 and abs(e[5][-1]) < 0.5 and abs(e[6][-1]) < 0.5]
        cands = swings or cands
    if cands:
        e = min(cands, key=lambda e: e[3])
        t = np.arange(len(e[5])) * PERIOD
        if not cartpole:
            t = np.arange(len(e[5]))
        (_, label_a), (_, label_b) = TRACES[plant]
        fig, ax = plt.subplots(2, 1, figsize=(7, 5), sharex=True)
        ax[0].plot(t, e[5])
        ax[0].set_ylabel(label_a)
        start = f", from theta {e[5][0]:+.2f} rad" if cartpole else ""
        ax[0].set_title(f"Episode {e[1]} under policy v{e[2]}{start} (penalty {e[3]:.0f})")
        ax[1].plot(t, e[6])
        ax[1].set_ylabel(label_b)
        if cartpole:
            ax[0].axhspan(-0.5, 0.5, color="green", alpha=0.15)
            ax[1].axhspan(-0.5, 0.5, color="green", alpha=0.15)
        ax[1].set_xlabel("time [s]" if cartpole else "step")
        fig.tight_layout()
        fig.savefig(os.path.join(run, "swingup.png" if cartpole else "trajectory.png"), dpi=110)
        plt.close(fig)

    pol_path = os.path.join(run, "trainer", "policies", f"v{final}.json")
    if final and os.path.exists(pol_path):
        pol = json.load(open(pol_path))
        bases = pol["rule_bases"]
        inputs = []
        for b in bases:
            for r in b["rules"]:
                for d in r["dims"]:
                    if d["input"] not in inputs:
                        inputs.append(d["input"])
        # Each input over the range the recorded data visited (IB "v@7" is column v):
        # wide rules reach far beyond it, and +-3 sigma would squeeze the part that
        # matters into a corner.
        seen = data_ranges(os.path.join(run, "trainer", "data.csv"), [n.split("@")[0] for n in inputs])
        fig, axes = plt.subplots(len(inputs), 1, figsize=(7, 2 * max(1, len(inputs))), squeeze=False)
        for i, name in enumerate(inputs):
            ax = axes[i][0]
            dims = [(k, r["output"], d) for b in bases for k, r in enumerate(b["rules"]) for d in r["dims"] if d["input"] == name]
            lo = min(d["center"] - 3 * d["sigma"] for _, _, d in dims)
            hi = max(d["center"] + 3 * d["sigma"] for _, _, d in dims)
            column = name.split("@")[0]
            if column in seen:
                width = seen[column][1] - seen[column][0]
                lo, hi = seen[column][0] - 0.05 * width, seen[column][1] + 0.05 * width
            x = np.linspace(lo, hi, 400)
            for k, out, d in dims:
                ax.plot(x, np.exp(-(x - d["center"]) ** 2 / (2 * d["sigma"] ** 2)), label=f"rule {k + 1} (out {out:+.2f})")
            ax.set_ylabel(name)
            ax.legend(fontsize=7, loc="upper right")
        axes[0][0].set_title(f"Final policy v{final}: memberships (alpha {bases[0]['alpha']:.2f})"
                             + (", over the recorded data's range" if seen else ""))
        fig.tight_layout()
        fig.savefig(os.path.join(run, "rules.png"), dpi=110)
        plt.close(fig)


if __name__ == "__main__":
    main(sys.argv[1])
