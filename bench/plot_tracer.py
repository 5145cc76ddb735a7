#!/usr/bin/env python3
"""Plot what bench_extraction measured, for docs/rendering.md.

    build/bench_extraction > out/tracer_extraction.tsv
    python3 bench/plot_tracer.py out/tracer_extraction.tsv docs/img

Writes two pictures per map into the output folder:
  tracer-rmse-time-<map>.png     relative RMSE against wall time, log-log, one
                                 curve per method (original map with MIS, sun
                                 extracted with MIS, original map BSDF-only):
                                 the curve users choose their samples from;
  tracer-rmse-bounces-<map>.png  relative RMSE against samples per pixel for
                                 max_bounces 1, 2, 4 and 8, against an
                                 8-bounce reference.
"""

import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

LABELS = {
    "original_mis": "original map, importance sampled (MIS)",
    "extracted_mis": "sun extracted: residual + parallel sun (MIS)",
    "original_bsdf_only": "original map, BSDF sampling only",
}


def read(path):
    rows = {}
    with open(path, encoding="utf-8") as f:
        for row in csv.reader(f, delimiter="\t"):
            if not row or row[0].startswith("#") or row[0] in ("map",) or "=" in row[0]:
                continue
            name, method, seconds, spp, rmse = row
            rows.setdefault(name, {}).setdefault(method, []).append(
                (float(seconds), int(spp), float(rmse)))
    return rows


def plot_time(name, methods, out):
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for method, label in LABELS.items():
        points = sorted(methods.get(method, []))
        if points:
            ax.loglog([p[0] for p in points], [p[2] for p in points], "o-", label=label)
    ax.set_xlabel("wall time per render, s (create + run + read, 160 x 90 px)")
    ax.set_ylabel("relative RMSE against the converged original")
    ax.set_title("Error against time under %s" % name)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "tracer-rmse-time-%s.png" % name.replace(".exr", "")), dpi=110)
    plt.close(fig)


def plot_bounces(name, methods, out):
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for method in sorted(m for m in methods if m.startswith("bounces_")):
        points = sorted(methods[method], key=lambda p: p[1])
        ax.loglog([p[1] for p in points], [p[2] for p in points], "o-",
                  label="max_bounces %s" % method.split("_")[1])
    ax.set_xlabel("samples per pixel")
    ax.set_ylabel("relative RMSE against the 8-bounce reference")
    ax.set_title("Error by max_bounces, %s, sun extracted" % name)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "tracer-rmse-bounces-%s.png" % name.replace(".exr", "")),
                dpi=110)
    plt.close(fig)


def main():
    if len(sys.argv) != 3:
        raise SystemExit("usage: plot_tracer.py TSV OUT_DIR")
    rows = read(sys.argv[1])
    os.makedirs(sys.argv[2], exist_ok=True)
    for name, methods in rows.items():
        plot_time(name, methods, sys.argv[2])
        plot_bounces(name, methods, sys.argv[2])


if __name__ == "__main__":
    main()
