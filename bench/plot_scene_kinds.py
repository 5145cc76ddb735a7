"""The panorama classification, shown and tabulated (docs/correction.md,
"What kind of panorama").

For Blender's eight bundled maps (package blender-data) and the synthetic
panoramas of tests/py/scene_panoramas.py, each is detected, classified
(sunlit_classify_scene) and compensated as the CLI and the add-on did
before the classification (the fixed 4:1 and the IES clear ratio, applied
to any map) and as they do now (the fitted sky's own ratio, only for
daylight). Writes

  OUT/scene-kinds.png   every panorama tone-mapped, with the open-sky sample
                        the classification measured (open sky, and smooth
                        sky-coloured pixels off the fitted CIE sky), its
                        sources circled and numbered, and the kind, the
                        confidence and the evidence written on it;
  stdout                the table of docs/correction.md (markdown).

    python3 bench/plot_scene_kinds.py [OUT]       (default docs/img)

It uses Debian's matplotlib and numpy and the library through
addon/sunlit/native.py (SUNLIT_LIBRARY may name the build's libsunlit.so).
"""

import glob
import math
import os
import sys
import tempfile
import textwrap

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
sys.path.insert(0, os.path.join(ROOT, "addon"))
sys.path.insert(0, os.path.join(ROOT, "tests", "py"))
from sunlit import native  # noqa: E402
import scene_panoramas  # noqa: E402

BLENDER_WORLDS = "/usr/share/blender/datafiles/studiolights/world"
# The synthetic panoramas are built at this width: the width the bundled
# maps have, so both are measured alike.
SYNTHETIC_WIDTH = 1024
OPEN_COLOUR = "#1f5fff"
OFF_COLOUR = "#ff7f0e"


def maps():
    """(label, image) pairs: the bundled maps, then the synthetic ones."""
    for path in sorted(glob.glob(os.path.join(BLENDER_WORLDS, "*.exr"))):
        yield os.path.basename(path) + " (Blender)", None, native.Image.load(path)
    for name, build in scene_panoramas.ALL:
        rgb, nits, kind = build(seed=0, width=SYNTHETIC_WIDTH)
        # Through a file, as a user's panorama comes: half floats, the
        # whiteLuminance of a calibrated map.
        with tempfile.TemporaryDirectory() as folder:
            path = os.path.join(folder, name + ".exr")
            scene_panoramas.write_exr(path, rgb, nits)
            image = native.Image.load(path)
        yield name + " (synthetic)", kind, image


def tone_mapped(image):
    """The panorama as display RGB: Reinhard et al.'s global operator (2002),
    the luminance scaled to a key of 0.18 over its log-average and mapped
    by L / (1 + L), then gamma 1/2.2."""
    rgb = np.clip(np.nan_to_num(image.to_array(), nan=0.0, posinf=0.0, neginf=0.0), 0.0, None)
    y = rgb @ np.array([0.2126, 0.7152, 0.0722])
    positive = y[y > 0]
    log_average = float(np.exp(np.mean(np.log(positive)))) if positive.size else 1.0
    scaled = 0.18 * y / log_average
    ratio = np.where(y > 0, scaled / (1.0 + scaled) / np.maximum(y, 1e-30), 0.0)
    return np.clip(rgb * ratio[..., None], 0.0, 1.0) ** (1.0 / 2.2)


def scale_of(image, found, **options):
    try:
        return native.compensate(image, found, **options)["scale"]
    except native.SunlitError:
        return None  # no source, or no ratio at the sun's elevation


def measure(label, expected, image):
    with native.detect(image) as found:
        scene = native.classify(image, found)
        row = {"map": label, "expected": expected, "scene": scene, "sources": found.sources,
               "before_fixed": scale_of(image, found, ratio=4.0, force=True),
               "before_ies": scale_of(image, found, ratio="ies", force=True),
               "after_fitted": scale_of(image, found, ratio="fitted"),
               "after_fixed": scale_of(image, found, ratio=4.0)}
        sun = found.sources[scene["sun_index"]] if scene["sun_index"] >= 0 else None
        try:
            row["points"], _ = native.open_sky_points(
                image, found, sun["elevation_deg"] if sun else 90.0,
                sun["azimuth_deg"] if sun else 0.0)
        except native.SunlitError:
            row["points"] = np.zeros((0, 3))
    row["picture"] = tone_mapped(image)
    return row


