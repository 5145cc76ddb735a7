"""Run inside Blender: blender -b --factory-startup --python-exit-code 1 -P this
(or ~/.cache/sunlit/bpy-5.0.1/bin/python this, Blender 5.0 as a module).

The Rendered viewport's logic without a GPU (background mode has none):
viewport.ViewportRender given the view and projection matrices Blender
would hand view_draw for the scene camera (Object.calc_matrix_camera)
renders, at half the region's size, the same image as a final render of
that size (the camera reaches the library through another path, the
projection matrix, so pixels agree to rounding of the rays, not bit for
bit); it renders progressively (passes grow while it runs); the same view
does not restart it; a moved object or lamp is moved in place (no export)
and restarts it with the image a fresh export gives; a selection changes
nothing; Film > Transparent restarts it with the final render's alpha; a
changed setting restarts the render without an export; an
edited material exports the scene again; a move while another render of
the viewport's scene runs (the library refuses the commit as busy) exports
the scene anew instead of failing.
"""

import os
import sys
import time

import bpy
import numpy as np
from mathutils import Vector

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import engine_testing as et  # noqa: E402
from engine_testing import sunlit  # noqa: E402
from sunlit import native  # noqa: E402
from sunlit.engine import session, viewport  # noqa: E402


def wait_passes(view, passes, timeout=20.0):
    end = time.perf_counter() + timeout
    while time.perf_counter() < end:
        shown = view.pixels()
        if shown is not None and (shown[1] >= passes or not shown[2]):
            return shown
        time.sleep(0.02)
    return view.pixels()


def rendered_and_fresh(view, depsgraph, params, region):
    """(the view's image after its restart, a fresh export's image of the
    same depsgraph and view), each after 16 passes."""
    view.view(params, *region)
    shown = wait_passes(view, 16)
    fresh = viewport.ViewportRender()
    fresh.sync(depsgraph)
    fresh.view(params, *region)
    again = wait_passes(fresh, 16)
    fresh.free()
    return shown, again


