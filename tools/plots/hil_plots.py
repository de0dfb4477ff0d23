#!/usr/bin/python3
"""Plots of a `fuzzyrl hil run` folder: trajectories, reward, lateness histogram.

Usage: /usr/bin/python3 tools/plots/hil_plots.py RUN_DIR
Reads RUN_DIR/recording*.csv (hil/recorder.hpp) and RUN_DIR/report.json; writes
RUN_DIR/trajectories.png, reward.png and lateness.png.
"""
import csv
import glob
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def load_rows(run_dir):
    rows = []
    for path in sorted(glob.glob(os.path.join(run_dir, "recording*.csv"))):
        with open(path, newline="") as f:
            for r in csv.DictReader(f):
                r["_file"] = os.path.basename(path)
                rows.append(r)
    return rows


def floats(rows, key):
    return [float(r[key]) for r in rows if r.get(key, "") != ""]


def plot_trajectories(rows, run_dir, title):
    steps = [r for r in rows if r["kind"] == "step"]
    if not steps:
        return
    obs_cols = [k for k in steps[0] if k.startswith("obs_")]
    act_cols = [k for k in steps[0] if k.startswith("act_")]
    cols = obs_cols + act_cols
    fig, axes = plt.subplots(len(cols), 1, figsize=(9, 1.8 * len(cols)), sharex=True)
    if len(cols) == 1:
        axes = [axes]
    keys = sorted({(r["_file"], int(r["episode"])) for r in steps})
    for key in keys:
        ep = [r for r in steps if (r["_file"], int(r["episode"])) == key]
        t = [float(r["sim_time"]) for r in ep]
        for ax, c in zip(axes, cols):
            ax.plot(t, [float(r[c]) for r in ep], lw=0.9, label=f"{key[0]} ep {key[1]}")
    for ax, c in zip(axes, cols):
        ax.set_ylabel(c[4:] if c.startswith("obs_") else c[4:] + " (action)", fontsize=8)
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("simulated time [s]")
    if len(keys) <= 8:
        axes[0].legend(fontsize=7, loc="upper right")
    fig.suptitle(f"{title}: trajectories")
    fig.tight_layout()
    fig.savefig(os.path.join(run_dir, "trajectories.png"), dpi=100)
    plt.close(fig)


def plot_reward(rows, run_dir, title):
    steps = [r for r in rows if r["kind"] == "step"]
    if not steps:
        return
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(9, 5), sharex=True)
    keys = sorted({(r["_file"], int(r["episode"])) for r in steps})
    for key in keys:
        ep = [r for r in steps if (r["_file"], int(r["episode"])) == key]
        t = [float(r["sim_time"]) for r in ep]
        rew = [float(r["reward"]) for r in ep]
        cum = []
        s = 0.0
        for x in rew:
            s += x
            cum.append(s)
        a1.plot(t, rew, lw=0.8)
        a2.plot(t, cum, lw=1.0, label=f"{key[0]} ep {key[1]}: {s:.4g}")
    a1.set_ylabel("reward per step")
    a2.set_ylabel("return so far")
    a2.set_xlabel("simulated time [s]")
    for a in (a1, a2):
        a.grid(alpha=0.3)
    if len(keys) <= 8:
        a2.legend(fontsize=7)
    fig.suptitle(f"{title}: reward")
    fig.tight_layout()
    fig.savefig(os.path.join(run_dir, "reward.png"), dpi=100)
    plt.close(fig)


def plot_lateness(rows, report, run_dir, title):
    late = [float(r["late_us"]) for r in rows if r["kind"] == "step" and r["late_us"] not in ("", "0")]
    e2e = floats([r for r in rows if r["kind"] == "act"], "e2e_us")
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8))
    if late:
        axes[0].hist(late, bins=50, color="tab:blue")
    axes[0].set_title("plant step wake-up lateness [us]", fontsize=9)
    axes[0].set_yscale("log")
    if e2e:
        axes[1].hist(e2e, bins=50, color="tab:orange")
    axes[1].set_title("observation -> action end to end [us]", fontsize=9)
    axes[1].set_yscale("log")
    ctrl = (report.get("controller") or {}).get("last_status") or {}
    if ctrl:
        lat = ctrl.get("lateness_us", {})
        fig.text(0.01, 0.01, "controller lateness p50/p99/max us: %s / %s / %s, deadline misses %s" % (
            lat.get("p50"), lat.get("p99"), lat.get("max"), ctrl.get("deadline_misses")), fontsize=7)
    fig.suptitle(f"{title}: timing")
    fig.tight_layout(rect=(0, 0.05, 1, 1))
    fig.savefig(os.path.join(run_dir, "lateness.png"), dpi=100)
    plt.close(fig)


def main():
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    run_dir = sys.argv[1]
    report = {}
    try:
        with open(os.path.join(run_dir, "report.json")) as f:
            report = json.load(f)
    except (OSError, ValueError):
        pass
    title = "%s (%s, %s)" % (report.get("scenario", "run"), report.get("plant", "?"), report.get("mode", "?"))
    rows = load_rows(run_dir)
    plot_trajectories(rows, run_dir, title)
    plot_reward(rows, run_dir, title)
    plot_lateness(rows, report, run_dir, title)
    return 0


if __name__ == "__main__":
    sys.exit(main())
