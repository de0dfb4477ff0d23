#!/usr/bin/python3
"""Plots of one `fuzzyrl demo` run folder (run with /usr/bin/python3: it has matplotlib).

  demo_plots.py RUN_DIR

Writes into RUN_DIR:
  live_penalty.png    live penalty per plant episode over plant time, one colour per
                      policy version, the swaps marked
  learning_curve.png  the trainer's best model fitness over evaluations (curve.csv)
  swingup.png         cart-pole: theta, rho and the force over the best complete episode of the
                      final policy that is a swing-up (starts with the pole hanging, |theta| > 2.5
                      rad, and ends in the goal); without one, the offline rollout of the final
                      policy from the hanging state the demo wrote (swingup_offline.csv, `fuzzyrl
                      plant trace --policy`), titled as such; without that, its best episode
  trajectory.png      IB: consumption c and fatigue f (mountain car: position and velocity) over
                      the best episode of the final policy
  rules.png           the final policy's membership functions, one panel per input, with units,
                      the range of the data it was learned from (trainer/data.csv) shaded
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

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from policy_rules import axis_label, axis_span, base_input, data_ranges  # noqa: E402

# Per plant: the two recorded observations drawn for the best episode, and the
# action drawn below them (cart-pole).
TRACES = {"cartpole": (("obs_theta", "theta [rad]"), ("obs_rho", "rho [m]")),
          "mountaincar": (("obs_position", "position"), ("obs_velocity", "velocity")),
          "ib": (("obs_c", "consumption c"), ("obs_f", "fatigue f"))}
ACTION = {"cartpole": ("act_force", "force [N]"), "mountaincar": ("act_force", "force")}
# Plants whose reward is 0 in a goal and -1 outside (plants/registry.hpp, has_goal).
GOAL_PLANTS = {"cartpole", "mountaincar"}
# The mountain car's goal on its first trace (position >= 0.45, plants/mountaincar).
ENDS_IN_GOAL = {"mountaincar": lambda position, velocity: position >= 0.45}
# The cart-pole's goal (|theta| < 0.5 rad and |rho| < 0.5 m) and a hanging start.
GOAL = 0.5
HANGING = 2.5


def load_steps(path):
    """The plant recording: its step rows (episode, version, reward, trace 1, trace 2,
    action, plant time within the episode), the initial observation (trace 1, trace 2)
    of every episode from its reset row, and the plant."""
    rows, starts = [], {}
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        fields = reader.fieldnames or []
        plant = next((name for name, ((a, _), _) in TRACES.items() if a in fields), "ib")
        (a, _), (b, _) = TRACES[plant]
        act = ACTION.get(plant, (None,))[0]
        for r in reader:
            if r["kind"] == "reset" and r[a] != "":
                starts[int(r["episode"])] = (float(r[a]), float(r[b]))
            if r["kind"] != "step":
                continue
            rows.append((int(r["episode"]), int(r["policy_version"]), float(r["reward"]), float(r[a]), float(r[b]),
                         float(r[act]) if act and r.get(act) else math.nan, float(r["sim_time"])))
    return rows, starts, plant


def period_of(steps):
    """The plant's control period: the smallest step of its time within an episode."""
    dts = [b[6] - a[6] for a, b in zip(steps, steps[1:]) if a[0] == b[0] and b[6] > a[6]]
    return min(dts) if dts else 0.02


def load_offline(path):
    """The offline rollout CSV of `plant trace --policy` (t, observations, force), or None."""
    if not os.path.exists(path):
        return None
    cols = {}
    with open(path, newline="") as f:
        for r in csv.DictReader(f):
            for k, v in r.items():
                cols.setdefault(k, []).append(float(v))
    return cols if all(k in cols for k in ("t", "theta", "rho", "force")) else None


def in_goal(theta, rho):
    return abs(theta) < GOAL and abs(rho) < GOAL


