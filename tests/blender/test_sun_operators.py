"""Run inside Blender: blender -b --factory-startup --python-exit-code 1 -P this
(or, for bpy 5.0, python this).

The sun panel's operators, headless, on Blender's forest.exr (a sun
through leaves that the map underestimates about 30-fold):

- Analyze fills the read-outs the panel shows with the library's figures
  (sources in the world frame, fluxes, sun:sky ratio and target, dynamic
  range, warnings, suggested sky pixels); a second Analyze analyses
  nothing (the cache);
- Extract Sun with mode OFF gives the lamp the source's own energy; with
  COMPENSATE the lamp's strength is OFF's times native.compensate's scale
  (the fitted sky's ratio, the default; IES; 4:1);
  with RECONSTRUCT times the scale `sunlit correct --reconstruct` gives;
  Restore brings the original map back and removes the lamp;
- the sky pixel: a suggested one chosen by index, one typed as u, v, and
  refusals of an index or a pixel that does not exist;
- the panel draws (every sub-panel's draw() runs without error);
- after a reconstruction with the fit, Turn World to Fitted Azimuth moves
  the sun onto the model sun's azimuth (with a Mapping node, and with none:
  one is added).
"""

import json
import os
import subprocess
import sys
import tempfile

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import sun_checks  # noqa: E402
from sun_checks import FOREST, LUMA, relative  # noqa: E402
from sunlit import extracted, native  # noqa: E402
from sunlit.sun import lighting  # noqa: E402

ROTATION = 30.0
STRENGTH = 1.5


def forest_world(mode):
    image = bpy.data.images.load(FOREST, check_existing=True)
    w = sun_checks.world(image, ROTATION, STRENGTH, name="forest-" + mode.lower())
    w.sunlit.mode = mode
    return w


def detected(w):
    image = native.Image.load(FOREST)
    return image, native.detect(image, **lighting.detection_overrides(w.sunlit))


def sun_lamps():
    return [o for o in bpy.context.scene.objects if o.type == "LIGHT" and extracted.TAG in o]


def case_analyze(c):
    w = forest_world("COMPENSATE")
    lighting.clear_cache()
    count = lighting.analysis_count()
    c.check("Analyze finishes", bpy.ops.sunlit.analyze_world() == {"FINISHED"})
    c.check("Analyze analysed once", lighting.analysis_count() == count + 1)
    s = w.sunlit
    image, found = detected(w)
    analysis = native.analyze(image, found)
    compensation = native.compensate(image, found, ratio="fitted")  # the default Ratio
    source = found.sources[0]
    c.check("read-out: one source, the sun", s.source_count == 1 == len(s.sources)
            and s.sources[0].is_sun)
    c.check("read-out: the source's flux (E_n, lux)",
            relative(s.sources[0].flux_lx, source["illuminance_normal"]) < 1e-6)
    c.check("read-out: corrected flux = flux x scale",
            relative(s.sources[0].flux_corrected_lx,
                     source["illuminance_normal"] * compensation["scale"]) < 1e-6)
    c.check("read-out: angular size = the disc's diameter",
            relative(s.sources[0].angular_size, 2 * source["disc_radius_deg"]) < 1e-6)
    c.check("read-out: azimuth in the world = image azimuth + Mapping rotation",
            abs((s.sun_azimuth - source["azimuth_deg"] - ROTATION + 180.0) % 360.0 - 180.0)
            < 1e-3, (s.sun_azimuth, source["azimuth_deg"]))
    c.check("read-out: elevation", abs(s.sun_elevation - source["elevation_deg"]) < 1e-4)
    c.check("read-out: sun:sky ratio", relative(s.sun_sky_ratio, analysis["sun_sky_ratio"])
            < 1e-6)
    c.check("read-out: its target (the fitted sky's)",
            relative(s.target_ratio, compensation["target_ratio"]) < 1e-6)
    c.check("read-out: measured and corrected sun flux",
            relative(s.sun_flux_measured, compensation["sun_flux_measured_lx"]) < 1e-6
            and relative(s.sun_flux_corrected, compensation["sun_flux_corrected_lx"]) < 1e-6)
    c.check("read-out: dynamic range", relative(s.dynamic_range, analysis["dynamic_range"])
            < 1e-6)
    c.check("read-out: warnings, with their text",
            any("sky_obstructed" in w_.text and "open" in w_.text for w_ in s.warnings),
            [w_.text for w_ in s.warnings])
    c.check("read-out: suggested sky pixels", len(s.suggested_pixels) >= 1)
    c.check("Analyze again analyses nothing", bpy.ops.sunlit.analyze_world() == {"FINISHED"}
            and lighting.analysis_count() == count + 1)
    c.check("Analyze with extract off still analyses (read-outs asked for)",
            _with(w, "extract", False, bpy.ops.sunlit.analyze_world) == {"FINISHED"}
            and s.source_count == 1)

    # The panel's draw() runs (headless: call it on a stand-in layout).
    drawn = _draw_panels(w)
    c.check("the sun panel and its sub-panels draw", drawn == 4, drawn)

    # The sky pixel: a suggestion by index, one typed, refusals.
    first = s.suggested_pixels[0]
    c.check("use suggested sky pixel 0", bpy.ops.sunlit.use_sky_pixel(index=0) == {"FINISHED"}
            and s.sky_pixel_mode == "PIXEL"
            and tuple(s.sky_pixel) == (np.float32(first.u), np.float32(first.v)))
    c.refused("use sky pixel 99 is refused", lambda: bpy.ops.sunlit.use_sky_pixel(index=99), "99")
    c.check("pick sky pixel (0.3, 0.2)", bpy.ops.sunlit.pick_sky_pixel(u=0.3, v=0.2)
            == {"FINISHED"} and abs(s.sky_pixel[0] - 0.3) < 1e-6
            and abs(s.sky_pixel[1] - 0.2) < 1e-6)
    c.refused("pick without a pixel or an Image Editor is refused", bpy.ops.sunlit.pick_sky_pixel,
              "outside", raised_name="pick without a pixel is refused")


