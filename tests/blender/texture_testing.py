"""What the textured-scene tests (test_textured_*.py) share: images the
test writes itself (numpy -> an image data-block -> a file, loaded back
the way a user's file is), a small synthetic sky, scenes of flat cells
seen from straight above, renders of a scene by Cycles and by Sunlit in
the same Blender, and the comparison on 8 x 8-pixel block means.

The comparison (the issue's criterion), per region of the frame:
- the mean: |sum(Sunlit) / sum(Cycles) - 1| <= 1 % (all three channels);
- the blocks: each 8 x 8 block's relative error is its L1 colour
  difference over its Cycles colour, sum_c |S - C| / sum_c C; the 90th
  percentile of those over the region's blocks <= 4 %. A block darker
  than 5 % of the region's mean (outside a CLIP texture, a tyre in
  shadow) is measured against that 5 % instead: relative to nothing,
  its last bit of noise would decide.
Each engine renders two halves of its samples with two seeds; their
difference measures each block's noise, which must stay far below the
tolerances (its p90 under 1 %, the mean's under 0.25 %), or a verdict
would be luck.

Not a test itself (tests/blender/run.py runs tests/blender/test_*.py only).
"""

import math
import os
import sys
import time

import bpy
import numpy as np
from mathutils import Vector

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.environ.get("SUNLIT_ROOT", os.path.join(HERE, "..", ".."))
for folder in (os.path.join(ROOT, "addon"), HERE, os.path.join(ROOT, "bench", "blender")):
    if folder not in sys.path:
        sys.path.insert(0, folder)

import blender_probe  # noqa: E402
import car_scene  # noqa: E402  (the agreement settings of both engines)
import engine_testing  # noqa: E402
from sunlit import compat  # noqa: E402

BLOCK = 8
MEAN_TOLERANCE = 0.01
BLOCK_P90_TOLERANCE = 0.04
# Noise far below the tolerances: a quarter of each.
MEAN_NOISE_LIMIT = MEAN_TOLERANCE / 4
BLOCK_NOISE_LIMIT = BLOCK_P90_TOLERANCE / 4
DARK_BLOCK_FLOOR = 0.05  # of the region's mean block
CELL_PX = 48  # a grid cell: 1 m seen by 48 x 48 pixels, 6 x 6 blocks
MAX_BOUNCES = 4


# ---- images written by the test ----


def write_image(folder, name, pixels, colorspace=None, float_exr=False):
    """Write `pixels` (H x W x 3 or 4 floats, top row first) to
    folder/name as an 8-bit PNG (values are the file's encoded bytes / 255:
    sRGB-encoded for colour, raw for data) or a 32-bit float OpenEXR, then
    load that file as a new image data-block, as a user's texture would
    be, with the colour space `colorspace` (None: the file's default for
    a PNG, linear Rec.709 for an EXR). Checks that the file holds the
    pixels given (straight alpha for an RGBA PNG)."""
    pixels = np.asarray(pixels, dtype=np.float32)
    height, width, channels = pixels.shape
    rgba = np.ones((height, width, 4), dtype=np.float32)
    rgba[..., :channels] = pixels
    path = os.path.join(folder, name + (".exr" if float_exr else ".png"))
    image = bpy.data.images.new(name + "-unsaved", width, height, alpha=channels == 4,
                                float_buffer=float_exr)
    if float_exr:
        # Saving a float image converts its pixels to the display's sRGB
        # unless its space is data: written as Non-Color, the file holds
        # the values given, which are linear Rec.709.
        image.colorspace_settings.name = "Non-Color"
        colorspace = colorspace or compat.linear_colorspace()
    image.pixels.foreach_set(np.ascontiguousarray(rgba[::-1]).ravel())  # bottom row first
    image.filepath_raw = path
    image.file_format = "OPEN_EXR" if float_exr else "PNG"
    image.save()
    bpy.data.images.remove(image)
    loaded = bpy.data.images.load(path, check_existing=False)
    loaded.name = name
    if colorspace is not None:
        loaded.colorspace_settings.name = colorspace
    # The file must hold what was asked (a byte image's pixels are its
    # encoded bytes / 255, a float image's its linear values), or every
    # comparison after would be of another texture.
    back = np.empty(width * height * 4, dtype=np.float32)
    loaded.pixels.foreach_get(back)
    back = back.reshape(height, width, 4)[::-1, :, :channels]
    error = float(np.abs(back - np.clip(pixels, 0, None if float_exr else 1)).max())
    if error > (1e-5 if float_exr else 0.5 / 255 + 1e-6):
        raise RuntimeError("%s: the saved file differs from its pixels by %.4g" % (path, error))
    return loaded


