"""Run inside Blender: blender -b --factory-startup --python-exit-code 1 -P this
(or, for bpy 5.0, python this).

sun.lighting.world_lighting against the library and the CLI on the same
inputs:

- file: Blender's forest.exr behind a Mapping node rotated 30 deg and a
  Background of strength 2; mode OFF gives the lights of
  native.Environment.create on the same file, detection and rotation;
  extract off gives the plain map (no light, the same map power);
- compensate: the lights are OFF's times native.compensate's scale, for
  the fitted sky's ratio (the default), the IES ratio and the fixed 4,
  with the library's kind of panorama;
- reconstruct: the scale, fitted time and azimuth, sky type and pixel of
  `sunlit correct --reconstruct --json` with the same place and time, for
  coordinates with a given offset and fitting, and for a named place with
  the offset from its time zone;
- cache: a second call analyses nothing; a changed parameter analyses
  again; the previous parameters are still cached;
- packed and generated images: pixels read through foreach_get and
  flipped (Blender stores the bottom row first) give the library's own
  result on the same array, and the sun stays above the horizon;
- missing file, no Environment Texture, no nodes: a clear error naming the
  file, or the uniform colour x strength, and Blender keeps running;
- the Image Editor's click to (u, v) conversion against the library's v.
"""

import json
import math
import os
import subprocess
import sys
import tempfile

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import sun_checks  # noqa: E402
from sun_checks import FOREST, relative  # noqa: E402
from sunlit import native, world_hdri  # noqa: E402
from sunlit.sun import lighting  # noqa: E402

ROTATION = 30.0
STRENGTH = 2.0


def forest_world():
    image = bpy.data.images.load(FOREST, check_existing=True)
    w = sun_checks.world(image, ROTATION, STRENGTH, name="forest")
    w.sunlit.mode = "OFF"
    return w


def mapping_rotation(w):
    """The Mapping node's Z rotation as Blender stores it (a float32 in
    radians: 30 deg reads back as 30.0000008)."""
    node = next(n for n in w.node_tree.nodes if n.type == "TEX_ENVIRONMENT")
    return world_hdri.rotation_z_deg(node)


def library_environment(found=None, scale=1.0, rotation=ROTATION):
    with native.Image.load(FOREST) as image:
        return native.Environment.create(image, found, hdri_rotation_deg=rotation,
                                         strength=STRENGTH, source_scale=scale)


def irradiance(environment):
    return np.array([light["irradiance_rgb"] for light in environment.lights])


def case_file(c):
    w = forest_world()
    result = lighting.world_lighting(w)
    image = native.Image.load(FOREST)
    found = native.detect(image, **lighting.detection_overrides(w.sunlit))
    rotation = mapping_rotation(w)
    expected = library_environment(found, rotation=rotation)
    lights, mine = expected.lights, result.environment.lights
    c.check("file: as many lights as the library's", len(mine) == len(lights) >= 1,
            (len(mine), len(lights)))
    c.check("file: the same irradiance (strength 2 included)",
            relative(irradiance(result.environment), irradiance(expected)) < 1e-12)
    source = found.sources[0]
    c.check("file: irradiance = the source's x strength",
            relative(mine[0]["irradiance_rgb"], np.array(source["irradiance_rgb"]) * STRENGTH)
            < 1e-9, (mine[0]["irradiance_rgb"], source["irradiance_rgb"]))
    turned = world_hdri.world_direction(source["direction"], rotation)
    c.check("file: the light comes from the source's direction turned by the Mapping node",
            relative(mine[0]["direction"], turned) < 1e-9, (mine[0]["direction"], turned))
    c.check("file: ... the library's own rotation of it",
            relative(mine[0]["direction"], lights[0]["direction"]) < 1e-12)
    summary = result.summary
    c.check("file: summary mode OFF, scale 1", summary["mode"] == "OFF"
            and summary["scale"] == 1.0)
    elevation, azimuth = native.elevation_azimuth(turned)
    s0 = summary["sources"][0]
    c.check("file: summary direction in the world",
            abs(s0["elevation_deg"] - elevation) < 1e-9 and abs(s0["azimuth_deg"] - azimuth)
            < 1e-9, (s0["elevation_deg"], s0["azimuth_deg"], elevation, azimuth))
    c.check("file: summary flux = the source's E_n, angular size = the disc's diameter",
            s0["flux_lx"] == source["illuminance_normal"]
            and s0["angular_size_deg"] == 2 * source["disc_radius_deg"])
    c.check("file: the world's rotation and strength", summary["rotation_deg"] == rotation
            and abs(rotation - ROTATION) < 1e-5 and summary["strength"] == STRENGTH)
    c.check("file: warnings name the file", all(FOREST in text for text in result.warnings)
            and result.warnings, result.warnings)

    w.sunlit.extract = False
    plain = lighting.world_lighting(w)
    baseline = library_environment(None)
    c.check("extract off: no parallel light", plain.environment.info["light_count"] == 0)
    c.check("extract off: the plain map's power",
            relative(plain.environment.info["map_power"], baseline.info["map_power"]) < 1e-12)
    c.check("extract off: more map power than the residual",
            plain.environment.info["map_power"] > result.environment.info["map_power"])


