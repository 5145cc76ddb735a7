"""Run inside Blender: blender -b --factory-startup --python-exit-code 1 -P this
(or, under the bpy module, PYTHON this).

Lobes in frames of their own render in Sunlit as in Cycles, in the same
Blender (texture_testing's criterion: each cell's mean within 1 %, the p90
of its 8 x 8 blocks' relative error within 4 %): smooth metal and
lacquer spheres seen from straight above under a synthetic float EXR sky
(a warm glow low in one direction over a blue gradient), each sphere's
reflection of it stretched by its material:

1. anisotropic GGX: the Glossy BSDF's Anisotropy (3.x: the Anisotropic
   BSDF) at 0 (the control), 0.8, 0.8 turned a quarter, -0.6 along a
   Tangent node (radial about X); Principled's Anisotropic on a metal and
   on a dielectric (its specular layer) with Anisotropic Rotation and a
   UV-map Tangent;
2. a node's own normal: a Mix Shader of a Diffuse and a Glossy BSDF, one
   normal-mapped and the other not (each lobe its own normal); a Principled whose
   Normal is a dimpled normal map under a clear coat whose Coat Normal is
   unlinked (Cycles keeps the coat smooth: the interpolated normal), and
   the same with the coat dimpled too (Blender 4.0+: under 3.x Principled
   v1's clear coat differs from Cycles by itself, see below);
3. Bump of a fine noise under a Glossy and a Diffuse: the height samples
   lie the running Blender's filter width apart (4.1+'s Filter Width, 0.1
   of a footprint; a whole one before), as Cycles reads them.

The control sphere is the same geometry as the anisotropic ones (an
orthographic camera sees every cell alike), and Cycles' anisotropic
sphere differs from it far beyond the tolerance: an isotropic rendering
could not pass.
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
from sunlit import compat  # noqa: E402

# Each engine's samples, split in two seeded halves: the noisiest sphere's
# block noise (p90) is 0.35% at 256, 0.5% at 128, half the limit the
# comparison checks (texture_testing.check_regions).
SUNLIT_SAMPLES, CYCLES_SAMPLES = 128, 128
P = compat.principled_socket_names()
# A sphere almost filling its 1 m cell; the comparison takes the square of
# 4 x 4 blocks at its centre, inside its silhouette (the sky behind the
# spheres is not what this test is about).
SPHERE_RADIUS = 0.48
INNER_PX = 32


def inner(region):
    top, bottom, left, right = region
    dy, dx = (bottom - top - INNER_PX) // 2, (right - left - INNER_PX) // 2
    return (top + dy, top + dy + INNER_PX, left + dx, left + dx + INNER_PX)


class Tree:
    def __init__(self, material):
        self.tree = material.node_tree

    def node(self, idname, **inputs):
        node = self.tree.nodes.new(idname)
        for name, value in inputs.items():
            node.inputs[name].default_value = value
        return node

    def link(self, a, b):
        self.tree.links.new(a, b)


def anisotropic_glossy(t, anisotropy, rotation=0.0):
    """Blender 4.0+'s Glossy BSDF has Anisotropy; 3.x has the Anisotropic
    BSDF for it."""
    idname = ("ShaderNodeBsdfGlossy" if compat.principled_is_layered()
              else "ShaderNodeBsdfAnisotropic")
    node = t.node(idname)
    node.distribution = "GGX"
    node.inputs["Color"].default_value = (0.9, 0.75, 0.5, 1.0)
    node.inputs["Roughness"].default_value = 0.35
    node.inputs["Anisotropy"].default_value = anisotropy
    node.inputs["Rotation"].default_value = rotation
    return node


def principled(t, **values):
    node = t.node("ShaderNodeBsdfPrincipled")
    for logical, value in values.items():
        node.inputs[P[logical]].default_value = value
    return node


def dimpled(t, image, strength=1.0):
    """A tangent-space Normal Map of the dimple image on the sphere's UV
    map (as a glTF asset brings its normal map), of the node's Strength."""
    texture = t.node("ShaderNodeTexImage")
    texture.image = image
    texture.interpolation = "Linear"
    uv = t.node("ShaderNodeTexCoord")
    mapping = t.node("ShaderNodeMapping")
    mapping.inputs["Scale"].default_value = (8.0, 4.0, 1.0)
    t.link(uv.outputs["UV"], mapping.inputs["Vector"])
    t.link(mapping.outputs["Vector"], texture.inputs["Vector"])
    normal_map = t.node("ShaderNodeNormalMap")
    normal_map.space = "TANGENT"
    normal_map.uv_map = "UVMap"
    normal_map.inputs["Strength"].default_value = strength
    t.link(texture.outputs["Color"], normal_map.inputs["Color"])
    return normal_map.outputs["Normal"]


