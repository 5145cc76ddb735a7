"""Run inside Blender: blender -b --factory-startup --python-exit-code 1 -P this
(or, under the bpy module, PYTHON this).

Textured scenes render in Sunlit as in Cycles, in the same Blender, same
camera, same lamps: images the test writes itself (8-bit sRGB and
Non-Color PNG, an RGBA PNG with alpha, float OpenEXR), evaluated per hit.
Each case is one scene whose objects are compared region by region
(texture_testing: image mean within 1 %, p90 of the 8 x 8 blocks'
relative error within 4 %, noise a quarter of that):

1. images: a colour-coded 4 x 4-texel image, magnified (6 px a texel) so
   the interpolation shows, on planes whose UVs run over [-0.5, 1.5]
   (a Mapping node), under Closest, Linear and Cubic x REPEAT, EXTEND,
   CLIP and MIRROR (3.5+), and a float EXR, a Non-Color PNG, a rotated
   mapping. The control: Cycles' own cells of neighbouring settings are
   told apart by the same comparison, so a wrong interpolation or
   extension cannot pass;
2. normal maps: a tangent-space map of bumps (a height field turned into
   normals) under a low sun, on a plane, the plane turned 90 degrees (its
   tangents turn), at half strength with the UVs scaled, and on a metal
   sphere (curved tangents). Cycles dims the light a diffuse surface gets
   through a bent normal by a shadowing term, Chiang et al. 2019 ("Taming
   the Shadow Terminator") in 3.4, Estevez et al. 2019 ("A
   Microfacet-Based Shadowing Function to Solve the Bump Terminator
   Problem") in 5.0: 0.72 and 0.96 of the plain cosine for a normal
   tilted 20 degrees towards a sun 18 degrees high (measured), so the two
   versions' images differ and each lane compares against its own;
3. alpha: an RGBA grille driving a Principled BSDF's Alpha, casting its
   shadow onto a ground plane under a sun; the decal and the shadow
   compared apart;
4. the car: primitives textured with all of the above (an image base
   colour, an ORM image through Separate Color, a normal map on the body;
   a tread normal map on the tyres; an alpha cabin), exported with
   Blender's glTF exporter to a .glb and imported back by its importer,
   as a user does, then rendered.

Under a synthetic float EXR sky (texture_testing.sky_image) and a Sun
lamp. Each case prints its time and its renders'; the whole script takes
20-30 s on 2 cores (up to a minute on a busy machine).
"""

import math
import os
import sys
import tempfile

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import texture_testing as tt  # noqa: E402  (puts the add-on and helpers on sys.path)
import blender_probe  # noqa: E402

# Samples per case, each engine's split in two seeded halves. Each case
# takes what its noise needs to stay far below the tolerances, a check the
# comparison makes itself (texture_testing.check_regions): the noise of the
# flat image grid and the alpha grille is a tenth of the limit at 256, so
# they take 64 (twice their noise at 256); the normal maps' metal sphere
# and the car's middle come within a factor of two of it and keep 256.
SAMPLES_FLAT = 64
SAMPLES_SHADED = 256
HAS_MIRROR = "MIRROR" in bpy.types.ShaderNodeTexImage.bl_rna.properties[
    "extension"].enum_items.keys()  # Blender 3.5+


# ---- 1. images: interpolation and extension ----


def checker_pixels(seed=7):
    """4 x 4 texels, each its own colour: a red ramp along u, a green ramp
    along v and a blue checker, jittered, in [0.05, 0.95] (sRGB-encoded
    values when written to an sRGB PNG)."""
    u, v = tt.texel_grid(4, 4)
    rng = np.random.default_rng(seed)
    checker = ((np.floor(u * 4) + np.floor(v * 4)) % 2)
    rgb = np.stack([0.1 + 0.8 * u, 0.1 + 0.8 * v, 0.15 + 0.7 * checker], axis=-1)
    rgb += rng.uniform(-0.08, 0.08, rgb.shape)
    return np.clip(rgb, 0.05, 0.95)


