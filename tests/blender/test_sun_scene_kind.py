"""Run inside Blender: blender -b --factory-startup --python-exit-code 1 -P this
(or, for bpy 5.0, python this).

Only daylight is corrected: the add-on follows the library's panorama
classification (native.classify), headless, on Blender's interior.exr (a
room: a ceiling lamp, a window, two smaller lamps) and forest.exr (a sun
through leaves):

- the summary of world_lighting holds the kind, its confidence and its
  evidence, as native.classify gives them; Analyze stores them and the
  panel draws them (the kind and confidence, the evidence names);
- default settings (Compensate, Fitted sky): interior.exr's lamps stay as
  measured (scale 1), with the warning naming the world, the file, the
  kind and confidence and Force Correction; a second world with the same
  map shares the analysis and its warning names that world;
- Force Correction scales the lamps as native.compensate(force=True) does
  (the IES ratio: the Fitted sky target of this overcast-fitting map has
  no direct sun) and keeps the not_daylight warning; it is part of the
  cache key;
- forest.exr is still compensated by default (the Fitted sky's ratio, CIE
  type 12: the IES clear one);
- Extract Sun on interior.exr makes one lamp per source of its measured
  energy (x the Background's strength), and with Force Correction of the
  forced scale;
- Reconstruct at a time and rotation the sun does not fit: the
  sun_position_mismatch warning gives the model sun and the map's, the
  angle between them and what Fit changed (time shift, HDRI azimuth); the
  read-outs keep the mismatch and the time shift;
- the Ratio items keep their numbers: Fitted sky is 2 and the default.
"""

import math
import os
import sys
import tempfile

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import sun_checks  # noqa: E402
from sun_checks import FOREST, LUMA, WORLDS, relative  # noqa: E402
from sunlit import extracted, native  # noqa: E402
from sunlit.sun import lighting, properties  # noqa: E402

INTERIOR = os.path.join(WORLDS, "interior.exr")
STRENGTH = 1.5


def interior_world(name="interior"):
    image = bpy.data.images.load(INTERIOR, check_existing=True)
    return sun_checks.world(image, 0.0, STRENGTH, name=name)


def classified(path, settings):
    image = native.Image.load(path)
    found = native.detect(image, **lighting.detection_overrides(settings))
    return image, found, native.classify(image, found)


def not_daylight_lines(warnings):
    return [w for w in warnings if "(not_daylight)" in w]


def case_ratio_items(c):
    numbers = {item[0]: item[3] for item in properties.RATIO_ITEMS}
    c.check("Ratio items keep their numbers (Fixed 4:1 0, IES 1, Fitted sky 2)",
            numbers == {"FIXED_4": 0, "IES": 1, "FITTED": 2}, numbers)
    w = bpy.data.worlds.new("defaults")
    c.check("the defaults: Compensate, Fitted sky, no Force Correction",
            w.sunlit.mode == "COMPENSATE" and w.sunlit.compensation_ratio == "FITTED"
            and not w.sunlit.force_correction)


