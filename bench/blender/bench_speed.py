"""Sunlit against Cycles at equal wall time on the car scene (docs/addon.md,
"Against Cycles"): the relative RMSE of each engine's image against a
converged reference, against the wall time of the whole
bpy.ops.render.render call, both on all cores. Goal: Sunlit's RMSE at most
0.5 x Cycles' at the same time.

    blender -b --factory-startup -P bench/blender/bench_speed.py -- [--quick] [--tsv F]
                                                                 [--sampler independent|sobol]
    /usr/bin/python3 bench/blender/plot_speed.py F docs/img/speed-NAME.png

The scene is bench_agreement's (Lambertian car, CIE clear sky with its
sun, 4 bounces, 0.01 px filter); Sunlit extracts the sun without
correction (mode 'OFF'), Cycles samples the original map. The reference is
Cycles at many samples in two halves (two seeds): its own noise, measured
from the halves, is taken out of every MSE (bench/blender/compare.py), so
the curves show each engine's error alone; Sunlit's curve includes its
disagreement with Cycles too (0.1-0.3% noise-free, bench_agreement).

Each engine first renders once unmeasured (Cycles loads its kernels,
Sunlit analyses the world's panorama and caches it, as in any session that
renders twice); then every render call is timed whole, export and
analysis look-up included. Prints one line per render, the RMSE ratio at
equal time and `speed_rmse_ratio=`; writes a TSV for the plot.
"""

import argparse
import math
import os
import sys
import time

import bpy  # noqa: F401
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import car_scene  # noqa: E402
import compare  # noqa: E402


def settings(quick):
    if quick:
        return dict(width=160, height=120, reference=2048,
                    samples=[2, 4, 8, 16, 32, 64, 128])
    return dict(width=320, height=240, reference=4096,
                samples=[2, 4, 8, 16, 32, 64, 128, 256, 512])


def set_engine(scene, engine, samples, seed, sampler=None):
    if engine == "CYCLES":
        car_scene.set_cycles(scene, samples, seed=seed)
    else:
        car_scene.set_sunlit(scene, samples, seed=seed, mode="OFF", sampler=sampler)


def ratio_at_equal_time(curves):
    """Sunlit's RMSE over Cycles' at Sunlit's times, Cycles' log RMSE
    interpolated linearly in log time (only inside Cycles' time range).
    Returns [(seconds, ratio)]."""
    cycles = sorted(curves["CYCLES"])
    t_c = np.log([c[0] for c in cycles])
    e_c = np.log([c[1] for c in cycles])
    out = []
    for seconds, error in sorted(curves["SUNLIT"]):
        if t_c[0] <= math.log(seconds) <= t_c[-1]:
            out.append((seconds, error / math.exp(np.interp(math.log(seconds), t_c, e_c))))
    return out


def main():
    parser = argparse.ArgumentParser(description="RMSE at equal wall time, Sunlit vs Cycles")
    parser.add_argument("--quick", action="store_true", help="160x120, a few minutes")
    parser.add_argument("--hdri", help="panorama (default: the CIE clear sky with its sun)")
    parser.add_argument("--strength", type=float)
    parser.add_argument("--tsv", help="write engine, samples, seconds, relative RMSE here")
    parser.add_argument("--folder", help="where the renders go (default out/bench)")
    parser.add_argument("--sampler", choices=("independent", "sobol"),
                        help="Sunlit's sampler (default: scene.sunlit's default)")
    args = parser.parse_args(car_scene.script_arguments())
    sampler = args.sampler.upper() if args.sampler else None
    car_scene.enable_sunlit()
    folder = args.folder or car_scene.sky_folder()
    config = settings(args.quick)
    scene = car_scene.build("lambert", hdri=args.hdri, strength=args.strength,
                            interpolation="Closest", width=config["width"],
                            height=config["height"])
    hdri = os.path.basename(scene.world.node_tree.nodes["Environment Texture"].image.filepath)
    started = time.perf_counter()

    halves = []
    for half in range(2):
        set_engine(scene, "CYCLES", config["reference"] // 2, 1000 + half)
        rgb, seconds = car_scene.render(scene, os.path.join(folder, "reference-%d.exr" % half))
        halves.append(rgb)
        print("reference half %d: Cycles %d spp, %.1f s" % (half, config["reference"] // 2,
                                                            seconds), flush=True)
    reference = compare.Halves(*halves)
    noise = math.sqrt(float(reference.variance.mean())) / reference.mean
    print("reference: Cycles %d spp, its own relative RMSE %.3f%% (taken out below)"
          % (config["reference"], 100 * noise), flush=True)

    curves = {"SUNLIT": [], "CYCLES": []}
    rows = []
    for engine in ("CYCLES", "SUNLIT"):
        set_engine(scene, engine, 1, 7, sampler)
        car_scene.render(scene, os.path.join(folder, "warm-up.exr"))  # unmeasured
        for samples in config["samples"]:
            set_engine(scene, engine, samples, 11, sampler)
            rgb, seconds = car_scene.render(scene, os.path.join(folder, "speed.exr"))
            error = compare.relative_rmse(rgb, reference.image, reference.variance)
            curves[engine].append((seconds, error))
            rows.append((engine, samples, seconds, error))
            print("%-6s %5d spp  %7.2f s  relative RMSE %.4f" % (engine, samples, seconds,
                                                                 error), flush=True)

    ratios = ratio_at_equal_time(curves)
    for seconds, ratio in ratios:
        print("at %.2f s: Sunlit's RMSE / Cycles' = %.3f" % (seconds, ratio))
    median = float(np.median([r for _, r in ratios])) if ratios else float("nan")
    print("speed_rmse_ratio=%.3f (median over %d times; goal <= 0.5: %s)"
          % (median, len(ratios), "met" if median <= 0.5 else "MISSED"))
    print("hdri=%s width=%d height=%d blender=%s total %.0f s"
          % (hdri, config["width"], config["height"], bpy.app.version_string,
             time.perf_counter() - started))
    if args.tsv:
        with open(args.tsv, "w") as f:
            f.write("# hdri=%s width=%d height=%d reference_spp=%d blender=%s "
                    "speed_rmse_ratio=%.4f\n" % (hdri, config["width"], config["height"],
                                                 config["reference"],
                                                 bpy.app.version_string, median))
            f.write("engine\tsamples\tseconds\trelative_rmse\n")
            for engine, samples, seconds, error in rows:
                f.write("%s\t%d\t%.4f\t%.6f\n" % (engine, samples, seconds, error))


if __name__ == "__main__":
    main()
