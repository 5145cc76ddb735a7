"""The car scene that Sunlit and Cycles both render (docs/addon.md, "Against
Cycles"): one builder, so the two engines see the same Blender data.

    body     a bevelled box under a Subdivision Surface, smooth shaded, and a
             smaller bevelled cabin on it (modifiers left live: the engines
             export the evaluated mesh)
    wheels   four objects sharing ONE wheel mesh (instances, not copies)
    window   a thin bevelled slab leaning on the cabin's front (glass)
    ground   a 400 m square
    camera   50 mm, a three-quarter view from the front left, 1.7 m up
    world    Environment Texture <- Mapping (Point, Z rotation) -> Background

Two material sets: "lambert" (every surface a Diffuse BSDF of roughness 0,
which Cycles evaluates as exactly Lambertian, the window a dark grey one:
glass would bring caustics that neither engine converges in a test's
time) for the agreement check, and "pictures" (car paint, chrome, glass)
for the pictures and the demo.

The default sky is a CIE clear sky with its sun (type 12, sun 35 deg up at
azimuth 225 deg, IES clear-day levels in cd/m^2), drawn by the library's
sky renderer (docs/sky.md): it is sunny by construction, its sun's
irradiance is known (the IES direct normal illuminance), and it has none of
the lossy-compression artefacts (negative pixels) of Blender's bundled
maps, on which Cycles and Sunlit disagree on purpose (Sunlit clamps
negative light to 0; Cycles lights with it). The Background's strength
1e-4 brings cd/m^2 to the order of 1.

Import it (bench/blender/*.py, tests/blender/test_cycles_agreement.py), or
run it to save the scene:

    blender -b --factory-startup -P bench/blender/car_scene.py -- \
        --save out/car.blend [--materials pictures] [--hdri FILE] [--engine SUNLIT]
"""

import argparse
import math
import os
import sys
import time

import bpy
import numpy as np

ROOT = os.environ.get("SUNLIT_ROOT",
                      os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                                    "..", "..")))
if os.path.join(ROOT, "addon") not in sys.path:
    sys.path.insert(0, os.path.join(ROOT, "addon"))

# The world comes from the Blender tests' shared builder (blender_probe.py),
# imported from their folder as test_cycles_agreement.py imports this file
# from ours: six test scripts build worlds with it and the bench is one more
# user, so it lives with the tests, which then need nothing from the bench
# for a fixture this basic.
if os.path.join(ROOT, "tests", "blender") not in sys.path:
    sys.path.insert(0, os.path.join(ROOT, "tests", "blender"))

import blender_probe  # noqa: E402
from sunlit import native  # noqa: E402

BUNDLED_WORLDS = "/usr/share/blender/datafiles/studiolights/world"
LUMA = np.array([0.2126, 0.7152, 0.0722])

# The CIE sky of the agreement check and the speed benchmark.
SKY_ELEVATION_DEG = 35.0
SKY_AZIMUTH_DEG = 225.0
SKY_WIDTH = 1024
SKY_STRENGTH = 1e-4  # Background strength: cd/m^2 -> map units of order 1

# The Mapping node's Z rotation that puts a bundled map's sun at a world
# azimuth of about 235 degrees (behind the car on the camera's left), so its
# shadow falls towards the camera: the detected sun is at image azimuth
# 125.3 deg (forest) and 126.0 deg (city), world = image + rotation
# (docs/rendering.md, "Frames").
SIDE_LIGHT_ROTATION_DEG = {"forest": 110.0, "city": 110.0}

# Bounce limits both engines get (Cycles' max_bounces B = Sunlit's: B + 1
# scatterings, docs/rendering.md "Depth, max_bounces").
MAX_BOUNCES = 4

# Lambertian albedos (linear Rec.709) of the agreement scene.
LAMBERT = {
    "body": (0.55, 0.12, 0.08),
    "cabin": (0.45, 0.45, 0.45),
    "window": (0.06, 0.06, 0.07),
    "tyre": (0.05, 0.05, 0.05),
    "ground": (0.18, 0.18, 0.18),
}


# ---- the sky ----------------------------------------------------------------

