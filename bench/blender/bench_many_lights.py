"""Many lamps: what a light sample costs and how noisy it is with 1, 10, 100
and 1000 area lamps, Sunlit's light tree against its power-only selection
and against Cycles (its Light Tree on in 3.5+; Cycles 3.4 has none).

    blender -b --factory-startup -P bench/blender/bench_many_lights.py -- [--samples N] [--quick]
    python bench/blender/bench_many_lights.py [--samples N] [--quick]   (the bpy module)

--quick: 1 and 100 lamps at 16 samples.

The scene: a grey ground of 40 x 40 m with a row of grey boxes, lit only by
N area lamps (0.4 m squares facing down, 2 to 3 m up, scattered over 30 x
30 m with a fixed seed), 4000 W in all whatever N, a black world, seen from
above at an angle; 160 x 120 pixels, 4 bounces. Each engine renders, through
the whole bpy.ops.render.render, one sample (its fixed cost: export, light
sync, film) and two seeded halves of N samples (default 64). Prints per lamp
count and engine:
  - time per sample: (a half's wall time - the one-sample render's) /
    (samples / 2 - 1), the renders' own cost per sample with what every
    render pays set apart;
  - noise: the relative RMS of the halves' difference / 2 over the image,
    the noise of their mean (no reference needed, both halves unbiased);
  - the image's mean (the engines agree in expectation);
then `tree_time_growth=` (Sunlit's light tree: time per sample at the most
lamps / at one lamp), `tree_noise_vs_power_<N>=` and
`tree_noise_vs_cycles_<N>=` (noise ratios at equal samples). Under a Blender
without Cycles' Light Tree switch (3.4) the add-on always renders with the
tree, and the power-only case is left out.
"""

import argparse
import math
import os
import random
import sys
import tempfile

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import car_scene  # noqa: E402

TOTAL_POWER_W = 4000.0
LAMP_COUNTS = (1, 10, 100, 1000)
WIDTH, HEIGHT = 160, 120
BOUNCES = 4


def _material(name, albedo):
    return car_scene.lambert_material(name, (albedo, albedo, albedo))


def build_scene():
    """The ground, the boxes, the camera and a black world (no lamps)."""
    scene = bpy.context.scene
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj, do_unlink=True)
    ground = bpy.data.meshes.new("ground")
    ground.from_pydata([(-20, -20, 0), (20, -20, 0), (20, 20, 0), (-20, 20, 0)], [],
                       [(0, 1, 2, 3)])
    grey = _material("grey", 0.5)
    ground.materials.append(grey)
    scene.collection.objects.link(bpy.data.objects.new("ground", ground))
    for k in range(5):
        box = car_scene._box_mesh("box%d" % k, (0.6, 0.6, 0.6))
        box.materials.append(_material("box%d" % k, 0.7))
        obj = bpy.data.objects.new("box%d" % k, box)
        obj.location = (-8.0 + 4.0 * k, 0.0, 0.6)
        scene.collection.objects.link(obj)
    camera = bpy.data.cameras.new("camera")
    camera.lens = 24.0
    cam = bpy.data.objects.new("camera", camera)
    cam.location = (0.0, -16.0, 10.0)
    cam.rotation_euler = (math.radians(58.0), 0.0, 0.0)
    scene.collection.objects.link(cam)
    scene.camera = cam
    scene.render.resolution_x, scene.render.resolution_y = WIDTH, HEIGHT
    scene.render.resolution_percentage = 100
    world = bpy.data.worlds.new("black")
    world.use_nodes = True
    world.node_tree.nodes["Background"].inputs["Color"].default_value = (0, 0, 0, 1)
    scene.world = world
    return scene


def set_lamps(scene, count):
    """`count` area lamps sharing TOTAL_POWER_W, scattered with a fixed seed."""
    for obj in [o for o in scene.objects if o.type == "LIGHT"]:
        bpy.data.objects.remove(obj, do_unlink=True)
    rng = random.Random(7)
    for k in range(count):
        light = bpy.data.lights.new("lamp%d" % k, "AREA")
        light.size = 0.4
        light.energy = TOTAL_POWER_W / count
        obj = bpy.data.objects.new("lamp%d" % k, light)
        obj.location = (rng.uniform(-15, 15), rng.uniform(-15, 15), rng.uniform(2.0, 3.0))
        scene.collection.objects.link(obj)