def srgb_encode(linear):
    linear = np.clip(np.asarray(linear, dtype=np.float64), 0.0, 1.0)
    return np.where(linear <= 0.0031308, 12.92 * linear,
                    1.055 * np.power(linear, 1.0 / 2.4) - 0.055)


def normal_map_pixels(height, strength):
    """A tangent-space normal map (OpenGL convention, Blender's: +X along
    u, +Y along v, the image's top row at v = 1) of a height field given
    top row first, its slopes scaled by `strength` (height units per
    texture width): n = normalize(-dh/du, -dh/dv, 1), stored (n + 1) / 2."""
    rows, cols = height.shape
    # v grows upwards, rows downwards: d/dv = -d/drow.
    dh_drow, dh_dcol = np.gradient(height)
    du = -strength * dh_dcol * cols
    dv = strength * dh_drow * rows
    normal = np.stack([du, dv, np.ones_like(du)], axis=-1)
    normal /= np.linalg.norm(normal, axis=-1, keepdims=True)
    return 0.5 * (normal + 1.0)


def texel_grid(rows, cols):
    """(u, v) of texel centres, top row first (v = 1 at the top)."""
    u = (np.arange(cols) + 0.5) / cols
    v = 1.0 - (np.arange(rows) + 0.5) / rows
    return np.meshgrid(u, v)


def sky_image(folder):
    """A small equirectangular float OpenEXR sky: a blue gradient from the
    horizon to the zenith, a broad warm glow low in one direction (so
    rough and sharp reflections differ), a darker ground. Smooth, so
    both engines' importance sampling see it alike and its noise is low.
    The sun is a separate Sun lamp."""
    width, height = 128, 64
    col, row = np.meshgrid(np.arange(width) + 0.5, np.arange(height) + 0.5)
    # Blender's equirectangular: u = -atan2(y, x) / 2 pi + 0.5, v = elevation.
    azimuth = (0.5 - col / width) * 2.0 * math.pi
    elevation = (0.5 - row / height) * math.pi
    direction = np.stack([np.cos(elevation) * np.cos(azimuth),
                          np.cos(elevation) * np.sin(azimuth), np.sin(elevation)], axis=-1)
    up = np.clip(np.sin(elevation), 0.0, 1.0)[..., None]
    sky = (1.0 - up) * np.array([0.55, 0.6, 0.65]) + up * np.array([0.25, 0.4, 0.75])
    glow_axis = np.array([math.cos(math.radians(25)) * math.cos(math.radians(60)),
                          math.cos(math.radians(25)) * math.sin(math.radians(60)),
                          math.sin(math.radians(25))])
    glow = np.exp((direction @ glow_axis - 1.0) / 0.08)[..., None]
    sky = sky + 1.5 * glow * np.array([1.0, 0.75, 0.5])
    ground = np.array([0.16, 0.14, 0.12])
    # The horizon blended over +-6 degrees (about two rows), not a step
    # from one row to the next, which the engines' lookups would round
    # differently.
    weight = np.clip(0.5 + elevation / math.radians(12.0), 0.0, 1.0)[..., None]
    rgb = weight * sky + (1.0 - weight) * ground
    return write_image(folder, "test-sky", rgb, float_exr=True)


# ---- scenes ----


def new_material(name):
    material = bpy.data.materials.new(name)
    if material.node_tree is None:  # 3.x: no tree until use_nodes (5.0 always has one)
        material.use_nodes = True
    nodes = material.node_tree.nodes
    for node in list(nodes):
        if node.bl_idname != "ShaderNodeOutputMaterial":
            nodes.remove(node)
    return material


def output_node(material):
    return [n for n in material.node_tree.nodes if n.bl_idname == "ShaderNodeOutputMaterial"][0]


