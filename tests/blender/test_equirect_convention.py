"""Run inside Blender: blender -b --factory-startup --python-exit-code 1 -P this.

Pins Sunlit's equirectangular convention to Blender's own. A panorama with
one bright pixel lights the world through an Environment Texture node; a
narrow camera is aimed where the library says that pixel lies, and Cycles
must show the pixel in the middle of the frame. The same with the world's
Mapping node rotating the panorama about Z, which pins the sign of the
HDRI azimuth rotation.
"""

import math
import os
import sys
import tempfile
import traceback

import bpy
import numpy as np
from mathutils import Matrix, Vector

ROOT = os.environ.get("SUNLIT_ROOT", os.path.join(os.path.dirname(__file__), "..", ".."))
sys.path.insert(0, os.path.join(ROOT, "addon"))
from sunlit import native  # noqa: E402

WIDTH, HEIGHT = 256, 128
FOV_DEG = 12.0
FRAME = 64


def make_panorama(folder, x, y):
    rgb = np.full((HEIGHT, WIDTH, 3), 0.01, np.float32)
    rgb[y, x] = 1000.0
    path = os.path.join(folder, "one-pixel.exr")
    native.Image.from_array(rgb).write_exr(path)
    return path


def set_up_world(panorama, rotation_z_deg):
    scene = bpy.context.scene
    world = bpy.data.worlds.new("probe")
    scene.world = world
    world.use_nodes = True
    nodes, links = world.node_tree.nodes, world.node_tree.links
    nodes.clear()
    coordinates = nodes.new("ShaderNodeTexCoord")
    mapping = nodes.new("ShaderNodeMapping")
    mapping.vector_type = "POINT"
    mapping.inputs["Rotation"].default_value = (0.0, 0.0, math.radians(rotation_z_deg))
    texture = nodes.new("ShaderNodeTexEnvironment")
    texture.image = bpy.data.images.load(panorama)
    texture.interpolation = "Closest"
    texture.projection = "EQUIRECTANGULAR"
    background = nodes.new("ShaderNodeBackground")
    output = nodes.new("ShaderNodeOutputWorld")
    links.new(coordinates.outputs["Generated"], mapping.inputs["Vector"])
    links.new(mapping.outputs["Vector"], texture.inputs["Vector"])
    links.new(texture.outputs["Color"], background.inputs["Color"])
    links.new(background.outputs["Background"], output.inputs["Surface"])


def render_towards(direction, folder, name):
    scene = bpy.context.scene
    for obj in list(scene.objects):
        bpy.data.objects.remove(obj, do_unlink=True)
    camera_data = bpy.data.cameras.new("probe")
    camera_data.angle = math.radians(FOV_DEG)
    camera = bpy.data.objects.new("probe", camera_data)
    scene.collection.objects.link(camera)
    scene.camera = camera
    camera.location = (0.0, 0.0, 0.0)
    camera.rotation_mode = "QUATERNION"
    camera.rotation_quaternion = Vector(direction).to_track_quat("-Z", "Y")
    scene.render.engine = "CYCLES"
    scene.cycles.device = "CPU"
    scene.cycles.samples = 1
    scene.cycles.use_denoising = False
    scene.cycles.filter_width = 0.01
    scene.render.resolution_x = FRAME
    scene.render.resolution_y = FRAME
    scene.render.resolution_percentage = 100
    scene.render.film_transparent = False
    scene.render.image_settings.file_format = "OPEN_EXR"
    scene.render.image_settings.color_depth = "32"
    scene.render.filepath = os.path.join(folder, name + ".exr")
    bpy.ops.render.render(write_still=True)
    return native.Image.load(scene.render.filepath).to_array()


def offset_from_centre_deg(frame):
    """Angle between the frame's centre and the centroid of its bright
    pixels, degrees (None when nothing bright is in view)."""
    luminance = frame @ np.array([0.2126, 0.7152, 0.0722])
    bright = luminance > 10.0
    if not bright.any():
        return None
    rows, cols = np.nonzero(bright)
    focal = (FRAME / 2) / math.tan(math.radians(FOV_DEG) / 2)
    dx = cols.mean() + 0.5 - FRAME / 2
    dy = rows.mean() + 0.5 - FRAME / 2
    return math.degrees(math.atan(math.hypot(dx, dy) / focal))


def check(folder, x, y, rotation_z_deg):
    panorama = make_panorama(folder, x, y)
    set_up_world(panorama, rotation_z_deg)
    d = native.equirect_direction((x + 0.5) / WIDTH, (y + 0.5) / HEIGHT)
    # Blender's Mapping node (POINT) rotates the lookup vector, so the pixel
    # the library places at d is seen from the world at R_z(-angle) d.
    world = Matrix.Rotation(-math.radians(rotation_z_deg), 3, "Z") @ Vector(d)
    frame = render_towards(world, folder, "view-%d-%d-%d" % (x, y, rotation_z_deg))
    offset = offset_from_centre_deg(frame)
    pixel_size = 360.0 / WIDTH
    assert offset is not None, "the bright pixel is not where the library puts it"
    assert offset < 0.25 * pixel_size, "off by %.3f degrees" % offset
    return offset


def check_control(folder):
    """The probe can fail: aimed at the mirror image of the pixel (u -> 1 - u,
    the commonest convention slip), the camera must see nothing bright."""
    x, y = 37, 40
    set_up_world(make_panorama(folder, x, y), 0.0)
    d = native.equirect_direction(1.0 - (x + 0.5) / WIDTH, (y + 0.5) / HEIGHT)
    frame = render_towards(d, folder, "control")
    assert offset_from_centre_deg(frame) is None, "a mirrored aim still sees the pixel"
    return 0.0


def main():
    cases = [(37, 40, 0.0), (200, 20, 0.0), (128, 70, 0.0), (3, 50, 0.0), (37, 40, 30.0),
             (150, 30, -75.0)]
    passed = failed = 0
    with tempfile.TemporaryDirectory() as folder:
        for x, y, rotation in cases:
            try:
                offset = check(folder, x, y, rotation)
                passed += 1
                print("ok   pixel (%d, %d), rotation %g: %.3f deg from centre"
                      % (x, y, rotation, offset))
            except Exception:
                failed += 1
                print("FAIL pixel (%d, %d), rotation %g" % (x, y, rotation))
                traceback.print_exc()
        try:
            check_control(folder)
            passed += 1
            print("ok   control: the mirrored direction sees nothing")
        except Exception:
            failed += 1
            print("FAIL control")
            traceback.print_exc()
    print("equirect convention: %d passed, %d failed" % (passed, failed))
    if failed:
        sys.exit(1)


main()