def cie_sky(path, elevation_deg=SKY_ELEVATION_DEG, azimuth_deg=SKY_AZIMUTH_DEG,
            width=SKY_WIDTH):
    """Write the CIE clear sky with its sun (cd/m^2) to `path` once; the
    path. Drawn by native.render_sky (sunlit sky --sun)."""
    if not os.path.exists(path):
        image, _ = native.render_sky(width=width, cie_type=12,
                                     sun_elevation_deg=elevation_deg,
                                     sun_azimuth_deg=azimuth_deg, include_sun=1)
        image.write_exr(path)
        image.close()
    return path


def bundled(name):
    """Blender's bundled studio-light world `name` (forest, city, ...)."""
    return os.path.join(BUNDLED_WORLDS, name + ".exr")


def set_world(scene, hdri, strength=1.0, rotation_deg=0.0, interpolation="Linear"):
    """The world the way an artist makes it: Environment Texture behind a
    Mapping node (Point, Z rotation), Background of `strength`
    (blender_probe.show_world), and Cycles' importance map at the
    panorama's resolution. Returns the world."""
    image = bpy.data.images.load(hdri, check_existing=True)
    world = blender_probe.show_world(image, rotation_deg, strength, interpolation,
                                     name="car-world", scene=scene)
    # Cycles: the world's importance map at the panorama's own resolution,
    # so a sun of a few pixels is sampled by its own pixels.
    world.cycles.sampling_method = "MANUAL"
    world.cycles.sample_map_resolution = image.size[0]
    return world


# ---- geometry ---------------------------------------------------------------

def _box_mesh(name, half):
    """An axis-aligned box of half extents `half`, centred on the origin."""
    hx, hy, hz = half
    vertices = [(x * hx, y * hy, z * hz) for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]
    faces = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4),
             (1, 5, 7, 3)]
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata(vertices, [], faces)
    mesh.update()
    return mesh


def _cylinder_mesh(name, radius, width, segments=32):
    """A closed cylinder along Y (a wheel), flat caps, smooth tread."""
    angles = 2 * np.pi * np.arange(segments) / segments
    ring = np.stack([radius * np.cos(angles), np.zeros(segments), radius * np.sin(angles)], 1)
    left, right = ring + (0, -width / 2, 0), ring + (0, width / 2, 0)
    vertices = [tuple(v) for v in np.concatenate([left, right])]
    faces = [(i, (i + 1) % segments, segments + (i + 1) % segments, segments + i)
             for i in range(segments)]
    faces.append(tuple(reversed(range(segments))))
    faces.append(tuple(range(segments, 2 * segments)))
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata(vertices, [], faces)
    mesh.update()
    smooth = np.zeros(len(mesh.polygons), dtype=bool)
    smooth[:segments] = True  # the tread; the caps stay flat
    mesh.polygons.foreach_set("use_smooth", smooth)
    return mesh


def _smooth(mesh):
    mesh.polygons.foreach_set("use_smooth", np.ones(len(mesh.polygons), dtype=bool))


def _object(scene, name, mesh, location, rotation=(0.0, 0.0, 0.0)):
    obj = bpy.data.objects.new(name, mesh)
    obj.location = location
    obj.rotation_euler = rotation
    scene.collection.objects.link(obj)
    return obj


def _rounded(obj, bevel_width, subdivisions):
    """Bevel then Subdivision Surface, live modifiers (the engines export
    the evaluated mesh)."""
    bevel = obj.modifiers.new("Bevel", "BEVEL")
    bevel.width = bevel_width
    bevel.segments = 3
    subsurf = obj.modifiers.new("Subdivision", "SUBSURF")
    subsurf.levels = subdivisions
    subsurf.render_levels = subdivisions
    _smooth(obj.data)