def case_interior(c):
    lighting.clear_cache()
    w = interior_world()
    image, found, scene = classified(INTERIOR, w.sunlit)
    result = lighting.world_lighting(w)
    summary = result.summary
    c.check("interior: the summary's kind is native.classify's (%s)" % scene["kind"],
            summary["scene_kind"] == scene["kind"] == "interior", summary["scene_kind"])
    c.check("interior: its confidence (%.3f) and evidence" % scene["confidence"],
            summary["scene_confidence"] == scene["confidence"]
            and summary["scene_evidence"] == scene["evidence"] and scene["evidence"],
            (summary["scene_confidence"], summary["scene_evidence"]))
    c.check("interior: Compensate leaves the lamps as measured (scale 1)",
            summary["mode"] == "COMPENSATE" and summary["scale"] == 1.0, summary["scale"])
    own = native.Environment.create(image, found, strength=STRENGTH)
    c.check("interior: the parallel lights carry the sources' own energy",
            relative([l["irradiance_rgb"] for l in result.environment.lights],
                     [l["irradiance_rgb"] for l in own.lights]) < 1e-12)
    expected = ("world 'interior': %s is interior (confidence %.2f): the sun was left as "
                "measured (not_daylight); tick Force Correction to scale it anyway"
                % (INTERIOR, scene["confidence"]))
    c.check("interior: the warning says so, naming world, file, kind and Force Correction",
            expected in result.warnings and expected in summary["warnings"],
            not_daylight_lines(result.warnings))
    c.check("interior: the warning comes first and only once",
            result.warnings[0] == expected and len(not_daylight_lines(result.warnings)) == 1)

    count = lighting.analysis_count()
    other = interior_world("second room")
    shared = lighting.world_lighting(other)
    c.check("a second world with the same map shares the analysis",
            lighting.analysis_count() == count)
    c.check("... and its warning names that world",
            shared.warnings[0].startswith("world 'second room': ")
            and not any("'interior'" in text for text in shared.warnings), shared.warnings[0])

    # IES, as add-on 0.2 corrected by default: the target asks for a scale.
    w.sunlit.compensation_ratio = "IES"
    asked = native.compensate(image, found, ratio="ies")["scale_asked"]
    summary = lighting.world_lighting(w).summary
    c.check("interior, IES: still scale 1, the target asked x%.3g" % asked,
            summary["scale"] == 1.0 and relative(summary["scale_asked"], asked) < 1e-12
            and asked > 1.5, (summary["scale"], summary["scale_asked"]))

    count = lighting.analysis_count()
    w.sunlit.force_correction = True
    forced = lighting.world_lighting(w)
    scale = native.compensate(image, found, ratio="ies", force=True)["scale"]
    c.check("Force Correction is part of the cache key", lighting.analysis_count() == count + 1)
    c.check("Force Correction scales the lamps as native.compensate(force=True) (x%.4g)"
            % scale, scale > 1.0 and relative(forced.summary["scale"], scale) < 1e-12,
            forced.summary["scale"])
    c.check("... the parallel lights too",
            relative([l["irradiance_rgb"] for l in forced.environment.lights],
                     [np.array(l["irradiance_rgb"]) * scale for l in own.lights]) < 1e-9)
    lines = not_daylight_lines(forced.warnings)
    c.check("... and keeps the not_daylight warning, saying it scaled",
            len(lines) == 1 and "Force Correction scaled" in lines[0]
            and ("x%.4g" % scale) in lines[0], lines)

    w.sunlit.compensation_ratio = "FITTED"
    fitted = lighting.world_lighting(w)
    c.check("Force Correction with the Fitted sky: an overcast fit has no sun target "
            "(no_sun_target), scale 1, the warning kept",
            fitted.summary["scale"] == 1.0
            and any("no_sun_target" in text for text in fitted.warnings)
            and len(not_daylight_lines(fitted.warnings)) == 1, fitted.warnings[:1])
    w.sunlit.force_correction = False

    w.sunlit.mode = "OFF"
    off = lighting.world_lighting(w)
    c.check("mode Off: the kind reported, no not_daylight warning (nothing to correct)",
            off.summary["scene_kind"] == "interior" and not not_daylight_lines(off.warnings))


def case_forest(c):
    image = bpy.data.images.load(FOREST, check_existing=True)
    w = sun_checks.world(image, 30.0, 1.0, name="forest")
    _, found, scene = classified(FOREST, w.sunlit)
    expected = native.compensate(native.Image.load(FOREST), found, ratio="fitted")
    summary = lighting.world_lighting(w).summary
    c.check("forest: daylight with a sun", summary["scene_kind"] == "daylight_sun"
            == scene["kind"], summary["scene_kind"])
    c.check("forest: compensated by default to the fitted sky (CIE type %d), x%.4g"
            % (expected["sky_cie_type"], expected["scale"]),
            expected["scale"] > 1.0 and relative(summary["scale"], expected["scale"]) < 1e-12
            and summary["sky_cie_type"] == expected["sky_cie_type"], summary["scale"])
    c.check("forest: no not_daylight warning", not not_daylight_lines(summary["warnings"]))


class _RecordingLayout:
    """Enough of UILayout for draw() to run headless; keeps the labels."""

    def __init__(self, labels):
        object.__setattr__(self, "labels", labels)

    def label(self, text="", **kwargs):
        self.labels.append(text)

    def __getattr__(self, name):
        return lambda *args, **kwargs: _RecordingLayout(self.labels)

    def __setattr__(self, name, value):
        pass


class _Panel:
    def __init__(self, labels):
        self.layout = _RecordingLayout(labels)


class _Context:
    def __init__(self, world):
        self.world = world
        self.scene = bpy.context.scene


