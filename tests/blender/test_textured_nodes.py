"""Run inside Blender: blender -b --factory-startup --python-exit-code 1 -P this
(or, under the bpy module, PYTHON this).

The nodes between a texture and a BSDF render in Sunlit as in Cycles, in
the same Blender (texture_testing: each cell's image mean within 1 %, the
p90 of its 8 x 8 blocks' relative error within 4 %, noise a quarter of
that). Flat cells seen from straight above under a synthetic float EXR sky
and a Sun lamp, each with its own material:

1. colour and value nodes on an image (an 8-bit sRGB PNG) and an ORM
   image (Non-Color): Mix (colour: Multiply; Mix by a texture's factor),
   the legacy MixRGB (Overlay), Separate Color's G as Roughness and B as
   Metallic (as glTF imports make them), Math (Multiply, Power; Subtract,
   Absolute, Maximum, Add clamped), ColorRamp, Hue/Saturation, Invert,
   Map Range, Gamma, Bright/Contrast;
2. procedural textures as base colour: Noise, Voronoi, Wave, Checker,
   Gradient, Brick, Musgrave (3.4; from 4.1 it is the Noise node's
   Ridged Multifractal), and a Noise left at its default (Generated)
   coordinates.

Diffuse BSDFs of roughness 0 carry the colours (exactly Lambert in both
engines), so only the nodes differ; the ORM cell is a GGX Principled BSDF.
Each case prints its time and its renders'; the whole script takes 15 s on
2 cores (up to 45 s on a busy machine).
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

# Each engine's samples, split in two seeded halves. The flat cells of both
# grids leave a block noise (p90) of 0.06% at 256, a sixteenth of the limit
# the comparison checks (texture_testing.check_regions); at 32 it is about
# three times that, still a fifth of the limit.
SUNLIT_SAMPLES, CYCLES_SAMPLES = 32, 32


# ---- 1. colour and value nodes ----


def albedo_pixels(size=32):
    """Smooth colour waves (sRGB-encoded values), a period or so per tile,
    so every block of a cell has its own colour."""
    u, v = tt.texel_grid(size, size)
    tau = 2.0 * math.pi
    return np.stack([0.5 + 0.4 * np.sin(tau * u),
                     0.5 + 0.4 * np.sin(tau * (1.5 * v + 0.2)),
                     0.5 + 0.4 * np.cos(tau * (u + v))], axis=-1)


def orm_pixels(size=32):
    """Non-Color: occlusion (R) 1, roughness (G) in four steps from 0.15 to
    0.9 along u, metallic (B) 1 on the upper half and 0 on the lower."""
    u, v = tt.texel_grid(size, size)
    roughness = 0.15 + 0.25 * np.floor(u * 4.0)
    metallic = (v > 0.5).astype(np.float64)
    return np.stack([np.ones_like(u), roughness, metallic], axis=-1)


class Tree:
    """Node-building shorthand for one material."""

    def __init__(self, material):
        self.material = material
        self.tree = material.node_tree

    def node(self, idname, **inputs):
        node = self.tree.nodes.new(idname)
        for key, value in inputs.items():
            node.inputs[key].default_value = value
        return node

    def link(self, socket, to):
        self.tree.links.new(socket, to)

    def math(self, operation, socket, value=None, clamp=False):
        node = self.node("ShaderNodeMath")
        node.operation = operation
        node.use_clamp = clamp
        self.link(socket, node.inputs[0])
        if value is not None:
            node.inputs[1].default_value = value
        return node.outputs[0]

    def rgb(self, colour):
        node = self.node("ShaderNodeRGB")
        node.outputs[0].default_value = (*colour, 1.0)
        return node.outputs[0]


def mix_colour(t, blend, factor, a, b):
    """The Mix node (3.4+) in colour mode: Factor and A, B are its first
    float and colour inputs (the node holds one socket set per data type)."""
    node = t.node("ShaderNodeMix")
    node.data_type = "RGBA"
    node.blend_type = blend
    colour_inputs = [s for s in node.inputs if s.type == "RGBA"]
    factor_input = [s for s in node.inputs if s.type == "VALUE"][0]
    if isinstance(factor, float):
        factor_input.default_value = factor
    else:
        t.link(factor, factor_input)
    t.link(a, colour_inputs[0])
    t.link(b, colour_inputs[1])
    return [s for s in node.outputs if s.type == "RGBA"][0]


def node_cells():
    """(name, build) per cell: build(t, image_colour, separate, orm_colour)
    returns the socket that becomes the Diffuse colour, or None when it
    made its own surface."""

    def mix_multiply(t, colour, separate, orm_colour):
        return mix_colour(t, "MULTIPLY", 1.0, colour, t.rgb((0.9, 0.55, 0.3)))

    def mixrgb_overlay(t, colour, separate, orm_colour):
        node = t.node("ShaderNodeMixRGB")
        node.blend_type = "OVERLAY"
        node.inputs[0].default_value = 0.8
        t.link(colour, node.inputs[1])
        t.link(t.rgb((0.2, 0.6, 0.8)), node.inputs[2])
        return node.outputs[0]

    def mix_by_texture(t, colour, separate, orm_colour):
        orm_parts = t.node("ShaderNodeSeparateColor")
        t.link(orm_colour, orm_parts.inputs["Color"])
        return mix_colour(t, "MIX", orm_parts.outputs["Green"], colour,
                          t.rgb((0.1, 0.2, 0.6)))

    def orm_principled(t, colour, separate, orm_colour):
        orm_parts = t.node("ShaderNodeSeparateColor")
        t.link(orm_colour, orm_parts.inputs["Color"])
        node = tt.principled_surface(t.material, {"Base Color": (0.8, 0.6, 0.4, 1.0)})
        t.link(orm_parts.outputs["Green"], node.inputs["Roughness"])
        t.link(orm_parts.outputs["Blue"], node.inputs["Metallic"])
        return None

    def math_multiply_power(t, colour, separate, orm_colour):
        # Up to 0.82: an albedo above 1, which Cycles renders as it is and
        # the library clamps, is not what the node is tested for.
        return t.math("POWER", t.math("MULTIPLY", separate.outputs["Red"], 1.15), 2.0)

    def math_chain(t, colour, separate, orm_colour):
        value = t.math("SUBTRACT", separate.outputs["Green"], 0.5)
        value = t.math("ABSOLUTE", value)
        value = t.math("MAXIMUM", value, 0.08)
        return t.math("ADD", t.math("MULTIPLY", value, 2.5), 0.15, clamp=True)

    def color_ramp(t, colour, separate, orm_colour):
        node = t.node("ShaderNodeValToRGB")
        ramp = node.color_ramp
        ramp.interpolation = "LINEAR"
        ramp.elements[0].position, ramp.elements[0].color = 0.2, (0.05, 0.1, 0.6, 1.0)
        ramp.elements[1].position, ramp.elements[1].color = 0.8, (0.95, 0.85, 0.1, 1.0)
        middle = ramp.elements.new(0.5)
        middle.color = (0.8, 0.1, 0.1, 1.0)
        t.link(separate.outputs["Red"], node.inputs[0])
        return node.outputs["Color"]

    def hue_saturation(t, colour, separate, orm_colour):
        node = t.node("ShaderNodeHueSaturation")
        node.inputs["Hue"].default_value = 0.3
        node.inputs["Saturation"].default_value = 1.4
        node.inputs["Value"].default_value = 0.9
        t.link(colour, node.inputs["Color"])
        return node.outputs["Color"]

    def invert(t, colour, separate, orm_colour):
        node = t.node("ShaderNodeInvert")
        node.inputs[0].default_value = 0.85
        t.link(colour, node.inputs["Color"])
        return node.outputs["Color"]

    def map_range(t, colour, separate, orm_colour):
        node = t.node("ShaderNodeMapRange")
        node.data_type = "FLOAT"
        node.interpolation_type = "LINEAR"
        node.clamp = True
        for index, value in ((1, 0.2), (2, 0.8), (3, 0.05), (4, 0.9)):
            node.inputs[index].default_value = value
        t.link(separate.outputs["Blue"], node.inputs[0])
        return node.outputs[0]

    def gamma(t, colour, separate, orm_colour):
        node = t.node("ShaderNodeGamma")
        node.inputs["Gamma"].default_value = 2.2
        t.link(colour, node.inputs["Color"])
        return node.outputs["Color"]

    def bright_contrast(t, colour, separate, orm_colour):
        node = t.node("ShaderNodeBrightContrast")
        node.inputs[1].default_value = 0.1  # Bright (Brightness in 4.0+)
        node.inputs[2].default_value = 0.4  # Contrast
        t.link(colour, node.inputs["Color"])
        return node.outputs["Color"]

    return [("Mix Multiply", mix_multiply), ("MixRGB Overlay", mixrgb_overlay),
            ("Mix by a texture factor", mix_by_texture),
            ("ORM: G roughness, B metallic", orm_principled),
            ("Math Multiply, Power", math_multiply_power),
            ("Math Subtract, Absolute, Maximum, Add", math_chain), ("ColorRamp", color_ramp),
            ("Hue/Saturation", hue_saturation), ("Invert", invert), ("Map Range", map_range),
            ("Gamma", gamma), ("Bright/Contrast", bright_contrast)]


def case_nodes(check, folder, sky):
    scene = tt.reset_scene(sky)
    tt.add_sun(scene, 40.0, 200.0)
    grid = tt.Grid(scene, 4, 3)
    albedo = tt.write_image(folder, "albedo", albedo_pixels(), "sRGB")
    orm = tt.write_image(folder, "orm", orm_pixels(), "Non-Color")
    cells = node_cells()
    regions = []
    for index, (name, build) in enumerate(cells):
        row, col = divmod(index, 4)
        material = tt.new_material(name)
        t = Tree(material)
        colour = tt.image_node(material, albedo).outputs["Color"]
        orm_colour = tt.image_node(material, orm).outputs["Color"]
        separate = t.node("ShaderNodeSeparateColor")
        t.link(colour, separate.inputs["Color"])
        result = build(t, colour, separate, orm_colour)
        if result is not None:
            tt.diffuse_surface(material, result)
        tt.plane(name, grid.centre(row, col), material)
        regions.append((name, grid.region(row, col)))
    sunlit, cycles = tt.render_both(scene, folder, "nodes", SUNLIT_SAMPLES, CYCLES_SAMPLES)
    tt.check_regions(check, "nodes", sunlit, cycles, regions)


# ---- 2. procedural textures ----


def procedural_cells():
    """(name, node id, settings, inputs, output, coordinates) per cell:
    `coordinates` 'UV' links the UV map into Vector, None leaves it at the
    node's default (Generated)."""
    cells = [
        ("Noise", "ShaderNodeTexNoise", {}, {"Scale": 4.0, "Detail": 2.0}, "Color", "UV"),
        ("Voronoi", "ShaderNodeTexVoronoi", {"feature": "F1", "distance": "EUCLIDEAN"},
         {"Scale": 5.0}, "Color", "UV"),
        ("Wave", "ShaderNodeTexWave", {"wave_type": "BANDS"},
         {"Scale": 3.0, "Distortion": 2.0}, "Color", "UV"),
        ("Checker", "ShaderNodeTexChecker", {},
         {"Scale": 5.0, "Color1": (0.8, 0.3, 0.1, 1.0), "Color2": (0.1, 0.4, 0.7, 1.0)},
         "Color", "UV"),
        ("Gradient", "ShaderNodeTexGradient", {"gradient_type": "LINEAR"}, {}, "Color", None),
        ("Brick", "ShaderNodeTexBrick", {}, {"Scale": 4.0}, "Color", "UV"),
    ]
    if hasattr(bpy.types, "ShaderNodeTexMusgrave"):  # up to 4.0
        cells.append(("Musgrave ridged multifractal", "ShaderNodeTexMusgrave",
                      {"musgrave_type": "RIDGED_MULTIFRACTAL"}, {"Scale": 3.0}, "Fac", "UV"))
    else:  # 4.1+: Musgrave became the Noise node's types
        cells.append(("Noise ridged multifractal (Musgrave)", "ShaderNodeTexNoise",
                      {"noise_type": "RIDGED_MULTIFRACTAL"}, {"Scale": 3.0}, "Fac", "UV"))
    cells.append(("Noise at Generated coordinates", "ShaderNodeTexNoise", {},
                  {"Scale": 3.0}, "Fac", None))
    return cells