def build_geometry(scene):
    """Body, cabin, window, four wheels of one mesh, ground. Returns
    {part: [objects]}."""
    parts = {}
    body = _object(scene, "Body", _box_mesh("Body", (2.2, 0.9, 0.38)), (0.0, 0.0, 0.72))
    _rounded(body, 0.18, 2)
    cabin = _object(scene, "Cabin", _box_mesh("Cabin", (1.15, 0.78, 0.3)), (-0.35, 0.0, 1.33))
    _rounded(cabin, 0.12, 2)
    # The windscreen leans back 35 degrees against the cabin's front.
    window = _object(scene, "Window", _box_mesh("Window", (0.02, 0.74, 0.34)),
                     (0.86, 0.0, 1.32), (0.0, math.radians(-35.0), 0.0))
    bevel = window.modifiers.new("Bevel", "BEVEL")
    bevel.width = 0.015
    bevel.segments = 2
    wheel_mesh = _cylinder_mesh("Wheel", 0.36, 0.26)
    wheels = [_object(scene, "Wheel.%s" % corner, wheel_mesh, (x, y, 0.36))
              for corner, x, y in (("FL", 1.35, -0.86), ("FR", 1.35, 0.86),
                                   ("RL", -1.35, -0.86), ("RR", -1.35, 0.86))]
    ground_mesh = bpy.data.meshes.new("Ground")
    ground_mesh.from_pydata([(-200, -200, 0), (200, -200, 0), (200, 200, 0), (-200, 200, 0)],
                            [], [(0, 1, 2, 3)])
    ground = _object(scene, "Ground", ground_mesh, (0.0, 0.0, 0.0))
    parts.update(body=[body], cabin=[cabin], window=[window], tyre=wheels, ground=[ground])
    return parts


def set_camera(scene, width, height):
    data = bpy.data.cameras.new("Camera")
    data.lens = 50.0
    data.sensor_width = 36.0
    data.sensor_fit = "AUTO"
    data.clip_start = 0.1
    data.clip_end = 1000.0
    camera = bpy.data.objects.new("Camera", data)
    scene.collection.objects.link(camera)
    eye, target = np.array([6.8, -7.4, 1.7]), np.array([0.0, 0.0, 0.75])
    from mathutils import Vector

    camera.location = eye
    camera.rotation_mode = "QUATERNION"
    camera.rotation_quaternion = Vector(target - eye).to_track_quat("-Z", "Y")
    scene.camera = camera
    scene.render.resolution_x = width
    scene.render.resolution_y = height
    scene.render.resolution_percentage = 100
    return camera


# ---- materials --------------------------------------------------------------

def _new_material(name):
    material = bpy.data.materials.new(name)
    material.use_nodes = True
    nodes = material.node_tree.nodes
    nodes.clear()
    output = nodes.new("ShaderNodeOutputMaterial")
    return material, nodes, output


def lambert_material(name, albedo):
    """A Diffuse BSDF of roughness 0: Lambertian in Cycles (Oren-Nayar
    reduces to Lambert at sigma = 0) and in Sunlit's material table."""
    material, nodes, output = _new_material(name)
    diffuse = nodes.new("ShaderNodeBsdfDiffuse")
    diffuse.inputs["Color"].default_value = (*albedo, 1.0)
    diffuse.inputs["Roughness"].default_value = 0.0
    material.node_tree.links.new(diffuse.outputs["BSDF"], output.inputs["Surface"])
    material.diffuse_color = (*albedo, 1.0)
    return material


def _principled(name, values):
    """A Principled BSDF with logical inputs (compat's names per version)."""
    material, nodes, output = _new_material(name)
    node = nodes.new("ShaderNodeBsdfPrincipled")
    from sunlit import compat  # the Principled BSDF's inputs were renamed in 4.0

    names = compat.principled_socket_names()
    for key, value in values.items():
        socket = names.get(key)
        if socket and socket in node.inputs:
            node.inputs[socket].default_value = value
    material.node_tree.links.new(node.outputs["BSDF"], output.inputs["Surface"])
    return material


