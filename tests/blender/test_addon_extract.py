"""Run inside Blender: blender -b --factory-startup --python-exit-code 1 -P this.

The add-on against Cycles itself. A white plane under a panorama with a
sun is rendered twice: lit by the panorama alone, and after the add-on's
Extract Sun has put the residual map into the world and the sun into a Sun
lamp. Both must give the plane the same brightness, and that brightness
must be the analytic rho * E_h / pi of the panorama. The world's Mapping
node is rotated, so the lamp's direction must follow the rotation.
"""

import math
import os
import sys
import tempfile
import traceback

import bpy
import numpy as np

ROOT = os.environ.get("SUNLIT_ROOT", os.path.join(os.path.dirname(__file__), "..", ".."))
sys.path.insert(0, os.path.join(ROOT, "addon"))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_probe  # noqa: E402
import sunlit  # noqa: E402
from sunlit import native  # noqa: E402

ALBEDO = 0.8
ROTATION_DEG = 40.0
SUN_ELEVATION, SUN_AZIMUTH = 40.0, 60.0   # in the unrotated map


def make_panorama(path, width=512):
    height = width // 2
    rgb = np.full((height, width, 3), 1.0, np.float32)
    rgb[height // 2:] = 0.2  # a ground, hidden by the plane
    e, a = math.radians(SUN_ELEVATION), math.radians(SUN_AZIMUTH)
    centre = np.array([math.cos(e) * math.sin(a), math.cos(e) * math.cos(a), math.sin(e)])
    radius = math.radians(2.0)
    n = 6
    cover = np.zeros((height, width))
    weight = np.zeros((height, 1))
    for j in range(n):
        v = (np.arange(height) + (j + 0.5) / n) / height
        el = np.pi * (0.5 - v)[:, None]
        weight += np.cos(el) * n
        for i in range(n):
            u = (np.arange(width) + (i + 0.5) / n) / width
            phi = 2 * np.pi * (0.5 - u)[None, :]
            dot = (np.cos(el) * np.cos(phi) * centre[0] + np.cos(el) * np.sin(phi) * centre[1]
                   + np.sin(el) * centre[2])
            cover += (dot >= math.cos(radius)) * np.cos(el)
    # E_n of the sun = 3 pi (three times the sky's E_h at normal incidence).
    radiance = 3 * math.pi / (2 * math.pi * (1 - math.cos(radius)))
    rgb += (radiance * cover / weight)[..., None].astype(np.float32)
    image = native.Image.from_array(rgb)
    image.write_exr(path)
    return image.horizontal_illuminance()


def set_up_scene(panorama):
    scene = bpy.context.scene
    for obj in list(scene.objects):
        bpy.data.objects.remove(obj, do_unlink=True)
    blender_probe.show_world(panorama, ROTATION_DEG)

    bpy.ops.mesh.primitive_plane_add(size=200.0, location=(0.0, 0.0, 0.0))
    plane = bpy.context.active_object
    material = bpy.data.materials.new("white")
    material.use_nodes = True
    tree = material.node_tree
    tree.nodes.remove(tree.nodes["Principled BSDF"])
    bsdf = tree.nodes.new("ShaderNodeBsdfDiffuse")  # exactly Lambertian (roughness 0)
    bsdf.inputs["Color"].default_value = (ALBEDO, ALBEDO, ALBEDO, 1.0)
    bsdf.inputs["Roughness"].default_value = 0.0
    tree.links.new(bsdf.outputs["BSDF"], tree.nodes["Material Output"].inputs["Surface"])
    plane.data.materials.append(material)

    camera_data = bpy.data.cameras.new("top")
    camera_data.type = "ORTHO"
    camera_data.ortho_scale = 1.0
    camera = bpy.data.objects.new("top", camera_data)
    camera.location = (0.0, 0.0, 1.0)
    scene.collection.objects.link(camera)
    scene.camera = camera
    blender_probe.set_cycles(512, 16, 16)
    scene.cycles.max_bounces = 0  # direct light only: the analytic answer
    scene.view_settings.view_transform = "Standard"


def render_mean(folder, name):
    return float(blender_probe.render(folder, name)[..., 1].mean())


def main():
    sunlit.register()
    checks = []
    with tempfile.TemporaryDirectory() as folder:
        panorama = os.path.join(folder, "sunny.exr")
        e_h = make_panorama(panorama)
        expected = ALBEDO * e_h / math.pi
        set_up_scene(panorama)
        scene = bpy.context.scene

        assert bpy.ops.sunlit.analyze_world() == {"FINISHED"}
        settings = scene.sunlit
        checks.append(("one source", settings.source_count == 1))
        # World azimuth = map azimuth + rotation (Mapping node, POINT: the
        # map's pixel at d is seen at R_z(-rotation) d, and azimuth runs
        # clockwise seen from above).
        checks.append(("sun elevation", abs(settings.sun_elevation - SUN_ELEVATION) < 0.2))
        azimuth_error = (settings.sun_azimuth - (SUN_AZIMUTH + ROTATION_DEG) + 180) % 360 - 180
        checks.append(("sun azimuth follows the Mapping rotation", abs(azimuth_error) < 0.2))

        with_map = render_mean(folder, "map")
        assert bpy.ops.sunlit.extract_sun() == {"FINISHED"}
        lamps = [o for o in scene.objects if o.type == "LIGHT" and o.data.type == "SUN"]
        checks.append(("a Sun lamp", len(lamps) == 1))
        texture = [n for n in scene.world.node_tree.nodes if n.type == "TEX_ENVIRONMENT"][0]
        checks.append(("world shows the residual",
                       texture.image.filepath.endswith("sunny-residual.exr")))
        with_lamp = render_mean(folder, "lamp")
        print("analytic %.4f, panorama %.4f, residual + lamp %.4f" % (expected, with_map,
                                                                       with_lamp))
        # 512 samples x 256 pixels: Monte Carlo noise of the panorama render
        # is well under 1%; the lamp render is nearly noiseless.
        checks.append(("panorama render matches rho E_h / pi", abs(with_map / expected - 1) < 0.01))
        checks.append(("lamp render matches rho E_h / pi", abs(with_lamp / expected - 1) < 0.005))
        checks.append(("the two renders agree", abs(with_lamp / with_map - 1) < 0.01))

        assert bpy.ops.sunlit.restore_world() == {"FINISHED"}
        checks.append(("restore puts the original back",
                       texture.image.filepath == panorama))
    sunlit.unregister()
    failed = [name for name, ok in checks if not ok]
    for name, ok in checks:
        print("%s %s" % ("ok  " if ok else "FAIL", name))
    print("add-on extract: %d passed, %d failed" % (len(checks) - len(failed), len(failed)))
    if failed:
        sys.exit(1)


try:
    main()
except Exception:
    traceback.print_exc()
    sys.exit(1)
