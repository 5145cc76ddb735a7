"""Run inside Blender: blender -b --factory-startup --python-exit-code 1 -P this
(or $HOME/.cache/sunlit-bpy-test/bin/python this, Blender 5.0 as a module).

The Rendered viewport's logic without a GPU (background mode has none):
viewport.ViewportRender given the view and projection matrices Blender
would hand view_draw for the scene camera (Object.calc_matrix_camera)
renders, at half the region's size, the same image as a final render of
that size (the camera reaches the library through another path, the
projection matrix, so pixels agree to rounding of the rays, not bit for
bit); it renders progressively (passes grow while it runs); an edit
(sync after moving an object) restarts it and changes the image; the same
view does not restart it.
"""

import os
import sys
import time

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import engine_testing as et  # noqa: E402
from engine_testing import sunlit  # noqa: E402
from sunlit.engine import session, viewport  # noqa: E402


def wait_passes(view, passes, timeout=20.0):
    end = time.perf_counter() + timeout
    while time.perf_counter() < end:
        shown = view.pixels()
        if shown is not None and (shown[1] >= passes or not shown[2]):
            return shown
        time.sleep(0.02)
    return view.pixels()


def main(checks):
    sunlit.register()
    region = (128, 96)
    scene = et.build_scene(width=region[0] // 2, height=region[1] // 2, samples=16)
    depsgraph = bpy.context.evaluated_depsgraph_get()
    camera = scene.camera
    window = camera.calc_matrix_camera(depsgraph, x=region[0], y=region[1])
    view_matrix = camera.matrix_world.inverted()
    params = viewport.view_camera(view_matrix, window, True, camera.data.clip_start,
                                  camera.data.clip_end)
    view = viewport.ViewportRender()
    view.sync(depsgraph)
    checks.check("viewport: the scene exports", view.error is None and view.scene is not None,
                 str(view.error))
    view.view(params, *region)
    checks.check("viewport: half the region's size", view.size == (64, 48), str(view.size))
    first = wait_passes(view, 1)
    final = wait_passes(view, 16)
    checks.check("viewport: progressive (a first pass, then more)",
                 first is not None and final is not None and final[1] >= first[1] and
                 final[1] == 16, "passes %s then %s" % (first and first[1], final and final[1]))
    frame = session.render_frame(depsgraph)
    reference = frame.sink.passes["Combined"]
    difference = np.abs(final[0][..., :3] - reference[..., :3])
    close = float(np.mean(difference.max(axis=-1) <= 1e-3 * max(1.0, reference.max())))
    checks.check("viewport: the same image as a final render of its size",
                 close >= 0.98, "%.1f%% of pixels within 1e-3, mean |difference| %.2e"
                 % (100 * close, difference.mean()))
    generation = view.generation
    view.view(params, *region)
    checks.check("viewport: the same view does not restart", view.generation == generation)
    bpy.data.objects["cube"].location.x += 0.8
    depsgraph = bpy.context.evaluated_depsgraph_get()
    depsgraph.update()
    view.sync(depsgraph)
    view.view(params, *region)
    moved = wait_passes(view, 16)
    checks.check("viewport: an edit restarts it and shows the change",
                 view.generation == generation + 1 and moved is not None and
                 float(np.abs(moved[0] - final[0]).max()) > 0.05,
                 "generation %d -> %d" % (generation, view.generation))
    view.free()
    sunlit.unregister()


et.run("engine viewport", main)
