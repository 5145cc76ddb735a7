"""What the tests run inside Blender share: a world that shows a panorama
through an Environment Texture behind a Mapping node, and a narrow camera
that looks at the world along one direction with Cycles.

Also what every test script uses to run under either Blender (run(),
Checks, blender_argv()). Not a test itself (tests/blender/run.py runs
tests/blender/test_*.py only)."""

import math
import os
import sys

import bpy
import numpy as np
from mathutils import Vector


def show_world(image, rotation_deg=0.0, strength=1.0, interpolation="Linear",
               name="sunlit-probe", scene=None):
    """Make `scene`'s world (the context scene's by default) a new world
    `name` showing `image` the way an artist makes it: Environment Texture
    (equirectangular, `interpolation`) behind a Mapping node (Point, Z
    rotation `rotation_deg`), into a Background of `strength`.

    `image` is an image data-block or a path, which is loaded as a new
    data-block. Returns the world. The one world builder of the Blender
    tests, sun_checks.py and bench/blender/car_scene.py."""
    from sunlit import compat  # the add-on is on sys.path in every caller

    world = bpy.data.worlds.new(name)
    (scene or bpy.context.scene).world = world
    if not compat.world_uses_nodes(world):  # before 5.0 (5.0: always nodes)
        world.use_nodes = True
    nodes, links = world.node_tree.nodes, world.node_tree.links
    nodes.clear()
    coordinates = nodes.new("ShaderNodeTexCoord")
    mapping = nodes.new("ShaderNodeMapping")
    mapping.vector_type = "POINT"
    mapping.inputs["Rotation"].default_value = (0.0, 0.0, math.radians(rotation_deg))
    texture = nodes.new("ShaderNodeTexEnvironment")
    texture.image = bpy.data.images.load(image) if isinstance(image, str) else image
    texture.interpolation = interpolation
    texture.projection = "EQUIRECTANGULAR"
    background = nodes.new("ShaderNodeBackground")
    background.inputs["Strength"].default_value = strength
    output = nodes.new("ShaderNodeOutputWorld")
    links.new(coordinates.outputs["Generated"], mapping.inputs["Vector"])
    links.new(mapping.outputs["Vector"], texture.inputs["Vector"])
    links.new(texture.outputs["Color"], background.inputs["Color"])
    links.new(background.outputs["Background"], output.inputs["Surface"])
    return world


def white_plane_from_above(albedo):
    """Empty the context scene, then a 200 m plane at the origin of an
    exactly Lambertian material (a Diffuse BSDF of roughness 0, colour
    `albedo`) and an orthographic camera 1 m above it seeing 1 m of it,
    the scene's camera. Returns the material."""
    scene = bpy.context.scene
    for obj in list(scene.objects):
        bpy.data.objects.remove(obj, do_unlink=True)
    bpy.ops.mesh.primitive_plane_add(size=200.0, location=(0.0, 0.0, 0.0))
    plane = bpy.context.active_object
    material = bpy.data.materials.new("white")
    material.use_nodes = True
    tree = material.node_tree
    tree.nodes.remove([n for n in tree.nodes if n.type == "BSDF_PRINCIPLED"][0])
    diffuse = tree.nodes.new("ShaderNodeBsdfDiffuse")
    diffuse.inputs["Color"].default_value = (albedo, albedo, albedo, 1.0)
    diffuse.inputs["Roughness"].default_value = 0.0
    output = [n for n in tree.nodes if n.type == "OUTPUT_MATERIAL"][0]
    tree.links.new(diffuse.outputs["BSDF"], output.inputs["Surface"])
    plane.data.materials.append(material)
    camera_data = bpy.data.cameras.new("top")
    camera_data.type = "ORTHO"
    camera_data.ortho_scale = 1.0
    camera = bpy.data.objects.new("top", camera_data)
    camera.location = (0.0, 0.0, 1.0)
    scene.collection.objects.link(camera)
    scene.camera = camera
    return material


def set_cycles(samples, width, height, filter_width=1.5):
    """Cycles on the CPU, no denoising, float EXR output."""
    scene = bpy.context.scene
    scene.render.engine = "CYCLES"
    scene.cycles.device = "CPU"
    scene.cycles.samples = samples
    scene.cycles.use_denoising = False
    scene.cycles.filter_width = filter_width
    scene.render.resolution_x = width
    scene.render.resolution_y = height
    scene.render.resolution_percentage = 100
    scene.render.film_transparent = False
    scene.render.image_settings.file_format = "OPEN_EXR"
    scene.render.image_settings.color_depth = "32"


def render(folder, name):
    """Render the scene to folder/name.exr; the pixels as H x W x 3."""
    from sunlit import native  # the tests put the add-on's folder on sys.path

    scene = bpy.context.scene
    scene.render.filepath = os.path.join(folder, name + ".exr")
    bpy.ops.render.render(write_still=True)
    return native.Image.load(scene.render.filepath).to_array()


