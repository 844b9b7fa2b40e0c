#!/usr/bin/env python3
"""Plots `lbmtrace report`'s backends.csv: every backend on the same axes.

Usage: plot_backends.py backends.csv OUTPUT FORMAT   (FORMAT: png or svg)

One point per configuration and backend: the frame's time (its rays, median of the runs)
against its RMSE to the configuration's truth; the marker names the backend, the colour the
configuration. Backends that could not run are left out (the table says why). Needs Debian's
python3-matplotlib.
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from plot_common import command_line, finish, style_log_axes  # noqa: E402

MARKERS = {"reference double": "o", "reference float": "s", "opencl": "^", "gl": "v"}


def main(csv_path, output, fmt):
    rows = []
    with open(csv_path, newline="") as f:
        rows = [r for r in csv.DictReader(f) if not r["unavailable"]]
    configurations = list(dict.fromkeys(r["configuration"] for r in rows))
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    fig, ax = plt.subplots(figsize=(9, 5.5))
    for i, configuration in enumerate(configurations):
        for r in rows:
            if r["configuration"] != configuration:
                continue
            ax.plot(float(r["frame_ms"]), max(float(r["rmse"]), 1e-7),
                    MARKERS.get(r["backend"], "x"), color=colours[i % len(colours)],
                    label=f"{configuration}: {r['backend']}", markersize=7)
    style_log_axes(ax, "frame time, ms (the rays; median of runs)",
                   "RMSE against the configuration's truth", fontsize=10, legend_fontsize=6)
    scene = rows[0]["scene"] if rows else ""
    finish(fig, f"lbmtrace report: {scene}, every backend on the same axes", output, fmt, 100)


if __name__ == "__main__":
    command_line(main, __doc__, sys.argv)