def _with(block, name, value, call):
    old = getattr(block.sunlit, name)
    setattr(block.sunlit, name, value)
    try:
        return call()
    finally:
        setattr(block.sunlit, name, old)


class _Layout:
    """Enough of UILayout for the panels' draw() to run headless."""

    def __getattr__(self, name):
        return self._call

    def _call(self, *args, **kwargs):
        return _Layout()

    def __setattr__(self, name, value):
        pass


class _Context:
    def __init__(self, w):
        self.world = w
        self.scene = bpy.context.scene
        self.view_layer = bpy.context.view_layer  # the Sun Light Group's list


def _draw_panels(w):
    from sunlit.sun import panel
    drawn = 0
    context = _Context(w)
    w.sunlit.mode = "RECONSTRUCT"
    for cls in panel._classes:
        if hasattr(cls, "poll") and not cls.poll(context):
            continue
        cls.draw(_Stub(), context)
        drawn += 1
    w.sunlit.mode = "COMPENSATE"
    return drawn


class _Stub:
    layout = _Layout()


def lamp_strength(mode, extra=None):
    """Extract with `mode` on a new world; the lamp's strength x luminance
    of its colour (Cycles' irradiance luminance), then Restore."""
    w = forest_world(mode)
    if extra:
        extra(w.sunlit)
    result = bpy.ops.sunlit.extract_sun()
    lamps = sun_lamps()
    value = None
    if result == {"FINISHED"} and len(lamps) == 1:
        data = lamps[0].data
        value = data.energy * float(np.dot(LUMA, data.color))
    restored = bpy.ops.sunlit.restore_world() == {"FINISHED"}
    return w, value, restored


def case_extract(c):
    w, off, restored = lamp_strength("OFF")
    image, found = detected(w)
    source = found.sources[0]
    own = float(np.dot(LUMA, source["irradiance_rgb"])) * STRENGTH
    c.check("Extract OFF: the lamp carries the source's energy x strength (%.5g)" % own,
            off is not None and relative(off, own) < 1e-5, off)
    c.check("Extract OFF: Restore", restored and not sun_lamps()
            and w.node_tree.nodes["Environment Texture"].image.filepath == FOREST)

    w, compensated, restored = lamp_strength("COMPENSATE")
    scale = native.compensate(image, found, ratio="fitted")["scale"]
    c.check("Extract COMPENSATE: the lamp x native.compensate's scale (%.4g)" % scale,
            compensated is not None and relative(compensated, own * scale) < 1e-5
            and scale > 10.0, (compensated, own * scale))
    c.check("Extract COMPENSATE: read-outs kept", relative(w.sunlit.scale, scale) < 1e-6)
    c.check("Extract COMPENSATE: Restore removes the lamp", restored and not sun_lamps())

    w, ies, restored = lamp_strength("COMPENSATE",
                                     lambda s: setattr(s, "compensation_ratio", "IES"))
    scale_ies = native.compensate(image, found, ratio="ies")["scale"]
    c.check("Extract COMPENSATE IES: x %.4g" % scale_ies,
            ies is not None and relative(ies, own * scale_ies) < 1e-5, (ies, own * scale_ies))

    w, fixed, restored = lamp_strength("COMPENSATE",
                                       lambda s: setattr(s, "compensation_ratio", "FIXED_4"))
    scale4 = native.compensate(image, found, ratio=4.0)["scale"]
    c.check("Extract COMPENSATE 4:1: x %.4g" % scale4,
            fixed is not None and relative(fixed, own * scale4) < 1e-5, (fixed, own * scale4))

    def place(s):
        sun_checks.reconstruct_forest_setting(s)
        s.fit = True

    w, reconstructed, restored = lamp_strength("RECONSTRUCT", place)
    out = subprocess.run([sun_checks.cli(), "correct", FOREST, "--reconstruct", "--lat", "48",
                          "--lon", "8", "--time", "2024-09-20T09:00:00+02:00", "--fit",
                          "--azimuth", "%.17g" % ROTATION, "--sky-pixel", "auto", "--json"],
                         check=True, capture_output=True, text=True).stdout
    cli_scale = json.loads(out)["scale"]
    c.check("Extract RECONSTRUCT: the lamp x the CLI's scale (%.4g)" % cli_scale,
            reconstructed is not None and relative(reconstructed, own * cli_scale) < 1e-5,
            (reconstructed, own * cli_scale))
    c.check("Extract RECONSTRUCT: fitted time read-out", w.sunlit.fitted_time
            == json.loads(out)["fitted_time"], w.sunlit.fitted_time)

    # A reconstruction that cannot be computed changes nothing.
    w = forest_world("RECONSTRUCT")
    w.sunlit.location, w.sunlit.place = "PLACE", ""
    c.refused("Extract RECONSTRUCT without a place is refused", bpy.ops.sunlit.extract_sun,
              "place")
    c.check("... and adds no lamp", not sun_lamps())


