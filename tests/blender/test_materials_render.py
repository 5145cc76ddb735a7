"""Run inside Blender: blender -b --factory-startup --python-exit-code 1 -P this
(Blender 3.4), or python this (the bpy 5.x module).

Materials through the whole engine: a smooth sphere under a uniform white
world (radiance L = 1), rendered by bpy.ops.render.render with Sunlit. A
convex object under a uniform sky sees only the sky, so each pixel is
L x the material's directional albedo at that pixel's view angle (the
white furnace):

- a white Diffuse sphere must be exactly L (Lambert rho = 1);
- a white Principled sphere (roughness 1, metallic 0) must be L times the
  directional albedo of the material the cache built, integrated here by
  Monte Carlo through native.Material.sample at each pixel's view angle
  (the mapping is a coat of F0 = 0.04 over white Lambert, energy-conserving
  by the coupled model: docs/addon.md, "Materials");
- the same scene in Cycles: the Principled sphere's mean against Sunlit's,
  within the statistics plus the documented model difference; Glossy,
  metal, glass, Transparent, Emission and a red Principled per channel;
- a CAR_PAINT sphere: the baked table's own albedo at each view angle;
- a missing BRDF file fails the render naming the material and the file,
  and the next render works.

Tolerances: 4 standard errors of the mean over the sphere's pixels (their
spread over the samples; pixels are independent) combined with the Monte
Carlo error of the albedo.
"""

import math
import os
import sys
import tempfile

import bpy
import numpy as np

ROOT = os.environ.get("SUNLIT_ROOT", os.path.join(os.path.dirname(__file__), "..", ".."))
sys.path.insert(0, os.path.join(ROOT, "addon"))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_probe  # noqa: E402
import sunlit  # noqa: E402
from sunlit import native  # noqa: E402
from sunlit.materials import export  # noqa: E402

CHECKS = blender_probe.Checks("materials render")
SIZE, FOV_DEG, DISTANCE, RADIUS = 48, 40.0, 4.0, 1.0
SAMPLES = 64
LUMA = np.array([0.2126, 0.7152, 0.0722])


check = CHECKS.check


def new_material(name):
    material = bpy.data.materials.new(name)
    if material.node_tree is None:  # 3.x: no tree until use_nodes (5.0 always has one)
        material.use_nodes = True
    return material


def set_up():
    scene = bpy.context.scene
    for obj in list(scene.objects):
        bpy.data.objects.remove(obj, do_unlink=True)
    bpy.ops.mesh.primitive_uv_sphere_add(segments=96, ring_count=48, radius=RADIUS)
    sphere = bpy.context.active_object
    for polygon in sphere.data.polygons:
        polygon.use_smooth = True
    data = bpy.data.cameras.new("camera")
    data.angle = math.radians(FOV_DEG)
    data.sensor_fit = "HORIZONTAL"
    camera = bpy.data.objects.new("camera", data)
    scene.collection.objects.link(camera)
    camera.location = (0.0, -DISTANCE, 0.0)
    camera.rotation_euler = (math.pi / 2, 0.0, 0.0)  # looks along +Y
    scene.camera = camera
    world = bpy.data.worlds.new("uniform")
    if world.node_tree is None:  # 3.x: no tree until use_nodes (5.0 always has one)
        world.use_nodes = True
    background = world.node_tree.nodes["Background"]
    background.inputs["Color"].default_value = (1.0, 1.0, 1.0, 1.0)
    background.inputs["Strength"].default_value = 1.0
    scene.world = world
    scene.render.resolution_x = scene.render.resolution_y = SIZE
    scene.render.resolution_percentage = 100
    scene.render.film_transparent = False
    scene.render.image_settings.file_format = "OPEN_EXR"
    scene.render.image_settings.color_depth = "32"
    scene.view_settings.view_transform = "Standard"
    return sphere


