"""Run inside Blender: blender -b --factory-startup --python-exit-code 1 -P this
(or ~/.cache/sunlit/bpy-5.0.1/bin/python this, Blender 5.0 as a module).

The engine's camera against Blender's own definition of it. A small black
square under a white uniform world is rendered by Sunlit; the centroid of its
dark pixels must be where Blender's world_to_camera_view (bpy_extras, built
on Camera.view_frame: lens, sensor fit, shift, orthographic scale) puts the
square's centre, to within a quarter of a pixel (64 samples of 1-pixel
filter: the edges' coverage noise moves the centroid by a few hundredths). Cases: landscape and
portrait images under AUTO fit, HORIZONTAL and VERTICAL fits, shift in x and
y, orthographic with shift, and depth of field focused on an object
(sharp) and elsewhere (blurred).
"""

import os
import sys

import bpy
import numpy as np
from bpy_extras.object_utils import world_to_camera_view
from mathutils import Vector

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import engine_testing as et  # noqa: E402
from engine_testing import sunlit  # noqa: E402
from sunlit.engine import session  # noqa: E402

TOLERANCE_PX = 0.25


def set_up():
    scene = et.reset()
    world = bpy.data.worlds.new("white")
    world.use_nodes = True
    world.node_tree.nodes["Background"].inputs["Color"].default_value = (1, 1, 1, 1)
    scene.world = world
    black = et.diffuse_material("black", (0.0, 0.0, 0.0))
    # A square facing the camera (the XZ plane): its image is an affine
    # image of it, so the image's centroid is the centre's image (a cube's
    # side faces would pull it by 0.2 px off the axis).
    s = 0.15
    cube = et.mesh_object("target", [(-s, 0, -s), (s, 0, -s), (s, 0, s), (-s, 0, s)],
                          [(0, 1, 2, 3)], black)
    data = bpy.data.cameras.new("camera")
    camera = bpy.data.objects.new("camera", data)
    scene.collection.objects.link(camera)
    scene.camera = camera
    camera.location = (0.0, -10.0, 0.0)
    camera.rotation_euler = (Vector((0, 0, 0)) - camera.location).to_track_quat("-Z", "Y").to_euler()
    # A 1-px filter antialiases the edges (coverage is what the centroid
    # weighs), and, being symmetric, moves no centroid.
    scene.sunlit.samples = 64
    scene.sunlit.filter_width = 1.0
    scene.sunlit.max_bounces = 0
    return scene, cube, camera


def dark(scene):
    frame = session.render_frame(bpy.context.evaluated_depsgraph_get())
    rgb = frame.sink.passes["Combined"][::-1, :, :3]  # top row first
    return 1.0 - rgb.mean(axis=-1)  # 1 on the cube, 0 on the world


def centroid(weights):
    rows, cols = np.indices(weights.shape)
    total = weights.sum()
    return (float((cols * weights).sum() / total) if total else float("nan"),
            float((rows * weights).sum() / total) if total else float("nan"))


def expected(scene, camera, point, width, height):
    x, y, _ = world_to_camera_view(scene, camera, Vector(point))
    return x * width - 0.5, (1.0 - y) * height - 0.5  # pixel centres at i + 0.5


CASES = [
    # label, resolution, camera settings, cube location
    ("perspective, AUTO, landscape", (80, 60), {"lens": 50.0}, (0.9, 0.0, 0.5)),
    ("perspective, AUTO, portrait", (60, 80), {"lens": 50.0}, (-0.6, 0.0, 1.1)),
    ("perspective, HORIZONTAL fit, portrait", (60, 80),
     {"lens": 40.0, "sensor_fit": "HORIZONTAL", "sensor_width": 30.0}, (0.7, 0.0, -1.2)),
    ("perspective, VERTICAL fit", (80, 60),
     {"lens": 40.0, "sensor_fit": "VERTICAL", "sensor_height": 20.0}, (-1.3, 0.0, 0.4)),
    ("perspective, shift", (80, 60), {"lens": 50.0, "shift_x": 0.2, "shift_y": -0.1},
     (1.5, 0.0, -0.2)),
    ("orthographic, shift", (80, 60),
     {"type": "ORTHO", "ortho_scale": 6.0, "shift_x": -0.15, "shift_y": 0.1}, (-1.0, 0.0, 1.2)),
]


