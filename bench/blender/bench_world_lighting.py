"""Run inside Blender: blender -b --factory-startup -P bench/blender/bench_world_lighting.py
(or ~/.cache/sunlit/bpy-5.0.1/bin/python bench/blender/bench_world_lighting.py).

What the add-on's world analysis costs a render (docs/addon.md, "The
world's lighting and its cache"): sun.lighting.world_lighting(world) from
a cold cache, then the mean of 5 cached calls, for Blender's forest.exr
(1024 x 512) and the same map upsampled 4 x (4096 x 2048), each read from
its file and packed into the .blend, in the modes Off, Compensate,
Reconstruct (48 N 8 E, 2024-09-20 09:00 +02:00, fitted) and with Extract
off. Prints a table; not a test (test_sun_lighting.py checks what the
analysis gives and that the cache is used)."""

import os
import sys
import tempfile
import time

import bpy
import numpy as np

ROOT = os.environ.get("SUNLIT_ROOT", os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                                  "..", ".."))
sys.path.insert(0, os.path.join(ROOT, "addon"))
sys.path.insert(0, os.path.join(ROOT, "tests", "blender"))
import sunlit  # noqa: E402
from sunlit import native  # noqa: E402
from sunlit.sun import lighting  # noqa: E402
import sun_checks  # noqa: E402  (the forest world and its reconstruction setting)

CACHED_CALLS = 5
ROTATION_DEG, STRENGTH = 30.0, 2.0


def upsampled_forest(folder, factor=4):
    """forest.exr repeated `factor` x `factor` per pixel, as an EXR."""
    with native.Image.load(sun_checks.FOREST) as image:
        rgb = image.to_array()[..., :3]
    big = np.repeat(np.repeat(rgb, factor, axis=0), factor, axis=1).astype(np.float32)
    path = os.path.join(folder, "forest-x%d.exr" % factor)
    native.Image.from_array(np.ascontiguousarray(big)).write_exr(path)
    return path


def world_of(path, packed):
    image = bpy.data.images.load(path, check_existing=False)
    if packed:
        image.pack()
    return sun_checks.world(image, ROTATION_DEG, STRENGTH, name=os.path.basename(path))


def set_mode(world, mode):
    s = world.sunlit
    s.extract = mode != "extract off"
    s.mode = {"Off": "OFF", "Compensate": "COMPENSATE", "Reconstruct": "RECONSTRUCT",
              "extract off": "OFF"}[mode]
    if mode == "Reconstruct":
        sun_checks.reconstruct_forest_setting(s)
        s.hdri_azimuth_mode, s.hdri_azimuth = "VALUE", 0.0
        s.fit = True


def timed(world):
    start = time.perf_counter()
    lighting.world_lighting(world)
    return time.perf_counter() - start


def main():
    sunlit.register()
    modes = ("Off", "Compensate", "Reconstruct", "extract off")
    print("world_lighting, Blender %s: first call per mode (cold cache), then the mean of %d "
          "cached calls" % (bpy.app.version_string, CACHED_CALLS))
    print("%-28s %s  %s" % ("panorama", "  ".join("%12s" % m for m in modes), "cached"))
    with tempfile.TemporaryDirectory() as folder:
        maps = [("forest.exr 1024x512", sun_checks.FOREST),
                ("forest x4 4096x2048", upsampled_forest(folder))]
        for label, path in maps:
            for packed in (False, True):
                world = world_of(path, packed)
                firsts = []
                for mode in modes:
                    set_mode(world, mode)
                    lighting.clear_cache()
                    firsts.append(timed(world))
                cached = sum(timed(world) for _ in range(CACHED_CALLS)) / CACHED_CALLS
                print("%-28s %s  %.2f ms" % ("%s, %s" % (label, "packed" if packed else "file"),
                                             "  ".join("%10.3f s" % t for t in firsts),
                                             1000 * cached))
                bpy.data.worlds.remove(world)
    sunlit.unregister()


if __name__ == "__main__":
    main()
