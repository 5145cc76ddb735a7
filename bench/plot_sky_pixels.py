#!/usr/bin/env python3
"""Draw the sky pixels `sunlit correct --reconstruct --sky-pixel auto`
suggests on Blender's forest and city worlds, for docs/correction.md.

    SUNLIT_CLI=build/sunlit /usr/bin/python3 bench/plot_sky_pixels.py docs/img/sky-pixels-forest-city.png

Each panel is the panorama (tone-mapped for display) with the five
suggestions, ranked, and the one the reconstruction used. The places and
times are the illustrative guesses of docs/correction.md's reconstruction
table (the maps carry none).
"""

import json
import os
import subprocess
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "addon"))
from sunlit import native  # noqa: E402

WORLDS = "/usr/share/blender/datafiles/studiolights/world"
CASES = [  # name, latitude, longitude, local time (docs/correction.md)
    ("forest", "48.0", "8.0", "2024-09-20T09:00+02:00"),
    ("city", "52.37", "4.90", "2024-06-21T11:00+02:00"),
]


def reconstruct(cli, path, latitude, longitude, time):
    run = subprocess.run([cli, "correct", path, "--reconstruct", "--fit", "--sky-pixel", "auto",
                          "--lat", latitude, "--lon", longitude, "--time", time, "--json"],
                         capture_output=True, text=True, check=False)
    if run.returncode != 0:
        raise SystemExit("sunlit correct %s failed: %s" % (path, run.stderr.strip()))
    return json.loads(run.stdout)


def display(path):
    """The panorama tone-mapped for the eye: Reinhard on luminance scaled to
    the median, then the sRGB curve."""
    rgb = native.Image.load(path).to_array().clip(0.0, None)
    luminance = rgb @ np.array([0.2126, 0.7152, 0.0722])
    key = np.median(luminance[luminance > 0]) * 4.0
    scaled = rgb / key
    mapped = scaled / (1.0 + (scaled @ np.array([0.2126, 0.7152, 0.0722])))[..., None]
    return np.where(mapped <= 0.0031308, 12.92 * mapped,
                    1.055 * np.power(mapped.clip(0.0031308, 1.0), 1 / 2.4) - 0.055).clip(0, 1)


def main():
    if len(sys.argv) != 2:
        raise SystemExit(__doc__)
    cli = os.environ.get("SUNLIT_CLI", "build/sunlit")
    figure, axes = plt.subplots(len(CASES), 1, figsize=(9, 4.6 * len(CASES)))
    for axis, (name, latitude, longitude, time) in zip(axes, CASES):
        path = os.path.join(WORLDS, name + ".exr")
        report = reconstruct(cli, path, latitude, longitude, time)
        # u from 0 to 1 across, elevation from +90 (top) to -90 (bottom).
        axis.imshow(display(path), extent=(0.0, 1.0, -90.0, 90.0), aspect="auto")
        pixels = report["suggested_sky_pixels"]
        axis.scatter([p["u"] for p in pixels], [90.0 - 180.0 * p["v"] for p in pixels],
                     marker="+", s=160, linewidths=2, color="red",
                     label="suggested sky pixels (best first: 1..%d)" % len(pixels))
        for rank, p in enumerate(pixels, 1):
            axis.annotate(str(rank), (p["u"], 90.0 - 180.0 * p["v"]), xytext=(6, 4),
                          textcoords="offset points", color="red", fontsize=9)
        axis.scatter([report["sky_u"]], [90.0 - 180.0 * report["sky_v"]], marker="o", s=160,
                     facecolors="none", edgecolors="yellow", linewidths=2,
                     label="pixel used (CIE type %d)" % report["sky_type"])
        axis.set_title("%s.exr (Blender studio light): open sky %.0f %%, sun scaled x%.3g"
                       % (name, 100.0 * report["open_sky_fraction"], report["scale"]))
        axis.set_xlabel("u (panorama width, 0 to 1)")
        axis.set_ylabel("elevation (degrees)")
        axis.set_ylim(-10.0, 90.0)
        axis.legend(loc="lower right", fontsize=8)
    figure.tight_layout()
    figure.savefig(sys.argv[1], dpi=100)


if __name__ == "__main__":
    main()