def case_images(check, folder, sky):
    scene = tt.reset_scene(sky)
    tt.add_sun(scene, 40.0, 200.0)
    grid = tt.Grid(scene, 4, 4)
    pixels = checker_pixels()
    srgb = tt.write_image(folder, "checker-srgb", pixels, "sRGB")
    data = tt.write_image(folder, "checker-data", pixels, "Non-Color")
    # The float image: the sRGB file's linear values (the same colours).
    linear = tt.write_image(folder, "checker-float",
                            np.where(pixels <= 0.04045, pixels / 12.92,
                                     ((pixels + 0.055) / 1.055) ** 2.4), float_exr=True)
    extensions = ["REPEAT", "EXTEND", "CLIP"] + (["MIRROR"] if HAS_MIRROR else [])
    cells = []
    for row, interpolation in enumerate(("Closest", "Linear", "Cubic")):
        for col, extension in enumerate(extensions):
            cells.append(("%s %s" % (interpolation, extension), row, col,
                          dict(image=srgb, interpolation=interpolation, extension=extension,
                               scale=2.0, offset=-0.5)))
    cells += [
        ("float EXR Linear REPEAT", 3, 0, dict(image=linear, interpolation="Linear",
                                               extension="REPEAT", scale=2.0, offset=-0.5)),
        ("float EXR Closest EXTEND", 3, 1, dict(image=linear, interpolation="Closest",
                                                extension="EXTEND", scale=2.0, offset=-0.5)),
        ("Non-Color PNG as colour", 3, 2, dict(image=data, interpolation="Linear",
                                               extension="REPEAT", scale=2.0, offset=-0.5)),
        ("rotated 30 deg, scale 1.5", 3, 3, dict(image=srgb, interpolation="Linear",
                                                 extension="REPEAT", scale=1.5, offset=-0.2,
                                                 rotation_deg=30.0)),
    ]
    for name, row, col, settings in cells:
        material = tt.new_material(name)
        texture = tt.image_node(material, **settings)
        tt.diffuse_surface(material, texture.outputs["Color"])
        tt.plane(name, grid.centre(row, col), material)
    sunlit, cycles = tt.render_both(scene, folder, "images", SAMPLES_FLAT, SAMPLES_FLAT)
    regions = [(name, grid.region(row, col)) for name, row, col, _ in cells]
    tt.check_regions(check, "images", sunlit, cycles, regions)
    if not HAS_MIRROR:
        print("images: MIRROR extension not in Blender %s (3.5+); not compared"
              % bpy.app.version_string)

    # The control: Cycles' cells of neighbouring settings, which have the
    # same geometry pixel for pixel, must fail the same comparison against
    # each other, or a wrong setting would pass unseen.
    by_name = {name: grid.region(row, col) for name, row, col, _ in cells}
    for first, second in (("Closest REPEAT", "Linear REPEAT"), ("Linear REPEAT", "Cubic REPEAT"),
                          ("Linear REPEAT", "Linear EXTEND"), ("Linear EXTEND", "Linear CLIP"),
                          ("Linear REPEAT", "Non-Color PNG as colour")):
        a, b = by_name[first], by_name[second]
        shifted = np.zeros_like(cycles.image)
        shifted[b[0]:b[1], b[2]:b[3]] = cycles.image[a[0]:a[1], a[2]:a[3]]
        figures = tt.block_figures(shifted, cycles.variance, cycles.image, cycles.variance, b)
        check("control: Cycles' %s is told from its %s" % (first, second),
              not tt.passes(figures), tt.describe(figures))


# ---- 2. normal maps ----


def bump_heights(size=64, bumps=3):
    """A field of round bumps, `bumps` x `bumps` over the tile, top row
    first, heights in [0, 1]."""
    u, v = tt.texel_grid(size, size)
    return (0.5 - 0.5 * np.cos(2 * math.pi * bumps * u)) * (
        0.5 - 0.5 * np.cos(2 * math.pi * bumps * v))