def main(checks):
    sunlit.register()
    scene, cube, camera = set_up()
    defaults_clip = (camera.data.clip_start, camera.data.clip_end)
    defaults = {name: getattr(camera.data, name) for name in
                ("type", "lens", "sensor_fit", "sensor_width", "sensor_height", "shift_x",
                 "shift_y", "ortho_scale")}
    for label, (width, height), settings, location in CASES:
        for name, value in defaults.items():
            setattr(camera.data, name, value)
        for name, value in settings.items():
            setattr(camera.data, name, value)
        scene.render.resolution_x, scene.render.resolution_y = width, height
        cube.location = location
        bpy.context.view_layer.update()
        got = centroid(dark(scene))
        want = expected(scene, camera, location, width, height)
        error = float(np.hypot(got[0] - want[0], got[1] - want[1]))
        checks.check("camera: %s" % label, error <= TOLERANCE_PX,
                     "centroid (%.2f, %.2f), Blender's (%.2f, %.2f), %.3f px"
                     % (got[0], got[1], want[0], want[1], error))
    # Clipping: the square 10 m away vanishes with clip_end 9 m or clip_start
    # 11 m, and shows with 9.5 .. 10.5 m around it.
    for name, value in defaults.items():
        setattr(camera.data, name, value)
    scene.render.resolution_x, scene.render.resolution_y = 80, 60
    cube.location = (0.0, 0.0, 0.0)
    bpy.context.view_layer.update()
    seen = {}
    for label, start, end in (("clip_end 9 m", 0.1, 9.0), ("clip_start 11 m", 11.0, 100.0),
                              ("clip 9.5 .. 10.5 m", 9.5, 10.5)):
        camera.data.clip_start, camera.data.clip_end = start, end
        seen[label] = int((dark(scene) > 0.5).sum())
    camera.data.clip_start, camera.data.clip_end = defaults_clip
    checks.check("clipping: clip start and end are depths along the view axis",
                 seen["clip_end 9 m"] == 0 and seen["clip_start 11 m"] == 0 and
                 seen["clip 9.5 .. 10.5 m"] > 10, str(seen))
    # Depth of field: a wide aperture focused on the square (through the
    # focus object) keeps its edge as sharp as the pinhole's; focused at 3 m
    # (7 m in front of it), the blur spreads the dark over partly dark pixels.
    for name, value in defaults.items():
        setattr(camera.data, name, value)
    camera.data.lens = 50.0
    scene.render.resolution_x, scene.render.resolution_y = 80, 60
    scene.sunlit.samples = 64
    scene.sunlit.filter_width = 0.01  # a pinhole's edge is then black or white
    cube.location = (0.0, 0.0, 0.0)
    bpy.context.view_layer.update()

    def partial(weights):
        return int(((weights > 0.05) & (weights < 0.95)).sum())

    pinhole = partial(dark(scene))
    camera.data.dof.use_dof = True
    camera.data.dof.aperture_fstop = 0.5
    camera.data.dof.focus_object = cube
    focused = partial(dark(scene))
    camera.data.dof.focus_object = None
    camera.data.dof.focus_distance = 3.0
    blurred = partial(dark(scene))
    checks.check("depth of field: the focus object is sharp, elsewhere blurred",
                 focused <= pinhole + 4 and blurred > 3 * max(pinhole, 1),
                 "partly dark pixels: pinhole %d, focused %d, defocused %d"
                 % (pinhole, focused, blurred))
    sunlit.unregister()


et.run("test_engine_camera", main)
