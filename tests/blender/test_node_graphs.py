"""Run inside Blender: blender -b --factory-startup --python-exit-code 1 -P this
(Blender 3.4), or python this (the bpy 5.x module).

The node-graph compiler (addon/sunlit/materials/compile.py) on real node
trees of the running Blender, and the material export binding its
registers (materials/export.py, compile_material). Values are read back
by running the material's program at chosen shading points
(native.Shader.evaluate) and compared with what Blender itself computes
(the image's pixels, ColorRamp.evaluate, CurveMapping.evaluate) or with
the node's formula. Cases:

- a glTF-like Principled BSDF: Base Color = an sRGB image x a colour
  (Mix Multiply, or MixRGB in 3.x terms), Roughness and Metallic from an
  ORM image through Separate Color (Separate RGB too), Normal from a Normal
  Map, Alpha from the image's alpha: the registers the library material
  reads hold the texel's values (roughness squared), the program asks for
  the tangent of the render UV map, the root carries the normal and the
  coverage;
- constants fold: Value -> Math -> Roughness builds the same material as
  the number typed in, without a program;
- nested node groups (Group Input / Output), a muted node passing its
  input through, implicit conversions (float -> colour, colour -> float
  by Rec.709 luminance);
- ColorRamp and RGB Curves against Blender's own evaluate;
- the procedural textures and the other colour and vector nodes compile
  without warnings; a node that is not evaluated warns once, naming it;
- a textured object exported to glTF and imported again by Blender's own
  importer compiles without warnings, and the engine's mesh export gives
  the library its UV map's tangents.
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
from sunlit import compat, native  # noqa: E402
from sunlit.engine import export as engine_export  # noqa: E402
from sunlit.materials import compile, export  # noqa: E402

CHECKS = blender_probe.Checks("node graphs")
check = CHECKS.check
P = compat.principled_socket_names()
SIZE = (4, 2)  # image width, height


def srgb_to_linear(c):
    c = np.asarray(c, dtype=np.float64)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def uv_of(i, j):
    return ((i + 0.5) / SIZE[0], (j + 0.5) / SIZE[1])


def new_material(name):
    material = bpy.data.materials.new(name)
    if material.node_tree is None:
        material.use_nodes = True
    nodes = material.node_tree.nodes
    for node in list(nodes):
        if node.bl_idname != "ShaderNodeOutputMaterial":
            nodes.remove(node)
    return material


def surface(material, idname):
    tree = material.node_tree
    output = [n for n in tree.nodes if n.bl_idname == "ShaderNodeOutputMaterial"][0]
    node = tree.nodes.new(idname)
    tree.links.new(node.outputs[0], output.inputs["Surface"])
    return node


def image(name, pixels, float_buffer, colorspace=None):
    """A generated image of `pixels` (H x W x 4, bottom row first)."""
    made = bpy.data.images.new(name, SIZE[0], SIZE[1], alpha=True, float_buffer=float_buffer)
    if colorspace:
        made.colorspace_settings.name = colorspace
    made.pixels.foreach_set(np.asarray(pixels, np.float32).ravel())
    return made


def image_node(tree, made, interpolation="Closest"):
    node = tree.nodes.new("ShaderNodeTexImage")
    node.image = made
    node.interpolation = interpolation
    return node


def find(spec, kind, field):
    """The first node of `kind` in a spec tree that has `field`."""
    if spec is None:
        return None
    k, fields, base, second = spec
    if k == kind and field in fields:
        return fields
    return find(base, kind, field) or find(second, kind, field)


def registers(build, **point):
    shader = build.spec[1].get("shader")
    return shader.evaluate(**point) if shader is not None else None


def pixels_levels():
    """Byte-exact levels (k / 255) so that the uint8 round trip is exact."""
    rng = np.random.default_rng(3)
    levels = rng.integers(0, 256, size=(SIZE[1], SIZE[0], 4)) / 255.0
    levels[..., 3] = 1.0
    levels[0, 1, 3] = 64 / 255.0
    return levels


def case_gltf_like():
    albedo = pixels_levels()
    orm = np.random.default_rng(5).random((SIZE[1], SIZE[0], 4))
    orm[..., 3] = 1.0
    base_image = image("albedo", albedo, False)
    orm_image = image("orm", orm, True, "Non-Color")
    normal_image = image("normal", np.tile([0.5, 0.5, 1.0, 1.0], (SIZE[1], SIZE[0], 1)),
                         False, "Non-Color")
    # Separate RGB is 3.x's (Blender 4.0 removed it).
    for separate_id in [i for i in ("ShaderNodeSeparateColor", "ShaderNodeSeparateRGB")
                        if hasattr(bpy.types, i)]:
        m = new_material("glTF-like " + separate_id)
        tree = m.node_tree
        bsdf = surface(m, "ShaderNodeBsdfPrincipled")
        albedo_node = image_node(tree, base_image)
        tint = tree.nodes.new("ShaderNodeMix")
        tint.data_type, tint.blend_type = "RGBA", "MULTIPLY"
        # Sockets by identifier: the Mix node has an A and a B of each type.
        sockets = compile.find_socket
        sockets(tint.inputs, "Factor_Float").default_value = 1.0
        sockets(tint.inputs, "B_Color").default_value = (0.5, 1.0, 0.25, 1.0)
        tree.links.new(albedo_node.outputs["Color"], sockets(tint.inputs, "A_Color"))
        tree.links.new(sockets(tint.outputs, "Result_Color"), bsdf.inputs[P["base_color"]])
        tree.links.new(albedo_node.outputs["Alpha"], bsdf.inputs[P["alpha"]])
        orm_node = image_node(tree, orm_image)
        separate = tree.nodes.new(separate_id)
        tree.links.new(orm_node.outputs["Color"], separate.inputs[0])
        tree.links.new(separate.outputs[1], bsdf.inputs[P["roughness"]])
        tree.links.new(separate.outputs[2], bsdf.inputs[P["metallic"]])
        normal_map = tree.nodes.new("ShaderNodeNormalMap")
        tree.links.new(image_node(tree, normal_image).outputs["Color"],
                       normal_map.inputs["Color"])
        tree.links.new(normal_map.outputs["Normal"], bsdf.inputs[P["normal"]])

        cache = export.MaterialCache()
        cache.native_material(m)
        build = export.compile_material(m)
        root = build.spec[1]
        check("%s: no warning" % m.name, not cache.warnings, "; ".join(cache.warnings))
        check("... the root carries the program, its normal and coverage",
              root.get("shader") is not None and root.get("normal_input", -1) >= 0
              and root.get("alpha_input", -1) >= 0, str(sorted(root)))
        check("... the program asks for the render UV map's tangent",
              ("", "tangent") in build.attributes, str(build.attributes))
        conductor = find(build.spec, "conductor", "roughness_input")
        if compat.principled_is_layered():
            diffuse = find(build.spec, "lambert", "color_input")
            metal = find(build.spec, "mix", "mix_weight_input")
        else:
            # 3.x (Principled v1): Metallic enters the diffuse's colour and
            # the specular's cspec0, both registers.
            diffuse = find(build.spec, "disney-diffuse", "color_input")
            metal = find(build.spec, "conductor", "color_input")
        ok = conductor is not None and diffuse is not None and metal is not None
        check("... Base Color, Roughness and Metallic read registers", ok, str(build.spec))
        if not ok:
            continue
        worst = 0.0
        for i in range(SIZE[0]):
            for j in range(SIZE[1]):
                regs = registers(build, uv=uv_of(i, j))
                colour = srgb_to_linear(albedo[j, i, :3]) * (0.5, 1.0, 0.25)
                metallic = orm[j, i, 2]
                if compat.principled_is_layered():
                    expected = ((diffuse, "color_input", colour),
                                (conductor, "color_input", colour),
                                (metal, "mix_weight_input", metallic))
                else:  # v1: diffuse x (1 - m); cspec0 from 0.04 to the colour
                    expected = ((diffuse, "color_input", colour * (1.0 - metallic)),
                                (metal, "color_input", 0.04 * (1.0 - metallic) + colour * metallic))
                for spec, field, value in expected:
                    got = regs[spec[field]]
                    worst = max(worst, float(np.abs(np.atleast_1d(got[:3] if np.ndim(value)
                                                                  else got[0]) - value).max()))
                worst = max(worst,
                            abs(regs[conductor["roughness_input"]][0] - orm[j, i, 1] ** 2),
                            abs(regs[root["alpha_input"]][0] - albedo[j, i, 3]))
        check("... at every texel: colour x tint, roughness^2, metallic, alpha", worst < 2e-6,
              "largest difference %.2g" % worst)
        normal = registers(build, uv=uv_of(0, 0), normal=(0, 0, 1),
                           tangents=np.tile([1.0, 0.0, 0.0, 1.0],
                                            (len(build.spec[1]["shader"].attribute_names), 1)))
        # 0.5 stored as the byte 128: 128 / 255 * 2 - 1 = 0.0039 off flat.
        check("... a flat normal map gives the interpolated normal",
              np.allclose(normal[root["normal_input"]][:3], (0, 0, 1), atol=6e-3),
              str(normal[root["normal_input"]]))
        built = export.build_material(build.spec, build.emission)
        check("... and the library builds it", built.handle.value is not None)


def case_folding():
    m = new_material("Folded")
    bsdf = surface(m, "ShaderNodeBsdfDiffuse")
    value = m.node_tree.nodes.new("ShaderNodeValue")
    value.outputs[0].default_value = 0.3
    power = m.node_tree.nodes.new("ShaderNodeMath")
    power.operation = "POWER"
    power.inputs[1].default_value = 2.0
    m.node_tree.links.new(value.outputs[0], power.inputs[0])
    m.node_tree.links.new(power.outputs[0], bsdf.inputs["Color"])
    build = export.compile_material(m)
    fields = build.spec[1]
    check("constants fold: Value -> Math -> Color builds no program",
          "shader" not in fields and "color_input" not in fields, str(build.spec))
    check("... and the folded colour (0.09 in each channel, float -> colour)",
          np.allclose(fields.get("color_rgb", (0, 0, 0)), (0.09,) * 3, atol=1e-6),
          str(fields))


def _uv_x(tree):
    coordinates = tree.nodes.new("ShaderNodeTexCoord")
    separate = tree.nodes.new("ShaderNodeSeparateXYZ")
    tree.links.new(coordinates.outputs["UV"], separate.inputs[0])
    return separate.outputs[0]


def _group_tree(name, inner=None):
    """A shader node group: Value in, Value out, doubling (or calling
    `inner` and passing its result through)."""
    group = bpy.data.node_groups.new(name, "ShaderNodeTree")
    if hasattr(group, "interface"):  # 4.0+
        group.interface.new_socket("In", in_out="INPUT", socket_type="NodeSocketFloat")
        group.interface.new_socket("Out", in_out="OUTPUT", socket_type="NodeSocketFloat")
    else:
        group.inputs.new("NodeSocketFloat", "In")
        group.outputs.new("NodeSocketFloat", "Out")
    entry = group.nodes.new("NodeGroupInput")
    leave = group.nodes.new("NodeGroupOutput")
    if inner is None:
        double = group.nodes.new("ShaderNodeMath")
        double.operation = "MULTIPLY"
        double.inputs[1].default_value = 2.0
        group.links.new(entry.outputs[0], double.inputs[0])
        group.links.new(double.outputs[0], leave.inputs[0])
    else:
        node = group.nodes.new("ShaderNodeGroup")
        node.node_tree = inner
        group.links.new(entry.outputs[0], node.inputs[0])
        group.links.new(node.outputs[0], leave.inputs[0])
    return group


def case_groups_mutes_conversions():
    m = new_material("Grouped")
    tree = m.node_tree
    bsdf = surface(m, "ShaderNodeBsdfDiffuse")
    outer = tree.nodes.new("ShaderNodeGroup")
    outer.node_tree = _group_tree("outer", _group_tree("inner"))
    muted = tree.nodes.new("ShaderNodeMath")
    muted.operation = "ADD"
    muted.inputs[1].default_value = 10.0
    muted.mute = True
    tree.links.new(_uv_x(tree), muted.inputs[0])
    tree.links.new(muted.outputs[0], outer.inputs[0])
    tree.links.new(outer.outputs[0], bsdf.inputs["Color"])
    cache = export.MaterialCache()
    cache.native_material(m)
    build = export.compile_material(m)
    regs = registers(build, uv=(0.2, 0.7))
    colour = regs[build.spec[1]["color_input"]][:3] if regs is not None else None
    check("nested groups, a muted Math passing its input: colour = 2 x U in each channel",
          colour is not None and np.allclose(colour, 0.4, atol=1e-6), str(colour))
    check("... without warnings", not cache.warnings, "; ".join(cache.warnings))

    m = new_material("Luminance")
    tree = m.node_tree
    bsdf = surface(m, "ShaderNodeBsdfGlossy")
    rgb = tree.nodes.new("ShaderNodeCombineXYZ")
    tree.links.new(_uv_x(tree), rgb.inputs[0])
    rgb.inputs[1].default_value, rgb.inputs[2].default_value = 0.5, 0.25
    tree.links.new(rgb.outputs[0], bsdf.inputs["Roughness"])  # vector -> float: average
    build = export.compile_material(m)
    regs = registers(build, uv=(0.6, 0.0))
    alpha = regs[build.spec[1]["roughness_input"]][0] if regs is not None else None
    expected = ((0.6 + 0.5 + 0.25) / 3.0) ** 2
    check("vector -> float is the average (Cycles), then squared as a GGX alpha",
          alpha is not None and abs(alpha - expected) < 1e-6, "%s, expected %s"
          % (alpha, expected))


def case_ramps_and_curves():
    m = new_material("Ramp")
    tree = m.node_tree
    bsdf = surface(m, "ShaderNodeBsdfDiffuse")
    ramp = tree.nodes.new("ShaderNodeValToRGB")
    ramp.color_ramp.elements[0].color = (0.1, 0.2, 0.9, 1.0)
    ramp.color_ramp.elements[1].position = 0.6
    ramp.color_ramp.interpolation = "EASE"
    tree.links.new(_uv_x(tree), ramp.inputs["Fac"])
    tree.links.new(ramp.outputs["Color"], bsdf.inputs["Color"])
    build = export.compile_material(m)
    worst = 0.0
    for x in (0.05, 0.3, 0.55, 0.9):
        regs = registers(build, uv=(x, 0.0))
        worst = max(worst, np.abs(regs[build.spec[1]["color_input"]][:3]
                                  - np.asarray(ramp.color_ramp.evaluate(x))[:3]).max())
    check("ColorRamp (Ease) = Blender's ColorRamp.evaluate within its table's step",
          worst < 5e-3, "largest difference %.2g" % worst)

    m = new_material("Curves")
    tree = m.node_tree
    bsdf = surface(m, "ShaderNodeBsdfDiffuse")
    curves = tree.nodes.new("ShaderNodeRGBCurve")
    mapping = curves.mapping
    mapping.curves[3].points.new(0.5, 0.8)   # the combined curve C
    mapping.curves[0].points.new(0.4, 0.1)   # red
    mapping.update()
    combine = tree.nodes.new("ShaderNodeCombineColor" if bpy.app.version >= (3, 3, 0)
                             else "ShaderNodeCombineRGB")
    x = _uv_x(tree)
    for k in range(3):
        tree.links.new(x, combine.inputs[k])
    tree.links.new(combine.outputs[0], curves.inputs["Color"])
    tree.links.new(curves.outputs["Color"], bsdf.inputs["Color"])
    build = export.compile_material(m)
    mapping.initialize()
    worst = 0.0
    for x in (0.1, 0.45, 0.7):
        regs = registers(build, uv=(x, 0.0))
        got = regs[build.spec[1]["color_input"]][:3]
        want = [mapping.evaluate(mapping.curves[c], mapping.evaluate(mapping.curves[3], x))
                for c in range(3)]
        worst = max(worst, np.abs(got - want).max())
    check("RGB Curves: each channel's curve after the combined one, as Blender evaluates",
          worst < 5e-3, "largest difference %.2g" % worst)


def case_nodes_compile_quietly():
    procedural = ["ShaderNodeTexNoise", "ShaderNodeTexVoronoi", "ShaderNodeTexWave",
                  "ShaderNodeTexBrick", "ShaderNodeTexChecker", "ShaderNodeTexGradient"]
    if bpy.app.version < (4, 1, 0):
        procedural.append("ShaderNodeTexMusgrave")
    others = [("ShaderNodeHueSaturation", "Color"), ("ShaderNodeInvert", "Color"),
              ("ShaderNodeBrightContrast", "Color"), ("ShaderNodeGamma", "Color"),
              ("ShaderNodeMapRange", "Result"), ("ShaderNodeClamp", "Result"),
              ("ShaderNodeMixRGB", "Color"), ("ShaderNodeFresnel", "Fac"),
              ("ShaderNodeLayerWeight", "Facing"), ("ShaderNodeVectorCurve", "Vector"),
              ("ShaderNodeFloatCurve", "Value"), ("ShaderNodeMapping", "Vector"),
              ("ShaderNodeVectorMath", "Vector"), ("ShaderNodeNewGeometry", "Normal"),
              ("ShaderNodeAttribute", "Color"), ("ShaderNodeVertexColor", "Color"),
              ("ShaderNodeUVMap", "UV")]
    cases = [(idname, "Color" if idname != "ShaderNodeTexMusgrave" else "Fac")
             for idname in procedural] + others
    for idname, output in cases:
        if not hasattr(bpy.types, idname):
            continue
        m = new_material("Quiet " + idname)
        bsdf = surface(m, "ShaderNodeBsdfDiffuse")
        node = m.node_tree.nodes.new(idname)
        if idname in ("ShaderNodeMapRange", "ShaderNodeClamp", "ShaderNodeFloatCurve",
                      "ShaderNodeHueSaturation", "ShaderNodeInvert",
                      "ShaderNodeBrightContrast", "ShaderNodeGamma", "ShaderNodeMixRGB",
                      "ShaderNodeVectorCurve", "ShaderNodeMapping",
                      "ShaderNodeVectorMath"):
            # A varying input, so that the node compiles into ops.
            m.node_tree.links.new(_uv_x(m.node_tree), node.inputs[
                {"ShaderNodeMapping": "Vector", "ShaderNodeVectorMath": 0,
                 "ShaderNodeVectorCurve": "Vector"}.get(idname, 1 if idname in (
                     "ShaderNodeMapRange", "ShaderNodeClamp", "ShaderNodeFloatCurve")
                     else (1 if idname == "ShaderNodeMixRGB" else "Color"))])
        socket = compile.find_socket(node.outputs, output)
        m.node_tree.links.new(socket, bsdf.inputs["Color"])
        cache = export.MaterialCache()
        cache.native_material(m)
        build = export.compile_material(m)
        check("%s compiles without warnings into a program" % idname,
              not cache.warnings and build.spec[1].get("shader") is not None,
              "; ".join(cache.warnings) or str(build.spec))

    m = new_material("Not evaluated")
    bsdf = surface(m, "ShaderNodeBsdfDiffuse")
    bsdf.inputs["Color"].default_value = (0.3, 0.2, 0.1, 1.0)
    node = m.node_tree.nodes.new("ShaderNodeWireframe")
    node.name = "Edges"
    m.node_tree.links.new(node.outputs[0], bsdf.inputs["Color"])
    cache = export.MaterialCache()
    built = cache.native_material(m)
    build = export.compile_material(m)
    check("a node not evaluated: one warning naming it, the input's own value",
          len(cache.warnings) == 1 and "'Edges'" in cache.warnings[0]
          and np.allclose(build.spec[1].get("color_rgb", (0, 0, 0)), (0.3, 0.2, 0.1)),
          "; ".join(cache.warnings))
    check("... and it builds", built.handle.value is not None)


def _textured_object(folder):
    """A subdivided plane with a UV map and a glTF-style material whose
    images are PNG files (the glTF exporter writes their data)."""
    bpy.ops.mesh.primitive_plane_add(size=2.0)
    plane = bpy.context.active_object
    plane.name = "Textured"
    m = new_material("Painted")
    tree = m.node_tree
    bsdf = surface(m, "ShaderNodeBsdfPrincipled")
    paths = {}
    for name, pixels, colorspace in (
            ("albedo", pixels_levels(), "sRGB"),
            ("orm", np.random.default_rng(9).random((SIZE[1], SIZE[0], 4)), "Non-Color"),
            ("normal", np.tile([0.5, 0.6, 0.9, 1.0], (SIZE[1], SIZE[0], 1)), "Non-Color")):
        made = image(name, pixels, False, colorspace)
        made.filepath_raw = os.path.join(folder, name + ".png")
        made.file_format = "PNG"
        made.save()
        paths[name] = made
    tree.links.new(image_node(tree, paths["albedo"]).outputs["Color"],
                   bsdf.inputs[P["base_color"]])
    separate = tree.nodes.new("ShaderNodeSeparateColor" if bpy.app.version >= (3, 3, 0)
                              else "ShaderNodeSeparateRGB")
    tree.links.new(image_node(tree, paths["orm"]).outputs["Color"], separate.inputs[0])
    tree.links.new(separate.outputs[1], bsdf.inputs[P["roughness"]])
    tree.links.new(separate.outputs[2], bsdf.inputs[P["metallic"]])
    normal_map = tree.nodes.new("ShaderNodeNormalMap")
    tree.links.new(image_node(tree, paths["normal"]).outputs["Color"],
                   normal_map.inputs["Color"])
    tree.links.new(normal_map.outputs["Normal"], bsdf.inputs[P["normal"]])
    plane.data.materials.append(m)
    return plane


def case_gltf_round_trip(folder):
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj)
    _textured_object(folder)
    path = os.path.join(folder, "painted.glb")
    bpy.ops.export_scene.gltf(filepath=path, export_format="GLB")
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj)
    if not hasattr(np, "bool"):  # Debian's 3.4 importer still says numpy.bool
        np.bool = bool
    before = set(bpy.data.materials)
    bpy.ops.import_scene.gltf(filepath=path)
    imported = [m for m in bpy.data.materials if m not in before]
    check("the glTF importer made a material", len(imported) == 1,
          str([m.name for m in imported]))
    if not imported:
        return
    cache = export.MaterialCache()
    cache.native_material(imported[0])
    build = export.compile_material(imported[0])
    root = build.spec[1]
    check("the imported material compiles without warnings", not cache.warnings,
          "; ".join(cache.warnings))
    check("... into a program with a normal (its textures from the imported files)",
          root.get("shader") is not None and root.get("normal_input", -1) >= 0
          and len(root["shader"].textures) == 3, str(sorted(root)))
    # The engine's mesh export: the library gets the tangents the normal
    # map asks for.
    depsgraph = bpy.context.evaluated_depsgraph_get()
    scene = native.Scene()
    seen = []
    original = engine_export.mesh_attributes

    def spy(*args, **kwargs):
        out = original(*args, **kwargs)
        seen.extend(out)
        return out

    engine_export.mesh_attributes = spy
    try:
        stats = engine_export.export_scene(depsgraph, scene, export.MaterialCache())
    finally:
        engine_export.mesh_attributes = original
    scene.commit()
    kinds = [(name, kind, array.shape) for name, kind, array, _ in seen]
    # The importer names the UV map in its Normal Map node ("UVMap").
    wanted = {name for name, kind in build.attributes if kind == "tangent"}
    check("the mesh export gives the normal map's UV map tangents per corner",
          wanted and all(any(kind == "tangent" and name == w and shape[1:] == (3, 4)
                             for name, kind, shape in kinds) for w in wanted),
          "%s for %s" % (kinds, wanted))
    check("... and the scene commits (%d triangles)" % stats.triangles, stats.triangles > 0)


def case_udim(folder):
    """A tiled (UDIM) image: tile 1001 red, 1002 green, files named
    paint.<UDIM>.png as Blender writes them; the Base Color reads each
    tile's own image at the UV's tile (Blender's numbering), and a UV on no
    tile reads black; the same once the tiles are packed into the .blend and
    their files deleted."""
    for number, colour in ((1001, (1.0, 0.0, 0.0, 1.0)), (1002, (0.0, 1.0, 0.0, 1.0))):
        image = bpy.data.images.new("udim-%d" % number, 4, 4)
        image.pixels.foreach_set(np.tile(colour, 16).astype(np.float32))
        image.filepath_raw = os.path.join(folder, "paint.%d.png" % number)
        image.file_format = "PNG"
        image.save()
    tiled = bpy.data.images.load(os.path.join(folder, "paint.1001.png"))
    tiled.source = "TILED"
    check("UDIM: Blender finds the two tiles", [t.number for t in tiled.tiles] == [1001, 1002],
          str([t.number for t in tiled.tiles]))
    m = new_material("UDIM")
    tree = m.node_tree
    bsdf = surface(m, "ShaderNodeBsdfPrincipled")
    texture = tree.nodes.new("ShaderNodeTexImage")
    texture.image = tiled
    texture.interpolation = "Closest"
    tree.links.new(texture.outputs["Color"], bsdf.inputs[P["base_color"]])
    build = export.compile_material(m)
    check("... no warning", not build.warnings, "; ".join(build.warnings))
    colour = find(build.spec, "lambert" if compat.principled_is_layered() else "disney-diffuse",
                  "color_input")
    got = {uv: tuple(np.round(registers(build, uv=uv)[colour["color_input"]][:3], 6))
           for uv in ((0.5, 0.5), (1.5, 0.5), (0.5, 1.5))} if colour else {}
    expected = {(0.5, 0.5): (1.0, 0.0, 0.0), (1.5, 0.5): (0.0, 1.0, 0.0),
                (0.5, 1.5): (0.0, 0.0, 0.0)}
    check("... tile 1001 red, 1002 green, no tile (1011) black", got == expected, str(got))
    # Packed into the .blend, its files gone: each tile from its packed bytes.
    tiled.pack()
    for number in (1001, 1002):
        os.remove(os.path.join(folder, "paint.%d.png" % number))
    check("UDIM packed: one packed file per tile",
          sorted(e.tile_number for e in tiled.packed_files) == [1001, 1002],
          str([(e.tile_number, e.filepath) for e in tiled.packed_files]))
    build = export.compile_material(m)
    check("... no warning (the files are gone)", not build.warnings, "; ".join(build.warnings))
    colour = find(build.spec, "lambert" if compat.principled_is_layered() else "disney-diffuse",
                  "color_input")
    got = {uv: tuple(np.round(registers(build, uv=uv)[colour["color_input"]][:3], 6))
           for uv in expected} if colour else {}
    check("... the same colours from the packed tiles", got == expected, str(got))


def main():
    sunlit.register()
    try:
        with tempfile.TemporaryDirectory() as folder:
            case_gltf_like()
            case_folding()
            case_groups_mutes_conversions()
            case_ramps_and_curves()
            case_nodes_compile_quietly()
            case_gltf_round_trip(folder)
            case_udim(folder)
    finally:
        sunlit.unregister()


blender_probe.run(lambda checks: main(), "node graphs", CHECKS)