def normal_mapped(name, image, strength=1.0, scale=1.0, base=None):
    """A material whose normal comes from `image` through a Normal Map node
    (tangent space, the active UV map): a Diffuse BSDF, or a Principled
    BSDF of the constant inputs `base`."""
    material = tt.new_material(name)
    tree = material.node_tree
    texture = tt.image_node(material, image, scale=scale)
    normal_map = tree.nodes.new("ShaderNodeNormalMap")
    normal_map.space = "TANGENT"
    normal_map.inputs["Strength"].default_value = strength
    tree.links.new(texture.outputs["Color"], normal_map.inputs["Color"])
    if base is None:
        tt.diffuse_surface(material, colour=(0.7, 0.7, 0.7),
                           normal_socket=normal_map.outputs["Normal"])
    else:
        node = tt.principled_surface(material, base)
        tree.links.new(normal_map.outputs["Normal"], node.inputs["Normal"])
    return material


def case_normal_maps(check, folder, sky):
    scene = tt.reset_scene(sky)
    tt.add_sun(scene, 18.0, 30.0, strength=4.0)  # low: the bumps' slopes show
    grid = tt.Grid(scene, 2, 2)
    # Slopes up to 30 degrees: past 45, seen from above, a normal would
    # mirror the view below the surface, where Cycles 3.x bends it back
    # (ensure_valid_reflection), a rule of its own beside what is tested.
    bumps = tt.write_image(folder, "bumps-normal",
                           tt.normal_map_pixels(bump_heights(), strength=0.06), "Non-Color")
    tt.plane("bumps", grid.centre(0, 0), normal_mapped("bumps", bumps))
    tt.plane("bumps turned", grid.centre(0, 1), normal_mapped("bumps turned", bumps),
             rotation_z_deg=90.0)
    tt.plane("bumps half, UV x2", grid.centre(1, 0),
             normal_mapped("bumps half", bumps, strength=0.5, scale=2.0))
    # A ground under the sphere: straight down, the frame would show the
    # sky's pole, where Cycles' lookup blends the map's bottom and top rows.
    ground = tt.new_material("ground")
    tt.diffuse_surface(ground, colour=(0.4, 0.4, 0.4))
    tt.plane("ground", grid.centre(1, 1, -0.01), ground)
    bpy.ops.mesh.primitive_uv_sphere_add(segments=48, ring_count=24, radius=0.42,
                                         location=grid.centre(1, 1, 0.42))
    sphere = bpy.context.active_object
    bpy.ops.object.shade_smooth()
    sphere.data.materials.append(normal_mapped(
        "bumped metal", bumps, scale=2.0,
        base={"Base Color": (0.9, 0.75, 0.5, 1.0), "Metallic": 1.0, "Roughness": 0.35}))
    sunlit, cycles = tt.render_both(scene, folder, "normals", SAMPLES_SHADED, SAMPLES_SHADED)
    regions = [("plane", grid.region(0, 0)), ("plane turned 90 deg", grid.region(0, 1)),
               ("half strength, UV x2", grid.region(1, 0)), ("metal sphere", grid.region(1, 1))]
    tt.check_regions(check, "normal maps", sunlit, cycles, regions)


# ---- 3. alpha: a grille and its shadow ----


def grille_pixels(size=32):
    """RGBA: three opaque bars across u and one across v, orange-red, the
    rest transparent (alpha 0), edges one texel soft."""
    u, v = tt.texel_grid(size, size)
    bars_u = np.clip(2.0 * np.abs(((u * 3.0) % 1.0) - 0.5) * size / 3.0 - size / 12.0 + 0.5,
                     0.0, 1.0)
    bar_v = np.clip(size / 8.0 - np.abs(v - 0.5) * size + 0.5, 0.0, 1.0)
    alpha = np.maximum(1.0 - bars_u, bar_v)
    rgb = np.stack([0.85 + 0.1 * v, 0.35 + 0.3 * u, 0.15 + 0.0 * u], axis=-1)
    return np.concatenate([rgb, alpha[..., None]], axis=-1)