def case_procedural(check, folder, sky):
    scene = tt.reset_scene(sky)
    tt.add_sun(scene, 40.0, 200.0)
    grid = tt.Grid(scene, 4, 2)
    regions = []
    for index, (name, idname, settings, inputs, output, coordinates) in enumerate(
            procedural_cells()):
        row, col = divmod(index, 4)
        material = tt.new_material(name)
        t = Tree(material)
        texture = t.node(idname, **inputs)
        for key, value in settings.items():
            setattr(texture, key, value)
        if coordinates == "UV":
            t.link(t.node("ShaderNodeTexCoord").outputs["UV"], texture.inputs["Vector"])
        tt.diffuse_surface(material, texture.outputs[output])
        tt.plane(name, grid.centre(row, col), material)
        regions.append((name, grid.region(row, col)))
    sunlit, cycles = tt.render_both(scene, folder, "procedural", SUNLIT_SAMPLES,
                                    CYCLES_SAMPLES)
    tt.check_regions(check, "procedural", sunlit, cycles, regions)


def main(checks):
    import sunlit

    sunlit.register()
    try:
        with tempfile.TemporaryDirectory() as folder:
            sky = tt.sky_image(folder)
            for name, case in (("nodes", case_nodes), ("procedural", case_procedural)):
                with tt.Timer(name):
                    case(checks.check, folder, sky)
    finally:
        sunlit.unregister()


if __name__ == "__main__":
    blender_probe.run(main, "textured nodes")
