"""Reference values of Blender's procedural textures, rendered by Cycles, for
tests/c/test_procedural.c (tests/data/procedural_reference.tsv).

Two modes:

  python3 tests/data/make_procedural_reference.py \
      --blender BLENDER_3_4 --bpy-python PYTHON_WITH_BPY_5_0 [--output TSV]
      runs both Blenders (the second as a Python interpreter with the bpy
      module) on this same file and writes the merged table.

  BLENDER -b --factory-startup --python-exit-code 1 -P THIS -- ROWS.tsv
  PYTHON_WITH_BPY THIS --bpy ROWS.tsv
      (what the first mode runs) renders the textures in that Blender and
      writes its rows.

How a value is measured: one render holds every texture configuration, each
on its own unit plane seen by an orthographic camera, 3 x 3 pixels to a
plane, one sample per pixel, no denoising. The material feeds the texture a
Mapping of the Object coordinates (so points are 3D and away from the
origin) and writes, through Shader AOV Output nodes, the exact vector the
texture received ("co"), its outputs ("fac", "col", "pos") and the
configuration's number ("id"). AOVs are written unweighted by camera rays,
so a pixel holds the float32 value Cycles computed at the point it hit:
there is no need to know where in the pixel the ray went, and no
emission/film scaling rounds the result. (AOVs are written only by a
material with a surface shader, under a transparent film: each material has
an unlit Diffuse BSDF.) The passes are read back from the 32-bit multilayer
OpenEXR through oiiotool (to FITS, plain float32). Needs oiiotool on PATH.

Each row's parameters are read back from the node after being set (Blender
stores socket values as float32 and clamps them to the socket's range), so
the table holds exactly what Cycles used (e.g. Brick's offset frequency 0
reads back 1, the property's minimum).
"""

import os
import struct
import subprocess
import sys
import tempfile

PIXELS_PER_PLANE = 3

# Musgrave types in sunlit__musgrave_texture's numbering (procedural.h).
MUSGRAVE_TYPES = ["FBM", "MULTIFRACTAL", "RIDGED_MULTIFRACTAL", "HYBRID_MULTIFRACTAL",
                  "HETERO_TERRAIN"]
VORONOI_METRICS = ["EUCLIDEAN", "MANHATTAN", "CHEBYCHEV", "MINKOWSKI"]
WAVE_TYPES = ["BANDS", "RINGS"]
WAVE_BANDS = ["X", "Y", "Z", "DIAGONAL"]
WAVE_RINGS = ["X", "Y", "Z", "SPHERICAL"]
WAVE_PROFILES = ["SIN", "SAW", "TRI"]


