"""Run inside Blender as a whole command, under /usr/bin/time -v for its wall
time and peak memory (bench/run.sh correct does):

    /usr/bin/time -v blender -b --factory-startup --python-exit-code 1 \
        -P bench/blender/bench_interior_command.py

A headless render of tests/blender/test_interior_render.py's scene (a grey
ground and sphere) under Blender's interior.exr with the add-on's default
world settings (Extract Sun on, Compensate, Fitted sky): the world is
analysed, classified as an interior, left as measured and lit; 64 x 48, 8
samples. Prints the bpy.ops.render.render call's wall time (the analysis,
the classification and the render); the command's own figures are
/usr/bin/time's. docs/correction.md records them. Not a test."""

import os
import sys
import time

import bpy

ROOT = os.environ.get("SUNLIT_ROOT", os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                                  "..", ".."))
sys.path.insert(0, os.path.join(ROOT, "tests", "blender"))
import test_interior_render as interior  # noqa: E402  (puts the add-on on sys.path)
import blender_probe  # noqa: E402
import sunlit  # noqa: E402

SAMPLES = 8


def main():
    sunlit.register()
    scene = interior.build_scene()
    blender_probe.show_world(interior.INTERIOR)
    interior.set_sunlit(scene, SAMPLES, seed=0)
    scene.render.filepath = os.path.join(bpy.app.tempdir, "interior-command.exr")
    start = time.perf_counter()
    bpy.ops.render.render(write_still=False)
    print("interior.exr, %d x %d, %d samples: bpy.ops.render.render %.2f s wall"
          % (scene.render.resolution_x, scene.render.resolution_y, SAMPLES,
             time.perf_counter() - start))
    sunlit.unregister()


main()