def case_compensate(c):
    w = forest_world()
    off = irradiance(lighting.world_lighting(w).environment)
    image = native.Image.load(FOREST)
    found = native.detect(image, **lighting.detection_overrides(w.sunlit))
    for ratio, native_ratio in (("FITTED", "fitted"), ("IES", "ies"), ("FIXED_4", 4.0)):
        w.sunlit.mode = "COMPENSATE"
        w.sunlit.compensation_ratio = ratio
        result = lighting.world_lighting(w)
        expected = native.compensate(image, found, ratio=native_ratio)
        c.check("compensate %s: the library's scale (%.4g)" % (ratio, expected["scale"]),
                relative(result.summary["scale"], expected["scale"]) < 1e-12
                and expected["scale"] > 1.0, result.summary["scale"])
        c.check("compensate %s: lights = OFF's x scale" % ratio,
                relative(irradiance(result.environment), off * expected["scale"]) < 1e-9)
        c.check("compensate %s: the target ratio" % ratio,
                relative(result.summary["target_ratio"], expected["target_ratio"]) < 1e-12)
        c.check("compensate %s: corrected sun flux" % ratio,
                relative(result.summary["sun_flux_corrected_lx"],
                         expected["sun_flux_corrected_lx"]) < 1e-12)
        c.check("compensate %s: the kind the library found (daylight_sun)" % ratio,
                result.summary["scene_kind"] == expected["scene_kind"] == "daylight_sun"
                and result.summary["scene_confidence"] == expected["scene_confidence"],
                result.summary["scene_kind"])


def cli_json(*arguments):
    out = subprocess.run([sun_checks.cli(), "correct", FOREST, *arguments, "--json"],
                         check=True, capture_output=True, text=True).stdout
    return json.loads(out)


