#!/usr/bin/env python3
"""Plots `lbmtrace report`'s CSV: error against time per frame, one curve per method.

Usage: plot_report.py report.csv OUTPUT FORMAT   (FORMAT: png or svg)

Each point is one configuration (a depth, a cast step, a mesh refinement), its time and
errors the means over the report's frames. Left: RMSE against the reference frame; right: the
fraction of pixels whose first hit (liquid or not) disagrees with the reference's.
Needs Debian's python3-matplotlib.
"""
import csv
import sys
from collections import OrderedDict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from plot_common import command_line, finish, style_log_axes  # noqa: E402


def main(csv_path, output, fmt):
    points = OrderedDict()  # (curve, parameter) -> [total_ms, rmse, disagree, count]
    with open(csv_path, newline="") as f:
        for row in csv.DictReader(f):
            key = (row["curve"], row["parameter"])
            p = points.setdefault(key, [0.0, 0.0, 0.0, 0])
            p[0] += float(row["total_ms"])
            p[1] += float(row["rmse"])
            p[2] += float(row["first_hit_disagree"])
            p[3] += 1
    curves = OrderedDict()
    for (curve, parameter), (ms, rmse, disagree, n) in points.items():
        curves.setdefault(curve, []).append((parameter, ms / n, rmse / n, disagree / n))

    fig, axes = plt.subplots(1, 2, figsize=(12, 4.8))
    styles = {"trace": "o-", "trace smooth": "D", "cast": "s--", "cast+bisection": "^--",
              "mesh": "v-."}
    for curve, values in curves.items():
        times = [v[1] for v in values]
        for ax, index, floor in ((axes[0], 2, 1e-5), (axes[1], 3, 1e-6)):
            errors = [max(v[index], floor) for v in values]
            ax.plot(times, errors, styles.get(curve, "x-"), label=curve)
            for v, t, e in zip(values, times, errors):
                ax.annotate(v[0].replace("depth ", "d").replace("step ", "").replace(
                    "refine ", "r"), (t, e), textcoords="offset points", xytext=(3, 3),
                    fontsize=7)
    axes[0].set_ylabel("RMSE against the reference frame")
    axes[1].set_ylabel("fraction of pixels whose first hit disagrees")
    for ax in axes:
        style_log_axes(ax, "time per frame, ms (preparation + tracing; median of runs)",
                       ax.get_ylabel(), fontsize=10, legend_fontsize=8)
    finish(fig, "lbmtrace report: error against time (reference: trace, double, depth 32)", output,
           fmt, 110)


if __name__ == "__main__":
    command_line(main, __doc__, sys.argv)
