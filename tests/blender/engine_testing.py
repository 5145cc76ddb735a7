"""What the engine's tests (test_engine_*.py) share: putting the add-on on
sys.path, a check list that ends the process with status 1 on failure
(bpy 5.0 as a Python module has no --python-exit-code), a small test scene,
the library's own render of that scene built from Blender's data read the
slow, plain way (Python loops, independent of engine/export.py), and
bench/blender/exr_layers.py's reader of Blender's multilayer OpenEXR files
(the passes; bpy cannot read a multilayer image's passes in background mode).

Not a test itself (build.sh runs tests/blender/test_*.py only)."""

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
sys.path.insert(0, os.path.join(ROOT, "bench", "blender"))

import sunlit  # noqa: E402,F401  (the tests take it from here)
from sunlit import compat, native  # noqa: E402
from exr_layers import read_exr  # noqa: E402,F401  (the tests take it from here)


class Checks:
    def __init__(self, name):
        self.name = name
        self.results = []

    def check(self, label, ok, detail=""):
        self.results.append((label, bool(ok), detail))
        print("%s %s%s" % ("ok  " if ok else "FAIL", label, " (%s)" % detail if detail else ""),
              flush=True)
        return ok

    def finish(self):
        # "NAME: N passed, N failed": one word before the counts, the form
        # test runners' summaries are read in.
        failed = [r for r in self.results if not r[1]]
        print("%s: %d passed, %d failed" % (self.name, len(self.results) - len(failed),
                                            len(failed)), flush=True)
        return not failed


def run(name, main):
    """Run main(checks) and exit 1 on a failed check or an exception."""
    checks = Checks(name)
    try:
        main(checks)
        ok = checks.finish()
    except Exception:
        traceback.print_exc()
        ok = False
    sys.stdout.flush()
    if not ok:
        sys.exit(1)


def reset():
    """An empty scene (Blender's factory startup has a cube, a lamp and a
    camera): every object, mesh, light, camera, material, world and
    collection removed."""
    for collection in (bpy.data.objects, bpy.data.meshes, bpy.data.lights,
                       bpy.data.cameras, bpy.data.materials, bpy.data.worlds,
                       bpy.data.collections):
        for block in list(collection):
            collection.remove(block)
    scene = bpy.context.scene
    scene.render.engine = "SUNLIT"
    return scene


# ---- the test scene ----

CUBE_VERTS = [(-1, -1, -1), (1, -1, -1), (1, 1, -1), (-1, 1, -1),
              (-1, -1, 1), (1, -1, 1), (1, 1, 1), (-1, 1, 1)]
CUBE_FACES = [(0, 3, 2, 1), (4, 5, 6, 7), (0, 1, 5, 4), (1, 2, 6, 5), (2, 3, 7, 6),
              (3, 0, 4, 7)]

WORLD_RGB = (0.6, 0.7, 0.9)


def diffuse_material(name, rgb):
    material = bpy.data.materials.new(name)
    material.use_nodes = True
    nodes = material.node_tree.nodes
    nodes.clear()
    diffuse = nodes.new("ShaderNodeBsdfDiffuse")
    diffuse.inputs["Color"].default_value = (*rgb, 1.0)
    output = nodes.new("ShaderNodeOutputMaterial")
    material.node_tree.links.new(diffuse.outputs["BSDF"], output.inputs["Surface"])
    material["rgb"] = list(rgb)
    return material


def mesh_object(name, verts, faces, material, location=(0, 0, 0), smooth=False,
                collection=None):
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata(verts, [], faces)
    mesh.update()
    if smooth:
        mesh.polygons.foreach_set("use_smooth", [True] * len(mesh.polygons))
    mesh.materials.append(material)
    obj = bpy.data.objects.new(name, mesh)
    obj.location = location
    (collection or bpy.context.scene.collection).objects.link(obj)
    return obj