def drawn_labels(world):
    from sunlit.sun import panel

    labels = []
    for cls in panel._classes:
        if not hasattr(cls, "poll") or cls.poll(_Context(world)):
            cls.draw(_Panel(labels), _Context(world))
    return labels


def case_panel(c):
    w = interior_world("panel room")
    assert bpy.ops.sunlit.analyze_world() == {"FINISHED"}
    s = w.sunlit
    _, _, scene = classified(INTERIOR, s)
    c.check("Analyze keeps the kind and confidence", s.scene_kind == "interior"
            and abs(s.scene_confidence - scene["confidence"]) < 1e-6)
    c.check("Analyze keeps the evidence names", s.scene_evidence == ", ".join(scene["evidence"]),
            s.scene_evidence)
    c.check("Analyze keeps the not_daylight warning",
            any("(not_daylight)" in w_.text and "'panel room'" in w_.text
                for w_ in s.warnings), [w_.text for w_ in s.warnings][:1])
    labels = drawn_labels(w)
    from sunlit import readout_text

    c.check("the panel gives the verdict in words, not its identifier %r" % s.verdict,
            readout_text.verdict_words(s.verdict) in labels and s.verdict not in labels
            and not any(s.verdict in label for label in labels), labels[:6])
    # At the default width (no region here: the panel takes the default's).
    fits = readout_text.chars_per_line(readout_text.DEFAULT_REGION_PX,
                                       bpy.context.preferences.system.ui_scale)
    long = [label for label in labels if len(label) > fits]
    c.check("every line of the panel fits the default width (%d characters)" % fits,
            not long, long[:3])
    kind = "Interior (confidence %.2f)" % scene["confidence"]
    c.check("the panel shows the kind and its confidence", kind in labels, labels[:6])
    # The evidence names follow it, wrapped to the panel's width.
    at = labels.index(kind) + 1 if kind in labels else len(labels)
    names = [n.strip() for label in labels[at:at + 4] for n in label.split(",") if n.strip()]
    c.check("the panel shows the evidence names under it",
            names[:len(scene["evidence"])] == scene["evidence"], labels[at:at + 4])
    c.check("the panel shows Force Correction with mode Compensate",
            "force_correction" in _props_drawn(w))


def _props_drawn(world):
    """The world.sunlit properties the main panel draws."""
    from sunlit.sun import panel

    drawn = []

    class Layout(_RecordingLayout):
        def prop(self, data, name, **kwargs):
            drawn.append(name)

        def __getattr__(self, name):
            return lambda *args, **kwargs: Layout([])

    holder = _Panel([])
    holder.layout = Layout([])
    panel.SUNLIT_PT_world.draw(holder, _Context(world))
    return drawn


def lamps():
    return [o for o in bpy.context.scene.objects if o.type == "LIGHT" and extracted.TAG in o]


def lamp_irradiance():
    """Each extracted lamp's strength x the luminance of its colour, by
    name (Cycles' irradiance luminance)."""
    return {o.name: o.data.energy * float(np.dot(LUMA, o.data.color)) for o in lamps()}


def case_extract(c):
    w = interior_world("extract room")
    image, found, _ = classified(INTERIOR, w.sunlit)
    own = sorted(float(np.dot(LUMA, s["irradiance_rgb"])) * STRENGTH for s in found.sources)
    c.check("Extract Sun on the interior finishes", bpy.ops.sunlit.extract_sun() == {"FINISHED"})
    got = sorted(lamp_irradiance().values())
    c.check("one lamp per source (%d)" % len(own), len(got) == len(own) >= 2, len(got))
    c.check("the lamps carry the sources' measured energy x strength (not scaled)",
            len(got) == len(own) and relative(got, own) < 1e-5, (got, own))
    c.check("the read-outs: scale 1, the kind, the warning", w.sunlit.scale == 1.0
            and w.sunlit.scene_kind == "interior"
            and any("(not_daylight)" in w_.text for w_ in w.sunlit.warnings))
    c.check("Restore", bpy.ops.sunlit.restore_world() == {"FINISHED"} and not lamps())

    w.sunlit.compensation_ratio = "IES"
    w.sunlit.force_correction = True
    scale = native.compensate(image, found, ratio="ies", force=True)["scale"]
    c.check("Extract with Force Correction finishes",
            bpy.ops.sunlit.extract_sun() == {"FINISHED"})
    got = sorted(lamp_irradiance().values())
    c.check("with Force Correction the lamps are scaled x%.4g" % scale,
            scale > 1.0 and len(got) == len(own)
            and relative(got, [e * scale for e in own]) < 1e-5, (got, own))
    c.check("... and the warning is kept",
            any("Force Correction scaled" in w_.text for w_ in w.sunlit.warnings))
    c.check("Restore again", bpy.ops.sunlit.restore_world() == {"FINISHED"} and not lamps())