def picture_materials():
    """Car paint (a red Principled with a clear coat for Cycles; Sunlit's
    CAR_PAINT kind, the library's layered paint, when the add-on is there),
    chrome, glass, rubber, a grey ground."""
    paint = _principled("Car paint", {"base_color": (0.5, 0.03, 0.02, 1.0), "metallic": 0.0,
                                      "roughness": 0.35, "coat_weight": 1.0,
                                      "coat_roughness": 0.03})
    if hasattr(paint, "sunlit") and hasattr(paint.sunlit, "kind"):
        paint.sunlit.kind = "CAR_PAINT"
        paint.sunlit.albedo = (0.5, 0.03, 0.02)      # the Principled's base colour
        paint.sunlit.flake_rgb = (0.7, 0.2, 0.15)    # red metallic flakes
        paint.sunlit.flake_weight = 0.3
    chrome = _principled("Chrome", {"base_color": (0.9, 0.9, 0.9, 1.0), "metallic": 1.0,
                                    "roughness": 0.02})
    glass, nodes, output = _new_material("Glass")
    node = nodes.new("ShaderNodeBsdfGlass")
    node.inputs["Color"].default_value = (0.9, 0.95, 0.95, 1.0)
    node.inputs["Roughness"].default_value = 0.0
    node.inputs["IOR"].default_value = 1.5
    glass.node_tree.links.new(node.outputs["BSDF"], output.inputs["Surface"])
    return {"body": paint, "cabin": chrome, "window": glass,
            "tyre": lambert_material("Rubber", (0.03, 0.03, 0.03)),
            "ground": lambert_material("Asphalt", (0.12, 0.12, 0.12))}


def assign(parts, materials):
    for part, objects in parts.items():
        for obj in objects:
            obj.data.materials.clear()
            obj.data.materials.append(materials[part])


# ---- the scene and the two engines -----------------------------------------

def build(materials="lambert", hdri=None, strength=None, rotation_deg=0.0,
          interpolation="Linear", width=320, height=240):
    """Empty the open file and build the car scene; returns the scene.
    hdri None is the CIE clear sky (written beside the other temporary
    files), with strength SKY_STRENGTH unless given."""
    scene = bpy.context.scene
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj, do_unlink=True)
    for block in (bpy.data.meshes, bpy.data.materials, bpy.data.cameras, bpy.data.lights):
        for item in list(block):
            if item.users == 0:
                block.remove(item)
    if hdri is None:
        hdri = cie_sky(os.path.join(sky_folder(), "cie-clear-%g-%g.exr"
                                    % (SKY_ELEVATION_DEG, SKY_AZIMUTH_DEG)))
        strength = SKY_STRENGTH if strength is None else strength
    parts = build_geometry(scene)
    assign(parts, {part: lambert_material("Lambert " + part, albedo)
                   for part, albedo in LAMBERT.items()}
           if materials == "lambert" else picture_materials())
    set_camera(scene, width, height)
    set_world(scene, hdri, 1.0 if strength is None else strength, rotation_deg,
              interpolation)
    scene.frame_set(1)
    return scene


def sky_folder():
    folder = os.environ.get("SUNLIT_BENCH_CACHE") or os.path.join(ROOT, "out", "bench")
    os.makedirs(folder, exist_ok=True)
    return folder


def set_cycles(scene, samples, seed=0, max_bounces=MAX_BOUNCES):
    """Cycles as the comparison needs it: CPU on all cores, clamping off,
    the same bounce limit for every kind of bounce, a pixel filter of width
    0.01 px (box-like: every sample at the pixel's centre), no
    denoising, no adaptive sampling, caustics on (Sunlit renders them)."""
    scene.render.engine = "CYCLES"
    cycles = scene.cycles
    cycles.device = "CPU"
    cycles.samples = samples
    cycles.seed = seed
    cycles.use_animated_seed = False
    cycles.use_denoising = False
    cycles.use_adaptive_sampling = False
    unbiased_light_paths(scene)
    cycles.max_bounces = max_bounces
    cycles.diffuse_bounces = max_bounces
    cycles.glossy_bounces = max_bounces
    cycles.transmission_bounces = max_bounces
    cycles.transparent_max_bounces = max_bounces
    cycles.volume_bounces = 0
    # Blackman-Harris, Cycles' default and Sunlit's filter, at width 0.01 px:
    # every sample within 0.01 px of the pixel's centre in both engines.
    # Not Cycles' BOX: Blender's sync gives the box filter a width of 1 px
    # whatever filter_width says (blender/sync.cpp), so the edges would be
    # antialiased in Cycles and not in Sunlit.
    cycles.pixel_filter_type = "BLACKMAN_HARRIS"
    cycles.filter_width = 0.01
    cycles.use_auto_tile = False
    cycles.time_limit = 0.0
    scene.render.threads_mode = "AUTO"
    _common_output(scene)