def case_packed_extract(c):
    """Extract and Restore on a packed panorama (no file to read)."""
    rgb = sun_checks.sun_panorama(256)
    path = os.path.join(tempfile.mkdtemp(), "packed-sun.exr")
    with native.Image.from_array(rgb) as image:
        image.write_exr(path)
        expected = native.detect(image).sources[0]
    blender_image = bpy.data.images.load(path)
    blender_image.pack()
    os.unlink(path)
    w = sun_checks.world(blender_image, 0.0, 1.0, name="packed")
    w.sunlit.mode = "OFF"
    c.check("packed: Extract finishes", bpy.ops.sunlit.extract_sun() == {"FINISHED"})
    lamps = sun_lamps()
    value = lamps[0].data.energy * float(np.dot(LUMA, lamps[0].data.color)) if lamps else None
    c.check("packed: the lamp carries the source's energy",
            value is not None
            and relative(value, float(np.dot(LUMA, expected["irradiance_rgb"]))) < 1e-4, value)
    c.check("packed: Restore gives the packed image back",
            bpy.ops.sunlit.restore_world() == {"FINISHED"}
            and w.node_tree.nodes["Environment Texture"].image == blender_image)


def case_fitted_azimuth(c):
    """After a reconstruction with the fit, the world turned to the fitted
    azimuth puts the sun where the model has it for the place and time
    (NREL SPA), as `sunlit correct --fit` reports it."""
    for with_mapping in (True, False):
        what = "Mapping node" if with_mapping else "no Mapping node"
        w = forest_world("RECONSTRUCT")
        if not with_mapping:
            texture = w.node_tree.nodes["Environment Texture"]
            for link in list(texture.inputs["Vector"].links):
                w.node_tree.links.remove(link)
        s = w.sunlit
        sun_checks.reconstruct_forest_setting(s)
        s.fit = True
        assert bpy.ops.sunlit.analyze_world() == {"FINISHED"}
        before = s.sun_azimuth
        fitted = s.fitted_azimuth
        c.check("%s: Apply fitted azimuth" % what,
                bpy.ops.sunlit.apply_fitted_azimuth() == {"FINISHED"})
        result = lighting.world_lighting(w)
        rec = result.summary["reconstruction"]
        sun = result.summary["sources"][0]
        c.check("%s: the world turned to %.3f deg" % (what, fitted),
                abs(result.summary["rotation_deg"] - fitted) < 1e-4,
                result.summary["rotation_deg"])
        c.check("%s: the sun moved (%.2f -> %.2f deg azimuth) onto the model sun's %.2f deg"
                % (what, before, sun["azimuth_deg"], rec["model_sun_azimuth_deg"]),
                abs(sun["azimuth_deg"] - rec["model_sun_azimuth_deg"]) < 0.01
                and abs(before - sun["azimuth_deg"]) > 1.0,
                (sun["azimuth_deg"], rec["model_sun_azimuth_deg"]))
        light = result.environment.lights[0]
        elevation, azimuth = native.elevation_azimuth(light["direction"])
        c.check("%s: the parallel light comes from there" % what,
                abs(azimuth - rec["model_sun_azimuth_deg"]) < 0.01)
        c.check("%s: the fit stays (the same azimuth)" % what,
                abs(rec["hdri_azimuth_deg"] - fitted) < 1e-6)
    w = forest_world("COMPENSATE")
    assert bpy.ops.sunlit.analyze_world() == {"FINISHED"}
    c.refused("Apply fitted azimuth without a reconstruction is refused",
              bpy.ops.sunlit.apply_fitted_azimuth, "Reconstruct")


if __name__ == "__main__":
    # Saved first, so Extract writes its residuals beside the file, in a
    # folder of the test's own.
    bpy.ops.wm.save_as_mainfile(filepath=os.path.join(tempfile.mkdtemp(), "operators.blend"))
    sun_checks.Checks("sun operators").run(case_analyze, case_extract, case_packed_extract,
                                           case_fitted_azimuth)
