"""Run inside Blender: blender -b --factory-startup --python-exit-code 1 -P this
(or, under the bpy module, PYTHON this).

Sunlit against Cycles on the car scene (bench/blender/car_scene.py), small
and quick: the Lambertian car under the CIE clear sky with its sun, 160 x
120, Sunlit with the sun extracted and not corrected (world.sunlit.mode
'OFF') at 2 x 64 samples, Cycles at 2 x 128 samples of the original map,
both through bpy.ops.render.render with a 0.01 px pixel filter and 4
bounces. The full check (1024 against 2048 samples, 320 x 240) is
bench/blender/bench_agreement.py.

Each engine renders two halves (two seeds), which measure each pixel's
noise (bench/blender/compare.py). The tolerances come from those
statistics, 4 standard errors:
- means: |mean(S) / mean(C) - 1| < 1% + 4 sigma of that difference;
- the noise-free relative RMSE sqrt(mean((S - C)^2) - noise) / mean(C): its
  lower 4-sigma bound must be under 3% (the disagreement is not shown to
  exceed the goal).
And the check must be able to fail: 1% + 4 sigma must be under 3% (a 3%
energy error would be caught), and the same statistics must reject the
Sunlit image mirrored left to right (a mapping slip).
"""

import os
import sys
import tempfile
import traceback

ROOT = os.environ.get("SUNLIT_ROOT", os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                                  "..", ".."))
sys.path.insert(0, os.path.join(ROOT, "addon"))
sys.path.insert(0, os.path.join(ROOT, "bench", "blender"))

import bpy  # noqa: E402,F401
import numpy as np  # noqa: E402

WIDTH, HEIGHT = 160, 120
SUNLIT_SAMPLES, CYCLES_SAMPLES = 128, 256


def main():
    failed = False
    try:
        with tempfile.TemporaryDirectory() as folder:
            os.environ.setdefault("SUNLIT_BENCH_CACHE", folder)
            import bench_agreement
            import car_scene
            import compare

            car_scene.enable_sunlit()
            figures, (cycles_rgb, sunlit_rgb) = bench_agreement.run(
                WIDTH, HEIGHT, SUNLIT_SAMPLES, CYCLES_SAMPLES, folder)
            for line in compare.report(figures, "Blender %s" % bpy.app.version_string):
                print(line)
            sigma = figures["mean_difference_sigma"]
            bound = 0.01 + 4 * sigma
            assert bound < 0.03, "too noisy to catch a 3%% error (bound %.4f)" % bound
            assert abs(figures["mean_difference"]) < bound, \
                "means differ by %+.3f%% (allowed %.3f%%)" % (
                    100 * figures["mean_difference"], 100 * bound)
            assert figures["bias_relative_rmse_lower"] < 0.03, \
                "noise-free relative RMSE %.3f%% (lower bound %.3f%%) exceeds 3%%" % (
                    100 * figures["bias_relative_rmse"],
                    100 * figures["bias_relative_rmse_lower"])
            # The control: the same statistics reject a mirrored image.
            images = [car_scene.native.Image.load(os.path.join(folder, "sunlit-%d.exr" % h))
                      for h in range(2)]
            mirrored = compare.Halves(*[np.flip(i.to_array()[..., :3], axis=1)
                                        for i in images])
            control = compare.agreement(mirrored, compare.Halves(
                *[car_scene.native.Image.load(os.path.join(folder, "cycles-%d.exr" % h))
                  .to_array()[..., :3] for h in range(2)]))
            print("control (Sunlit mirrored): noise-free relative RMSE %.2f%% (lower %.2f%%)"
                  % (100 * control["bias_relative_rmse"],
                     100 * control["bias_relative_rmse_lower"]))
            assert control["bias_relative_rmse_lower"] > 0.03, "a mirrored image passes"
            print("ok   Sunlit agrees with Cycles: means %+.3f%% (bound %.3f%%), noise-free "
                  "relative RMSE %.3f%%; Sunlit %.1f s, Cycles %.1f s"
                  % (100 * figures["mean_difference"], 100 * bound,
                     100 * figures["bias_relative_rmse"], figures["sunlit_seconds"],
                     figures["cycles_seconds"]))
    except Exception:
        failed = True
        print("FAIL Sunlit against Cycles")
        traceback.print_exc()
    print("cycles agreement: %s" % ("FAILED" if failed else "passed"))
    if failed:
        sys.exit(1)


main()