def plot_swingup(path, t, theta, rho, force, title):
    """theta, rho and the force over one episode (force held over each step)."""
    fig, ax = plt.subplots(3, 1, figsize=(7, 6.5), sharex=True)
    ax[0].plot(t, theta)
    ax[0].set_ylabel("theta [rad]")
    ax[0].set_title(title, fontsize=9)
    ax[1].plot(t, rho)
    ax[1].set_ylabel("rho [m]")
    for a in ax[:2]:
        a.axhspan(-GOAL, GOAL, color="green", alpha=0.15)
    # Force k acts from t[k-1] to t[k]: a step drawn to the left of each sample.
    ax[2].plot(t, force, drawstyle="steps-pre", color="tab:red")
    ax[2].set_ylabel("force [N]")
    ax[2].axhline(0, color="0.6", lw=0.6)
    ax[2].set_xlabel("time [s]")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(run):
    # The demo runs this before it writes report.json: the figures come from the
    # trainer's summary and the recording itself.
    summary_path = os.path.join(run, "trainer", "summary.json")
    summary = json.load(open(summary_path)) if os.path.exists(summary_path) else {}
    report = {"exploration_version": summary.get("exploration_version"),
              "trainer": {"published": summary.get("published", [])}}
    final = summary.get("active_version") or 0
    steps, starts, plant = load_steps(os.path.join(run, "plant_record.csv"))
    cartpole = plant == "cartpole"
    goal_plant = plant in GOAL_PLANTS
    period = period_of(steps)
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
    for i, (ep, v, rew, a, b, act, sim_time) in enumerate(steps):
        t = (i + 1) * period
        if last_version is not None and v != last_version:
            swaps.append((t, v))
        last_version = v
        if cur is None or cur["ep"] != ep:
            cur = {"ep": ep, "v": v, "n": 0, "pen": 0, "mixed": False, "trace_a": [], "trace_b": [], "act": [],
                   "t": []}
        if cur["n"] > 0 and v != cur["v"]:
            cur["mixed"] = True
        cur["v"] = v
        cur["n"] += 1
        cur["pen"] -= rew  # cart-pole: the steps outside the goal; IB: the cost
        cur["trace_a"].append(a)
        cur["trace_b"].append(b)
        cur["act"].append(act)
        cur["t"].append(sim_time)
        if cur["n"] == steps_per_episode:
            episodes.append((t, ep, v, cur["pen"], cur["mixed"], cur["trace_a"], cur["trace_b"], cur["act"], cur["t"]))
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
    top = steps_per_episode if goal_plant else max([e[3] for e in episodes] or [1.0])
    for t, v in swaps:
        ax.axvline(t, color="red", lw=0.8, ls="--")
        ax.text(t, top * 1.01, f"v{v}", color="red", fontsize=8, ha="center")
    ax.set_xlabel("plant time [s]" if goal_plant else "plant time [IB steps, one per 20 ms of wall time]")
    if goal_plant:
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
        # A swing-up, not an episode that started near the goal: the best live one that
        # starts with the pole hanging and ends in the goal; else the final policy offline
        # from the hanging state (the demo's swingup_offline.csv); else the best episode.
        def start(e):
            return starts.get(e[1], (e[5][0], e[6][0]))
        swings = [e for e in cands if abs(start(e)[0]) > HANGING and in_goal(e[5][-1], e[6][-1])]
        offline = None if swings else load_offline(os.path.join(run, "swingup_offline.csv"))
        out = os.path.join(run, "swingup.png")
        if swings or (cands and offline is None):
            e = min(swings or cands, key=lambda e: e[3])
            theta0, rho0 = start(e)
            kind = "swing-up" if swings else "no swing-up from hanging in this run; best episode"
            plot_swingup(out, [0.0] + e[8], [theta0] + e[5], [rho0] + e[6], [e[7][0]] + e[7],
                         f"Episode {e[1]} under policy v{e[2]} ({kind}), from theta {theta0:+.2f} rad "
                         f"(penalty {e[3]:.0f})")
        elif offline is not None:
            ends = "ends in the goal" if in_goal(offline["theta"][-1], offline["rho"][-1]) else "does not end in the goal"
            outside = sum(not in_goal(a, b) for a, b in zip(offline["theta"], offline["rho"]))
            plot_swingup(out, offline["t"], offline["theta"], offline["rho"], offline["force"],
                         f"Offline rollout of the final policy v{final} from the hanging state (not a live episode)\n"
                         f"theta {offline['theta'][0]:+.2f} rad after the first step; {ends}; "
                         f"{outside} of {len(offline['t'])} steps outside the goal")
    elif cands:
        # The best episode; for a goal plant the longest way that still ends in the goal
        # (the best one often starts at the goal already).
        ends = ENDS_IN_GOAL.get(plant)
        held = [e for e in cands if ends and ends(e[5][-1], e[6][-1])]
        e = max(held, key=lambda e: e[3]) if held else min(cands, key=lambda e: e[3])
        t = np.arange(len(e[5]))
        (_, label_a), (_, label_b) = TRACES[plant]
        fig, ax = plt.subplots(2, 1, figsize=(7, 5), sharex=True)
        ax[0].plot(t, e[5])
        ax[0].set_ylabel(label_a)
        ax[0].set_title(f"Episode {e[1]} under policy v{e[2]} (penalty {e[3]:.0f})")
        ax[1].plot(t, e[6])
        ax[1].set_ylabel(label_b)
        ax[1].set_xlabel("step")
        fig.tight_layout()
        fig.savefig(os.path.join(run, "trajectory.png"), dpi=110)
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
        # Each input around the range the recorded data visited (IB "v@7" is column v),
        # shaded: wide rules reach far beyond it, and +-3 sigma would squeeze the part
        # that matters into a corner.
        seen = data_ranges(os.path.join(run, "trainer", "data.csv"), sorted({base_input(n) for n in inputs}))
        fig, axes = plt.subplots(len(inputs), 1, figsize=(7, 2.2 * max(1, len(inputs))), squeeze=False)
        for i, name in enumerate(inputs):
            ax = axes[i][0]
            dims = [(k, r["output"], d) for b in bases for k, r in enumerate(b["rules"]) for d in r["dims"] if d["input"] == name]
            shaded = seen.get(base_input(name))
            lo, hi = axis_span([d for _, _, d in dims], shaded)
            if shaded:
                ax.axvspan(*shaded, color="0.88", zorder=0, label="data range")
            x = np.linspace(lo, hi, 400)
            for k, out, d in dims:
                ax.plot(x, np.exp(-(x - d["center"]) ** 2 / (2 * d["sigma"] ** 2)), label=f"rule {k + 1} (out {out:+.2f})")
            ax.set_xlim(lo, hi)
            ax.set_xlabel(axis_label(pol.get("plant", plant), name), fontsize=8, labelpad=1)
            ax.set_ylabel("membership", fontsize=8)
            ax.legend(fontsize=7, loc="upper right")
        axes[0][0].set_title(f"Final policy v{final}: memberships (alpha {bases[0]['alpha']:.2f})"
                             + ("\ngrey: the range of the data it was learned from (trainer/data.csv)" if seen else ""),
                             fontsize=9)
        fig.tight_layout()
        fig.savefig(os.path.join(run, "rules.png"), dpi=110)
        plt.close(fig)


if __name__ == "__main__":
    main(sys.argv[1])