def uv_sphere(segments=24, rings=12, radius=1.0):
    verts = [(0, 0, radius)]
    for i in range(1, rings):
        theta = math.pi * i / rings
        for j in range(segments):
            phi = 2 * math.pi * j / segments
            verts.append((radius * math.sin(theta) * math.cos(phi),
                          radius * math.sin(theta) * math.sin(phi), radius * math.cos(theta)))
    verts.append((0, 0, -radius))
    faces = [(0, 1 + j, 1 + (j + 1) % segments) for j in range(segments)]
    for i in range(rings - 2):
        a, b = 1 + i * segments, 1 + (i + 1) * segments
        for j in range(segments):
            k = (j + 1) % segments
            faces.append((a + j, b + j, b + k, a + k))
    last = len(verts) - 1
    base = 1 + (rings - 2) * segments
    faces += [(base + j, last, base + (j + 1) % segments) for j in range(segments)]
    return verts, faces


def build_scene(width=64, height=48, samples=8, seed=3):
    """A ground plane (flat), a flat cube, a smooth sphere and a linked
    duplicate of it, a small cube instanced three times through a
    collection instance, a point lamp, a camera and a uniform world."""
    scene = reset()
    world = bpy.data.worlds.new("engine-test")
    world.use_nodes = True
    background = world.node_tree.nodes.get("Background")
    background.inputs["Color"].default_value = (*WORLD_RGB, 1.0)
    background.inputs["Strength"].default_value = 1.0
    scene.world = world
    grey = diffuse_material("grey", (0.5, 0.5, 0.5))
    red = diffuse_material("red", (0.8, 0.2, 0.2))
    green = diffuse_material("green", (0.2, 0.7, 0.3))
    blue = diffuse_material("blue", (0.2, 0.3, 0.8))
    mesh_object("ground", [(-6, -6, 0), (6, -6, 0), (6, 6, 0), (-6, 6, 0)], [(0, 1, 2, 3)],
                grey)
    cube = mesh_object("cube", [(x * 0.7, y * 0.7, z * 0.7 + 0.7) for x, y, z in CUBE_VERTS],
                       CUBE_FACES, red, location=(-1.5, 0.5, 0))
    # Two slots: the top face takes the second (per-triangle materials).
    cube.data.materials.append(diffuse_material("yellow", (0.9, 0.8, 0.1)))
    cube.data.polygons[1].material_index = 1
    # Mixed shading (smooth sides, a flat top and bottom): per-corner normals.
    verts, faces = uv_sphere(segments=12, rings=6, radius=0.5)
    mixed = mesh_object("mixed", verts, faces, blue, location=(2.6, -1.8, 0.5), smooth=True)
    mixed.data.polygons[0].use_smooth = False
    mixed.data.polygons[len(faces) - 1].use_smooth = False
    # Custom normals on a flat panel, tilted 40° off its face normal: they
    # shade it (per corner), as Cycles does. 3.4 needs auto smooth for them.
    panel = mesh_object("panel", [(0, 0, 0), (1.2, 0, 0), (1.2, 0, 1.2), (0, 0, 1.2)],
                        [(0, 1, 2, 3)], grey, location=(0.2, -3.5, 0.05))
    if hasattr(panel.data, "use_auto_smooth"):
        panel.data.use_auto_smooth = True
    tilt = (math.sin(math.radians(40)), -math.cos(math.radians(40)), 0.0)
    panel.data.normals_split_custom_set([tilt] * len(panel.data.loops))
    verts, faces = uv_sphere()
    sphere = mesh_object("sphere", verts, faces, green, location=(1.2, -0.6, 1.0),
                         smooth=True)
    twin = bpy.data.objects.new("sphere-twin", sphere.data)  # shares the mesh
    twin.location = (-0.5, 2.5, 0.6)
    twin.scale = (0.6, 0.6, 0.6)
    scene.collection.objects.link(twin)
    parts = bpy.data.collections.new("parts")  # not linked to the scene
    mesh_object("block", [(x * 0.25, y * 0.25, z * 0.25 + 0.25) for x, y, z in CUBE_VERTS],
                CUBE_FACES, blue, collection=parts)
    for index, (location, angle) in enumerate([((2.5, 1.5, 0), 0.3), ((0.5, -2.5, 0), 1.1),
                                               ((-2.8, -1.5, 0), 2.0)]):
        empty = bpy.data.objects.new("parts-%d" % index, None)
        empty.instance_type = "COLLECTION"
        empty.instance_collection = parts
        empty.location = location
        empty.rotation_euler = (0, 0, angle)
        scene.collection.objects.link(empty)
    lamp_data = bpy.data.lights.new("lamp", "POINT")
    lamp_data.energy = 800.0
    lamp_data.shadow_soft_size = 0.2
    lamp_data.color = (1.0, 0.9, 0.8)
    lamp = bpy.data.objects.new("lamp", lamp_data)
    lamp.location = (2.0, -3.0, 4.5)
    scene.collection.objects.link(lamp)
    spot = bpy.data.lights.new("spot", "SPOT")
    spot.energy, spot.spot_size, spot.spot_blend = 600.0, 0.9, 0.3
    spot.shadow_soft_size = 0.1
    area = bpy.data.lights.new("area", "AREA")
    area.energy, area.shape, area.size, area.size_y = 300.0, "RECTANGLE", 1.0, 0.5
    sun = bpy.data.lights.new("sun", "SUN")
    sun.energy, sun.angle = 1.5, 0.05
    for data, location in ((spot, (-3.0, -2.0, 4.0)), (area, (0.0, 3.0, 3.0)),
                           (sun, (0.0, 0.0, 8.0))):
        obj = bpy.data.objects.new(data.name, data)
        obj.location = location
        obj.rotation_euler = (0.4, -0.3, 0.2)
        scene.collection.objects.link(obj)
    cam_data = bpy.data.cameras.new("camera")
    cam_data.lens = 35.0
    camera = bpy.data.objects.new("camera", cam_data)
    camera.location = (7.0, -7.0, 5.0)
    direction = Vector((0, 0, 0.5)) - camera.location
    camera.rotation_euler = direction.to_track_quat("-Z", "Y").to_euler()
    scene.collection.objects.link(camera)
    scene.camera = camera
    render = scene.render
    render.resolution_x, render.resolution_y, render.resolution_percentage = width, height, 100
    render.film_transparent = False
    scene.sunlit.samples = samples
    scene.sunlit.seed = seed
    scene.sunlit.max_bounces = 3
    scene.sunlit.filter_width = 1.5
    return scene