def geometry():
    """Per pixel: whether its centre ray hits the sphere well inside its
    outline (2 pixels from it, clear of the pixel filter), and cos of the
    view angle there."""
    focal = (SIZE / 2) / math.tan(math.radians(FOV_DEG) / 2)
    c = np.arange(SIZE) + 0.5 - SIZE / 2
    x, z = np.meshgrid(c / focal, -c / focal)  # image rows top first
    d = np.stack([x, np.ones_like(x), z], axis=-1)
    d /= np.linalg.norm(d, axis=-1, keepdims=True)
    # Ray from (0, -D, 0) along d against the sphere at the origin.
    o = np.array([0.0, -DISTANCE, 0.0])
    b = d @ o
    disc = b * b - (o @ o - RADIUS ** 2)
    t = -b - np.sqrt(np.maximum(disc, 0.0))
    normal = o + t[..., None] * d
    cos_view = np.clip(-(normal * d).sum(axis=-1), 0.0, 1.0)
    # Impact parameter in pixels from the outline: keep > 2 px inside.
    offset = np.sqrt(np.maximum(o @ o - b * b, 0.0))  # distance of the ray from the centre
    px_per_unit = focal / math.sqrt(DISTANCE ** 2 - RADIUS ** 2)
    inside = (disc > 0) & ((RADIUS - offset) * px_per_unit > 2.0)
    return inside, cos_view


def render(folder, name, engine):
    scene = bpy.context.scene
    scene.render.engine = engine
    if engine == "SUNLIT":
        scene.sunlit.samples = SAMPLES
        scene.sunlit.max_bounces = 4
        scene.sunlit.filter_width = 1.0
    else:
        scene.cycles.device = "CPU"
        scene.cycles.samples = SAMPLES * 4
        scene.cycles.use_denoising = False
        scene.cycles.max_bounces = 4
        scene.cycles.sample_clamp_direct = scene.cycles.sample_clamp_indirect = 0.0
        scene.cycles.filter_width = 1.0
        if hasattr(scene.cycles, "use_adaptive_sampling"):
            scene.cycles.use_adaptive_sampling = False
    scene.render.filepath = os.path.join(folder, name + ".exr")
    bpy.ops.render.render(write_still=True)
    return native.Image.load(scene.render.filepath).to_array()


def albedo_curve(material, cos_values, n=6000, seed=3):
    """Directional albedo (luminance) of a native material at each cos of
    the view angle, by Monte Carlo over its sampler; and its standard
    error."""
    rng = np.random.default_rng(seed)
    means, errors = [], []
    for cos_o in cos_values:
        sin_o = math.sqrt(max(0.0, 1.0 - cos_o * cos_o))
        wo = (sin_o, 0.0, cos_o)
        values = np.zeros(n)
        for i, u in enumerate(rng.random((n, 3))):
            s = material.sample(wo, *u)
            if s["flags"]:
                values[i] = s["weight"] @ LUMA
        means.append(values.mean())
        errors.append(values.std() / math.sqrt(n))
    return np.array(means), np.array(errors)


def sphere_mean(pixels, inside):
    values = pixels[..., :3][inside] @ LUMA
    return values.mean(), values.std() / math.sqrt(values.size), values.size


def node_material(name, idname, values, distribution=None):
    material = new_material(name)
    nodes = material.node_tree.nodes
    for node in list(nodes):
        if node.bl_idname != "ShaderNodeOutputMaterial":
            nodes.remove(node)
    node = nodes.new(idname)
    for socket, value in values.items():
        node.inputs[socket].default_value = value
    if distribution:
        node.distribution = distribution
    output = [n for n in nodes if n.bl_idname == "ShaderNodeOutputMaterial"][0]
    material.node_tree.links.new(node.outputs[0], output.inputs["Surface"])
    return material


def channel_means(pixels, inside):
    values = pixels[..., :3][inside]
    return values.mean(axis=0), values.std(axis=0) / math.sqrt(len(values))