def diffuse_surface(material, colour_socket=None, colour=(0.8, 0.8, 0.8), normal_socket=None):
    """A Diffuse BSDF (roughness 0: exactly Lambert in both engines, so
    only the texture differs) as the material's surface, its colour
    linked from `colour_socket`. Returns the node."""
    tree = material.node_tree
    diffuse = tree.nodes.new("ShaderNodeBsdfDiffuse")
    diffuse.inputs["Roughness"].default_value = 0.0
    diffuse.inputs["Color"].default_value = (*colour, 1.0)
    if colour_socket is not None:
        tree.links.new(colour_socket, diffuse.inputs["Color"])
    if normal_socket is not None:
        tree.links.new(normal_socket, diffuse.inputs["Normal"])
    tree.links.new(diffuse.outputs["BSDF"], output_node(material).inputs["Surface"])
    return diffuse


def sunny_ground(folder, sun_elevation_deg, sun_azimuth_deg):
    """reset_scene under the test sky with a Sun lamp (add_sun) and a grey
    ground (Diffuse BSDF 0.6, 4 m): the scene the pass and visibility
    tests start from."""
    scene = reset_scene(sky_image(folder))
    add_sun(scene, sun_elevation_deg, sun_azimuth_deg)
    grey = new_material("grey")
    diffuse_surface(grey, colour=(0.6, 0.6, 0.6))
    plane("ground", (0.0, 0.0, 0.0), grey, size=4.0)
    return scene


def white_metal_sphere(name, location, radius, roughness):
    """A smooth-shaded UV sphere of a white Glossy BSDF (GGX): every Fresnel
    model of a white F0 is 1, so both engines' lobes are the same
    single-scattering GGX. Returns the object."""
    metal = new_material(name)
    glossy = metal.node_tree.nodes.new("ShaderNodeBsdfGlossy")
    glossy.distribution = "GGX"
    glossy.inputs["Color"].default_value = (1.0, 1.0, 1.0, 1.0)
    glossy.inputs["Roughness"].default_value = roughness
    metal.node_tree.links.new(glossy.outputs["BSDF"], output_node(metal).inputs["Surface"])
    bpy.ops.mesh.primitive_uv_sphere_add(radius=radius, location=location, segments=48,
                                         ring_count=24)
    bpy.ops.object.shade_smooth()
    sphere = bpy.context.active_object
    sphere.name = name
    sphere.data.materials.append(metal)
    return sphere


def principled_surface(material, values=None):
    """A Principled BSDF as the surface, GGX, constant inputs from `values`
    {socket name: value}. Returns the node."""
    tree = material.node_tree
    node = tree.nodes.new("ShaderNodeBsdfPrincipled")
    node.distribution = "GGX"
    for socket, value in (values or {}).items():
        node.inputs[socket].default_value = value
    tree.links.new(node.outputs["BSDF"], output_node(material).inputs["Surface"])
    return node


def image_node(material, image, interpolation="Linear", extension="REPEAT", scale=1.0,
               offset=0.0, rotation_deg=0.0):
    """An Image Texture of `image` looked up at the UV map through a Mapping
    node (Point: UV x scale, rotated about the tile's corner, + offset), so
    UVs leave [0, 1] when scale > 1 or offset != 0."""
    tree = material.node_tree
    coordinates = tree.nodes.new("ShaderNodeTexCoord")
    mapping = tree.nodes.new("ShaderNodeMapping")
    mapping.vector_type = "POINT"
    mapping.inputs["Scale"].default_value = (scale, scale, 1.0)
    mapping.inputs["Location"].default_value = (offset, offset, 0.0)
    mapping.inputs["Rotation"].default_value = (0.0, 0.0, math.radians(rotation_deg))
    texture = tree.nodes.new("ShaderNodeTexImage")
    texture.image = image
    texture.interpolation = interpolation
    texture.extension = extension
    tree.links.new(coordinates.outputs["UV"], mapping.inputs["Vector"])
    tree.links.new(mapping.outputs["Vector"], texture.inputs["Vector"])
    return texture


def reset_scene(sky):
    """An empty scene (engine_testing.reset) lit by the synthetic sky `sky`
    (an image data-block): Sunlit takes the map as it is (no sun to
    extract: the sun is a lamp), Cycles samples it by an importance map at
    its resolution."""
    scene = engine_testing.reset()
    world = blender_probe.show_world(sky, name="test-sky", scene=scene)
    world.sunlit.extract = False
    world.sunlit.mode = "OFF"
    world.cycles.sampling_method = "MANUAL"
    world.cycles.sample_map_resolution = sky.size[0]
    scene.view_settings.view_transform = "Standard"
    return scene