def case_alpha(check, folder, sky):
    scene = tt.reset_scene(sky)
    elevation = 35.0
    tt.add_sun(scene, elevation, 180.0, strength=4.0)  # from -X: shadows fall towards +X
    tt.top_camera(scene, 3.0, 2.0)
    ground = tt.new_material("ground")
    tt.diffuse_surface(ground, colour=(0.7, 0.7, 0.7))
    tt.plane("ground", (0.0, 0.0, 0.0), ground, size=6.0)
    grille = tt.write_image(folder, "grille", grille_pixels(), "sRGB")
    decal = tt.new_material("grille")
    texture = tt.image_node(decal, grille, extension="CLIP")
    node = tt.principled_surface(decal, {"Roughness": 0.6})
    decal.node_tree.links.new(texture.outputs["Color"], node.inputs["Base Color"])
    decal.node_tree.links.new(texture.outputs["Alpha"], node.inputs["Alpha"])
    if hasattr(decal, "blend_method"):
        decal.blend_method = "CLIP"  # what EEVEE needs; Cycles and Sunlit take the alpha
    height, x = 1.0, -0.75
    tt.plane("grille", (x, 0.0, height), decal)
    shift = height / math.tan(math.radians(elevation))
    sunlit, cycles = tt.render_both(scene, folder, "alpha", SAMPLES_FLAT, SAMPLES_FLAT)
    regions = [
        ("the grille", tt.metres_to_pixels(scene, x - 0.5, x + 0.5, -0.5, 0.5)),
        ("its shadow", tt.metres_to_pixels(scene, x - 0.5 + shift, x + 0.5 + shift,
                                           -0.5, 0.5)),
        ("the whole frame", (0, scene.render.resolution_y, 0, scene.render.resolution_x)),
    ]
    tt.check_regions(check, "alpha", sunlit, cycles, regions)


# ---- 4. the car, through glTF ----