def dimple_image(folder, size=64):
    """Round dimples, 3 x 3 over the tile: a normal map of slopes up to
    about 30 degrees (texture_testing.normal_map_pixels)."""
    u, v = tt.texel_grid(size, size)
    heights = (0.5 - 0.5 * np.cos(6 * math.pi * u)) * (0.5 - 0.5 * np.cos(6 * math.pi * v))
    return tt.write_image(folder, "dimples", tt.normal_map_pixels(heights, 0.06), "Non-Color")


def cells(dimples):
    """(name, build(t) -> shader output socket) per cell."""

    def glossy(anisotropy, rotation=0.0, tangent_axis=None):
        def build(t):
            node = anisotropic_glossy(t, anisotropy, rotation)
            if tangent_axis:
                tangent = t.node("ShaderNodeTangent")
                tangent.direction_type = "RADIAL"
                tangent.axis = tangent_axis
                t.link(tangent.outputs["Tangent"], node.inputs["Tangent"])
            return node.outputs[0]
        return build

    def metal(t):
        node = principled(t, base_color=(0.95, 0.93, 0.88, 1.0), metallic=1.0, roughness=0.45,
                          anisotropic=0.9)
        return node.outputs[0]

    def lacquer(t):
        node = principled(t, base_color=(0.05, 0.12, 0.4, 1.0), roughness=0.4, anisotropic=0.8,
                          anisotropic_rotation=0.15)
        tangent = t.node("ShaderNodeTangent")
        tangent.direction_type = "UV_MAP"
        tangent.uv_map = "UVMap"
        t.link(tangent.outputs["Tangent"], node.inputs[P["tangent"]])
        return node.outputs[0]

    def coat(map_the_coat):
        def build(t):
            node = principled(t, base_color=(0.5, 0.05, 0.05, 1.0), roughness=0.5,
                              coat_weight=1.0, coat_roughness=0.05)
            normal = dimpled(t, dimples, strength=1.8)
            t.link(normal, node.inputs[P["normal"]])
            if map_the_coat:
                t.link(normal, node.inputs[P["coat_normal"]])
            return node.outputs[0]
        return build

    def mixed(map_diffuse):
        """A Mix Shader of a Diffuse and a Glossy BSDF, one normal-mapped:
        each lobe takes its own normal (the other the interpolated one)."""
        def build(t):
            diffuse = t.node("ShaderNodeBsdfDiffuse", Color=(0.2, 0.5, 0.2, 1.0))
            shiny = anisotropic_glossy(t, 0.0)
            shiny.inputs["Roughness"].default_value = 0.15
            t.link(dimpled(t, dimples), (diffuse if map_diffuse else shiny).inputs["Normal"])
            mix = t.node("ShaderNodeMixShader", Fac=0.5)
            t.link(diffuse.outputs[0], mix.inputs[1])
            t.link(shiny.outputs[0], mix.inputs[2])
            return mix.outputs[0]
        return build

    out = [("Glossy isotropic (control)", glossy(0.0)), ("Glossy anisotropy 0.8", glossy(0.8)),
           ("Glossy anisotropy 0.8, rotation 0.25", glossy(0.8, 0.25)),
           ("Glossy anisotropy -0.6, radial X tangent", glossy(-0.6, 0.0, "X")),
           ("Principled metal, anisotropic 0.9", metal),
           ("Principled lacquer, anisotropic 0.8, UV tangent", lacquer),
           ("mix: dimpled Diffuse, smooth Glossy", mixed(True)),
           ("mix: smooth Diffuse, dimpled Glossy", mixed(False))]
    def bumped(shader, distance):
        """A Bump of a fine noise (features of a few pixels) bending a
        Diffuse or a Glossy BSDF: its height samples lie the running
        Blender's filter width apart (4.1+: 0.1 of a footprint; 3.x: all of
        it), or the finite difference flattens it."""
        def build(t):
            noise = t.node("ShaderNodeTexNoise", Scale=12.0, Detail=2.0)
            bump = t.node("ShaderNodeBump", Strength=0.6 if shader == "glossy" else 1.0,
                          Distance=distance)
            t.link(noise.outputs["Fac"], bump.inputs["Height"])
            if shader == "glossy":
                node = anisotropic_glossy(t, 0.0)
                node.inputs["Roughness"].default_value = 0.15
            else:
                node = t.node("ShaderNodeBsdfDiffuse", Color=(0.6, 0.6, 0.6, 1.0))
            t.link(bump.outputs["Normal"], node.inputs["Normal"])
            return node.outputs[0]
        return build

    out += [("Bump of a fine noise under a Glossy", bumped("glossy", 0.02)),
            ("Bump of a fine noise under a Diffuse", bumped("diffuse", 0.05))]
    if compat.principled_is_layered():
        out += [("dimpled base under a smooth coat", coat(False)),
                ("dimpled base and coat", coat(True))]
    else:
        print("The coat-normal cells are left out under Blender %s: Principled v1's clear "
              "coat alone, with no normal map, differs from Cycles 3.x by about 4 %% (block "
              "p90), a gap of its own (docs/addon.md)" % bpy.app.version_string)
    return out


