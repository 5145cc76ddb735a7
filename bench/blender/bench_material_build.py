"""Run inside Blender: blender -b --factory-startup -P bench/blender/bench_material_build.py
(or ~/.cache/sunlit/bpy-5.0.1/bin/python bench/blender/bench_material_build.py).

What a material costs the add-on at a render (docs/addon.md, "Materials"):
a default Principled BSDF built from nothing and again unchanged (the
add-on keeps built materials by their parameters), and a default car paint baked (material.sunlit.kind
CAR_PAINT) and taken from the table cache by a later render. Each figure
is the median of 5 (the bake's of 1: it is cached after). Not a test."""

import os
import statistics
import sys
import time

import bpy

ROOT = os.environ.get("SUNLIT_ROOT", os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                                  "..", ".."))
sys.path.insert(0, os.path.join(ROOT, "addon"))
import sunlit  # noqa: E402
from sunlit.materials import export  # noqa: E402

RUNS = 5


def seconds(call):
    # The materials are the caches' (shared with later builds): not closed.
    start = time.perf_counter()
    call()
    return time.perf_counter() - start


def default_principled(name):
    material = bpy.data.materials.new(name)
    material.use_nodes = True
    return material


def main():
    sunlit.register()
    print("material builds, Blender %s" % bpy.app.version_string)
    firsts, agains = [], []
    for run in range(RUNS):
        # The built materials' cache emptied (the add-on keeps them by their
        # parameters across renders), so the first build is one from nothing.
        export._built.clear()
        material = default_principled("principled-%d" % run)
        firsts.append(seconds(lambda: export.MaterialCache().native_material(material)))
        agains.append(seconds(lambda: export.MaterialCache().native_material(material)))
    print("default Principled: first build %.1f ms (median of %d), unchanged again %.2f ms"
          % (1000 * statistics.median(firsts), RUNS, 1000 * statistics.median(agains)))
    paint = default_principled("paint")
    paint.sunlit.kind = "CAR_PAINT"
    export.clear_table_cache()
    baked = seconds(lambda: export.MaterialCache().native_material(paint))
    cached = statistics.median(seconds(lambda: export.MaterialCache().native_material(paint))
                               for _ in range(RUNS))
    print("default car paint: bake %.2f s, from the table cache %.2f ms" % (baked, 1000 * cached))
    sunlit.unregister()


main()