def configurations(version):
    """(texture, settings, mapping) for this Blender version. settings are
    this script's names; mapping = (location, rotation, scale) of the
    Mapping node that moves the plane's Object coordinates."""
    blender5 = version >= (4, 1, 0)
    maps = [((0.3, -0.2, 0.7), (0.4, 0.3, 0.2), (2.0, 2.0, 2.0)),
            ((-3.7, 1.3, 2.1), (0.9, -0.5, 1.2), (3.0, 2.5, 4.0)),
            ((12.25, -7.5, -4.0), (-0.3, 1.1, 0.6), (1.5, 3.5, 2.0)),
            ((-0.45, 0.6, -1.35), (1.3, 0.2, -0.8), (0.7, 0.9, 1.1))]
    out = []

    def add(texture, settings):
        out.append((texture, settings, maps[len(out) % len(maps)]))

    noise = [dict(scale=5.0, detail=2.0, roughness=0.5, distortion=0.0),
             dict(scale=1.7, detail=0.0, roughness=0.5, distortion=0.0),
             dict(scale=3.1, detail=4.35, roughness=0.62, distortion=0.0),
             dict(scale=2.2, detail=2.0, roughness=0.5, distortion=1.3),
             dict(scale=0.9, detail=7.8, roughness=0.8, distortion=-2.4),
             dict(scale=11.0, detail=15.0, roughness=0.3, distortion=0.4),
             dict(scale=4.0, detail=1.5, roughness=0.0, distortion=0.0),
             dict(scale=6.5, detail=3.0, roughness=1.0, distortion=0.0)]
    for s in noise:
        add("noise", dict(s, lacunarity=2.0, normalize=1))
    if blender5:
        for s in [dict(scale=5.0, detail=2.0, roughness=0.5, lacunarity=2.0, distortion=0.0,
                       normalize=0),
                  dict(scale=2.4, detail=3.6, roughness=0.55, lacunarity=2.7, distortion=0.0,
                       normalize=1),
                  dict(scale=2.4, detail=3.6, roughness=0.55, lacunarity=2.7, distortion=0.0,
                       normalize=0),
                  dict(scale=1.3, detail=5.25, roughness=0.7, lacunarity=1.45, distortion=0.8,
                       normalize=1),
                  dict(scale=3.3, detail=2.5, roughness=0.4, lacunarity=3.5, distortion=-0.6,
                       normalize=0),
                  dict(scale=7.0, detail=1.0, roughness=0.5, lacunarity=0.0, distortion=0.0,
                       normalize=1)]:
            add("noise", s)

    for metric in range(4):
        for randomness, scale, exponent in [(1.0, 5.0, 0.5), (0.35, 2.3, 1.5),
                                            (0.8, 7.1, 2.0)]:
            if metric != 3 and exponent != 0.5:
                exponent = 0.5
            add("voronoi_f1", dict(scale=scale, randomness=randomness, exponent=exponent,
                                   metric=metric))
    add("voronoi_f1", dict(scale=4.0, randomness=0.0, exponent=0.5, metric=0))
    add("voronoi_f1", dict(scale=3.0, randomness=1.0, exponent=4.0, metric=3))

    wave = []
    for wave_type in range(2):
        for direction in range(4):
            profile = (direction + wave_type) % 3
            wave.append(dict(type=wave_type, direction=direction, profile=profile, scale=5.0,
                             distortion=0.0, detail=2.0, detail_scale=1.0,
                             detail_roughness=0.5, phase=0.0))
    wave += [dict(type=0, direction=3, profile=0, scale=2.7, distortion=3.5, detail=2.0,
                  detail_scale=1.3, detail_roughness=0.5, phase=0.7),
             dict(type=1, direction=3, profile=1, scale=1.9, distortion=-6.0, detail=4.6,
                  detail_scale=2.2, detail_roughness=0.75, phase=-1.4),
             dict(type=0, direction=0, profile=2, scale=3.3, distortion=1.5, detail=0.0,
                  detail_scale=0.6, detail_roughness=0.5, phase=2.5),
             dict(type=1, direction=2, profile=0, scale=0.8, distortion=10.0, detail=8.25,
                  detail_scale=4.0, detail_roughness=0.35, phase=0.0)]
    for s in wave:
        add("wave", s)

    grey = (0.8, 0.8, 0.8)
    dark = (0.2, 0.2, 0.2)
    black = (0.0, 0.0, 0.0)
    for s in [dict(color1=grey, color2=dark, mortar=black, scale=5.0, mortar_size=0.02,
                   mortar_smooth=0.1, bias=0.0, brick_width=0.5, row_height=0.25, offset=0.5,
                   offset_frequency=2, squash=1.0, squash_frequency=2),
              dict(color1=(0.9, 0.3, 0.1), color2=(0.2, 0.5, 0.7), mortar=(0.6, 0.6, 0.55),
                   scale=3.0, mortar_size=0.06, mortar_smooth=0.0, bias=0.3, brick_width=0.7,
                   row_height=0.3, offset=0.25, offset_frequency=3, squash=0.6,
                   squash_frequency=2),
              dict(color1=(0.1, 0.7, 0.2), color2=(0.95, 0.9, 0.1), mortar=(0.05, 0.0, 0.3),
                   scale=8.0, mortar_size=0.1, mortar_smooth=0.8, bias=-0.4, brick_width=0.45,
                   row_height=0.2, offset=0.7, offset_frequency=1, squash=1.8,
                   squash_frequency=3),
              dict(color1=(0.5, 0.4, 0.3), color2=(0.1, 0.2, 0.9), mortar=(1.0, 1.0, 1.0),
                   scale=2.0, mortar_size=0.12, mortar_smooth=1.0, bias=0.9, brick_width=1.1,
                   row_height=0.4, offset=0.0, offset_frequency=2, squash=1.0,
                   squash_frequency=1),
              dict(color1=grey, color2=dark, mortar=(0.3, 0.1, 0.1), scale=6.0,
                   mortar_size=0.05, mortar_smooth=0.3, bias=-1.0, brick_width=0.3,
                   row_height=0.15, offset=0.5, offset_frequency=0, squash=2.0,
                   squash_frequency=2)]:
        add("brick", s)

    if not blender5:
        for musgrave_type in range(5):
            for scale, detail, dimension, lacunarity, offset, gain in [
                    (5.0, 2.0, 2.0, 2.0, 0.0, 1.0),
                    (2.3, 5.4, 1.2, 2.6, 0.8, 1.7),
                    (3.7, 3.0, 0.6, 1.8, 1.1, 0.7)]:
                add("musgrave", dict(type=musgrave_type, scale=scale, detail=detail,
                                     dimension=dimension, lacunarity=lacunarity, offset=offset,
                                     gain=gain))
    return out


