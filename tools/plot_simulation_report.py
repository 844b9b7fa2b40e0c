#!/usr/bin/env python3
"""Plots `lbmtrace report --scene validation`'s CSV: the simulation's error against run time.

Usage: plot_simulation_report.py report.csv OUTPUT FORMAT   (FORMAT: png or svg)

One column per case: the error against the wall time of the steps (top) and against the
resolution (bottom), one curve per backend. Needs Debian's python3-matplotlib.
"""
import csv
import sys
from collections import OrderedDict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from plot_common import command_line, finish, style_log_axes  # noqa: E402

STYLES = {"reference double": "o-", "reference float": "s--", "opencl": "^:"}


def main(csv_path, output, fmt):
    cases = OrderedDict()
    with open(csv_path, newline="") as f:
        for r in csv.DictReader(f):
            if r["unavailable"]:
                continue
            cases.setdefault(r["case"], OrderedDict()).setdefault(r["backend"], []).append(r)
    fig, axes = plt.subplots(2, max(len(cases), 1), figsize=(4.5 * max(len(cases), 1), 8),
                             squeeze=False)
    for column, (case, backends) in enumerate(cases.items()):
        top, bottom = axes[0][column], axes[1][column]
        for backend, rows in backends.items():
            error = [max(float(r["error"]), 1e-17) for r in rows]
            top.plot([float(r["seconds"]) for r in rows], error, STYLES.get(backend, "x-"),
                     label=backend)
            bottom.plot([int(r["resolution"]) for r in rows], error, STYLES.get(backend, "x-"),
                        label=backend)
        top.set_title(case, fontsize=10)
        style_log_axes(top, "wall time of the steps, s", "error")
        style_log_axes(bottom, "resolution, cells", "error")
    finish(fig, "lbmtrace report: the simulation's error against run time and resolution",
           output, fmt, 90)


if __name__ == "__main__":
    command_line(main, __doc__, sys.argv)
