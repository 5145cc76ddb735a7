"""Run inside Blender: blender -b --factory-startup --python-exit-code 1 -P this.

The add-on against Cycles itself. A white Lambertian plane under a
panorama is rendered lit by the panorama alone, and again after the
add-on's Extract Sun has put the residual map into the world and the
sources into Sun lamps. The brightness (mean luminance) must be the same,
and the panorama's own must be the analytic rho * E_h / pi times the
world's strength. Each case below is one way this used to break:

- basic: one sun, the world's Mapping node rotated (the lamp follows it);
  the lamp's angle is the solar disc's (2 x disc_radius_deg), not the
  detection region's;
- strength: the Background at Strength 2, unlinked and through Value and
  Math nodes; a Strength the add-on cannot evaluate is refused;
- several: three sources give three lamps (and Blender's interior.exr one
  lamp per source);
- restore: Restore removes the lamps, their data and the residual image,
  and leaves a user's own lamp;
- twice: Extract on an extracted world starts from the original map, and
  a user's file with the residual's name is never overwritten;
- failure: an Extract that cannot write its residual leaves the world
  and any earlier extraction as they were;
- reopened: after saving and reopening the file, Restore gives back the
  world's own image data-block.
"""

import hashlib
import math
import os
import sys
import tempfile
import traceback

import bpy
import numpy as np

ROOT = os.environ.get("SUNLIT_ROOT", os.path.join(os.path.dirname(__file__), "..", ".."))
sys.path.insert(0, os.path.join(ROOT, "addon"))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_probe  # noqa: E402
import sunlit  # noqa: E402
from sunlit import compat, extracted, native  # noqa: E402
from sunlit.sun import lighting  # noqa: E402

ALBEDO = 0.8
ROTATION_DEG = 40.0
SUN_RADIUS_DEG = 0.2666  # mean solar semi-diameter (Astronomical Almanac); a lamp takes twice it
INTERIOR = "/usr/share/blender/datafiles/studiolights/world/interior.exr"
LUMA = np.array([0.2126, 0.7152, 0.0722])

# (elevation, azimuth, radius, normal illuminance E_n, colour) of each disc,
# in the unrotated map. The sun's E_n is three times the sky's E_h (pi).
ONE_SUN = [(40.0, 60.0, 2.0, 3 * math.pi, (1.0, 1.0, 1.0))]
SEVERAL = [
    (40.0, 60.0, 2.0, 3 * math.pi, (1.0, 0.97, 0.92)),
    (25.0, 200.0, 1.5, 0.8 * math.pi, (1.0, 0.8, 0.55)),
    (62.0, 300.0, 1.0, 0.4 * math.pi, (1.0, 0.9, 0.75)),
]