def case_reconstruct(c):
    w = forest_world()
    off = irradiance(lighting.world_lighting(w).environment)
    s = w.sunlit
    s.mode = "RECONSTRUCT"
    sun_checks.reconstruct_forest_setting(s)
    s.hdri_azimuth_mode, s.hdri_azimuth = "VALUE", 0.0
    s.fit = True
    result = lighting.world_lighting(w)
    expected = cli_json("--reconstruct", "--lat", "48", "--lon", "8", "--time",
                        "2024-09-20T09:00:00+02:00", "--fit", "--sky-pixel", "auto")
    rec = result.summary["reconstruction"]
    c.check("reconstruct (coordinates, fit): the CLI's scale (%.5g)" % expected["scale"],
            relative(result.summary["scale"], expected["scale"]) < 1e-9, result.summary["scale"])
    c.check("reconstruct: lights = OFF's x scale",
            relative(irradiance(result.environment), off * expected["scale"]) < 1e-9)
    c.check("reconstruct: the CLI's fitted time", rec["fitted_time"] == expected["fitted_time"],
            (rec["fitted_time"], expected["fitted_time"]))
    c.check("reconstruct: the CLI's fitted azimuth",
            abs(rec["hdri_azimuth_deg"] - expected["hdri_azimuth_deg"]) < 1e-9)
    c.check("reconstruct: the CLI's sky type and pixel", rec["sky_type"] == expected["sky_type"]
            and abs(rec["sky_pixel"][0] - expected["sky_u"]) < 1e-12
            and abs(rec["sky_pixel"][1] - expected["sky_v"]) < 1e-12)
    c.check("reconstruct: the CLI's corrected flux",
            relative(result.summary["sun_flux_corrected_lx"],
                     expected["sun_flux_corrected_lx"]) < 1e-9)
    sun = result.summary["sources"][0]
    c.check("reconstruct: the source's flux in lux at the calibrated scale (the CLI's %.5g)"
            % expected["sun_flux_measured_lx"],
            relative(sun["flux_lx"], expected["sun_flux_measured_lx"]) < 1e-9
            and relative(sun["flux_corrected_lx"], expected["sun_flux_corrected_lx"]) < 1e-9,
            (sun["flux_lx"], sun["flux_corrected_lx"]))

    # A named place, the offset from its time zone (CEST in June), the
    # Mapping node's rotation as the HDRI azimuth, sky type 12 and a pixel.
    s.location, s.place = "PLACE", "Berlin"
    s.date, s.time = "2024-06-21", "12:00"
    s.utc_offset_mode = "AUTO"
    s.hdri_azimuth_mode = "MAPPING"
    s.fit = False
    s.sky_type = "TYPE_12"
    s.sky_pixel_mode, s.sky_pixel = "PIXEL", (0.73, 0.0889)
    result = lighting.world_lighting(w)
    expected = cli_json("--reconstruct", "--location", "Berlin", "--time", "2024-06-21T12:00:00",
                        "--azimuth", "%.17g" % ROTATION, "--sky-type", "12",
                        "--sky-pixel", "0.73,0.0889")
    rec = result.summary["reconstruction"]
    c.check("reconstruct (place, zone offset): the CLI's offset (+2)",
            expected["utc_offset_hours"] == 2.0 and rec["utc_offset_hours"] == 2.0,
            (rec["utc_offset_hours"], expected["utc_offset_hours"]))
    c.check("reconstruct (place): the CLI's scale (%.5g)" % expected["scale"],
            relative(result.summary["scale"], expected["scale"]) < 1e-6, result.summary["scale"])
    c.check("reconstruct (place): the Mapping rotation as the azimuth",
            abs(rec["hdri_azimuth_deg"] - ROTATION) < 1e-5)
    c.check("reconstruct (place): the given type", rec["sky_type"] == 12)

    s.date = "2024-02-30"
    c.refused("an invalid date is refused", lambda: lighting.world_lighting(w), "2024-02-30",
              world_hdri.WorldHdriError, raised_name="an invalid date is refused, naming it")
    s.date = "2024-06-21"
    s.location = "COORDINATES"
    s.utc_offset_mode = "AUTO"
    c.refused("AUTO offset without a place is refused", lambda: lighting.world_lighting(w),
              "offset", world_hdri.WorldHdriError)


def case_cache(c):
    lighting.clear_cache()
    w = forest_world()
    start = lighting.analysis_count()
    first = lighting.world_lighting(w)
    c.check("cache: the first call analyses once", lighting.analysis_count() == start + 1)
    again = lighting.world_lighting(w)
    c.check("cache: a second call analyses nothing", lighting.analysis_count() == start + 1)
    c.check("cache: ... and gives the same environment", again.environment is first.environment)
    w.sunlit.t1_factor = 40.0
    lighting.world_lighting(w)
    c.check("cache: a changed detection parameter analyses again",
            lighting.analysis_count() == start + 2)
    w.sunlit.t1_factor = 30.0
    lighting.world_lighting(w)
    c.check("cache: going back reuses the earlier analysis",
            lighting.analysis_count() == start + 2)
    w.sunlit.mode = "COMPENSATE"
    lighting.world_lighting(w)
    c.check("cache: a changed mode analyses again", lighting.analysis_count() == start + 3)
    # A second world with the same map and settings shares the analysis.
    other = forest_world()
    other.sunlit.mode = "COMPENSATE"
    lighting.world_lighting(other)
    c.check("cache: another world with the same map and settings shares it",
            lighting.analysis_count() == start + 3)
    # The file changes on disk: a copy whose modification time moves.
    folder = tempfile.mkdtemp()
    path = os.path.join(folder, "copy.exr")
    with native.Image.load(FOREST) as image:
        image.write_exr(path)
    copy = sun_checks.world(bpy.data.images.load(path), ROTATION, STRENGTH, name="copy")
    lighting.world_lighting(copy)
    count = lighting.analysis_count()
    stat = os.stat(path)
    os.utime(path, ns=(stat.st_atime_ns, stat.st_mtime_ns + 10 ** 9))
    lighting.world_lighting(copy)
    c.check("cache: a file changed on disk is analysed again",
            lighting.analysis_count() == count + 1)