def add_sun(scene, elevation_deg, azimuth_deg, strength=3.0, angle_deg=1.0):
    """A Sun lamp whose light comes from (elevation, azimuth: degrees from
    +X towards +Y) with irradiance `strength` on a surface facing it."""
    el, az = math.radians(elevation_deg), math.radians(azimuth_deg)
    towards_sun = Vector((math.cos(el) * math.cos(az), math.cos(el) * math.sin(az),
                          math.sin(el)))
    data = bpy.data.lights.new("sun", "SUN")
    data.energy = strength
    data.angle = math.radians(angle_deg)
    data.color = (1.0, 0.95, 0.9)
    lamp = bpy.data.objects.new("sun", data)
    lamp.rotation_mode = "QUATERNION"
    lamp.rotation_quaternion = (-towards_sun).to_track_quat("-Z", "Y")  # shines along -Z
    scene.collection.objects.link(lamp)
    return towards_sun


def top_camera(scene, width_m, height_m, px_per_m=CELL_PX):
    """An orthographic camera straight above the origin, image up = +Y,
    seeing width_m x height_m metres at px_per_m pixels per metre."""
    data = bpy.data.cameras.new("top")
    data.type = "ORTHO"
    data.ortho_scale = max(width_m, height_m)
    data.clip_start, data.clip_end = 0.1, 100.0
    camera = bpy.data.objects.new("top", data)
    camera.location = (0.0, 0.0, 20.0)
    scene.collection.objects.link(camera)
    scene.camera = camera
    scene.render.resolution_x = int(round(width_m * px_per_m))
    scene.render.resolution_y = int(round(height_m * px_per_m))
    scene.render.resolution_percentage = 100
    return camera


def plane(name, location, material, size=1.0, rotation_z_deg=0.0):
    """A square plane with Blender's own UVs ([0, 1], u along its X)."""
    bpy.ops.mesh.primitive_plane_add(size=size, location=location,
                                     rotation=(0.0, 0.0, math.radians(rotation_z_deg)))
    obj = bpy.context.active_object
    obj.name = name
    obj.data.materials.append(material)
    return obj


class Grid:
    """Cells of 1 m, `cols` x `rows`, filling the top camera's frame; cell
    (row, col) counts from the top left, its plane centred in it."""

    def __init__(self, scene, cols, rows):
        self.cols, self.rows = cols, rows
        top_camera(scene, cols, rows)

    def centre(self, row, col, z=0.0):
        return (col - (self.cols - 1) / 2.0, (self.rows - 1) / 2.0 - row, z)

    def region(self, row, col):
        """(top, bottom, left, right) pixels of the cell."""
        return (row * CELL_PX, (row + 1) * CELL_PX, col * CELL_PX, (col + 1) * CELL_PX)


def metres_to_pixels(scene, x0, x1, y0, y1):
    """(top, bottom, left, right) pixels of the rectangle [x0, x1] x [y0, y1]
    of the ground seen by the top camera, whole blocks only, inside it."""
    camera = scene.camera
    width, height = scene.render.resolution_x, scene.render.resolution_y
    per_m = max(width, height) / camera.data.ortho_scale
    left = int(math.ceil((x0 - camera.location.x) * per_m + width / 2))
    right = int(math.floor((x1 - camera.location.x) * per_m + width / 2))
    top = int(math.ceil(height / 2 - (y1 - camera.location.y) * per_m))
    bottom = int(math.floor(height / 2 - (y0 - camera.location.y) * per_m))
    return (top, bottom, left, right)


def perspective_camera(scene, location, target, lens_mm, width, height):
    data = bpy.data.cameras.new("view")
    data.lens = lens_mm
    camera = bpy.data.objects.new("view", data)
    camera.location = location
    camera.rotation_euler = (Vector(target) - Vector(location)).to_track_quat(
        "-Z", "Y").to_euler()
    scene.collection.objects.link(camera)
    scene.camera = camera
    scene.render.resolution_x, scene.render.resolution_y = width, height
    scene.render.resolution_percentage = 100
    return camera


# ---- renders ----


class Halves(list):
    """An engine's two seeded renders (seeds 0 and 1, in that order) and the
    wall seconds the two took."""
    seconds = 0.0


