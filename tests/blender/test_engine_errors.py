"""Run inside Blender: blender -b --factory-startup --python-exit-code 1 -P this
(or ~/.cache/sunlit/bpy-5.0.1/bin/python this, Blender 5.0 as a module).

What must leave Blender running with a clear message: an object with no
faces (rendered without it, a warning naming it), a scene without a camera,
a world whose HDRI file is missing (an error naming the file), and a
render cancelled mid-way (Esc: the engine's loop sees test_break and the
render stops within a second, keeping its last complete pass). And a .blend
saved with Sunlit settings reloads with them and renders the same pixels.
A world of colour 3e38 (light too bright for the renderer's float): the
render finishes and the engine reports, as a warning, how many light terms
it left out (sunlit_render_stats.dropped_contributions); an ordinary scene
reports none.
"""

import math
import os
import sys
import time

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import engine_testing as et  # noqa: E402
from engine_testing import sunlit  # noqa: E402
from sunlit.engine import engine, session  # noqa: E402


def render_ok(scene, folder, name):
    """bpy.ops.render.render; (pixels or None, error text or '')."""
    try:
        return et.exr_rgba(et.render_to_exr(scene, folder, name)), ""
    except RuntimeError as error:
        return None, str(error)


def case_no_faces(checks, folder):
    scene = et.build_scene(samples=2)
    mesh = bpy.data.meshes.new("wire")
    mesh.from_pydata([(0, 0, 0), (1, 0, 0), (1, 1, 0)], [(0, 1), (1, 2)], [])
    wire = bpy.data.objects.new("wire", mesh)
    scene.collection.objects.link(wire)
    frame = session.render_frame(bpy.context.evaluated_depsgraph_get())
    checks.check("an object with no faces: a warning naming it",
                 any("'wire'" in text and "no faces" in text for text in frame.warnings),
                 "; ".join(frame.warnings))
    pixels, error = render_ok(scene, folder, "wire")
    checks.check("an object with no faces: the render goes on", pixels is not None, error)


def case_unsupported(checks, folder):
    """What the library has no model of: a panoramic camera is refused with
    a message naming it; an area lamp's spread and light nodes warn once,
    naming the lamp, and the render goes on."""
    scene = et.build_scene(samples=2)
    area = bpy.data.objects["area"].data
    area.spread = math.radians(90.0)
    area.use_nodes = True
    frame = session.render_frame(bpy.context.evaluated_depsgraph_get())
    checks.check("an area lamp's spread and light nodes warn, naming the lamp",
                 any("'area'" in t and "spread" in t for t in frame.warnings) and
                 any("'area'" in t and "light nodes" in t for t in frame.warnings),
                 "; ".join(frame.warnings))
    scene.render.use_motion_blur = True
    frame = session.render_frame(bpy.context.evaluated_depsgraph_get())
    checks.check("motion blur warns", any("motion blur" in t for t in frame.warnings),
                 "; ".join(frame.warnings))
    scene.render.use_motion_blur = False
    scene.camera.data.type = "PANO"
    pixels, error = render_ok(scene, folder, "panoramic")
    checks.check("a panoramic camera is refused, naming it",
                 pixels is None and "'camera'" in error and "panoramic" in error, error.strip())


def case_no_camera(checks, folder):
    scene = et.build_scene(samples=2)
    scene.camera = None
    for obj in [o for o in scene.objects if o.type == "CAMERA"]:
        bpy.data.objects.remove(obj)
    pixels, error = render_ok(scene, folder, "no-camera")
    checks.check("no camera: bpy.ops.render.render fails with a message",
                 pixels is None and "camera" in error.lower(), error.strip())
    try:
        session.render_frame(bpy.context.evaluated_depsgraph_get())
        message = ""
    except session.RenderFailed as failure:
        message = str(failure)
    checks.check("no camera: render_frame names the scene", "has no camera" in message and
                 scene.name in message, message)


def case_missing_hdri(checks, folder):
    scene = et.build_scene(samples=2)
    nodes, links = scene.world.node_tree.nodes, scene.world.node_tree.links
    texture = nodes.new("ShaderNodeTexEnvironment")
    missing = os.path.join(folder, "no-such-sky.exr")
    image = bpy.data.images.new("no-such-sky", 8, 4, float_buffer=True)
    image.source = "FILE"
    image.filepath = missing
    texture.image = image
    links.new(texture.outputs["Color"], nodes["Background"].inputs["Color"])
    try:
        session.render_frame(bpy.context.evaluated_depsgraph_get())
        message = ""
    except session.RenderFailed as failure:
        message = str(failure)
    checks.check("missing HDRI: the error names the file", "no-such-sky" in message, message)
    pixels, error = render_ok(scene, folder, "missing")
    # The engine's report({'ERROR'}) makes the operator raise in a script.
    checks.check("missing HDRI: bpy.ops.render.render reports the file",
                 pixels is None and "no-such-sky" in error, error.strip())
    nodes.remove(texture)
    pixels, error = render_ok(scene, folder, "after")
    checks.check("the next render works", pixels is not None, error)


