"""The sun's shadow on a shadow catcher, Sunlit against Cycles in the same
Blender (docs/addon.md, "Shadow catcher: measured"): the car scene
(car_scene.py, Lambertian) with its ground marked Shadow Catcher, Film
Transparent and View Layer > Passes > Shadow Catcher on in both engines,
under the CIE clear sky with its sun. Sunlit extracts the sun (a parallel
light: the shadow ray decides the umbra), Cycles samples the map.

    blender -b --factory-startup -P bench/blender/bench_shadow_catcher.py -- [--quick]
    PYTHON_WITH_BPY bench/blender/bench_shadow_catcher.py [--quick]

For each engine and each sample count (16, 64, 256; --quick: 16 and 64),
two seeded renders of half the samples; the Shadow Catcher pass (the ratio
the backplate is multiplied by) read from the multilayer EXR. Figures, over
the ground pixels (transparent in every render's matte) of the shadow's box
(whole 8-pixel blocks around the pixels whose ratio in Cycles'
most-sampled render is under 0.7):
- noise: the relative standard error of the two halves' mean, sqrt(mean
  of (a - b)^2 / 4) / mean ratio, and the same spread measured by the
  median (1.4826 x median |a - b| / 2, which fireflies do not move), with
  the wall time of the two renders;
- the shadow's edge: its 10-90 % width in pixels down the image's columns,
  the mean over the ground columns that cross the shadow, at the highest
  sample count;
- the two engines' mean ratio in the box (the extraction's and the
  sampling's agreement);
- time_to_1pct_ratio=: Sunlit's wall time to a noise of 1 % over Cycles',
  each interpolated (or extrapolated) log-log between its sample counts
  (an upper bound when Cycles' noise does not reach 1 %), and
  time_to_1pct_ratio_median= by the median's noise. The goal: <= 0.25.
"""

import argparse
import math
import os
import sys
import tempfile
import time

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import car_scene  # noqa: E402  (puts the add-on on sys.path)
import exr_layers  # noqa: E402
from sunlit import compat  # noqa: E402

WIDTH, HEIGHT = 320, 240
BLOCK = 8
GOAL_TIME_RATIO = 0.25
NOISE_TARGET = 0.01


def arguments():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="16 and 64 samples only")
    parser.add_argument("--keep", metavar="FOLDER",
                        help="write the renders' multilayer EXRs there (default: a temporary "
                             "folder, removed)")
    return parser.parse_args(car_scene.script_arguments())


def build():
    scene = car_scene.build("lambert", width=WIDTH, height=HEIGHT)
    bpy.data.objects["Ground"].is_shadow_catcher = True
    layer = scene.view_layers[0]
    layer.cycles.use_pass_shadow_catcher = True
    layer.sunlit.use_pass_shadow_catcher = True
    return scene


def ratio_pass(scene, engine, samples, seed, folder):
    """(H x W x 3 ratio, top row first; H x W the matte's alpha, 0 on the
    ground; wall seconds of the render)."""
    compat.use_multilayer_exr(scene.render.image_settings, False)  # set_* below expects it
    if engine == "CYCLES":
        car_scene.set_cycles(scene, samples, seed=seed)
    else:
        car_scene.set_sunlit(scene, samples, seed=seed, mode="OFF", extract=True)
    scene.render.film_transparent = True
    settings = scene.render.image_settings
    compat.use_multilayer_exr(settings, True)
    settings.color_depth = "32"
    settings.exr_codec = "NONE"
    scene.render.filepath = os.path.join(folder, "%s-%d-%d.exr" % (engine, samples, seed))
    start = time.perf_counter()
    bpy.ops.render.render(write_still=True)
    seconds = time.perf_counter() - start
    found = exr_layers.passes(exr_layers.read_exr(scene.render.filepath),
                              scene.view_layers[0].name,
                              (("Shadow Catcher", "RGB"), ("Combined", "RGBA")))
    return found["Shadow Catcher"], found["Combined"][..., 3], seconds


