"""Plot bench_speed.py's TSV: relative RMSE against wall time, log-log, one
curve per engine (Debian's matplotlib: /usr/bin/python3).

    /usr/bin/python3 bench/blender/plot_speed.py out/bench/speed.tsv docs/img/speed.png
"""

import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

LABELS = {"SUNLIT": "Sunlit (sun extracted, mode OFF)", "CYCLES": "Cycles CPU (original map)"}


def read(path):
    header, rows = {}, []
    with open(path) as f:
        for line in f:
            if line.startswith("#"):
                header.update(item.split("=", 1) for item in line[1:].split() if "=" in item)
            elif not line.startswith("engine"):
                engine, samples, seconds, error = line.split("\t")
                rows.append((engine, int(samples), float(seconds), float(error)))
    return header, rows


def main(tsv, png):
    header, rows = read(tsv)
    figure, axes = plt.subplots(figsize=(7.0, 4.8), dpi=110)
    for engine, style in (("CYCLES", "s-"), ("SUNLIT", "o-")):
        points = sorted((s, t, e) for en, s, t, e in rows if en == engine)
        if not points:
            continue
        axes.loglog([t for _, t, _ in points], [e for _, _, e in points], style,
                    label=LABELS[engine])
        for samples, seconds, error in points:
            axes.annotate("%d" % samples, (seconds, error), textcoords="offset points",
                          xytext=(4, 4), fontsize=7)
    axes.set_xlabel("wall time of bpy.ops.render.render (s)")
    axes.set_ylabel("relative RMSE of luminance vs converged reference (1)")
    axes.set_title("Car scene under %s, %s x %s px, Blender %s\n"
                   "reference: Cycles %s spp, its noise removed; point labels: samples per "
                   "pixel\nSunlit / Cycles RMSE at equal time, median: %s"
                   % (header.get("hdri", "?"), header.get("width", "?"),
                      header.get("height", "?"), header.get("blender", "?"),
                      header.get("reference_spp", "?"),
                      header.get("speed_rmse_ratio", "?")[:5]),
                   fontsize=9)
    axes.grid(True, which="both", alpha=0.3)
    axes.legend()
    figure.tight_layout()
    figure.savefig(png)
    print("wrote %s" % png)


if __name__ == "__main__":
    main(*sys.argv[1:3])