def case_mismatch(c):
    """Forest at 48 N 8 E, 2024-09-20 09:00 +02:00, turned 30 deg: at the
    given time and rotation the model sun is far from the map's."""
    image = bpy.data.images.load(FOREST, check_existing=True)
    w = sun_checks.world(image, 30.0, 1.0, name="mismatch")
    s = w.sunlit
    s.mode = "RECONSTRUCT"
    sun_checks.reconstruct_forest_setting(s)
    time = "2024-09-20T09:00:00+02:00"
    _, found, _ = classified(FOREST, s)
    sun = found.sources[0]
    for fit in (True, False):
        s.fit = fit
        result = lighting.world_lighting(w)
        rec = result.summary["reconstruction"]
        given = native.sun_position(time, 48.0, 8.0)
        lines = [text for text in result.warnings if "sun_position_mismatch" in text]
        detected_azimuth = (sun["azimuth_deg"] + 30.0) % 360.0
        angle = math.degrees(math.acos(np.clip(np.dot(
            _unit(given["elevation_deg"], given["azimuth_deg"]),
            _unit(sun["elevation_deg"], detected_azimuth)), -1.0, 1.0)))
        what = "fit" if fit else "no fit"
        c.check("%s: the mismatch (%.1f deg) is the angle between the model sun at the given "
                "time and the map's turned 30 deg" % (what, angle),
                abs(rec["sun_position_mismatch_deg"] - angle) < 0.05 and angle > 5.0,
                rec["sun_position_mismatch_deg"])
        c.check("%s: one sun_position_mismatch warning" % what, len(lines) == 1, lines)
        if not lines:
            continue
        line = lines[0]
        c.check("%s: it gives both suns' directions" % what,
                ("%.1f° up at azimuth %.1f°" % (given["elevation_deg"], given["azimuth_deg"]))
                in line and ("%.1f° up at azimuth %.1f°" % (sun["elevation_deg"],
                                                           detected_azimuth)) in line, line)
        if fit:
            c.check("fit: it says what the fit changed (time shift, azimuth)",
                    ("%+.1f min" % rec["time_shift_minutes"]) in line
                    and ("HDRI azimuth to %.2f°" % rec["hdri_azimuth_deg"]) in line
                    and abs(rec["time_shift_minutes"]) > 1.0, line)
        else:
            c.check("no fit: it points to the inputs and to Fit", "tick Fit" in line, line)
    s.fit = True
    assert bpy.ops.sunlit.analyze_world() == {"FINISHED"}
    c.check("read-outs: the mismatch and the fit's time shift",
            s.sun_position_mismatch > 5.0 and abs(s.fit_time_shift) > 1.0,
            (s.sun_position_mismatch, s.fit_time_shift))
    labels = drawn_labels(w)
    # Label and value rows: each label followed by its value.
    pairs = list(zip(labels, labels[1:]))
    c.check("the panel shows the mismatch and the fit's shift",
            ("Model sun off", "%.2f°" % s.sun_position_mismatch) in pairs
            and ("Fit shift", "%+.1f min" % s.fit_time_shift) in pairs,
            [p for p in pairs if p[0] in ("Model sun off", "Fit shift")])


def _unit(elevation_deg, azimuth_deg):
    e, a = math.radians(elevation_deg), math.radians(azimuth_deg)
    return np.array([math.cos(e) * math.sin(a), math.cos(e) * math.cos(a), math.sin(e)])


if __name__ == "__main__":
    if not os.path.exists(INTERIOR):
        print("FAIL interior.exr missing (package blender-data): %s" % INTERIOR)
        sys.exit(1)
    # Saved first, so Extract writes its residuals beside the file, in a
    # folder of the test's own.
    bpy.ops.wm.save_as_mainfile(filepath=os.path.join(tempfile.mkdtemp(), "scene-kind.blend"))
    sun_checks.Checks("scene kind").run(case_ratio_items, case_interior, case_forest,
                                        case_panel, case_extract, case_mismatch)