def shadow_box(ratio):
    rows, cols = np.nonzero(ratio.mean(axis=-1) < 0.7)
    if rows.size == 0:
        raise SystemExit("bench_shadow_catcher: no shadow in view (no ratio under 0.7)")
    top = max(0, (rows.min() // BLOCK - 1) * BLOCK)
    bottom = min(HEIGHT, (rows.max() // BLOCK + 2) * BLOCK)
    left = max(0, (cols.min() // BLOCK - 1) * BLOCK)
    right = min(WIDTH, (cols.max() // BLOCK + 2) * BLOCK)
    return int(top), int(bottom), int(left), int(right)


def _falls_below(profile, level, start):
    """Where `profile`, walking down from index `start` (above `level`
    there), first falls below `level`: the position between the two pixels
    around the crossing, linearly interpolated; None when it never does."""
    for x in range(start, profile.size - 1):
        a, b = profile[x], profile[x + 1]
        if a >= level > b:
            return x + (a - level) / (a - b)
    return None


def edge_width(ratio, ground, box):
    """The shadow's 10-90 % width in pixels down the image's columns (the
    camera sees the ground at a grazing angle: the shadow's long edges run
    along the rows): on each column of the box that is ground from top to
    bottom and crosses the shadow (its grey ratio falls by 0.3 or more from
    the column's lit level, its 95th percentile, to its minimum), the
    distance between its falls below 90 % and below 10 % of the drop at the
    shadow's upper edge; the mean over those columns, and their count."""
    top, bottom, left, right = box
    grey = ratio.mean(axis=-1)
    widths = []
    for x in range(left, right):
        if not ground[top:bottom, x].all():
            continue
        column = grey[top:bottom, x]
        lit, umbra = float(np.percentile(column, 95)), float(column.min())
        drop = lit - umbra
        if drop < 0.3:
            continue
        middle = int(np.argmax(column < umbra + 0.5 * drop))
        # The last pixel above 90 % before the middle, then the two
        # crossings downwards from there.
        above = np.nonzero(column[:middle] >= umbra + 0.9 * drop)[0]
        if above.size == 0:
            continue
        start = int(above[-1])
        y90 = _falls_below(column, umbra + 0.9 * drop, start)
        y10 = _falls_below(column, umbra + 0.1 * drop, start)
        if y90 is not None and y10 is not None:
            widths.append(y10 - y90)
    return (float(np.mean(widths)) if widths else float("nan")), len(widths)


def time_to_target(points):
    """Wall seconds to NOISE_TARGET from (seconds, noise) pairs, log-log
    between the two nearest (or extrapolated from the last two)."""
    points = sorted(points)
    for (t0, n0), (t1, n1) in zip(points, points[1:]):
        if n1 <= NOISE_TARGET <= n0 or (t1, n1) == points[-1]:
            slope = (math.log(n1) - math.log(n0)) / (math.log(t1) - math.log(t0))
            if slope >= 0:
                return float("inf")
            return math.exp(math.log(t0) + (math.log(NOISE_TARGET) - math.log(n0)) / slope)
    return points[0][0]


def main():
    args = arguments()
    car_scene.enable_sunlit()
    counts = (16, 64) if args.quick else (16, 64, 256)
    scene = build()
    results = {}
    with tempfile.TemporaryDirectory() as temporary:
        folder = args.keep or temporary
        os.makedirs(folder, exist_ok=True)
        for engine in ("CYCLES", "SUNLIT"):
            for samples in counts:
                halves = [ratio_pass(scene, engine, samples // 2, seed, folder)
                          for seed in (1, 2)]
                results[engine, samples] = halves
    box = shadow_box(0.5 * (results["CYCLES", counts[-1]][0][0]
                            + results["CYCLES", counts[-1]][1][0]))
    top, bottom, left, right = box
    # The ground: transparent in every render's matte (the car is not).
    ground = np.ones((HEIGHT, WIDTH), bool)
    for halves in results.values():
        for _, alpha, _ in halves:
            ground &= alpha == 0.0
    inside = ground[top:bottom, left:right]
    print("bench_shadow_catcher: Blender %s, %d x %d, the shadow's box rows %d-%d, columns "
          "%d-%d, %d ground pixels in it" % (bpy.app.version_string, WIDTH, HEIGHT, top, bottom,
                                            left, right, int(inside.sum())))
    noise_points, robust_points = {}, {}
    for (engine, samples), halves in sorted(results.items()):
        (a, _, ta), (b, _, tb) = halves
        a, b = a[top:bottom, left:right][inside], b[top:bottom, left:right][inside]
        mean = float((0.5 * (a + b)).mean())
        noise = float(np.sqrt(np.mean((a - b) ** 2 / 4.0))) / mean
        # The same spread by the median: the scale of the bulk of the
        # pixels, which a few fireflies do not move (1.4826 x the median
        # absolute deviation is a Gaussian's sigma).
        robust = 1.4826 * float(np.median(np.abs(a - b) / 2.0)) / mean
        seconds = ta + tb
        noise_points.setdefault(engine, []).append((seconds, noise))
        robust_points.setdefault(engine, []).append((seconds, robust))
        print("%-6s %4d samples: %6.2f s, noise %.4f (%.2f%%; by the median %.2f%%), "
              "mean ratio %.4f" % (engine.title(), samples, seconds, noise, 100 * noise,
                                   100 * robust, mean))
    for engine in ("CYCLES", "SUNLIT"):
        (a, _, _), (b, _, _) = results[engine, counts[-1]]
        width, columns = edge_width(0.5 * (a + b), ground, box)
        print("%s: the shadow edge's 10-90%% width at %d samples: %.2f px (%d columns)"
              % (engine.title(), counts[-1], width, columns))
    cycles_time = time_to_target(noise_points["CYCLES"])
    sunlit_time = time_to_target(noise_points["SUNLIT"])
    bound = ""
    if not math.isfinite(cycles_time) or cycles_time > max(noise_points["CYCLES"])[0]:
        # Cycles' noise did not fall to 1 % within its sample counts (its
        # fireflies): its time to 1 % is at least its longest render's, and
        # the ratio at most Sunlit's time over that.
        longest = max(noise_points["CYCLES"])[0]
        cycles_time, bound = longest, " (an upper bound: Cycles' noise did not reach 1 %% within " \
            "%d samples, %.1f s)" % (counts[-1], longest)
    ratio = sunlit_time / cycles_time
    print("time to a noise of 1%%: Sunlit %.2f s, Cycles %s" % (
        sunlit_time, "%.2f s" % cycles_time if not bound else "more than %.2f s" % cycles_time))
    print("time_to_1pct_ratio=%.3f%s (goal <= %.2f: %s)"
          % (ratio, bound, GOAL_TIME_RATIO, "met" if ratio <= GOAL_TIME_RATIO else "missed"))
    cycles_robust = time_to_target(robust_points["CYCLES"])
    sunlit_robust = time_to_target(robust_points["SUNLIT"])
    print("time to a noise of 1%% by the median: Sunlit %.2f s, Cycles %.2f s; "
          "time_to_1pct_ratio_median=%.3f" % (sunlit_robust, cycles_robust,
                                              sunlit_robust / cycles_robust))


if __name__ == "__main__":
    main()
