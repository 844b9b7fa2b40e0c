#!/usr/bin/env python3
"""Plots `lbmtrace report`'s analytic CSV (one row per scene, curve, parameter and truth).

Usage: plot_analytic_report.py report.csv OUTPUT FORMAT   (FORMAT: png or svg)

One row of panels per scene: RMSE against the analytic truth over time (every curve), RMSE
and normal error against the analytic truth over the cells across the scene's first shape
(trace on the sampled fill, per ramp and normal definition: the representation error), and
RMSE against trace on the same volume over time (the method error). Needs Debian's
python3-matplotlib.
"""
import csv
import sys
from collections import OrderedDict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from plot_common import command_line, finish, style_log_axes  # noqa: E402

FLOOR = 1e-5


def main(csv_path, output, fmt):
    scenes = OrderedDict()  # scene -> list of rows
    with open(csv_path, newline="") as f:
        for row in csv.DictReader(f):
            scenes.setdefault(row["scene"], []).append(row)
    fig, axes = plt.subplots(len(scenes), 4, figsize=(20, 4.2 * len(scenes)), squeeze=False)
    for axrow, (scene, rows) in zip(axes, scenes.items()):
        curves = OrderedDict()
        for r in rows:
            curves.setdefault((r["curve"], r["against"]), []).append(r)
        for (curve, against), values in curves.items():
            t = [float(v["total_ms"]) for v in values]
            e = [max(float(v["rmse"]), FLOOR) for v in values]
            representation = curve.startswith("trace ramp")
            style = "o-" if representation else "s--"
            if against == "analytic" and curve != "analytic":
                axrow[0].plot(t, e, style, label=curve, markersize=4)
            if against == "trace":
                axrow[3].plot(t, e, style, label=curve, markersize=4)
            if representation:
                across = [float(v["across"]) for v in values]
                axrow[1].plot(across, e, style, label=curve, markersize=4)
                axrow[2].plot(across, [max(float(v["normal_error_deg"]), 1e-3) for v in values],
                              style, label=curve, markersize=4)
        titles = (
            f"{scene}: RMSE against analytic, over time",
            f"{scene}: representation error (trace) over resolution",
            f"{scene}: normal error (trace) over resolution",
            f"{scene}: method error against trace, over time",
        )
        xlabels = ("frame time, ms (prepare + trace)", "cells across the first shape",
                   "cells across the first shape", "frame time, ms (prepare + trace)")
        ylabels = ("RMSE", "RMSE", "mean normal error, degrees", "RMSE")
        for ax, title, xl, yl in zip(axrow, titles, xlabels, ylabels):
            ax.set_title(title, fontsize=9)
            style_log_axes(ax, xl, yl, legend_fontsize=6)
    finish(fig, "lbmtrace report: error against independent (analytic) truth", output, fmt, 90)


if __name__ == "__main__":
    command_line(main, __doc__, sys.argv)
