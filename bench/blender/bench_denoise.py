"""What denoising buys, Sunlit against Cycles at equal wall time, each
with OpenImageDenoise (docs/addon.md, "Denoise: measured"): the car scene
of bench_speed.py (Lambertian car, CIE clear sky with its sun, 4 bounces,
0.01 px filter), Sunlit with the sun extracted (mode OFF), Cycles on the
original map. Both denoise with Blender's OpenImageDenoise, Accurate
prefilter, albedo and normal guides (Sunlit: scene.sunlit.use_denoising;
Cycles: use_denoising, denoiser OPENIMAGEDENOISE). Needs a Blender whose
build has it: the bpy module (Debian's 3.4.1 has none, and says so).

    PYTHON_WITH_BPY bench/blender/bench_denoise.py [--quick]

The reference: Cycles at 2048 samples (--quick: 1024) in two seeded halves,
undenoised; its own noise is taken out of every MSE (compare.py). Each
engine renders once unmeasured, then at 16, 64 and 256 samples (--quick:
16 and 64), each render call timed whole. Prints per render the relative
RMSE of the denoised image (and, for Sunlit, of its Noisy Image pass: what
denoising took away), then Sunlit's denoised RMSE over Cycles' at Sunlit's
wall times, Cycles' interpolated log-log: `denoised_equal_time_ratio=`.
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
import compare  # noqa: E402
import exr_layers  # noqa: E402
from sunlit import compat  # noqa: E402

WIDTH, HEIGHT = 320, 240


def set_engine(scene, engine, samples, seed, denoise):
    if engine == "CYCLES":
        car_scene.set_cycles(scene, samples, seed=seed)
        cycles = scene.cycles
        cycles.use_denoising = denoise
        if denoise:
            cycles.denoiser = "OPENIMAGEDENOISE"
            cycles.denoising_prefilter = "ACCURATE"
            cycles.denoising_input_passes = "RGB_ALBEDO_NORMAL"
    else:
        car_scene.set_sunlit(scene, samples, seed=seed, mode="OFF")
        settings = scene.sunlit
        settings.use_denoising = denoise
        settings.denoising_prefilter = "ACCURATE"
        settings.denoising_input_passes = "RGB_ALBEDO_NORMAL"


def render(scene, path):
    """(Combined RGB, Noisy Image RGB or None, wall seconds) of one render
    into a multilayer EXR."""
    settings = scene.render.image_settings
    compat.use_multilayer_exr(settings, True)
    settings.color_depth = "32"
    settings.exr_codec = "NONE"
    scene.render.filepath = path
    start = time.perf_counter()
    bpy.ops.render.render(write_still=True)
    seconds = time.perf_counter() - start
    found = exr_layers.passes(exr_layers.read_exr(path), scene.view_layers[0].name,
                              (("Combined", "RGB"), ("Noisy Image", "RGB")))
    compat.use_multilayer_exr(settings, False)  # what car_scene's settings expect next
    return found.get("Combined"), found.get("Noisy Image"), seconds


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    args = parser.parse_args(car_scene.script_arguments())
    car_scene.enable_sunlit()
    from sunlit.engine import denoise

    ok, why = denoise.available()
    if not ok:
        print("bench_denoise: SKIPPED: %s" % why)
        return
    counts = (16, 64) if args.quick else (16, 64, 256)
    reference_samples = 1024 if args.quick else 2048
    scene = car_scene.build("lambert", interpolation="Closest", width=WIDTH, height=HEIGHT)
    with tempfile.TemporaryDirectory() as folder:
        halves = []
        for half in range(2):
            set_engine(scene, "CYCLES", reference_samples // 2, 1000 + half, False)
            rgb, _, seconds = render(scene, os.path.join(folder, "reference-%d.exr" % half))
            halves.append(rgb)
            print("reference half %d: Cycles %d spp, %.1f s" % (half, reference_samples // 2,
                                                                seconds), flush=True)
        reference = compare.Halves(*halves)
        curves = {"CYCLES": [], "SUNLIT": []}
        for engine in ("CYCLES", "SUNLIT"):
            set_engine(scene, engine, 1, 7, True)
            render(scene, os.path.join(folder, "warm-up.exr"))  # unmeasured
            for samples in counts:
                set_engine(scene, engine, samples, 11, True)
                rgb, noisy, seconds = render(scene, os.path.join(folder, "denoised.exr"))
                error = compare.relative_rmse(rgb, reference.image, reference.variance)
                curves[engine].append((seconds, error))
                extra = ""
                if noisy is not None:
                    extra = ", undenoised %.4f" % compare.relative_rmse(
                        noisy, reference.image, reference.variance)
                print("%-6s %4d spp  %6.2f s  relative RMSE denoised %.4f%s"
                      % (engine.title(), samples, seconds, error, extra), flush=True)
    cycles = sorted(curves["CYCLES"])
    t_c = np.log([c[0] for c in cycles])
    e_c = np.log([c[1] for c in cycles])
    ratios = []
    for seconds, error in sorted(curves["SUNLIT"]):
        if t_c[0] <= math.log(seconds) <= t_c[-1]:
            ratio = error / math.exp(np.interp(math.log(seconds), t_c, e_c))
            ratios.append(ratio)
            print("at %.2f s: Sunlit's denoised RMSE / Cycles' = %.3f" % (seconds, ratio))
    median = float(np.median(ratios)) if ratios else float("nan")
    print("denoised_equal_time_ratio=%.3f (median over %d times; Blender %s, %d x %d, "
          "reference %d spp)" % (median, len(ratios), bpy.app.version_string, WIDTH, HEIGHT,
                                 reference_samples))


if __name__ == "__main__":
    main()