def set_engine(scene, engine, samples, seed):
    if engine == "cycles":
        car_scene.set_cycles(scene, samples, seed=seed, max_bounces=BOUNCES)
        if hasattr(scene.cycles, "use_light_tree"):
            scene.cycles.use_light_tree = True
        return
    car_scene.set_sunlit(scene, samples, seed=seed, max_bounces=BOUNCES, extract=False)
    if hasattr(scene.cycles, "use_light_tree"):
        scene.cycles.use_light_tree = engine == "sunlit tree"


def measure(scene, engine, samples, folder):
    """(seconds per sample, relative noise, mean luminance) of `engine`."""
    set_engine(scene, engine, 1, 0)
    _, fixed = car_scene.render(scene, os.path.join(folder, "one.exr"))
    halves, spent = [], []
    for seed in range(2):
        set_engine(scene, engine, samples // 2, seed + 1)
        rgb, seconds = car_scene.render(scene, os.path.join(folder, "half%d.exr" % seed))
        halves.append(car_scene.luminance(rgb))
        spent.append(seconds)
    a, b = halves
    mean = float((0.5 * (a + b)).mean())
    noise = float(np.sqrt(np.mean((a - b) ** 2 / 4.0))) / mean if mean > 0 else float("nan")
    per_sample = max(0.5 * sum(spent) - fixed, 0.0) / max(samples // 2 - 1, 1)
    return per_sample, noise, mean


def main():
    parser = argparse.ArgumentParser(description="Sunlit's light tree with many lamps")
    parser.add_argument("--samples", type=int, default=64)
    parser.add_argument("--counts", type=int, nargs="*", default=list(LAMP_COUNTS))
    parser.add_argument("--quick", action="store_true")
    args = parser.parse_args(car_scene.script_arguments())
    if args.quick:
        args.samples, args.counts = 16, [1, 100]
    car_scene.enable_sunlit()
    scene = build_scene()
    has_tree = hasattr(scene.cycles, "use_light_tree")
    # Without Cycles' Light Tree switch (3.4) the add-on always takes the
    # tree: there is no power-only render to measure.
    engines = ("cycles", "sunlit tree", "sunlit power") if has_tree else ("cycles", "sunlit tree")
    print("bench_many_lights: Blender %s (Cycles' light tree: %s), %d x %d, %d samples in two "
          "halves, %d bounces" % (bpy.app.version_string, "on" if has_tree else "none",
                                 WIDTH, HEIGHT, args.samples, BOUNCES))
    figures = {}
    with tempfile.TemporaryDirectory() as folder:
        for count in args.counts:
            set_lamps(scene, count)
            for engine in engines:
                per_sample, noise, mean = measure(scene, engine, args.samples, folder)
                figures[count, engine] = (per_sample, noise)
                print("%5d lamps  %-13s %8.2f ms a sample, noise %6.2f%%, mean luminance %.5f"
                      % (count, engine, 1e3 * per_sample, 100 * noise, mean))
    first, last = args.counts[0], args.counts[-1]
    print("tree_time_growth=%.3f (time per sample, %d lamps over %d)"
          % (figures[last, "sunlit tree"][0] / figures[first, "sunlit tree"][0], last, first))
    if has_tree:
        print("power_time_growth=%.3f" % (figures[last, "sunlit power"][0]
                                          / figures[first, "sunlit power"][0]))
    print("cycles_time_growth=%.3f" % (figures[last, "cycles"][0] / figures[first, "cycles"][0]))
    for count in args.counts:
        tree = figures[count, "sunlit tree"][1]
        if has_tree:
            print("tree_noise_vs_power_%d=%.3f" % (count, tree / figures[count, "sunlit power"][1]))
        print("tree_noise_vs_cycles_%d=%.3f" % (count, tree / figures[count, "cycles"][1]))


if __name__ == "__main__":
    main()
