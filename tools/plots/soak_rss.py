#!/usr/bin/python3
"""Plot of a `fuzzyrl bench soak` folder: the resident set of every process over the soak.

Usage: /usr/bin/python3 tools/plots/soak_rss.py RUN_DIR
Reads RUN_DIR/rss.csv and RUN_DIR/soak.json; writes RUN_DIR/rss.png: each process's
RSS (controller, plant node, publisher) less its value at the end of the warm-up, in
KiB, against time, with the +-1 MiB band the soak judges by and the warm-up shaded;
below, the controller's deadline misses per 10 s.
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
        base = soak["rss"][name].get("after_warmup_kib", kib[0])
        top.plot(t, [k - base for k in kib], label="%s (%.0f MiB)" % (name, base / 1024.0))
    top.axvspan(0, soak["warmup_s"], color="0.9", label="warm-up")
    for y in (-1024, 1024):
        top.axhline(y, color="0.5", linestyle="--", linewidth=0.8)
    top.set_ylabel("RSS - RSS after warm-up [KiB]")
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