def sphere(name, location, material):
    bpy.ops.mesh.primitive_uv_sphere_add(segments=64, ring_count=32, radius=SPHERE_RADIUS,
                                         location=location)
    obj = bpy.context.active_object
    obj.name = name
    for polygon in obj.data.polygons:
        polygon.use_smooth = True
    obj.data.materials.append(material)
    return obj


def case_spheres(check, folder, sky):
    scene = tt.reset_scene(sky)
    # The sky alone: its warm glow and gradient are what the lobes stretch;
    # a sun's glint through a stretched lobe would need thousands of
    # samples for the noise to fall below the tolerances.
    grid = tt.Grid(scene, 4, 3)
    regions = []
    for index, (name, build) in enumerate(cells(dimple_image(folder))):
        row, col = divmod(index, 4)
        material = tt.new_material(name)
        output = tt.output_node(material)
        material.node_tree.links.new(build(Tree(material)), output.inputs["Surface"])
        sphere(name, grid.centre(row, col), material)
        regions.append((name, inner(grid.region(row, col))))
    sunlit, cycles = tt.render_both(scene, folder, "anisotropy", SUNLIT_SAMPLES, CYCLES_SAMPLES)
    tt.check_regions(check, "frames", sunlit, cycles, regions)

    # The comparison sees what is tested: Cycles' isotropic sphere against
    # its anisotropic one, and its smooth coat against its dimpled one (the
    # coat taking the base's normal, as before coat normals, would render
    # the latter in both cells), each pair the same geometry.
    names = [name for name, _ in regions]
    pairs = [("Glossy isotropic (control)", "Glossy anisotropy 0.8", "anisotropy")]
    if "dimpled base and coat" in names:
        pairs.append(("dimpled base and coat", "dimpled base under a smooth coat",
                      "the coat's own normal"))
    for first, second, what in pairs:
        figures = cell_against_cell(cycles, dict(regions)[first], dict(regions)[second])
        print("Cycles: '%s' against '%s': %s" % (first, second, tt.describe(figures)))
        # Half again the tolerance: the other picture would fail the check.
        check("Cycles' cells with and without %s differ beyond the tolerance" % what,
              figures["p90"] > 1.5 * tt.BLOCK_P90_TOLERANCE, tt.describe(figures))


def cell_against_cell(render, region_a, region_b):
    """The comparison's figures of region_a's pixels moved onto region_b
    against region_b (equal sizes)."""
    moved = render.image.copy()
    top, bottom, left, right = region_a
    b_top, _, b_left, _ = region_b
    moved[b_top:b_top + bottom - top, b_left:b_left + right - left] = \
        render.image[top:bottom, left:right]
    return tt.block_figures(moved, 0.0 * render.variance, render.image, render.variance,
                            region_b)


def main(checks):
    import sunlit

    sunlit.register()
    try:
        with tempfile.TemporaryDirectory() as folder:
            sky = tt.sky_image(folder)
            with tt.Timer("spheres"):
                case_spheres(checks.check, folder, sky)
    finally:
        sunlit.unregister()


if __name__ == "__main__":
    blender_probe.run(main, "node frames")