# ---- inside Blender ----

def socket(node, *names):
    for name in names:
        if name in node.inputs:
            return node.inputs[name]
    raise KeyError("%s has none of the inputs %s" % (node.bl_idname, names))


def output(node, *names):
    for name in names:
        if name in node.outputs:
            return node.outputs[name]
    raise KeyError("%s has none of the outputs %s" % (node.bl_idname, names))


def set_input(node, value, *names):
    """Sets a socket and returns the float32 value Blender stored."""
    s = socket(node, *names)
    s.default_value = value
    return s.default_value


def exponent(voronoi, settings):
    """The Voronoi node's Exponent (Blender 5.0 lists the socket only for
    the Minkowski metric, the only one that uses it)."""
    if "Exponent" in voronoi.inputs:
        return set_input(voronoi, settings["exponent"], "Exponent")
    if settings["metric"] == 3:
        raise KeyError("no Exponent input with the Minkowski metric")
    return settings["exponent"]


def build_texture(nodes, texture, settings):
    """The texture node, its outputs {aov: socket} and the values it uses,
    in the order of the row's parameter column (test_procedural.c)."""
    if texture == "noise":
        node = nodes.new("ShaderNodeTexNoise")
        node.noise_dimensions = "3D"
        if hasattr(node, "noise_type"):
            node.noise_type = "FBM"
        values = [set_input(node, settings["scale"], "Scale"),
                  set_input(node, settings["detail"], "Detail"),
                  set_input(node, settings["roughness"], "Roughness")]
        if "Lacunarity" in node.inputs:
            values.append(set_input(node, settings["lacunarity"], "Lacunarity"))
        else:
            values.append(2.0)
        values.append(set_input(node, settings["distortion"], "Distortion"))
        if "Normalize" in node.inputs:
            node.inputs["Normalize"].default_value = bool(settings["normalize"])
            values.append(int(node.inputs["Normalize"].default_value))
        elif hasattr(node, "normalize"):
            node.normalize = bool(settings["normalize"])
            values.append(int(node.normalize))
        else:
            values.append(1)
        outs = {"fac": output(node, "Fac"), "col": output(node, "Color")}
    elif texture == "voronoi_f1":
        node = nodes.new("ShaderNodeTexVoronoi")
        node.voronoi_dimensions = "3D"
        node.feature = "F1"
        node.distance = VORONOI_METRICS[settings["metric"]]
        if hasattr(node, "normalize"):
            node.normalize = False
        if "Detail" in node.inputs:
            node.inputs["Detail"].default_value = 0.0
        values = [set_input(node, settings["scale"], "Scale"),
                  set_input(node, settings["randomness"], "Randomness"),
                  exponent(node, settings),
                  settings["metric"]]
        outs = {"fac": output(node, "Distance"), "col": output(node, "Color"),
                "pos": output(node, "Position")}
    elif texture == "wave":
        node = nodes.new("ShaderNodeTexWave")
        node.wave_type = WAVE_TYPES[settings["type"]]
        node.bands_direction = WAVE_BANDS[settings["direction"]]
        node.rings_direction = WAVE_RINGS[settings["direction"]]
        node.wave_profile = WAVE_PROFILES[settings["profile"]]
        values = [settings["type"], settings["direction"], settings["profile"],
                  set_input(node, settings["scale"], "Scale"),
                  set_input(node, settings["distortion"], "Distortion"),
                  set_input(node, settings["detail"], "Detail"),
                  set_input(node, settings["detail_scale"], "Detail Scale"),
                  set_input(node, settings["detail_roughness"], "Detail Roughness"),
                  set_input(node, settings["phase"], "Phase Offset")]
        outs = {"fac": output(node, "Fac"), "col": output(node, "Color")}
    elif texture == "brick":
        node = nodes.new("ShaderNodeTexBrick")
        values = []
        for key, name in (("color1", "Color1"), ("color2", "Color2"), ("mortar", "Mortar")):
            stored = set_input(node, tuple(settings[key]) + (1.0,), name)
            values += [stored[0], stored[1], stored[2]]
        values += [set_input(node, settings["scale"], "Scale"),
                   set_input(node, settings["mortar_size"], "Mortar Size"),
                   set_input(node, settings["mortar_smooth"], "Mortar Smooth"),
                   set_input(node, settings["bias"], "Bias"),
                   set_input(node, settings["brick_width"], "Brick Width"),
                   set_input(node, settings["row_height"], "Row Height")]
        node.offset = settings["offset"]
        node.offset_frequency = settings["offset_frequency"]
        node.squash = settings["squash"]
        node.squash_frequency = settings["squash_frequency"]
        values += [node.offset, node.offset_frequency, node.squash, node.squash_frequency]
        outs = {"fac": output(node, "Fac"), "col": output(node, "Color")}
    elif texture == "musgrave":
        node = nodes.new("ShaderNodeTexMusgrave")
        node.musgrave_dimensions = "3D"
        node.musgrave_type = MUSGRAVE_TYPES[settings["type"]]
        values = [settings["type"],
                  set_input(node, settings["scale"], "Scale"),
                  set_input(node, settings["detail"], "Detail"),
                  set_input(node, settings["dimension"], "Dimension"),
                  set_input(node, settings["lacunarity"], "Lacunarity"),
                  set_input(node, settings["offset"], "Offset"),
                  set_input(node, settings["gain"], "Gain")]
        outs = {"fac": node.outputs[0]}
    else:
        raise ValueError(texture)
    return node, outs, values