def draw(rows, path):
    columns = 2
    lines = math.ceil(len(rows) / columns)
    figure, axes = plt.subplots(lines, columns, figsize=(15, 3.9 * lines), squeeze=False)
    for axis in axes.flat[len(rows):]:
        axis.axis("off")
    for axis, row in zip(axes.flat, rows):
        picture = row["picture"]
        axis.imshow(picture, extent=(0.0, 1.0, -90.0, 90.0), aspect="auto")
        # Every second sampled pixel, small, so the panorama stays
        # readable under them.
        points = row["points"][::2]
        for value, colour in ((1.0, OPEN_COLOUR), (0.0, OFF_COLOUR)):
            chosen = points[points[:, 2] == value]
            axis.scatter(chosen[:, 0], 90.0 - 180.0 * chosen[:, 1], s=2.0, c=colour,
                         alpha=0.85, linewidths=0)
        for number, source in enumerate(row["sources"], 1):
            u, v = native.equirect_uv(source["direction"])
            axis.scatter([u], [90.0 - 180.0 * v], s=90, facecolors="none", edgecolors="red",
                         linewidths=1.2)
            axis.annotate(str(number), (u, 90.0 - 180.0 * v), xytext=(4, 4),
                          textcoords="offset points", color="red", fontsize=8)
        scene = row["scene"]
        verdict = "%s (%.2f)" % (scene["kind"], scene["confidence"])
        if row["expected"] and row["expected"] != scene["kind"]:
            verdict += ", expected %s" % row["expected"]
        axis.set_title("%s: %s" % (row["map"], verdict), fontsize=10)
        axis.text(0.005, -88.0, textwrap.fill(" ".join(scene["evidence"]), 95), fontsize=7,
                  color="white", va="bottom",
                  bbox={"facecolor": "black", "alpha": 0.6, "pad": 1.5})
        axis.axhline(0.0, color="white", linewidth=0.5, linestyle=":")
        axis.set_xlim(0.0, 1.0)
        axis.set_ylim(-90.0, 90.0)
        axis.set_xlabel("panorama u (0 to 1, Blender's equirectangular mapping)", fontsize=8)
        axis.set_ylabel("elevation (deg)", fontsize=8)
        axis.tick_params(labelsize=7)
    handles = [plt.Line2D([], [], color=OPEN_COLOUR, marker="o", markersize=5, linestyle=""),
               plt.Line2D([], [], color=OFF_COLOUR, marker="o", markersize=5, linestyle=""),
               plt.Line2D([], [], color="red", marker="o", markersize=9, fillstyle="none",
                          linestyle="")]
    labels = ["open sky: sampled pixel within a factor of 2 of the fitted CIE sky",
              "sampled pixel, smooth and sky-coloured, off the fitted CIE sky",
              "detected source (numbered, brightest first)"]
    figure.suptitle("Panorama classification (sunlit_classify_scene): kind (confidence), "
                    "evidence at the bottom left of each map", y=0.997)
    figure.legend(handles, labels, loc="upper center", ncol=3, fontsize=9,
                  bbox_to_anchor=(0.5, 0.988))
    figure.tight_layout(rect=(0, 0, 1, 0.975))
    figure.savefig(path, dpi=80)
    plt.close(figure)


def number(value, digits=3):
    if value is None:
        return "-"
    return "%.*g" % (digits, value)


def table(rows):
    print("| map | kind (confidence) | solar disc: contrast, core radius | 2nd source share "
          "| open sky, CIE type | upper/lower | sources' share | sky colour | scale before: "
          "4:1, IES | scale now: fitted, 4:1 |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for row in rows:
        s = row["scene"]
        disc = ("%s, %.2f deg%s" % (number(s["sun_contrast"]), s["sun_core_radius_deg"],
                                     " (clipped)" if s["sun_clipped"] else "")
                if s["sun_index"] >= 0 else "no candidate")
        print("| %s | %s (%.2f) | %s | %.2f | %s, %d | %s | %.2f | %.0f K, %.3f | %s, %s | "
              "%s, %s |" % (
                  row["map"], s["kind"], s["confidence"], disc, s["second_source_share"],
                  "%.2f" % s["open_sky_fraction"] if s["open_sky_fraction"] >= 0 else "unfit",
                  s["sky_cie_type"], number(s["upper_lower_ratio"]), s["sources_share"],
                  s["sky_cct_k"], s["sky_daylight_distance"], number(row["before_fixed"]),
                  number(row["before_ies"]), number(row["after_fitted"]),
                  number(row["after_fixed"])))


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "docs", "img")
    os.makedirs(out, exist_ok=True)
    rows = [measure(label, expected, image) for label, expected, image in maps()]
    draw(rows, os.path.join(out, "scene-kinds.png"))
    table(rows)
    wrong = [r["map"] for r in rows if r["expected"] and r["expected"] != r["scene"]["kind"]]
    print("\n%d maps, %d classified against their construction: %s" % (
        len(rows), len(rows) - len(wrong), "all right" if not wrong else "wrong: %s" % wrong))


if __name__ == "__main__":
    main()
