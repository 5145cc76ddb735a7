#!/usr/bin/env python3
"""Plot the tabular-BRDF resolution study printed by bench_brdf.

    build/bench_brdf > brdf_resolution.tsv
    /usr/bin/python3 bench/plot_brdf.py brdf_resolution.tsv docs/img/brdf_resolution.png

Reads the tab-separated rows (a '#' comment line, a header, one row per model
and resolution) and draws three panels against nodes per axis: the relative
RMS error of the table against its analytic model (all direction pairs, and
pairs away from grazing), the albedo error, and memory with evaluation time.
"""

import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_rows(path):
    with open(path, newline="") as handle:
        lines = [line for line in handle if line.strip() and not line.startswith("#")]
    rows = list(csv.DictReader(lines, delimiter="\t"))
    if not rows:
        raise SystemExit("%s: no rows (expected bench_brdf's output)" % path)
    return rows


def main(argv):
    if len(argv) != 3:
        raise SystemExit("usage: plot_brdf.py BENCH_OUTPUT.tsv OUT.png")
    rows = read_rows(argv[1])
    models = []
    for row in rows:
        if row["model"] not in models:
            models.append(row["model"])
    colours = dict(zip(models, ["#555555", "#c08a00", "#2a6fbb", "#b83a3a", "#3a9a4a"]))
    figure, axes = plt.subplots(1, 3, figsize=(13, 4.2))
    floor = 1e-5  # Lambert tables are exact: draw their zeros at the floor
    for model in models:
        data = [r for r in rows if r["model"] == model]
        n = [int(r["resolution"]) for r in data]
        rms_all = [max(floor, float(r["rms_all"])) for r in data]
        rms_30 = [max(floor, float(r["rms_30"])) for r in data]
        albedo = [max(floor, float(r["albedo_err"])) for r in data]
        colour = colours[model]
        axes[0].plot(n, rms_30, "o-", color=colour, label=model + " (cos > 0.3)")
        axes[0].plot(n, rms_all, "o--", color=colour, alpha=0.6, label=model + " (all)")
        axes[1].plot(n, albedo, "o-", color=colour, label=model)
        if model == models[0]:
            mib = [int(r["bytes"]) / 2**20 for r in data]
            axes[2].plot(n, mib, "s-", color="black", label="memory (MiB)")
        ns = [float(r["ns_eval"]) for r in data]
        axes[2].plot(n, [x / 100.0 for x in ns], "o:", color=colour,
                     label=model + " eval (100 ns)")
    for axis in axes:
        axis.set_xscale("log", base=2)
        axis.set_xticks([8, 16, 32, 64])
        axis.set_xticklabels(["8", "16", "32", "64"])
        axis.set_xlabel("nodes per axis (sigma = theta = phi)")
        axis.grid(True, which="both", alpha=0.3)
    axes[0].set_yscale("log")
    axes[0].set_ylabel("relative RMS error of pi f_r")
    axes[0].set_title("table vs analytic model")
    axes[0].legend(fontsize=6.5, ncol=2)
    axes[1].set_yscale("log")
    axes[1].set_ylabel("max |albedo error| (sigma 0..80)")
    axes[1].set_title("albedo")
    axes[1].legend(fontsize=7)
    axes[2].set_yscale("log")
    axes[2].set_title("memory and evaluation time")
    axes[2].legend(fontsize=7)
    figure.tight_layout()
    figure.savefig(argv[2], dpi=110)


if __name__ == "__main__":
    main(sys.argv)