def case_against_cycles(folder, sphere, inside):
    """Mapped nodes against Cycles on the sphere, per RGB channel. GGX is
    chosen explicitly where Cycles 4.0+ defaults to Multiscatter GGX, so
    the lobes are the same model; what remains is documented
    (docs/addon.md, "Materials"): Schlick's Fresnel for the metal against
    Cycles 4.0+'s F82 (2 %), and for the dielectric Principled at r = 0.5
    Cycles 3.x's own model (its specular lobe over an undimmed diffuse:
    Sunlit measured 4-5 % below it; bound 7 %) or, in 4.0+, the rounding of
    the two layerings (measured within 0.3 %; bound 1.5 %)."""
    from sunlit import compat
    p = compat.principled_socket_names()
    modern = bpy.app.version >= (4, 0, 0)
    cases = [
        ("Glossy white r 0.3 (GGX)", "ShaderNodeBsdfGlossy",
         {"Color": (1.0, 1.0, 1.0, 1.0), "Roughness": 0.3}, "GGX", 0.0),
        ("Principled gold metallic r 0.2 (GGX)", "ShaderNodeBsdfPrincipled",
         {p["base_color"]: (1.0, 0.77, 0.34, 1.0), p["roughness"]: 0.2, p["metallic"]: 1.0},
         "GGX", 0.02),
        ("Glass clear r 0, IOR 1.5", "ShaderNodeBsdfGlass",
         {"Color": (1.0, 1.0, 1.0, 1.0), "Roughness": 0.0, "IOR": 1.5}, None, 0.0),
        ("Transparent (0.9, 0.7, 0.5)", "ShaderNodeBsdfTransparent",
         {"Color": (0.9, 0.7, 0.5, 1.0)}, None, 0.0),
        ("Emission (1, 0.5, 0.25) x 2", "ShaderNodeEmission",
         {"Color": (1.0, 0.5, 0.25, 1.0), "Strength": 2.0}, None, 0.0),
        ("Principled red dielectric r 0.5", "ShaderNodeBsdfPrincipled",
         {p["base_color"]: (0.8, 0.2, 0.1, 1.0), p["roughness"]: 0.5, p["ior"]: 1.5},
         None, 0.015 if modern else 0.07),
    ]
    scene = bpy.context.scene
    scene.sunlit.max_bounces = 16  # glass: light crosses the sphere
    scene.cycles.max_bounces = scene.cycles.transmission_bounces = 16
    scene.cycles.glossy_bounces = 16
    for name, idname, values, distribution, gap in cases:
        material = node_material(name, idname, values, distribution)
        sphere.data.materials.clear()
        sphere.data.materials.append(material)
        s, s_error = channel_means(render(folder, "s", "SUNLIT"), inside)
        c, c_error = channel_means(render(folder, "c", "CYCLES"), inside)
        allowed = 4 * np.hypot(s_error, c_error) + gap * c + 1e-4
        check("%s: Sunlit = Cycles per channel (4 s.e.%s)"
              % (name, " + %.0f %%" % (100 * gap) if gap else ""),
              np.all(np.abs(s - c) < allowed),
              "Sunlit %s, Cycles %s, ratio %s" % (np.round(s, 4), np.round(c, 4),
                                                  np.round(s / c, 3)))
    scene.sunlit.max_bounces = scene.cycles.max_bounces = 4