def aov_output(nodes, links, name, source):
    aov = nodes.new("ShaderNodeOutputAOV")
    if hasattr(aov, "aov_name"):
        aov.aov_name = name
    else:
        aov.name = name
    if source.type in ("VALUE", "INT"):
        links.new(source, aov.inputs["Value"])
    else:
        links.new(source, aov.inputs["Color"])


def render_rows(rows_path):
    import bpy

    version = tuple(bpy.app.version)
    configs = configurations(version)
    columns = 8
    rows = (len(configs) + columns - 1) // columns

    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.render.engine = "CYCLES"
    scene.cycles.device = "CPU"
    scene.cycles.samples = 1
    scene.cycles.use_adaptive_sampling = False
    scene.cycles.use_denoising = False
    scene.cycles.pixel_filter_type = "BOX"
    scene.cycles.filter_width = 0.01
    scene.render.resolution_x = columns * PIXELS_PER_PLANE
    scene.render.resolution_y = rows * PIXELS_PER_PLANE
    scene.render.resolution_percentage = 100
    # AOVs are written by camera rays of a transparent film only
    # (svm_node_aov_check in kernel/svm/aov.h).
    scene.render.film_transparent = True
    settings = scene.render.image_settings
    if hasattr(settings, "media_type"):
        settings.media_type = "MULTI_LAYER_IMAGE"
    settings.file_format = "OPEN_EXR_MULTILAYER"
    settings.color_depth = "32"
    settings.exr_codec = "ZIP"

    view_layer = scene.view_layers[0]
    for name, kind in (("co", "COLOR"), ("fac", "VALUE"), ("col", "COLOR"), ("pos", "COLOR"),
                       ("id", "VALUE")):
        aov = view_layer.aovs.add()
        aov.name = name
        aov.type = kind

    camera_data = bpy.data.cameras.new("camera")
    camera_data.type = "ORTHO"
    camera_data.ortho_scale = float(max(columns, rows))
    camera = bpy.data.objects.new("camera", camera_data)
    camera.location = (columns / 2.0, rows / 2.0, 10.0)
    scene.collection.objects.link(camera)
    scene.camera = camera

    mesh = bpy.data.meshes.new("plane")
    mesh.from_pydata([(-0.5, -0.5, 0.0), (0.5, -0.5, 0.0), (0.5, 0.5, 0.0), (-0.5, 0.5, 0.0)],
                     [], [(0, 1, 2, 3)])
    mesh.update()
    described = []
    for index, (texture, config, mapping) in enumerate(configs):
        material = bpy.data.materials.new("m%d" % index)
        material.use_nodes = True
        tree = material.node_tree
        nodes, links = tree.nodes, tree.links
        for node in list(nodes):
            if node.bl_idname != "ShaderNodeOutputMaterial":
                nodes.remove(node)
        # A surface shader: without one Cycles skips the material, AOVs
        # included (no light in the scene, so it renders black).
        surface = nodes.new("ShaderNodeBsdfDiffuse")
        material_output = [n for n in nodes if n.bl_idname == "ShaderNodeOutputMaterial"][0]
        links.new(surface.outputs["BSDF"], material_output.inputs["Surface"])
        coords = nodes.new("ShaderNodeTexCoord")
        mapping_node = nodes.new("ShaderNodeMapping")
        mapping_node.vector_type = "POINT"
        mapping_node.inputs["Location"].default_value = mapping[0]
        mapping_node.inputs["Rotation"].default_value = mapping[1]
        mapping_node.inputs["Scale"].default_value = mapping[2]
        links.new(coords.outputs["Object"], mapping_node.inputs["Vector"])
        node, outs, values = build_texture(nodes, texture, config)
        links.new(mapping_node.outputs["Vector"], node.inputs["Vector"])
        aov_output(nodes, links, "co", mapping_node.outputs["Vector"])
        for name, source in outs.items():
            aov_output(nodes, links, name, source)
        ident = nodes.new("ShaderNodeValue")
        ident.outputs[0].default_value = float(index + 1)
        aov_output(nodes, links, "id", ident.outputs[0])

        plane = bpy.data.objects.new("p%d" % index, mesh.copy())
        plane.data.materials.append(material)
        plane.location = (index % columns + 0.5, rows - 1 - index // columns + 0.5, 0.0)
        scene.collection.objects.link(plane)
        described.append((texture, values, list(outs)))

    names = ["co.R", "co.G", "co.B", "fac.X", "col.R", "col.G", "col.B", "pos.R", "pos.G",
             "pos.B", "id.X"]
    with tempfile.TemporaryDirectory(prefix="procedural_reference_") as work:
        exr = os.path.join(work, "render.exr")
        scene.render.filepath = exr
        bpy.ops.render.render(write_still=True)
        pixels = read_channels(exr, ["ViewLayer." + name for name in names])

    label = "%d.%d.%d" % version
    seen = set()
    with open(rows_path, "w") as f:
        for pixel in pixels:
            ident = int(round(pixel[10]))
            if ident <= 0:
                continue
            seen.add(ident)
            texture, values, outs = described[ident - 1]
            outputs = [pixel[3]]
            if "col" in outs:
                outputs += pixel[4:7]
            if "pos" in outs:
                outputs += pixel[7:10]
            if texture == "brick":  # the function's order: colour, then fac
                outputs = outputs[1:] + outputs[:1]
            f.write("\t".join([label, texture, " ".join(number(v) for v in pixel[0:3]),
                               " ".join(number(v) for v in values),
                               " ".join(number(v) for v in outputs)]) + "\n")
    if len(seen) != len(described):
        raise RuntimeError("%d of %d configurations rendered" % (len(seen), len(described)))


def number(value):
    """Shortest text that reads back as the same float32 (repr of the
    double of a float32 round-trips; integers print as integers)."""
    if isinstance(value, (bool, int)):
        return str(int(value))
    f32 = struct.unpack("<f", struct.pack("<f", value))[0]
    if f32 == int(f32) and abs(f32) < 1e7:
        return str(int(f32))
    for digits in range(6, 10):
        text = "%.*g" % (digits, f32)
        if struct.unpack("<f", struct.pack("<f", float(text)))[0] == f32:
            return text
    return repr(f32)


def read_fits(path):
    """The float32 values of a FITS file oiiotool wrote: NAXIS1 channels
    interleaved, big-endian, after a header of 80-character cards."""
    with open(path, "rb") as f:
        data = f.read()
    axes = {}
    for i in range(0, len(data) - 80, 80):
        card = data[i:i + 80].decode("ascii", "replace")
        key = card[:8].strip()
        if key in ("NAXIS1", "NAXIS2", "NAXIS3"):
            axes[key] = int(card[10:].split("/")[0])
        if key == "END":
            break
    channels = axes["NAXIS1"] if "NAXIS3" in axes else 1
    count = axes["NAXIS1"] * axes["NAXIS2"] * axes.get("NAXIS3", 1)
    values = struct.unpack(">%df" % count, data[len(data) - 4 * count:])
    return channels, values


def read_channels(exr, names):
    """The named channels of every pixel of the multilayer EXR, as a list of
    tuples (in no particular pixel order: a row is told by its "id"),
    through oiiotool: it copies each part (Blender 3.x writes one part with
    every pass, 5.0 one part per pass) to a FITS file, plain float32."""
    info = subprocess.run(["oiiotool", "--info", "-v", "-a", exr], check=True,
                          capture_output=True, text=True).stdout
    parts = [line.split(":", 1)[1].strip().split(", ")
             for line in info.splitlines() if line.strip().startswith("channel list:")]
    columns = {}
    for index, part in enumerate(parts):
        fits = "%s_%d.fits" % (exr[:-4], index)
        select = ["--subimage", str(index)] if len(parts) > 1 else []
        subprocess.run(["oiiotool", exr] + select + ["-d", "float", "-o", fits], check=True)
        channels, values = read_fits(fits)
        if channels != len(part):
            raise RuntimeError("part %d: %d channels, expected %s" % (index, channels, part))
        for c, name in enumerate(part):
            columns[name] = values[c::channels]
    missing = [name for name in names if name not in columns]
    if missing:
        raise RuntimeError("the render has no %s" % missing)
    return list(zip(*(columns[name] for name in names)))


# ---- the merge ----

HEADER = """\
# Reference values of Blender's procedural textures, as Cycles renders them.
# Produced by tests/data/make_procedural_reference.py (which says how) with
# Debian's blender {v34} and the PyPI bpy module {v50}: every value is the
# float32 Cycles computed (CPU kernel), read from Shader AOV outputs of a
# one-sample render, for the texture-space point Cycles passed the texture.
# Read by tests/c/test_procedural.c.
#
# Columns (tab-separated; lists space-separated, in the order of the
# arguments and outputs of the functions in native/src/shading/procedural.h):
#   blender   the version that rendered the row
#   texture   noise | voronoi_f1 | wave | brick | musgrave
#   point     x y z: the texture's Vector input
#   params    noise:      scale detail roughness lacunarity distortion normalize
#             voronoi_f1: scale randomness exponent metric
#             wave:       type direction profile scale distortion detail
#                         detail_scale detail_roughness phase
#             brick:      color1(3) color2(3) mortar(3) scale mortar_size
#                         mortar_smooth bias brick_width row_height offset
#                         offset_frequency squash squash_frequency
#             musgrave:   type scale detail dimension lacunarity offset gain
#   outputs   noise:      fac r g b
#             voronoi_f1: distance r g b x y z (colour, position)
#             wave:       fac r g b (r = g = b = fac)
#             brick:      r g b fac
#             musgrave:   fac
"""


def main():
    args = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else sys.argv[1:]
    try:
        import bpy  # noqa: F401
        inside_blender = True
    except ImportError:
        inside_blender = False
    if inside_blender:
        if args and args[0] == "--bpy":
            args = args[1:]
        render_rows(args[0])
        return
    import argparse
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--blender", required=True, help="Blender 3.4 executable")
    parser.add_argument("--bpy-python", required=True,
                        help="a Python interpreter that imports bpy 5.0")
    parser.add_argument("--output", default=os.path.join(os.path.dirname(
        os.path.abspath(__file__)), "procedural_reference.tsv"))
    options = parser.parse_args(args)
    parts, versions = [], []
    work_directory = tempfile.TemporaryDirectory(prefix="procedural_reference_")
    work = work_directory.name
    for command, part in (
            ([options.blender, "-b", "--factory-startup", "--python-exit-code", "1", "-P",
              os.path.abspath(__file__), "--"], os.path.join(work, "a.tsv")),
            ([options.bpy_python, os.path.abspath(__file__), "--bpy"],
             os.path.join(work, "b.tsv"))):
        subprocess.run(command + [part], check=True)
        with open(part) as f:
            lines = f.readlines()
        parts.append(lines)
        versions.append(lines[0].split("\t")[0])
    with open(options.output, "w") as f:
        f.write(HEADER.format(v34=versions[0], v50=versions[1]))
        for lines in parts:
            f.writelines(lines)


if __name__ == "__main__":
    main()