def case_cancel(checks, folder):
    scene = et.build_scene(width=160, height=120, samples=100000)
    # Esc, as the engine sees it: test_break() turns True after two passes.
    original = engine.EngineSink.test_break
    asked = {}

    def esc(sink):
        if getattr(sink, "_updates", 0) >= 2:
            asked.setdefault("at", time.perf_counter())
            asked.setdefault("updates", sink._updates)
            asked["last_sink"] = sink
            return True
        return False

    original_update = engine.EngineSink.update

    def counting_update(sink, passes, final):
        sink._updates = getattr(sink, "_updates", 0) + 1
        original_update(sink, passes, final)

    engine.EngineSink.test_break = esc
    engine.EngineSink.update = counting_update
    try:
        start = time.perf_counter()
        pixels, error = render_ok(scene, folder, "cancelled")
        end = time.perf_counter()
    finally:
        engine.EngineSink.test_break = original
        engine.EngineSink.update = original_update
    took = end - asked["at"] if "at" in asked else float("inf")
    # Esc stops the render at the pass in flight: at most that pass and the
    # final update follow it (of the 100 000 samples asked). The time it
    # took is printed, never judged: a shared machine's time is no verdict.
    after = (getattr(asked["last_sink"], "_updates", 0) - asked["updates"]
             if "updates" in asked else None)
    checks.check("Esc stops the render at the pass in flight",
                 after is not None and after <= 2,
                 "%s updates after test_break; %.3f s from test_break to the end of "
                 "bpy.ops.render.render (%.2f s in all)" % (after, took, end - start))
    checks.check("a cancelled render keeps its last complete pass",
                 pixels is not None and float(pixels[..., :3].mean()) > 0.05, error)
    # Through render_frame, for batch scripts: the same stop.
    sink = session.ArraySink(cancel_after=1)
    start = time.perf_counter()
    frame = session.render_frame(bpy.context.evaluated_depsgraph_get(), sink=sink)
    checks.check("render_frame: a cancel is reported as such", frame.status == "cancelled"
                 and sink.cancelled, "%s after %.2f s" % (frame.status, time.perf_counter() - start))


def case_dropped_light(checks, folder):
    scene = et.build_scene(samples=2)
    frame = session.render_frame(bpy.context.evaluated_depsgraph_get())
    checks.check("an ordinary scene leaves no light out",
                 frame.final_stats["dropped_contributions"] == 0 and
                 not any("too bright" in t for t in frame.warnings), "; ".join(frame.warnings))
    background = scene.world.node_tree.nodes["Background"]
    background.inputs["Color"].default_value = (3e38, 3e38, 3e38, 1.0)
    sink = session.ArraySink()
    frame = session.render_frame(bpy.context.evaluated_depsgraph_get(), sink=sink)
    dropped = frame.final_stats["dropped_contributions"]
    warned = [text for level, text in sink.messages
              if "WARNING" in level and "too bright for the renderer's float" in text]
    checks.check("a world of 3e38: the light left out is counted and warned of",
                 dropped > 0 and len(warned) == 1 and warned[0].startswith("%d " % dropped),
                 "%d dropped; messages %s" % (dropped, sink.messages))
    # The engine's own report (bpy.ops.render.render), as the user sees it.
    reported = []
    original = engine.EngineSink.report

    def keep(sink, level, text):
        reported.append((set(level), text))
        original(sink, level, text)

    engine.EngineSink.report = keep
    try:
        pixels, error = render_ok(scene, folder, "too-bright")
    finally:
        engine.EngineSink.report = original
    checks.check("the render engine reports the count as a warning",
                 pixels is not None and any(level == {"WARNING"} and
                                            "%d light terms were too bright" % dropped in text
                                            for level, text in reported),
                 error or str(reported))


def case_reload(checks, folder):
    scene = et.build_scene(samples=5, seed=11)
    settings = {"samples": 5, "max_bounces": 2, "threads": 1, "seed": 11,
                "noise_threshold": 0.05, "time_limit_s": 0.0, "filter_width": 0.8}
    for name, value in settings.items():
        setattr(scene.sunlit, name, value)
    before, _ = render_ok(scene, folder, "before")
    path = os.path.join(folder, "saved.blend")
    bpy.ops.wm.save_as_mainfile(filepath=path)
    bpy.ops.wm.read_homefile(use_empty=True)
    bpy.ops.wm.open_mainfile(filepath=path)
    scene = bpy.context.scene
    kept = {name: getattr(scene.sunlit, name) for name in settings}
    checks.check("a saved file keeps the engine and scene.sunlit",
                 scene.render.engine == "SUNLIT" and
                 all(abs(kept[n] - settings[n]) < 1e-6 for n in settings), str(kept))
    after, error = render_ok(scene, folder, "after-reload")
    checks.check("the reloaded file renders the same pixels",
                 after is not None and before is not None and np.array_equal(before, after),
                 error or "max |difference| %.2e" % float(np.max(np.abs(before - after))))


def main(checks):
    sunlit.register()
    folder = et.temp_folder()
    case_no_faces(checks, folder)
    case_unsupported(checks, folder)
    case_no_camera(checks, folder)
    case_missing_hdri(checks, folder)
    case_cancel(checks, folder)
    case_dropped_light(checks, folder)
    case_reload(checks, folder)
    sunlit.unregister()


et.run("test_engine_errors", main)