def unbiased_light_paths(scene):
    """Light Paths > Clamping and Caustics off in both engines (Sunlit
    renders with the Cycles settings, session.light_path_params): no clamp,
    no Filter Glossy, caustics on, so that the two estimates agree in
    expectation whichever engine renders first."""
    cycles = getattr(scene, "cycles", None)
    if cycles is None:
        return
    cycles.sample_clamp_direct = 0.0
    cycles.sample_clamp_indirect = 0.0
    cycles.caustics_reflective = True
    cycles.caustics_refractive = True
    cycles.blur_glossy = 0.0


def set_sunlit(scene, samples, seed=0, max_bounces=MAX_BOUNCES, mode="OFF", extract=True,
               sampler=None):
    """Sunlit with the same limits: filter width 0.01 px, all cores, no
    noise threshold or time limit, the unbiased Light Paths
    (unbiased_light_paths); the world's sun extracted, corrected by `mode`.
    sampler: 'INDEPENDENT' or 'SOBOL' (None: the property's default)."""
    scene.render.engine = "SUNLIT"
    settings = scene.sunlit
    settings.samples = samples
    settings.seed = seed
    settings.max_bounces = max_bounces
    settings.threads = 0
    settings.filter_width = 0.01
    settings.noise_threshold = 0.0
    settings.time_limit_s = 0.0
    if sampler is not None:
        settings.sampler = sampler
    unbiased_light_paths(scene)
    scene.world.sunlit.extract = extract
    scene.world.sunlit.mode = mode
    _common_output(scene)


def _common_output(scene):
    scene.render.film_transparent = False
    scene.render.use_border = False
    scene.render.image_settings.file_format = "OPEN_EXR"
    scene.render.image_settings.color_depth = "32"
    scene.render.image_settings.exr_codec = "ZIP"


def render(scene, path):
    """bpy.ops.render.render to `path` (EXR, linear); returns (H x W x 3
    float64 pixels, top row first, wall seconds of the render call)."""
    scene.render.filepath = path
    start = time.perf_counter()
    bpy.ops.render.render(write_still=True)
    seconds = time.perf_counter() - start
    image = native.Image.load(path)
    rgb = image.to_array()[..., :3].astype(np.float64)
    image.close()
    return rgb, seconds


def luminance(rgb):
    return rgb @ LUMA


def enable_sunlit():
    """Register the add-on from the source tree (as the tests do)."""
    import sunlit

    if not hasattr(bpy.types.Scene, "sunlit") or "SUNLIT" not in _engine_ids():
        sunlit.register()


def _engine_ids():
    return {engine.bl_idname for engine in bpy.types.RenderEngine.__subclasses__()}


def script_arguments():
    """The script's own arguments: after `--` under the blender executable,
    all of them under the bpy module."""
    if "--" in sys.argv:
        return sys.argv[sys.argv.index("--") + 1:]
    return [] if bpy.app.binary_path else sys.argv[1:]


def main():
    parser = argparse.ArgumentParser(description="build (and save) the car scene")
    parser.add_argument("--save", required=True, help="the .blend to write")
    parser.add_argument("--materials", choices=("lambert", "pictures"), default="pictures")
    parser.add_argument("--hdri", help="panorama (default: the CIE clear sky)")
    parser.add_argument("--strength", type=float)
    parser.add_argument("--rotation", type=float, default=0.0, help="Mapping Z, degrees")
    parser.add_argument("--width", type=int, default=640)
    parser.add_argument("--height", type=int, default=480)
    parser.add_argument("--samples", type=int, default=64)
    parser.add_argument("--engine", choices=("SUNLIT", "CYCLES"), default="SUNLIT")
    parser.add_argument("--mode", default="COMPENSATE", help="world.sunlit.mode")
    args = parser.parse_args(script_arguments())
    enable_sunlit()
    scene = build(args.materials, args.hdri, args.strength, args.rotation,
                  width=args.width, height=args.height)
    if args.engine == "CYCLES":
        set_cycles(scene, args.samples)
    else:
        set_sunlit(scene, args.samples, mode=args.mode)
    scene.render.image_settings.file_format = "PNG"
    bpy.ops.wm.save_as_mainfile(filepath=os.path.abspath(args.save))
    print("saved %s" % args.save)


if __name__ == "__main__":
    main()
