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

import bpy  # noqa: F401  (this runs inside Blender)
import numpy as np
from mathutils import Matrix, Vector

ROOT = os.environ.get("SUNLIT_ROOT", os.path.join(os.path.dirname(__file__), "..", ".."))
sys.path.insert(0, os.path.join(ROOT, "addon"))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_probe  # noqa: E402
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


def check(folder, x, y, rotation_z_deg):
    panorama = make_panorama(folder, x, y)
    blender_probe.show_world(panorama, rotation_z_deg, interpolation="Closest")
    d = native.equirect_direction((x + 0.5) / WIDTH, (y + 0.5) / HEIGHT)
    # Blender's Mapping node (POINT) rotates the lookup vector, so the pixel
    # the library places at d is seen from the world at R_z(-angle) d.
    world = Matrix.Rotation(-math.radians(rotation_z_deg), 3, "Z") @ Vector(d)
    frame = blender_probe.look(world, folder, "view-%d-%d-%d" % (x, y, rotation_z_deg),
                               FOV_DEG, FRAME)
    offset = blender_probe.bright_offset_deg(frame, 10.0, FOV_DEG)
    pixel_size = 360.0 / WIDTH
    assert offset is not None, "the bright pixel is not where the library puts it"
    assert offset < 0.25 * pixel_size, "off by %.3f degrees" % offset
    return offset


def check_control(folder):
    """The probe can fail: aimed at the mirror image of the pixel (u -> 1 - u,
    the commonest convention slip), the camera must see nothing bright."""
    x, y = 37, 40
    blender_probe.show_world(make_panorama(folder, x, y), 0.0, interpolation="Closest")
    d = native.equirect_direction(1.0 - (x + 0.5) / WIDTH, (y + 0.5) / HEIGHT)
    frame = blender_probe.look(d, folder, "control", FOV_DEG, FRAME)
    assert blender_probe.bright_offset_deg(frame, 10.0, FOV_DEG) is None, \
        "a mirrored aim still sees the pixel"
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