def seeded_halves(render_seed):
    """Halves of render_seed(0) and render_seed(1), timed together."""
    start = time.monotonic()
    halves = Halves(render_seed(seed) for seed in range(2))
    halves.seconds = time.monotonic() - start
    return halves


def transparent_film_halves(scene, folder, engine, tag, samples, setup=None):
    """seeded_halves of RGBA renders (H x W x 4 float64, top row first) by
    `engine` with the agreement settings and Film > Transparent (set after
    car_scene.set_*, which reset the film), `setup(scene)` called last."""
    def one(seed):
        engine_testing.compat.use_multilayer_exr(scene.render.image_settings, False)
        if engine == "CYCLES":
            car_scene.set_cycles(scene, samples // 2, seed=seed, max_bounces=MAX_BOUNCES)
        else:
            car_scene.set_sunlit(scene, samples // 2, seed=seed, max_bounces=MAX_BOUNCES,
                                 mode="OFF", extract=False)
        scene.render.film_transparent = True
        if setup is not None:
            setup(scene)
        path = engine_testing.render_to_exr(scene, folder, "%s-%s-%d"
                                            % (tag, engine.lower(), seed))
        return engine_testing.exr_rgba(path).astype(np.float64)
    return seeded_halves(one)


class Render:
    """An engine's image of the scene from two halves of its samples:
    `image` (H x W x 3, their average) and `variance` (per pixel and
    channel, of that average: (a1 - a2)^2 / 4)."""

    def __init__(self, first, second, seconds):
        self.image = 0.5 * (first + second)
        self.variance = 0.25 * (first - second) ** 2
        self.seconds = seconds


def render_both(scene, folder, tag, sunlit_samples, cycles_samples, setup=None):
    """(sunlit, cycles) Renders of the scene, each in two seeded halves,
    with the agreement settings (car_scene.set_cycles / set_sunlit: 0.01 px
    pixel filter, no clamping, no denoising or adaptive sampling, the same
    bounce limit), then setup(scene) when given (a case's own settings,
    which those would reset). The world's settings are the test's
    (reset_scene)."""
    world = scene.world
    extract, mode = world.sunlit.extract, world.sunlit.mode
    out = []
    for engine, samples in (("SUNLIT", sunlit_samples), ("CYCLES", cycles_samples)):
        halves, seconds = [], 0.0
        for seed in range(2):
            if engine == "CYCLES":
                car_scene.set_cycles(scene, samples // 2, seed=seed, max_bounces=MAX_BOUNCES)
            else:
                car_scene.set_sunlit(scene, samples // 2, seed=seed, max_bounces=MAX_BOUNCES,
                                     mode=mode, extract=extract)
            if setup is not None:
                setup(scene)
            rgb, spent = car_scene.render(scene, os.path.join(
                folder, "%s-%s-%d.exr" % (tag, engine.lower(), seed)))
            halves.append(rgb)
            seconds += spent
        out.append(Render(halves[0], halves[1], seconds))
    return out


# ---- the comparison ----


def _blocks(array, region):
    top, bottom, left, right = region
    rows, cols = (bottom - top) // BLOCK, (right - left) // BLOCK
    part = array[top:top + rows * BLOCK, left:left + cols * BLOCK]
    return part.reshape(rows, BLOCK, cols, BLOCK, -1)


def block_figures(test_image, test_variance, reference_image, reference_variance, region):
    """The comparison's figures of `test` against `reference` over `region`
    (top, bottom, left, right pixels): a dict with mean_error (signed),
    p90 (the blocks' relative error), blocks, and the noise of both
    (mean_noise: one standard error of mean_error; block_noise_p90: the p90
    of one standard error of each block's relative error)."""
    t = _blocks(test_image, region)
    r = _blocks(reference_image, region)
    n = BLOCK * BLOCK
    t_mean, r_mean = t.mean(axis=(1, 3)), r.mean(axis=(1, 3))  # rows x cols x 3
    r_sum = r_mean.sum(axis=-1)
    floor = max(DARK_BLOCK_FLOOR * float(r_sum.mean()), 1e-6)
    relative = np.abs(t_mean - r_mean).sum(axis=-1) / np.maximum(r_sum, floor)
    variance = (_blocks(test_variance, region).sum(axis=(1, 3))
                + _blocks(reference_variance, region).sum(axis=(1, 3))) / n ** 2
    # The noise relative to the brighter of the two blocks: where the test
    # is bright and the reference dark, the test's noise is its own.
    block_noise = np.sqrt(variance.sum(axis=-1)) / np.maximum(
        np.maximum(r_sum, t_mean.sum(axis=-1)), floor)
    total_t, total_r = float(t_mean.sum()), float(r_mean.sum())
    mean_noise = math.sqrt(float(variance.sum())) / total_r
    return {"mean_error": total_t / total_r - 1.0,
            "p90": float(np.percentile(relative, 90)),
            "worst": float(relative.max()),
            "blocks": int(relative.size),
            "mean_noise": mean_noise,
            "block_noise_p90": float(np.percentile(block_noise, 90))}


def compare(sunlit, cycles, region):
    return block_figures(sunlit.image, sunlit.variance, cycles.image, cycles.variance, region)


def flat_figures(cycles, region):
    """The figures an image that is Cycles' region mean everywhere (what a
    texture replaced by its average colour gives, to first order) would
    get: the region's structure, which the comparison must be able to see."""
    flat = np.empty_like(cycles.image)
    top, bottom, left, right = region
    flat[top:bottom, left:right] = cycles.image[top:bottom, left:right].reshape(
        -1, 3).mean(axis=0)
    zero = np.zeros_like(cycles.variance)
    return block_figures(flat, zero, cycles.image, cycles.variance, region)


def passes(figures):
    return (abs(figures["mean_error"]) <= MEAN_TOLERANCE
            and figures["p90"] <= BLOCK_P90_TOLERANCE)


def describe(figures):
    return ("mean %+.2f%%, block p90 %.2f%% (worst %.1f%%, %d blocks); noise: mean %.2f%%, "
            "block p90 %.2f%%" % (100 * figures["mean_error"], 100 * figures["p90"],
                                  100 * figures["worst"], figures["blocks"],
                                  100 * figures["mean_noise"],
                                  100 * figures["block_noise_p90"]))


def check_setting_seen(check, what, control, sunlit, cycles, region, subject):
    """The control of a setting's comparison: Sunlit's render of the scene
    without it (`control`) fails the comparison with Cycles' render with
    it, or (a small region) differs in its worst block three times as much
    as the two engines' renders with it do; `subject` names the control."""
    changed = compare(control, cycles, region)
    engines = compare(sunlit, cycles, region)
    check("%s: %s differs (fails the comparison, or its worst block 3x the engines')"
          % (what, subject),
          not passes(changed) or changed["worst"] > 3 * engines["worst"],
          "%s; the engines' worst block %.1f%%" % (describe(changed), 100 * engines["worst"]))


def check_regions(check, case, sunlit, cycles, regions):
    """For each named region: Sunlit against Cycles within the criterion,
    and the noise far below it. Prints each region's figures, with its
    structure (the flat image's p90), on one line."""
    noisy = []
    for name, region in regions:
        figures = compare(sunlit, cycles, region)
        structure = flat_figures(cycles, region)["p90"]
        print("%s / %s: %s; structure p90 %.1f%%"
              % (case, name, describe(figures), 100 * structure))
        check("%s / %s: Sunlit = Cycles (mean <= 1%%, block p90 <= 4%%)" % (case, name),
              passes(figures), describe(figures))
        if (figures["mean_noise"] > MEAN_NOISE_LIMIT
                or figures["block_noise_p90"] > BLOCK_NOISE_LIMIT):
            noisy.append("%s (mean %.2f%%, p90 %.2f%%)" % (
                name, 100 * figures["mean_noise"], 100 * figures["block_noise_p90"]))
    check("%s: noise far below the tolerances (mean < %.2f%%, block p90 < %.0f%%)"
          % (case, 100 * MEAN_NOISE_LIMIT, 100 * BLOCK_NOISE_LIMIT), not noisy,
          "; ".join(noisy))
    print("%s: renders: Sunlit %.1f s, Cycles %.1f s" % (case, sunlit.seconds, cycles.seconds))


class Timer:
    def __init__(self, case):
        self.case = case

    def __enter__(self):
        self.start = time.monotonic()
        return self

    def __exit__(self, *exc):
        print("%s: %.1f s" % (self.case, time.monotonic() - self.start), flush=True)
        return False