# ---- the library's own render of the same data ----


def _plain_mesh(mesh):
    """positions, triangles and per-vertex normals (smooth) or None (flat)
    read with Python loops: independent of export.py's foreach_get path."""
    mesh.calc_loop_triangles()
    positions = np.array([tuple(v.co) for v in mesh.vertices], dtype=np.float32)
    triangles = np.array([tuple(t.vertices) for t in mesh.loop_triangles], dtype=np.uint32)
    slots = [t.material_index for t in mesh.loop_triangles]
    smooth = [p.use_smooth for p in mesh.polygons]
    normals = None
    if all(smooth) and not mesh.has_custom_normals:
        normals = np.array([tuple(v.normal) for v in mesh.vertices], dtype=np.float32)
    elif any(smooth) or mesh.has_custom_normals:
        # Per corner, Blender's own corner normals one by one (4.1+ treats
        # the edges between flat and smooth faces as sharp; 3.4 gives a
        # smooth corner its vertex normal).
        if hasattr(mesh, "corner_normals"):
            corner = [tuple(c.vector) for c in mesh.corner_normals]
        else:
            mesh.calc_normals_split()
            corner = [tuple(loop.normal) for loop in mesh.loops]
        normals = np.array([[corner[i] for i in t.loops] for t in mesh.loop_triangles],
                           dtype=np.float32)
    return positions, triangles, normals, slots


