"""Sunlit against Cycles on the car scene, in the same Blender (docs/addon.md,
"Against Cycles"): the Lambertian car under the CIE clear sky with its sun,
Sunlit with the sun extracted and not corrected (world.sunlit.mode 'OFF')
at 1024 samples, Cycles at 2048 samples of the original map, 320 x 240,
both with a 0.01 px pixel filter and 4 bounces. Goals: the means differ by
less than 1% and the whole image's relative RMSE is under 3%.

    blender -b --factory-startup -P bench/blender/bench_agreement.py -- [options]
    PYTHON_WITH_BPY bench/blender/bench_agreement.py [options]

Each engine renders two halves of its samples (two seeds) so that the
noise can be measured and taken out (bench/blender/compare.py). Prints the
figures, writes them as JSON (--json) and a picture Cycles | Sunlit |
difference (--picture). Exit status 1 when a goal is missed.
"""

import argparse
import json
import os
import sys

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import car_scene  # noqa: E402
import compare  # noqa: E402
import strip  # noqa: E402


def render_halves(scene, engine, samples, folder, tag, seed=0, mode="OFF", extract=True):
    """Two renders of samples / 2 each (seeds seed, seed + 1); returns
    (Halves, (rgb1, rgb2), seconds of the two render calls)."""
    images, seconds = [], 0.0
    for half in range(2):
        if engine == "CYCLES":
            car_scene.set_cycles(scene, samples // 2, seed=seed + half)
        else:
            car_scene.set_sunlit(scene, samples // 2, seed=seed + half, mode=mode,
                                 extract=extract)
        rgb, t = car_scene.render(scene, os.path.join(folder, "%s-%d.exr" % (tag, half)))
        images.append(rgb)
        seconds += t
    return compare.Halves(*images), images, seconds


def write_picture(path, cycles_rgb, sunlit_rgb, figures, caption):
    """Cycles | Sunlit | |difference| x 10 (luminance), one exposure."""
    scale = strip.grey_card_scale(cycles_rgb)
    difference = np.abs(compare.luminance(sunlit_rgb) - compare.luminance(cycles_rgb))
    panels = [strip.srgb8(cycles_rgb, scale), strip.srgb8(sunlit_rgb, scale),
              strip.srgb8(np.repeat((10 * difference)[..., None], 3, axis=2), scale)]
    picture = strip.strip(panels, ["Cycles %d spp" % figures["cycles_samples"],
                                   "Sunlit %d spp, mode OFF" % figures["sunlit_samples"],
                                   "|Sunlit - Cycles| x 10"],
                          "%s: means %+.2f%%, relative RMSE %.2f%%"
                          % (caption, 100 * figures["mean_difference"],
                             100 * figures["relative_rmse"]))
    strip.write_png(path, picture)


def run(width, height, sunlit_samples, cycles_samples, folder, hdri=None,
        strength=None, mode="OFF", extract=True):
    scene = car_scene.build("lambert", hdri=hdri, strength=strength,
                            interpolation="Closest", width=width, height=height)
    cycles, cycles_images, cycles_s = render_halves(scene, "CYCLES", cycles_samples, folder,
                                                    "cycles")
    sunlit, sunlit_images, sunlit_s = render_halves(scene, "SUNLIT", sunlit_samples, folder,
                                                    "sunlit", mode=mode, extract=extract)
    figures = compare.agreement(sunlit, cycles)
    figures.update(width=width, height=height, sunlit_samples=sunlit_samples,
                   cycles_samples=cycles_samples, sunlit_seconds=sunlit_s,
                   cycles_seconds=cycles_s, blender=bpy.app.version_string,
                   hdri=os.path.basename(scene.world.node_tree.nodes[
                       "Environment Texture"].image.filepath), mode=mode, extract=extract)
    return figures, (0.5 * (cycles_images[0] + cycles_images[1]),
                     0.5 * (sunlit_images[0] + sunlit_images[1]))


def main():
    parser = argparse.ArgumentParser(description="Sunlit against Cycles on the car scene")
    parser.add_argument("--width", type=int, default=320)
    parser.add_argument("--height", type=int, default=240)
    parser.add_argument("--sunlit-samples", type=int, default=1024)
    parser.add_argument("--cycles-samples", type=int, default=2048)
    parser.add_argument("--hdri", help="panorama (default: the CIE clear sky with its sun)")
    parser.add_argument("--strength", type=float)
    parser.add_argument("--mode", default="OFF")
    parser.add_argument("--no-extract", action="store_true",
                        help="Sunlit lights with the original map (a diagnosis)")
    parser.add_argument("--json", help="write the figures here")
    parser.add_argument("--picture", help="write Cycles | Sunlit | difference here (PNG)")
    parser.add_argument("--folder", help="where the renders go (default out/bench)")
    args = parser.parse_args(car_scene.script_arguments())
    car_scene.enable_sunlit()
    folder = args.folder or car_scene.sky_folder()
    figures, (cycles_rgb, sunlit_rgb) = run(args.width, args.height, args.sunlit_samples,
                                            args.cycles_samples, folder, args.hdri,
                                            args.strength, args.mode, not args.no_extract)
    for line in compare.report(figures, "Sunlit %d spp vs Cycles %d spp, %dx%d, Blender %s"
                               % (args.sunlit_samples, args.cycles_samples, args.width,
                                  args.height, figures["blender"])):
        print(line)
    print("  render calls: Sunlit %.1f s, Cycles %.1f s"
          % (figures["sunlit_seconds"], figures["cycles_seconds"]))
    ok = abs(figures["mean_difference"]) < 0.01 and figures["relative_rmse"] < 0.03
    figures["goals_met"] = ok
    print("agreement: means %s 1%%, relative RMSE %s 3%%: %s"
          % ("<" if abs(figures["mean_difference"]) < 0.01 else ">=",
             "<" if figures["relative_rmse"] < 0.03 else ">=", "met" if ok else "MISSED"))
    if args.json:
        with open(args.json, "w") as f:
            json.dump(figures, f, indent=1)
    if args.picture:
        write_picture(os.path.abspath(args.picture), cycles_rgb, sunlit_rgb, figures,
                      "%s, %dx%d, Sunlit %d / Cycles %d spp, Blender %s"
                      % (figures["hdri"], args.width, args.height, args.sunlit_samples,
                         args.cycles_samples, figures["blender"]))
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