def make_panorama(path, discs, width=512):
    """A sky of radiance 1 over a ground of 0.2 (hidden by the plane), with
    uniform discs antialiased by 6 x 6 subsamples per pixel. Returns the
    map's horizontal illuminance (luminance, map units)."""
    height = width // 2
    rgb = np.full((height, width, 3), 1.0, np.float32)
    rgb[height // 2:] = 0.2
    n = 6
    for elevation, azimuth, radius_deg, e_n, colour in discs:
        e, a = math.radians(elevation), math.radians(azimuth)
        centre = np.array([math.cos(e) * math.sin(a), math.cos(e) * math.cos(a), math.sin(e)])
        radius = math.radians(radius_deg)
        cover = np.zeros((height, width))
        weight = np.zeros((height, 1))
        for j in range(n):
            v = (np.arange(height) + (j + 0.5) / n) / height
            el = np.pi * (0.5 - v)[:, None]
            weight += np.cos(el) * n
            for i in range(n):
                u = (np.arange(width) + (i + 0.5) / n) / width
                phi = 2 * np.pi * (0.5 - u)[None, :]
                dot = (np.cos(el) * np.cos(phi) * centre[0] + np.cos(el) * np.sin(phi) * centre[1]
                       + np.sin(el) * centre[2])
                cover += (dot >= math.cos(radius)) * np.cos(el)
        colour = np.array(colour) / (np.array(colour) @ LUMA)  # luminance 1
        radiance = e_n / (2 * math.pi * (1 - math.cos(radius)))
        rgb += (radiance * cover / weight)[..., None] * colour[None, None, :].astype(np.float32)
    image = native.Image.from_array(rgb.astype(np.float32))
    image.write_exr(path)
    return image.horizontal_illuminance()


def set_up_scene(folder):
    """A 200 m white plane seen from above by an orthographic camera; the
    file saved in `folder` so Extract writes its residuals there."""
    scene = bpy.context.scene
    blender_probe.white_plane_from_above(ALBEDO)
    blender_probe.set_cycles(512, 16, 16)
    scene.cycles.max_bounces = 0  # direct light only: the analytic answer
    scene.view_settings.view_transform = "Standard"
    bpy.ops.wm.save_as_mainfile(filepath=os.path.join(folder, "scene.blend"))


def fresh_world(panorama, rotation_deg):
    """A new world showing `panorama`, and no lamp left from an earlier
    case, so each case's figures are its own. Mode OFF: these cases check
    that the lamps carry the map's own energy (test_sun_operators.py checks
    the corrections)."""
    for obj in [o for o in bpy.context.scene.objects if o.type == "LIGHT"]:
        bpy.data.objects.remove(obj, do_unlink=True)
    world = blender_probe.show_world(panorama, rotation_deg)
    world.sunlit.mode = "OFF"
    # Cycles 3.x builds its automatic importance map of the world (the
    # map's own size) in 2-4 s at every render; one at half the map's width
    # still gives the sun's pixel nearly all the sun's samples there (the
    # energy checks below stay within 1%). Cycles 4+ builds its own quickly,
    # and under 5.0 that coarser map lit the plane 1.4% dark: it keeps its own.
    if bpy.app.version < (4, 0, 0):
        world.cycles.sampling_method = "MANUAL"
        world.cycles.sample_map_resolution = 256


def detected(path):
    """The sources the add-on's own settings find in `path`."""
    settings = bpy.context.scene.world.sunlit
    return native.detect(native.Image.load(path), **lighting.detection_overrides(settings))


def background(scene):
    return [n for n in scene.world.node_tree.nodes if n.type == "BACKGROUND"][0]


def texture(scene):
    return [n for n in scene.world.node_tree.nodes if n.type == "TEX_ENVIRONMENT"][0]


def shown_path(scene):
    image = texture(scene).image
    return os.path.normpath(bpy.path.abspath(image.filepath))


def sun_lamps(scene):
    return [o for o in scene.objects if o.type == "LIGHT" and o.data.type == "SUN"]


def added_lamps(scene):
    return [o for o in sun_lamps(scene) if extracted.TAG in o]


def anything_tagged():
    """Data-blocks Extract added that are still in the file."""
    return [block.name for collection in (bpy.data.objects, bpy.data.lights, bpy.data.images)
            for block in collection if extracted.TAG in block]


class Case:
    def __init__(self, name, folder):
        self.name, self.folder, self.checks = name, folder, []
        self.renders = 0

    def check(self, what, ok, detail=""):
        self.checks.append(("%s: %s" % (self.name, what), bool(ok), detail))

    def render(self):
        """Mean luminance of a render of the plane."""
        self.renders += 1
        pixels = blender_probe.render(self.folder, "%s-%d" % (self.name, self.renders))
        return float((pixels @ LUMA).mean())

    def energy_kept(self, before, after, expected):
        """The panorama's render against the analytic figure (Monte Carlo
        noise of 512 samples x 256 pixels is well under 1%), and residual +
        lamps against the panorama (the lamps are nearly noiseless)."""
        print("%s: analytic %.4f, panorama %.4f, after %.4f" % (self.name, expected, before, after))
        self.check("panorama render matches rho E_h / pi x strength",
                   abs(before / expected - 1) < 0.01, "%.4f vs %.4f" % (before, expected))
        self.check("render after matches the panorama's within 1%",
                   abs(after / before - 1) < 0.01, "%.4f vs %.4f" % (after, before))


def case_basic(folder, checks):
    case = Case("basic", folder)
    scene = bpy.context.scene
    panorama = os.path.join(folder, "sunny.exr")
    e_h = make_panorama(panorama, ONE_SUN)
    fresh_world(panorama, ROTATION_DEG)

    assert bpy.ops.sunlit.analyze_world() == {"FINISHED"}
    settings = scene.world.sunlit
    case.check("one source", settings.source_count == 1)
    # World azimuth = map azimuth + rotation (Mapping node, POINT: the map's
    # pixel at d is seen at R_z(-rotation) d, azimuth clockwise from above).
    case.check("sun elevation", abs(settings.sun_elevation - ONE_SUN[0][0]) < 0.2)
    azimuth_error = (settings.sun_azimuth - (ONE_SUN[0][1] + ROTATION_DEG) + 180) % 360 - 180
    case.check("sun azimuth follows the Mapping rotation", abs(azimuth_error) < 0.2)

    before = case.render()
    assert bpy.ops.sunlit.extract_sun() == {"FINISHED"}
    lamps = added_lamps(scene)
    case.check("one Sun lamp", len(lamps) == 1)
    energy = lamps[0].data.energy if lamps else 0.0
    residual = shown_path(scene)
    case.check("world shows the residual, named after the map",
               os.path.basename(residual) == "sunny-sunlit-residual.exr", residual)
    case.check("residual beside the .blend file", os.path.dirname(residual) == folder)
    case.check("... with a relative path", texture(scene).image.filepath.startswith("//"),
               texture(scene).image.filepath)
    shown = extracted.shown(scene.world)
    case.check("the panel sees the extraction", shown is not None
               and shown["original_path"] == panorama)
    found = detected(panorama)
    sun = found.sources[0]
    angle = math.degrees(lamps[0].data.angle) if lamps else 0.0
    case.check("lamp angle is 2 x the source's disc_radius_deg",
               abs(angle - 2 * sun["disc_radius_deg"]) < 1e-4, "%.4f deg" % angle)
    case.check("the sun's lamp angle is the solar disc's (0.533 deg), not the region's",
               sun["is_sun"] and abs(angle - 2 * SUN_RADIUS_DEG) < 1e-3, "%.4f deg" % angle)
    after = case.render()
    case.energy_kept(before, after, ALBEDO * e_h / math.pi)

    assert bpy.ops.sunlit.restore_world() == {"FINISHED"}
    case.check("restore puts the original back", shown_path(scene) == panorama)
    checks += case.checks
    return energy


def case_strength(folder, checks, energy_at_1):
    case = Case("strength", folder)
    scene = bpy.context.scene
    panorama = os.path.join(folder, "sunny.exr")
    e_h = make_panorama(panorama, ONE_SUN)
    fresh_world(panorama, ROTATION_DEG)
    background(scene).inputs["Strength"].default_value = 2.0

    before = case.render()
    assert bpy.ops.sunlit.extract_sun() == {"FINISHED"}
    lamps = added_lamps(scene)
    energy = lamps[0].data.energy if lamps else 0.0
    case.check("Strength 2 doubles the lamp", abs(energy / energy_at_1 - 2) < 1e-6,
               "%.5f vs %.5f" % (energy, energy_at_1))
    after = case.render()
    case.energy_kept(before, after, 2 * ALBEDO * e_h / math.pi)
    assert bpy.ops.sunlit.restore_world() == {"FINISHED"}

    # Strength 2 through nodes: Value 4 x Math 0.5.
    tree = scene.world.node_tree
    value = tree.nodes.new("ShaderNodeValue")
    value.outputs[0].default_value = 4.0
    math_node = tree.nodes.new("ShaderNodeMath")
    math_node.operation = "MULTIPLY"
    math_node.inputs[1].default_value = 0.5
    tree.links.new(value.outputs[0], math_node.inputs[0])
    tree.links.new(math_node.outputs[0], background(scene).inputs["Strength"])
    assert bpy.ops.sunlit.extract_sun() == {"FINISHED"}
    lamps = added_lamps(scene)
    energy = lamps[0].data.energy if lamps else 0.0
    case.check("a Strength of Value x Math = 2 doubles the lamp",
               abs(energy / energy_at_1 - 2) < 1e-6, "%.5f" % energy)
    assert bpy.ops.sunlit.restore_world() == {"FINISHED"}

    # The camera sees another background: a Mix Shader on Light Path's Is
    # Camera Ray. The map still lights the plane, at Strength 2.
    for link in list(background(scene).inputs["Strength"].links):
        tree.links.remove(link)
    background(scene).inputs["Strength"].default_value = 2.0
    light_path = tree.nodes.new("ShaderNodeLightPath")
    for_camera = tree.nodes.new("ShaderNodeBackground")
    for_camera.inputs["Color"].default_value = (0.1, 0.1, 0.1, 1.0)
    mix = tree.nodes.new("ShaderNodeMixShader")
    output = [n for n in tree.nodes if n.type == "OUTPUT_WORLD"][0]
    tree.links.new(light_path.outputs["Is Camera Ray"], mix.inputs["Fac"])
    tree.links.new(background(scene).outputs["Background"], mix.inputs[1])
    tree.links.new(for_camera.outputs["Background"], mix.inputs[2])
    tree.links.new(mix.outputs["Shader"], output.inputs["Surface"])
    before = case.render()
    assert bpy.ops.sunlit.extract_sun() == {"FINISHED"}
    lamps = added_lamps(scene)
    energy = lamps[0].data.energy if lamps else 0.0
    case.check("a Mix Shader on Is Camera Ray: the lighting side's Strength 2",
               abs(energy / energy_at_1 - 2) < 1e-6, "%.5f" % energy)
    after = case.render()
    case.energy_kept(before, after, 2 * ALBEDO * e_h / math.pi)
    assert bpy.ops.sunlit.restore_world() == {"FINISHED"}

    # A Strength that differs between the rays that light the scene: no
    # constant lamp matches it.
    tree.links.new(light_path.outputs["Is Glossy Ray"], background(scene).inputs["Strength"])
    result = bpy.ops.sunlit.extract_sun()
    case.check("a Strength it cannot evaluate is refused", result == {"CANCELLED"})
    case.check("... and nothing is added", not anything_tagged() and shown_path(scene) == panorama)
    checks += case.checks


def case_several(folder, checks):
    """Three sources, a user's own lamp (hidden from the render) named like
    the add-on's, then restore."""
    case = Case("several", folder)
    scene = bpy.context.scene
    panorama = os.path.join(folder, "three.exr")
    e_h = make_panorama(panorama, SEVERAL)
    fresh_world(panorama, 0.0)
    mine = bpy.data.objects.new("Sunlit Sun", bpy.data.lights.new("Sunlit Sun", type="SUN"))
    scene.collection.objects.link(mine)
    mine.hide_render = True

    before = case.render()
    assert bpy.ops.sunlit.extract_sun() == {"FINISHED"}
    count = len(detected(panorama).sources)
    lamps = added_lamps(scene)
    case.check("three sources found", count == 3, "%d" % count)
    case.check("one lamp per source", len(lamps) == count, "%d lamps" % len(lamps))
    after = case.render()
    case.energy_kept(before, after, ALBEDO * e_h / math.pi)
    checks += case.checks

    case = Case("restore", folder)
    assert bpy.ops.sunlit.restore_world() == {"FINISHED"}
    case.check("the original is back", shown_path(scene) == panorama)
    case.check("the lamps, their data and the residual image are gone", not anything_tagged(),
               str(anything_tagged()))
    case.check("the user's own lamp stays", "Sunlit Sun" in scene.objects
               and scene.objects["Sunlit Sun"] == mine and mine.data is not None)
    restored = case.render()
    case.check("render after restore matches the panorama's within 1%",
               abs(restored / before - 1) < 0.01, "%.4f vs %.4f" % (restored, before))
    result = bpy.ops.sunlit.restore_world()
    case.check("a second restore has nothing to do", result == {"CANCELLED"})
    bpy.data.objects.remove(mine, do_unlink=True)
    checks += case.checks


def case_blue_source(folder, checks):
    """A corrupted blue source (RGB 0.136, 0.113, 3.63 in shape) beside a
    white sun: its lamp is a daylight white of its luminance, and Extract
    says so."""
    case = Case("blue source", folder)
    scene = bpy.context.scene
    panorama = os.path.join(folder, "blue.exr")
    make_panorama(panorama, [(40.0, 150.0, 0.6, 600.0, (1.0, 1.0, 1.0)),
                             (25.0, 260.0, 0.6, 300.0, (0.136, 0.113, 3.63))])
    fresh_world(panorama, 0.0)
    assert bpy.ops.sunlit.extract_sun() == {"FINISHED"}
    found = detected(panorama).sources
    blue = [i for i, s in enumerate(found) if not s["colour_plausible"]]
    case.check("the blue source is found and not trusted", len(found) == 2 and len(blue) == 1,
               "%d sources, untrusted %s" % (len(found), blue))
    lamps = {lamp.name: lamp for lamp in added_lamps(scene)}
    lamp = lamps.get("Sunlit Source %d" % (blue[0] + 1)) if blue else None
    colour = tuple(lamp.data.color) if lamp else (0.0, 0.0, 0.0)
    case.check("its lamp is white, not blue", lamp is not None
               and max(colour) - min(colour) < 1e-6, str(colour))
    if blue and lamp:
        luminance = sum(c * w for c, w in zip(found[blue[0]]["irradiance_rgb"], LUMA))
        case.check("its lamp keeps the source's luminance",
                   abs(lamp.data.energy * (np.array(colour) @ LUMA) / luminance - 1) < 1e-5,
                   "%.6g vs %.6g" % (lamp.data.energy, luminance))
    case.check("Extract says so", "implausible" in scene.world.sunlit.report, scene.world.sunlit.report)
    assert bpy.ops.sunlit.restore_world() == {"FINISHED"}
    checks += case.checks


def case_interior(folder, checks):
    """Blender's interior.exr: one lamp per source, the lamps' total equal
    to the sources' (luminance of irradiance_rgb)."""
    case = Case("interior", folder)
    if not os.path.exists(INTERIOR):
        case.check("interior.exr present (package blender-data)", False)
        checks += case.checks
        return
    scene = bpy.context.scene
    fresh_world(INTERIOR, 0.0)
    sources = detected(INTERIOR).sources
    assert bpy.ops.sunlit.extract_sun() == {"FINISHED"}
    lamps = added_lamps(scene)
    case.check("one lamp per source", len(lamps) == len(sources) >= 2,
               "%d lamps, %d sources" % (len(lamps), len(sources)))
    total = sum(np.dot(s["irradiance_rgb"], LUMA) for s in sources)
    lamp_total = sum(lamp.data.energy * np.dot(lamp.data.color, LUMA) for lamp in lamps)
    case.check("the lamps carry all the sources' energy", abs(lamp_total / total - 1) < 1e-5,
               "%.5f vs %.5f" % (lamp_total, total))
    # Its residual keeps remains bright enough to be found again: a second
    # Extract must not see them.
    first = shown_path(scene)
    bpy.ops.sunlit.extract_sun()
    case.check("extracting twice gives the same lamps", len(added_lamps(scene)) == len(sources),
               "%d lamps" % len(added_lamps(scene)))
    case.check("... and the same residual", shown_path(scene) == first, shown_path(scene))
    assert bpy.ops.sunlit.restore_world() == {"FINISHED"}
    case.check("restore leaves nothing", not anything_tagged())
    checks += case.checks


def digest(path):
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def case_twice(folder, checks):
    case = Case("twice", folder)
    scene = bpy.context.scene
    panorama = os.path.join(folder, "again.exr")
    e_h = make_panorama(panorama, SEVERAL)
    # A user's file with the name Extract would choose first.
    taken = os.path.join(folder, "again-sunlit-residual.exr")
    native.Image.from_array(np.full((8, 16, 3), 0.5, np.float32)).write_exr(taken)
    taken_digest = digest(taken)
    fresh_world(panorama, 0.0)

    before = case.render()
    assert bpy.ops.sunlit.extract_sun() == {"FINISHED"}
    first = shown_path(scene)
    first_digest = digest(first)
    count = len(added_lamps(scene))
    energies = sorted(lamp.data.energy for lamp in added_lamps(scene))
    result = bpy.ops.sunlit.extract_sun()
    second = shown_path(scene)
    case.check("a second Extract succeeds", result == {"FINISHED"}, str(result))
    case.check("... with the same lamps", energies == sorted(
        lamp.data.energy for lamp in added_lamps(scene)))
    case.check("the user's file is not overwritten", digest(taken) == taken_digest)
    case.check("the residual takes a free name", first != taken
               and os.path.basename(first) == "again-sunlit-residual-2.exr", first)
    case.check("the second Extract works from the original map: same residual file",
               second == first and digest(second) == first_digest, second)
    case.check("no residual of a residual", "residual-residual" not in second
               and "residual-2-sunlit" not in second)
    lamps = added_lamps(scene)
    case.check("the same lamps, not a second set", len(lamps) == count == len(SEVERAL),
               "%d then %d" % (count, len(lamps)))
    residuals = [i for i in bpy.data.images if extracted.TAG in i]
    case.check("one residual image in the file", len(residuals) == 1, str(residuals))
    after = case.render()
    case.energy_kept(before, after, ALBEDO * e_h / math.pi)
    assert bpy.ops.sunlit.restore_world() == {"FINISHED"}
    case.check("restore after two extractions gives the original", shown_path(scene) == panorama
               and not anything_tagged())
    checks += case.checks


def case_reopened(folder, checks):
    """Extract, save, reopen, Restore: the world gets back its own image
    data-block (with its settings), not a copy, and nothing Extract added
    stays in the file."""
    case = Case("reopened", folder)
    panorama = os.path.join(folder, "kept.exr")
    make_panorama(panorama, ONE_SUN)
    fresh_world(panorama, 0.0)
    scene = bpy.context.scene
    original = texture(scene).image
    original.colorspace_settings.name = "Non-Color"  # a setting of the user's to keep
    name = original.name
    assert bpy.ops.sunlit.extract_sun() == {"FINISHED"}
    path = bpy.data.filepath
    bpy.ops.wm.save_as_mainfile(filepath=path)
    bpy.ops.wm.open_mainfile(filepath=path)
    scene = bpy.context.scene
    case.check("the original image survives saving", name in bpy.data.images)
    assert bpy.ops.sunlit.restore_world() == {"FINISHED"}
    image = texture(scene).image
    case.check("restore gives back the same data-block", image.name == name, image.name)
    case.check("... with its colour space", image.colorspace_settings.name == "Non-Color",
               image.colorspace_settings.name)
    case.check("no copy of it", len([i for i in bpy.data.images
                                     if os.path.normpath(bpy.path.abspath(i.filepath))
                                     == panorama]) == 1)
    case.check("nothing tagged left", not anything_tagged(), str(anything_tagged()))
    texture(scene).image.colorspace_settings.name = compat.linear_colorspace()
    checks += case.checks


def case_failure(folder, checks):
    """An Extract that cannot write its residual changes nothing: not a
    fresh world, not an earlier extraction."""
    case = Case("failure", folder)
    scene = bpy.context.scene
    panorama = os.path.join(folder, "fails.exr")
    make_panorama(panorama, ONE_SUN)
    fresh_world(panorama, 0.0)
    writable = sunlit.operators._output_folder
    missing = os.path.join(folder, "no such folder")
    sunlit.operators._output_folder = lambda: missing
    try:
        try:
            result = bpy.ops.sunlit.extract_sun()
        except RuntimeError as error:  # an ERROR report raises in scripts
            result = str(error)
        case.check("refused", result != {"FINISHED"}, str(result))
        case.check("a fresh world is untouched", shown_path(scene) == panorama
                   and not anything_tagged())
        sunlit.operators._output_folder = writable
        assert bpy.ops.sunlit.extract_sun() == {"FINISHED"}
        residual, lamps = shown_path(scene), len(added_lamps(scene))
        sunlit.operators._output_folder = lambda: missing
        try:
            bpy.ops.sunlit.extract_sun()
        except RuntimeError:
            pass
        case.check("an earlier extraction is untouched", shown_path(scene) == residual
                   and len(added_lamps(scene)) == lamps == 1)
        case.check("no file left behind", not os.path.exists(missing)
                   and not [f for f in os.listdir(folder) if f.startswith(".sunlit-")])
    finally:
        sunlit.operators._output_folder = writable
    assert bpy.ops.sunlit.restore_world() == {"FINISHED"}
    checks += case.checks


def main():
    sunlit.register()
    checks = []
    with tempfile.TemporaryDirectory() as folder:
        folder = os.path.realpath(folder)
        set_up_scene(folder)
        energy_at_1 = case_basic(folder, checks)
        case_strength(folder, checks, energy_at_1)
        case_several(folder, checks)
        case_blue_source(folder, checks)
        case_interior(folder, checks)
        case_twice(folder, checks)
        case_failure(folder, checks)
        case_reopened(folder, checks)
    sunlit.unregister()
    failed = [name for name, ok, _ in checks if not ok]
    for name, ok, detail in checks:
        print("%s %s%s" % ("ok  " if ok else "FAIL", name, " (%s)" % detail if detail else ""))
    print("add-on extract: %d passed, %d failed" % (len(checks) - len(failed), len(failed)))
    if failed:
        sys.exit(1)


try:
    main()
except Exception:
    traceback.print_exc()
    sys.exit(1)