def updated(view, depsgraph, change):
    """Make `change`, let the depsgraph evaluate it and hand its updates to
    view.update, as Blender calls view_update: depsgraph.updates is only
    filled inside the update handlers."""
    outcome = []

    def handler(scene, handed):
        outcome.append(view.update(handed))

    bpy.app.handlers.depsgraph_update_post.append(handler)
    try:
        change()
        depsgraph.update()
    finally:
        bpy.app.handlers.depsgraph_update_post.remove(handler)
    return outcome[-1] if outcome else None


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
    # A moved object (and a moved lamp) is moved in place: no export, the
    # render restarts, and the image is a fresh export's.
    exports = view.exports

    def move():
        bpy.data.objects["cube"].location.x += 0.8
        bpy.data.objects["lamp"].location.z += 1.0

    outcome = updated(view, depsgraph, move)
    moved, again = rendered_and_fresh(view, depsgraph, params, region)
    checks.check("viewport: a move is applied in place and restarts the render",
                 outcome == "moved" and view.exports == exports and
                 view.generation == generation + 1 and
                 float(np.abs(moved[0] - final[0]).max()) > 0.05,
                 "%s, exports %d -> %d, generation %d -> %d"
                 % (outcome, exports, view.exports, generation, view.generation))
    checks.check("viewport: the moved scene renders as a fresh export",
                 float(np.abs(moved[0] - again[0]).max()) <= 1e-5,
                 "max |difference| %.2e" % float(np.abs(moved[0] - again[0]).max()))
    # A selection changes nothing; a setting or a material exports again.
    outcome = updated(view, depsgraph, lambda: bpy.data.objects["cube"].select_set(True))
    checks.check("viewport: a selection changes nothing", outcome == "unchanged", str(outcome))
    # A Shadow Terminator offset: Blender 4+ tags the Object with no flag
    # (sent in place, the render restarts); 3.x's Cycles setting tags nothing.
    cube = bpy.data.objects["cube"]
    generation = view.generation

    def offset():
        if hasattr(cube, "shadow_terminator_geometry_offset"):
            cube.shadow_terminator_geometry_offset = 0.5
        else:
            cube.cycles.shadow_terminator_geometry_offset = 0.5

    outcome = updated(view, depsgraph, offset)
    if bpy.app.version >= (4, 0, 0):
        checks.check("viewport: a changed Shadow Terminator offset is sent in place",
                     outcome == "moved" and view.exports == exports and
                     view.terminators[cube.original.as_pointer()] == (0.5, 0.0),
                     "%s, exports %d -> %d" % (outcome, exports, view.exports))
        shown, again = rendered_and_fresh(view, depsgraph, params, region)
        checks.check("... the render restarts as a fresh export's",
                     view.generation == generation + 1 and
                     float(np.abs(shown[0] - again[0]).max()) <= 1e-5)
    else:
        checks.check("viewport: 3.x tags no update for a Shadow Terminator offset",
                     outcome is None, str(outcome))
    # Film > Transparent: the viewport restarts and keeps the alpha (the
    # background transparent, drawn premultiplied over the viewport's own
    # background), as the final render of the same size does.
    generation = view.generation
    bpy.context.scene.render.film_transparent = True
    view.view(params, *region, bpy.context.scene)
    clear = wait_passes(view, 16)
    frame = session.render_frame(depsgraph)
    reference = frame.sink.passes["Combined"]
    alpha_same = float(np.mean(np.abs(clear[0][..., 3] - reference[..., 3]) <= 1e-3))
    checks.check("viewport: Film Transparent restarts it, and its alpha is the final "
                 "render's (the background 0)",
                 view.generation == generation + 1 and float(clear[0][..., 3].min()) == 0.0
                 and alpha_same >= 0.98,
                 "%.1f%% of pixels' alpha within 1e-3" % (100 * alpha_same))
    bpy.context.scene.render.film_transparent = False
    generation = view.generation
    bpy.context.scene.sunlit.max_bounces = 1
    view.view(params, *region, bpy.context.scene)
    checks.check("viewport: a changed setting restarts the render, no export",
                 view.generation == generation + 1 and view.exports == exports)

    def recolour():
        node = bpy.data.materials["red"].node_tree.nodes["Diffuse BSDF"]
        node.inputs["Color"].default_value = (0.1, 0.9, 0.1, 1.0)

    outcome = updated(view, depsgraph, recolour)
    checks.check("viewport: an edited material exports again",
                 outcome == "exported" and view.exports == exports + 1, str(outcome))
    # A move while another render of the viewport's scene runs: the library
    # refuses the commit (SUNLIT_ERROR_BUSY, native.SunlitBusy); the viewport
    # stops its own render and tries again, and with the scene still busy it
    # exports the scene anew rather than fail. The other render goes on with
    # the old scene, which outlives it.
    view.view(params, *region, bpy.context.scene)
    wait_passes(view, 1)
    other = native.Render(view.scene, params, width=32, height=24, samples=1 << 20,
                          samples_per_pass=1)
    other.start()
    busy_scene, exports = view.scene, view.exports
    try:
        cube = bpy.data.objects["cube"]
        kind, ident = view.placements[cube.original.as_pointer()]
        view.scene.set_instance_transform(ident, np.array(cube.matrix_world))
        view.scene.commit()
        refused = None
    except native.SunlitBusy as error:
        refused = str(error)
    checks.check("viewport: a commit while a render of the scene runs is refused as busy",
                 refused is not None, str(refused))
    outcome = updated(view, depsgraph,
                      lambda: setattr(bpy.data.objects["cube"], "location",
                                      bpy.data.objects["cube"].location + Vector((0, 0.5, 0))))
    checks.check("viewport: a move while the scene is busy exports it anew",
                 outcome == "exported" and view.exports == exports + 1 and
                 view.scene is not busy_scene and view.error is None,
                 "%s, exports %d -> %d, error %s" % (outcome, exports, view.exports, view.error))
    busy_moved, busy_fresh = rendered_and_fresh(view, depsgraph, params, region)
    checks.check("viewport: ... and renders the moved scene as a fresh export",
                 busy_moved is not None and busy_fresh is not None and
                 float(np.abs(busy_moved[0] - busy_fresh[0]).max()) <= 1e-5)
    checks.check("viewport: the other render still runs on the old scene, then stops",
                 other.progress["state"] == "running")
    other.close()
    view.free()
    sunlit.unregister()


et.run("test_engine_viewport", main)