def _pixels_world(rgb_top_first, name, pack):
    """A world showing the array as a Blender float image: generated with
    its pixels set (rows bottom first), or packed in the .blend file."""
    height, width = rgb_top_first.shape[:2]
    rgba = np.ones((height, width, 4), np.float32)
    rgba[:, :, :3] = rgb_top_first[::-1]
    if pack:
        folder = tempfile.mkdtemp()
        path = os.path.join(folder, name + ".exr")
        with native.Image.from_array(rgb_top_first) as image:
            image.write_exr(path)
        image = bpy.data.images.load(path)
        image.pack()
        os.unlink(path)  # only the packed copy is left
    else:
        image = bpy.data.images.new(name, width, height, alpha=True, float_buffer=True)
        image.pixels.foreach_set(rgba.ravel())
    w = sun_checks.world(image, 0.0, 1.0, name=name)
    w.sunlit.mode = "OFF"
    return w, image


def case_pixels(c):
    rgb = sun_checks.sun_panorama(elevation=35.0, azimuth=120.0)
    with native.Image.from_array(rgb) as image:
        found = native.detect(image)
        expected = native.Environment.create(image, found)
        expected_lights = expected.lights
    for pack in (False, True):
        kind = "packed" if pack else "generated"
        w, image = _pixels_world(rgb, "pixels-" + kind, pack)
        c.check("%s: Blender calls it %s" % (kind, image.source),
                (image.packed_file is not None) if pack else image.source == "GENERATED")
        result = lighting.world_lighting(w)
        lights = result.environment.lights
        c.check("%s: one light, as the library finds on the array" % kind,
                len(lights) == len(expected_lights) == 1, len(lights))
        if not lights:
            continue
        elevation, azimuth = native.elevation_azimuth(lights[0]["direction"])
        c.check("%s: the sun stays up (rows flipped to top first): %.2f deg" % (kind, elevation),
                abs(elevation - 35.0) < 1.0 and abs(azimuth - 120.0) < 1.0, (elevation, azimuth))
        c.check("%s: the library's irradiance on the same array" % kind,
                relative(lights[0]["irradiance_rgb"], expected_lights[0]["irradiance_rgb"])
                < 1e-5)
        c.check("%s: labelled by the image's name" % kind,
                result.summary["panorama"] == "image '%s'" % image.name)
        count = lighting.analysis_count()
        lighting.world_lighting(w)
        c.check("%s: cached by name and checksum" % kind, lighting.analysis_count() == count)
        flat = np.empty(len(image.pixels), np.float32)
        image.pixels.foreach_get(flat)
        flat[0] += 1.0  # one pixel changes (a packed image is then dirty)
        image.pixels.foreach_set(flat)
        lighting.world_lighting(w)
        c.check("%s: changed pixels are analysed again" % kind,
                lighting.analysis_count() == count + 1)