def livery_pixels(size=64):
    """The body's base colour (sRGB): a red paint with two white stripes
    along u and darker panels."""
    u, v = tt.texel_grid(size // 2, size)
    stripe = (np.abs(v - 0.45) < 0.04) | (np.abs(v - 0.55) < 0.04)
    panel = ((u * 6.0) % 1.0) < 0.5
    rgb = np.where(stripe[..., None], [0.9, 0.9, 0.88],
                   np.where(panel[..., None], [0.75, 0.08, 0.06], [0.5, 0.05, 0.05]))
    return rgb


def body_orm_pixels(size=64):
    """Occlusion 1, roughness (G) 0.25 on the paint and 0.6 on the stripes,
    metallic (B) 1 on the panels and 0 elsewhere (Non-Color)."""
    u, v = tt.texel_grid(size // 2, size)
    stripe = (np.abs(v - 0.45) < 0.04) | (np.abs(v - 0.55) < 0.04)
    panel = ((u * 6.0) % 1.0) < 0.5
    roughness = np.where(stripe, 0.6, 0.25)
    metallic = np.where(panel & ~stripe, 1.0, 0.0)
    return np.stack([np.ones_like(u), roughness, metallic], axis=-1)


def panel_line_heights(size=64):
    """Grooves between the body's panels: a height dip at every sixth of u
    (with the strength build_car gives it, walls of 24 degrees; the tread's
    too: see case_normal_maps on steeper ones)."""
    u, _ = tt.texel_grid(size // 2, size)
    distance = np.abs(((u * 6.0) % 1.0) - 0.5)
    return np.clip((distance - 0.42) / 0.08, 0.0, 1.0)


def tread_heights(size=64):
    """Tread blocks: grooves around the tyre (along u, the cylinder's
    circumference on Blender's cylinder UVs) and across it."""
    u, v = tt.texel_grid(size, size)
    across = np.abs(((u * 16.0) % 1.0) - 0.5) * 2.0
    around = np.abs(((v * 4.0) % 1.0) - 0.5) * 2.0
    return np.minimum(np.clip(across * 3.0, 0.0, 1.0), np.clip(around * 3.0, 0.0, 1.0))


def cabin_pixels(size=32):
    """RGBA: a dark tinted glass (alpha 0.35) with an opaque frame band."""
    u, v = tt.texel_grid(size, size)
    frame = (np.abs(v - 0.5) > 0.3) | (((u * 4.0) % 1.0) < 0.12)
    rgb = np.where(frame[..., None], [0.08, 0.08, 0.09], [0.2, 0.3, 0.35])
    alpha = np.where(frame, 1.0, 0.35)
    return np.concatenate([rgb, alpha[..., None]], axis=-1)


def gltf_material(name, base_image=None, base_colour=(0.8, 0.8, 0.8), orm_image=None,
                  normal_image=None, alpha_from_base=False, roughness=0.5, metallic=0.0):
    """A material the way the glTF exporter reads one: images straight into
    the Principled BSDF, the ORM image's G to Roughness and B to Metallic
    through Separate Color, the normal map through a Normal Map node."""
    material = tt.new_material(name)
    tree = material.node_tree
    node = tt.principled_surface(material, {"Base Color": (*base_colour, 1.0),
                                            "Roughness": roughness, "Metallic": metallic})
    coordinates = tree.nodes.new("ShaderNodeTexCoord")

    def texture(image):
        found = tree.nodes.new("ShaderNodeTexImage")
        found.image = image
        tree.links.new(coordinates.outputs["UV"], found.inputs["Vector"])
        return found

    if base_image is not None:
        base = texture(base_image)
        tree.links.new(base.outputs["Color"], node.inputs["Base Color"])
        if alpha_from_base:
            tree.links.new(base.outputs["Alpha"], node.inputs["Alpha"])
            if hasattr(material, "blend_method"):
                material.blend_method = "BLEND"  # the exporter's cue for alphaMode BLEND
    if orm_image is not None:
        separate = tree.nodes.new("ShaderNodeSeparateColor")
        tree.links.new(texture(orm_image).outputs["Color"], separate.inputs["Color"])
        tree.links.new(separate.outputs["Green"], node.inputs["Roughness"])
        tree.links.new(separate.outputs["Blue"], node.inputs["Metallic"])
    if normal_image is not None:
        normal_map = tree.nodes.new("ShaderNodeNormalMap")
        tree.links.new(texture(normal_image).outputs["Color"], normal_map.inputs["Color"])
        tree.links.new(normal_map.outputs["Normal"], node.inputs["Normal"])
    return material


def build_car(folder):
    """The car's parts (selected, the rest not), returns them."""
    livery = tt.write_image(folder, "livery", livery_pixels(), "sRGB")
    orm = tt.write_image(folder, "body-orm", body_orm_pixels(), "Non-Color")
    panel_lines = tt.write_image(folder, "body-normal",
                                 tt.normal_map_pixels(panel_line_heights(), 0.006),
                                 "Non-Color")
    tread = tt.write_image(folder, "tread-normal",
                           tt.normal_map_pixels(tread_heights(), 0.005), "Non-Color")
    cabin_image = tt.write_image(folder, "cabin", cabin_pixels(), "sRGB")
    body = gltf_material("body", base_image=livery, orm_image=orm, normal_image=panel_lines)
    tyre = gltf_material("tyre", base_colour=(0.05, 0.05, 0.05), normal_image=tread,
                         roughness=0.8)
    cabin = gltf_material("cabin", base_image=cabin_image, alpha_from_base=True,
                          roughness=0.1)
    parts = []
    bpy.ops.mesh.primitive_uv_sphere_add(segments=48, ring_count=24, radius=1.0,
                                         location=(0.0, 0.0, 0.75))
    shell = bpy.context.active_object
    shell.scale = (2.0, 0.9, 0.5)
    shell.data.materials.append(body)
    parts.append(shell)
    bpy.ops.mesh.primitive_uv_sphere_add(segments=32, ring_count=16, radius=1.0,
                                         location=(-0.2, 0.0, 1.15))
    glass = bpy.context.active_object
    glass.scale = (0.9, 0.65, 0.4)
    glass.data.materials.append(cabin)
    parts.append(glass)
    for x in (-1.25, 1.25):
        for y in (-0.85, 0.85):
            bpy.ops.mesh.primitive_cylinder_add(vertices=32, radius=0.36, depth=0.26,
                                                location=(x, y, 0.36),
                                                rotation=(math.pi / 2, 0.0, 0.0))
            wheel = bpy.context.active_object
            wheel.data.materials.append(tyre)
            parts.append(wheel)
    for part in parts:
        bpy.ops.object.select_all(action="DESELECT")
        part.select_set(True)
        bpy.context.view_layer.objects.active = part
        bpy.ops.object.shade_smooth()
    bpy.ops.object.select_all(action="DESELECT")
    for part in parts:
        part.select_set(True)
    return parts


def through_gltf(folder, parts):
    """Export the selected parts to a .glb with Blender's exporter, delete
    them and their materials, import the file back with Blender's
    importer. Returns the imported objects."""
    path = os.path.join(folder, "car.glb")
    bpy.ops.export_scene.gltf(filepath=path, export_format="GLB", use_selection=True)
    for part in parts:
        bpy.data.objects.remove(part, do_unlink=True)
    for name in ("body", "tyre", "cabin"):
        bpy.data.materials.remove(bpy.data.materials[name])
    if bpy.app.version < (3, 5, 0) and "bool" not in np.__dict__:
        # Blender 3.4's importer still uses numpy.bool, which numpy 1.24
        # removed (it was an alias of bool).
        np.bool = bool
    before = set(bpy.data.objects)
    bpy.ops.import_scene.gltf(filepath=path)
    return [obj for obj in bpy.data.objects if obj not in before]


def describe_imported(objects):
    """What the importer made: each material and its nodes, printed so a
    failure can be read against it."""
    seen = set()
    for obj in objects:
        for material in obj.data.materials:
            if material is None or material.name in seen:
                continue
            seen.add(material.name)
            kinds = sorted(node.bl_idname.replace("ShaderNode", "")
                           for node in material.node_tree.nodes)
            print("car: imported material %s: %s" % (material.name, ", ".join(kinds)))


def case_car(check, folder, sky):
    scene = tt.reset_scene(sky)
    tt.add_sun(scene, 38.0, 240.0, strength=3.5)
    ground = tt.new_material("ground")
    tt.diffuse_surface(ground, colour=(0.45, 0.45, 0.42))
    tt.plane("ground", (0.0, 0.0, 0.0), ground, size=80.0)
    parts = build_car(folder)
    imported = through_gltf(folder, parts)
    meshes = [obj for obj in imported if obj.type == "MESH"]
    check("car: the importer gave back the 6 parts", len(meshes) == 6,
          sorted(obj.name for obj in meshes))
    describe_imported(meshes)
    images = {node.image.name for obj in meshes for material in obj.data.materials
              for node in material.node_tree.nodes
              if node.bl_idname == "ShaderNodeTexImage" and node.image is not None}
    check("car: the imported materials hold the 5 images (packed in the .glb)",
          len(images) == 5, sorted(images))
    # Looking 30 degrees down: the frame's top edge meets the ground 21 m
    # away, so only the car and the ground are seen, not the sky.
    tt.perspective_camera(scene, (4.2, -4.8, 4.2), (0.0, 0.0, 0.5), 40.0, 128, 96)
    sunlit, cycles = tt.render_both(scene, folder, "car", SAMPLES_SHADED, SAMPLES_SHADED)
    keep = os.environ.get("SUNLIT_TEXTURED_CAR_OUT")
    if keep:  # the picture of docs/addon.md (bench/plot_textured_car.py)
        np.savez(keep, sunlit=sunlit.image, cycles=cycles.image,
                 blender=np.array(bpy.app.version_string))
    width, height = scene.render.resolution_x, scene.render.resolution_y
    tt.check_regions(check, "car", sunlit, cycles, [
        ("the whole frame", (0, height, 0, width)),
        ("the car's middle", (height // 4, 3 * height // 4, width // 4, 3 * width // 4))])


def main(checks):
    import sunlit

    sunlit.register()
    try:
        with tempfile.TemporaryDirectory() as folder:
            sky = tt.sky_image(folder)
            for name, case in (("images", case_images), ("normal maps", case_normal_maps),
                               ("alpha", case_alpha), ("car", case_car)):
                with tt.Timer(name):
                    case(checks.check, folder, sky)
    finally:
        sunlit.unregister()


if __name__ == "__main__":
    blender_probe.run(main, "textured render")