def look(direction, folder, name, fov_deg, frame):
    """Render the world seen along `direction` by a frame x frame camera of
    `fov_deg` at the origin, with nothing else in the scene (1 sample, no
    pixel filter: each pixel shows the world along its centre ray)."""
    scene = bpy.context.scene
    for obj in list(scene.objects):
        bpy.data.objects.remove(obj, do_unlink=True)
    data = bpy.data.cameras.new(name)
    data.angle = math.radians(fov_deg)
    camera = bpy.data.objects.new(name, data)
    scene.collection.objects.link(camera)
    scene.camera = camera
    camera.rotation_mode = "QUATERNION"
    camera.rotation_quaternion = Vector(direction).to_track_quat("-Z", "Y")
    set_cycles(1, frame, frame, filter_width=0.01)
    # Camera rays only: no light is sampled, so the world's importance map
    # (some seconds per render of a large map in Cycles 3.4) is not built.
    world = scene.world
    sampling = world.cycles.sampling_method if world else None
    if world:
        world.cycles.sampling_method = "NONE"
    try:
        return render(folder, name)
    finally:
        if world:
            world.cycles.sampling_method = sampling


def bright_offset_deg(frame, threshold, fov_deg):
    """Angle from the frame's centre to the centroid of the pixels whose
    luminance exceeds `threshold`, degrees; None when there are none."""
    size = frame.shape[1]
    luminance = frame @ np.array([0.2126, 0.7152, 0.0722])
    rows, cols = np.nonzero(luminance > threshold)
    if rows.size == 0:
        return None
    focal = (size / 2) / math.tan(math.radians(fov_deg) / 2)
    return math.degrees(math.atan(math.hypot(cols.mean() + 0.5 - size / 2,
                                             rows.mean() + 0.5 - size / 2) / focal))


# ---- running a test script under either Blender ----
#
# A script runs under the Blender executable (`blender -b --factory-startup
# --python-exit-code 1 -P script -- ARGS`) or under the bpy module
# (`python script ARGS`, no --python-exit-code there): run() makes both
# exit 1 on a failed check or an exception, and says which Blender ran.


def is_module():
    """True under the bpy module (no Blender executable)."""
    return not bpy.app.binary_path


def lane_independent_checks():
    """True in the one lane that makes the checks which do not depend on the
    Blender running them (tests/blender/run.py sets SUNLIT_TEST_LANE_
    INDEPENDENT=1 there), and when a script runs alone, outside run.py."""
    return os.environ.get("SUNLIT_TEST_LANE_INDEPENDENT", "1") == "1"


def script_args():
    """The script's own arguments: after '--' under the executable, all of
    them under the module."""
    if "--" in sys.argv:
        return sys.argv[sys.argv.index("--") + 1:]
    return [] if not is_module() else sys.argv[1:]


def blender_argv(*, blend=None, factory=True, script=None, expr=None, args=(), extra=()):
    """The command line that runs `script` (or the Python `expr`) in a new
    Blender of the same kind as this one, on the file `blend`. Under the
    module there is no command line for a .blend file: `expr`/`script` are
    wrapped so that the file is opened first. `extra` are Blender
    options (-E, -f, -a, ...) for the executable only."""
    if not is_module():
        argv = [bpy.app.binary_path, "-b"]
        if factory:
            argv.append("--factory-startup")
        if blend:
            argv.append(blend)
        argv += ["--python-exit-code", "1"]
        if script:
            argv += ["-P", script]
        if expr:
            argv += ["--python-expr", expr]
        argv += list(extra)
        if args:
            argv += ["--"] + list(args)
        return argv
    prelude = []
    if not factory:
        prelude.append("bpy.ops.wm.read_userpref()")
    if blend:
        prelude.append("bpy.ops.wm.open_mainfile(filepath=%r)" % blend)
    if script:
        body = "import runpy, sys; sys.argv = [%r] + sys.argv[1:]; runpy.run_path(%r, run_name='__main__')" % (script, script)
    else:
        body = expr or ""
    code = "import bpy\n" + "\n".join(prelude) + "\n" + body
    return [sys.executable, "-c", code] + (["--"] + list(args) if args else [])


def skipped(what, why):
    """Say that `what` is not checked here, and why: tests/blender/run.py
    lists every such line in the last lines of the run."""
    print("SKIPPED: %s: %s" % (what, why), flush=True)


class Checks:
    """Named checks of a test script, printed at the end."""

    def __init__(self, title):
        self.title, self.items = title, []

    def check(self, what, ok, detail=""):
        self.items.append((what, bool(ok), str(detail)))
        return bool(ok)

    def failed(self):
        return [what for what, ok, _ in self.items if not ok]

    def report(self):
        for what, ok, detail in self.items:
            print("%s %s%s" % ("ok  " if ok else "FAIL", what, " (%s)" % detail if detail else ""))
        print("%s: %d passed, %d failed" % (self.title, len(self.items) - len(self.failed()),
                                            len(self.failed())))


def run(main, title, checks=None):
    """Run main(checks) under either Blender; exit 1 when a check failed, an
    exception escaped or nothing was checked. `checks`: a Checks the script
    fills already (through a module-level check = CHECKS.check), else a new
    one titled `title`."""
    import time
    import traceback

    print("%s under Blender %s (%s)" % (title, bpy.app.version_string,
                                        "bpy module" if is_module() else bpy.app.binary_path))
    checks = checks if checks is not None else Checks(title)
    start = time.monotonic()
    try:
        main(checks)
    except Exception:  # a crash of the test is a failure, with its traceback
        traceback.print_exc()
        checks.check("the script ran to its end", False, "exception above")
    checks.report()
    print("%s: %.1f s" % (title, time.monotonic() - start))
    sys.stdout.flush()
    if checks.failed() or not checks.items:
        sys.exit(1)