def main():
    sunlit.register()
    try:
        sphere = set_up()
        inside, cos_view = geometry()
        with tempfile.TemporaryDirectory() as folder:
            # White Lambert: exactly L.
            white = new_material("white diffuse")
            nodes = white.node_tree.nodes
            for node in list(nodes):
                if node.bl_idname != "ShaderNodeOutputMaterial":
                    nodes.remove(node)
            diffuse = nodes.new("ShaderNodeBsdfDiffuse")
            diffuse.inputs["Color"].default_value = (1.0, 1.0, 1.0, 1.0)
            output = [n for n in nodes if n.bl_idname == "ShaderNodeOutputMaterial"][0]
            white.node_tree.links.new(diffuse.outputs[0], output.inputs["Surface"])
            sphere.data.materials.clear()
            sphere.data.materials.append(white)
            pixels = render(folder, "diffuse", "SUNLIT")
            mean, error, count = sphere_mean(pixels, inside)
            check("white Diffuse sphere under L = 1 is L (furnace)",
                  abs(mean - 1.0) < 4 * error + 1e-4,
                  "mean %.5f +- %.5f over %d pixels" % (mean, error, count))
            background = pixels[..., :3][~inside & (cos_view == 0)] @ LUMA
            check("the background is the world's L = 1",
                  abs(background.mean() - 1.0) < 1e-3, "%.5f" % background.mean())

            # White Principled, roughness 1.
            principled = new_material("white principled")
            node = principled.node_tree.nodes["Principled BSDF"]
            node.inputs["Base Color"].default_value = (1.0, 1.0, 1.0, 1.0)
            node.inputs["Roughness"].default_value = 1.0
            node.inputs["Metallic"].default_value = 0.0
            node.inputs["IOR"].default_value = 1.5
            sphere.data.materials.clear()
            sphere.data.materials.append(principled)
            pixels = render(folder, "principled", "SUNLIT")
            mean, error, count = sphere_mean(pixels, inside)
            built = export.MaterialCache().native_material(principled)
            nodes_cos = np.linspace(0.05, 1.0, 12)
            curve, curve_error = albedo_curve(built, nodes_cos)
            expected = np.interp(cos_view[inside], nodes_cos, curve).mean()
            tolerance = 4 * math.hypot(error, curve_error.max())
            check("white Principled (r 1) sphere = L x the built material's albedo",
                  abs(mean - expected) < tolerance,
                  "Sunlit %.5f +- %.5f, albedo %.5f +- %.5f" % (mean, error, expected,
                                                                curve_error.max()))
            print("white Principled r=1: Sunlit mean %.4f (furnace-white would be 1)" % mean)

            # The same in Cycles.
            cycles = render(folder, "principled-cycles", "CYCLES")
            c_mean, c_error, _ = sphere_mean(cycles, inside)
            # Documented model difference (docs/addon.md, "Materials"): both
            # the library's coat over Lambert (the coupled model) and Cycles
            # 4.0+'s Principled are energy-conserving (measured 0.999 : 1,
            # so 1 % bounds it); Cycles 3.x adds its specular lobe on top of
            # an undimmed Disney diffuse (measured 1.053 : 0.999, so 7 %).
            gap = 0.01 if bpy.app.version >= (4, 0, 0) else 0.07
            check("white Principled: Sunlit's mean against Cycles' (statistics + %.0f %% "
                  "model difference)" % (100 * gap),
                  abs(mean - c_mean) < 4 * math.hypot(error, c_error) + gap * c_mean,
                  "Sunlit %.4f +- %.4f, Cycles %.4f +- %.4f, ratio %.4f"
                  % (mean, error, c_mean, c_error, mean / c_mean))
            print("white Principled r=1 in Blender %s: Sunlit %.4f, Cycles %.4f, ratio %.4f"
                  % (bpy.app.version_string, mean, c_mean, mean / c_mean))
            case_against_cycles(folder, sphere, inside)

            # CAR_PAINT through the engine: each pixel is the table's albedo
            # at its view angle (reciprocity: the baked paint's error is
            # ~1e-5), the table's own quadrature (Brdf.albedo).
            paint = new_material("paint")
            paint.sunlit.kind = "CAR_PAINT"
            paint.sunlit.albedo = (0.5, 0.03, 0.05)
            paint.sunlit.pearlescent = True
            paint.sunlit.resolution = 24
            sphere.data.materials.clear()
            sphere.data.materials.append(paint)
            s, s_error = channel_means(render(folder, "paint", "SUNLIT"), inside)
            table = export._car_paint_table(paint, paint.sunlit)
            angles = np.linspace(0.0, 89.0, 90)
            curve = np.array([table.albedo(a) for a in angles])
            view = np.degrees(np.arccos(cos_view[inside]))
            expected = np.stack([np.interp(view, angles, curve[:, c]) for c in range(3)],
                                axis=1).mean(axis=0)
            check("CAR_PAINT sphere = L x the table's albedo at each view angle (4 s.e. + 1 %)",
                  np.all(np.abs(s - expected) < 4 * s_error + 0.01 * expected + 1e-4),
                  "Sunlit %s, table albedo %s, ratio %s, reciprocity error %.1g"
                  % (np.round(s, 4), np.round(expected, 4), np.round(s / expected, 3),
                     table.reciprocity_error()))

            # A missing BRDF file: the render fails with a message naming the
            # material and the file, and Blender keeps running.
            lost = new_material("lost table")
            lost.sunlit.kind = "TABULAR"
            lost.sunlit.brdf_path = os.path.join(folder, "missing.ddr")
            sphere.data.materials.clear()
            sphere.data.materials.append(lost)
            scene = bpy.context.scene
            scene.render.engine = "SUNLIT"
            scene.render.filepath = os.path.join(folder, "lost.exr")
            message = ""
            try:
                bpy.ops.render.render(write_still=True)
            except RuntimeError as error:
                message = str(error)
            check("a missing BRDF file: the render reports the material and the file",
                  "lost table" in message and "missing.ddr" in message, message.strip())
            sphere.data.materials.clear()
            sphere.data.materials.append(white)
            pixels = render(folder, "after", "SUNLIT")
            mean, error, _ = sphere_mean(pixels, inside)
            check("... and the next render works", abs(mean - 1.0) < 4 * error + 1e-4,
                  "mean %.5f" % mean)
    finally:
        sunlit.unregister()


blender_probe.run(lambda checks: main(), "materials render", CHECKS)