def reference_scene(scene, device=None):
    """A native.Scene of the test scene built directly: each object's mesh
    (the meshes here have no modifiers), its instances, the lamp and the
    uniform world; Lambert materials of the materials' "rgb"."""
    ns = native.Scene(device)
    materials, meshes = {}, {}

    def material_index(material):
        if material.name not in materials:
            materials[material.name] = ns.add_material(
                native.Material("lambert", color_rgb=tuple(material["rgb"])))
        return materials[material.name]

    def mesh_id(mesh):
        if mesh.name not in meshes:
            positions, triangles, normals, slots = _plain_mesh(mesh)
            indices = [material_index(m) for m in mesh.materials]
            meshes[mesh.name] = ns.add_mesh(
                positions, triangles, normals=normals,
                material_indices=np.array([indices[i] for i in slots], dtype=np.uint32))
        return meshes[mesh.name]

    for obj in scene.objects:
        # Each instance with its object's shadow terminator, as the
        # engine exports it (Cycles' defaults: geometry offset 0.1).
        if obj.type == "MESH":
            instance = ns.add_instance(mesh_id(obj.data), np.array(obj.matrix_world))
            ns.set_instance_shadow_terminator(instance, *compat.shadow_terminator(obj))
        elif obj.type == "EMPTY" and obj.instance_type == "COLLECTION":
            for part in obj.instance_collection.objects:
                matrix = (obj.matrix_world @ Matrix.Translation(
                    -obj.instance_collection.instance_offset) @ part.matrix_world)
                instance = ns.add_instance(mesh_id(part.data), np.array(matrix))
                ns.set_instance_shadow_terminator(instance, *compat.shadow_terminator(part))
        elif obj.type == "LIGHT":
            m, light = np.array(obj.matrix_world), obj.data
            common = dict(color_rgb=tuple(light.color), power=light.energy,
                          visible_to_camera=int(getattr(obj, "visible_camera", True)))
            if light.type == "POINT":
                ns.add_lamp("point", m, radius=light.shadow_soft_size, **common)
            elif light.type == "SPOT":
                ns.add_lamp("spot", m, radius=light.shadow_soft_size,
                            spot_size_deg=math.degrees(light.spot_size),
                            spot_blend=light.spot_blend, **common)
            elif light.type == "AREA":
                # The running Blender's area-lamp radiance (Cycles 4+:
                # power / (pi area)), as the export converts it.
                common["power"] = light.energy * compat.area_lamp_power_scale(
                    light, light.size * light.size_y)
                ns.add_lamp("area-rectangle", m, size_x=light.size, size_y=light.size_y,
                            **common)
            elif light.type == "SUN":
                ns.add_lamp("sun", m, angle_deg=math.degrees(light.angle), **common)
    background = scene.world.node_tree.nodes["Background"]
    rgb = np.array(background.inputs["Color"].default_value[:3], dtype=np.float32)
    with native.image_from_buffer(rgb.reshape(1, 1, 3)) as image:
        ns.set_environment(native.Environment.create(
            image, None, strength=background.inputs["Strength"].default_value))
    ns.commit()
    return ns


def reference_camera(scene):
    cam = scene.camera
    data = cam.data
    kind = "orthographic" if data.type == "ORTHO" else "perspective"
    return native.camera_params(kind, matrix=np.array(cam.matrix_world),
                                sensor_fit=data.sensor_fit.lower(),
                                focal_length_mm=data.lens, sensor_width_mm=data.sensor_width,
                                sensor_height_mm=data.sensor_height, shift_x=data.shift_x,
                                shift_y=data.shift_y, clip_start=data.clip_start,
                                clip_end=data.clip_end, ortho_scale=data.ortho_scale)


def reference_render(scene, **params):
    """The library's render of the test scene: combined, albedo, normal
    (top row first)."""
    settings = scene.sunlit
    width = int(scene.render.resolution_x * scene.render.resolution_percentage / 100)
    height = int(scene.render.resolution_y * scene.render.resolution_percentage / 100)
    ns = reference_scene(scene)
    fields = dict(width=width, height=height, samples=settings.samples, seed=settings.seed,
                  max_bounces=settings.max_bounces, filter_width_px=settings.filter_width)
    fields.update(params)
    render = native.Render(ns, reference_camera(scene), **fields)
    render.run()
    out = {name: render.read_pass(name) for name in ("combined", "albedo", "normal")}
    info = ns.info
    render.close()
    ns.close()
    return out, info


# ---- Blender renders and their files ----


def render_to_exr(scene, folder, name, multilayer=False):
    """bpy.ops.render.render into folder/name.exr (32-bit float, no
    compression); returns the path."""
    settings = scene.render.image_settings
    compat.use_multilayer_exr(settings, multilayer)
    settings.color_depth = "32"
    settings.exr_codec = "NONE"
    if not multilayer:
        settings.color_mode = "RGBA"
    scene.render.filepath = os.path.join(folder, name + ".exr")
    bpy.ops.render.render(write_still=True)
    return scene.render.filepath


def exr_rgba(path):
    channels = read_exr(path)
    return np.stack([channels[c] for c in "RGBA"], axis=-1)


def temp_folder():
    return os.path.realpath(tempfile.mkdtemp(prefix="sunlit-engine-test-"))
