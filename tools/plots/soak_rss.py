#!/usr/bin/python3
"""Plot of a `fuzzyrl bench soak` folder: the resident set of every process over the soak.

Usage: /usr/bin/python3 tools/plots/soak_rss.py RUN_DIR
Reads RUN_DIR/rss.csv and RUN_DIR/soak.json; writes RUN_DIR/rss.png (RSS in MiB of the
controller, the plant node and the publisher against time, the warm-up shaded, and the
controller's deadline misses per 10 s below).
"""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(run_dir):
    with open(os.path.join(run_dir, "rss.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    with open(os.path.join(run_dir, "soak.json")) as f:
        soak = json.load(f)
    t = [float(r["seconds"]) for r in rows]
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(9, 6), sharex=True, gridspec_kw={"height_ratios": [3, 1]})
    for name in ("controller", "plant", "publisher"):
        kib = [float(r[name + "_kib"]) for r in rows]
        top.plot(t, [k / 1024.0 for k in kib], label=name)
    top.axvspan(0, soak["warmup_s"], color="0.9", label="warm-up")
    top.set_ylabel("RSS [MiB]")
    top.set_title("bench soak: %.1f min, a new policy every %d ms, %d versions"
                  % (soak["minutes"], soak["swap_ms"], soak["versions"]["published"]))
    top.legend(loc="center right")
    misses = [int(r["controller_misses"]) for r in rows]
    step = 10
    xs, ys = [], []
    for i in range(step, len(rows), step):
        xs.append(t[i])
        ys.append(misses[i] - misses[i - step])
    bottom.bar(xs, ys, width=step * 0.8, color="tab:red")
    bottom.set_ylabel("misses / 10 s")
    bottom.set_xlabel("time [s]")
    fig.tight_layout()
    fig.savefig(os.path.join(run_dir, "rss.png"), dpi=100)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
