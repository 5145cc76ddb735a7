"""What Cycles' Light Paths defaults buy Sunlit on the demo car: the
"pictures" car (coated paint with coat roughness 0.03, chrome, glass) under
Blender's forest.exr, its sun extracted, rendered by Sunlit with the Light
Paths controls off (unbiased: Clamp 0, Filter Glossy 0, caustics on) and
with Cycles' defaults (Clamp Indirect 10, Filter Glossy 1.0), which is what
an artist's F12 gives (session.light_path_params reads scene.cycles).

    blender -b --factory-startup -P bench/blender/bench_light_paths.py -- [--samples N]

Each setting renders two seeded halves of N samples (default 64) through
the whole bpy.ops.render.render. Prints per setting the wall time, the
image's mean luminance, its noise (the relative RMS of the halves'
difference / 2, and the same by the median absolute deviation, which a few
fireflies do not move) and its fireflies: pixels brighter than 3 x the
median of their 5 x 5 neighbourhood and than 0.05 of the image's mean
above it. The clamp and the blur are biased; the mean ratio says by how
much on this scene.
"""

import argparse
import os
import sys
import tempfile

import bpy  # noqa: F401
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import car_scene  # noqa: E402

HDRI = "forest"
SETTINGS = (("off (unbiased)", {"sample_clamp_direct": 0.0, "sample_clamp_indirect": 0.0,
                                "blur_glossy": 0.0}),
            ("Cycles' defaults", {"sample_clamp_direct": 0.0, "sample_clamp_indirect": 10.0,
                                  "blur_glossy": 1.0}))


def fireflies(luma):
    """Pixels brighter than 3 x their 5 x 5 neighbourhood's median and than
    the image mean / 20 above it."""
    padded = np.pad(luma, 2, mode="edge")
    stack = np.stack([padded[y:y + luma.shape[0], x:x + luma.shape[1]]
                      for y in range(5) for x in range(5)])
    median = np.median(stack, axis=0)
    return int(np.count_nonzero((luma > 3.0 * median) & (luma - median > 0.05 * luma.mean())))


def main():
    parser = argparse.ArgumentParser(description="Sunlit with and without Cycles' Light Paths "
                                     "defaults on the demo car")
    parser.add_argument("--samples", type=int, default=64)
    parser.add_argument("--width", type=int, default=320)
    args = parser.parse_args(car_scene.script_arguments())
    car_scene.enable_sunlit()
    height = args.width * 3 // 4
    scene = car_scene.build("pictures", hdri=car_scene.bundled(HDRI), strength=1.0,
                            rotation_deg=car_scene.SIDE_LIGHT_ROTATION_DEG[HDRI],
                            width=args.width, height=height)
    print("bench_light_paths: Blender %s, %d x %d, %s, Sunlit at %d samples in two halves"
          % (bpy.app.version_string, args.width, height, HDRI, args.samples))
    results = {}
    with tempfile.TemporaryDirectory() as folder:
        # One render unmeasured: the world's analysis is made and cached.
        car_scene.set_sunlit(scene, 1, mode="OFF")
        car_scene.render(scene, os.path.join(folder, "warm.exr"))
        for name, values in SETTINGS:
            halves, seconds = [], 0.0
            for seed in range(2):
                car_scene.set_sunlit(scene, args.samples // 2, seed=seed, mode="OFF")
                for key, value in values.items():
                    setattr(scene.cycles, key, value)
                rgb, spent = car_scene.render(scene, os.path.join(folder, "%d-%d.exr"
                                                                  % (len(results), seed)))
                halves.append(car_scene.luminance(rgb))
                seconds += spent
            a, b = halves
            mean = 0.5 * (a + b)
            results[name] = mean
            noise = float(np.sqrt(np.mean((a - b) ** 2 / 4.0))) / float(mean.mean())
            robust = 1.4826 * float(np.median(np.abs(a - b) / 2.0)) / float(mean.mean())
            print("%-18s %6.2f s, mean luminance %.5f, noise %.2f%% (by the median %.2f%%), "
                  "%d fireflies" % (name, seconds, float(mean.mean()), 100 * noise,
                                    100 * robust, fireflies(mean)))
    off, on = (results[name] for name, _ in SETTINGS)
    print("mean_ratio=%.4f (Cycles' defaults over off)" % (float(on.mean()) / float(off.mean())))


if __name__ == "__main__":
    main()