def case_failures(c):
    # A missing file: the message names it; Blender goes on.
    folder = tempfile.mkdtemp()
    path = os.path.join(folder, "gone.exr")
    with native.Image.from_array(sun_checks.sun_panorama(64)) as image:
        image.write_exr(path)
    blender_image = bpy.data.images.load(path)
    w = sun_checks.world(blender_image, name="missing")
    os.unlink(path)
    c.refused("missing HDRI raises", lambda: lighting.world_lighting(w), path,
              world_hdri.WorldHdriError,
              raised_name="missing HDRI: WorldHdriError naming the file")
    c.refused("missing HDRI: Analyze reports an error", bpy.ops.sunlit.analyze_world, path,
              raised_name="missing HDRI: Analyze reports an error naming the file")

    # No Environment Texture: the Background's colour x strength.
    w = bpy.data.worlds.new("plain")
    bpy.context.scene.world = w
    if bpy.app.version < (5, 0, 0):
        w.use_nodes = True
    background = next(n for n in w.node_tree.nodes if n.type == "BACKGROUND")
    background.inputs["Color"].default_value = (0.2, 0.3, 0.4, 1.0)
    background.inputs["Strength"].default_value = 1.5
    result = lighting.world_lighting(w)
    seen = [result.environment.eval(d) for d in ((0, 0, 1), (1, 0, 0), (0.3, -0.5, -0.8))]
    c.check("no Environment Texture: uniform colour x strength",
            all(relative(rgb, np.array([0.2, 0.3, 0.4]) * 1.5) < 1e-6 for rgb in seen), seen)
    c.check("no Environment Texture: no parallel light",
            result.environment.info["light_count"] == 0)
    c.refused("no Environment Texture: Extract reports an error", bpy.ops.sunlit.extract_sun,
              "Environment Texture", raised_name="no Environment Texture: Extract says so")

    # No nodes at all: black, as Cycles renders a world without an output.
    w.node_tree.nodes.clear()
    result = lighting.world_lighting(w)
    c.check("no nodes: a black environment, no crash",
            result.environment is not None and not result.environment.eval((0, 0, 1)).any())
    c.refused("no nodes: Analyze reports an error", bpy.ops.sunlit.analyze_world,
              "Environment Texture", raised_name="no nodes: Analyze says so")
    if bpy.app.version < (5, 0, 0):
        # Before 5.0 a world may switch its nodes off: its plain colour.
        w.use_nodes = False
        w.color = (0.1, 0.2, 0.05)
        result = lighting.world_lighting(w)
        c.check("use_nodes off (3.4): the world's colour",
                relative(result.environment.eval((0, 0, 1)), [0.1, 0.2, 0.05]) < 1e-6)
    bpy.context.scene.world = None
    result = lighting.world_lighting(None)
    c.check("no world: no environment, a warning", result.environment is None
            and result.warnings)
    c.refused("no world: Analyze reports an error", bpy.ops.sunlit.analyze_world, "no world",
              raised_name="no world: Analyze says so")


def case_image_editor(c):
    width, height = 1024, 512
    # Image space: (0, 0) bottom-left, (1, 1) top-right; v = 0 at the top row.
    uv = lighting.uv_from_image_editor(0.25, 0.75, width, height)
    c.check("click: pixel centre of column 256, row 128 from the top",
            uv == ((256 + 0.5) / width, (128 + 0.5) / height), uv)
    c.check("click outside the image: None",
            lighting.uv_from_image_editor(1.2, 0.5, width, height) is None)
    c.check("click on the top edge: the top row",
            lighting.uv_from_image_editor(0.0, 1.0, width, height) == (0.5 / width, 0.5 / height))
    # Where a Blender image shows the sun, the click gives the library's v.
    rgb = sun_checks.sun_panorama(256, elevation=50.0, azimuth=200.0)
    w, image = _pixels_world(rgb, "click", False)
    flat = np.empty(len(image.pixels), np.float32)
    image.pixels.foreach_get(flat)
    rows, cols = np.nonzero(flat.reshape(128, 256, 4)[:, :, 0] > 100.0)  # bottom row first
    x, y = (cols.mean() + 0.5) / 256, (rows.mean() + 0.5) / 128
    u, v = lighting.uv_from_image_editor(x, y, 256, 128)
    e = math.radians(50.0)
    a = math.radians(200.0)
    eu, ev = native.equirect_uv((math.cos(e) * math.sin(a), math.cos(e) * math.cos(a),
                                 math.sin(e)))
    c.check("click on the sun in the Image Editor: the library's (u, v) of the sun",
            abs(u - eu) < 1.0 / 256 and abs(v - ev) < 1.0 / 128, ((u, v), (eu, ev)))


if __name__ == "__main__":
    sun_checks.Checks("sun lighting").run(case_file, case_compensate, case_reconstruct,
                                          case_cache, case_pixels, case_failures,
                                          case_image_editor)
