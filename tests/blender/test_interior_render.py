"""Run inside Blender: blender -b --factory-startup --python-exit-code 1 -P this
(or, under the bpy module, PYTHON this).

Only daylight is corrected, seen in a render. Blender's interior.exr (a
room lit by a ceiling lamp, a window and two smaller lamps) as the world,
with the add-on's default world settings (Extract Sun on, mode
Compensate, Ratio Fitted sky, no Force Correction): the library finds an
interior and leaves its lamps as measured, so Sunlit lights a grey
Lambertian ground and sphere (64 x 48, seen from above: no background in
the frame) exactly as Cycles does with the plain map, the means within 1%.
Before the classification the ceiling lamp was taken for an underestimated
sun and compensated, and the image came out about 2.15 x too bright; the
control render with that correction forced shows that the check sees such
a scale (the IES ratio, the earlier default, forced). forest.exr (a sun
through leaves) is still compensated by default.

Both engines render two halves of their samples (two seeds), whose
difference measures the noise of the mean (bench/blender/compare.py), at a
0.01 px pixel filter, 4 bounces, the map's pixels looked up by Closest
interpolation and Cycles' importance map at the map's resolution
(car_scene.set_cycles, set_world: the settings of the car's agreement
check, docs/addon.md "Against Cycles"). About 10 s in each lane.
"""

import math
import os
import sys
import tempfile

import bpy
from mathutils import Vector

ROOT = os.environ.get("SUNLIT_ROOT", os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                                  "..", ".."))
sys.path.insert(0, os.path.join(ROOT, "addon"))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "bench", "blender"))

import blender_probe  # noqa: E402
import car_scene  # noqa: E402
import compare  # noqa: E402
import engine_testing  # noqa: E402
from sunlit.sun import lighting  # noqa: E402

WORLDS = "/usr/share/blender/datafiles/studiolights/world"
INTERIOR = os.path.join(WORLDS, "interior.exr")
FOREST = os.path.join(WORLDS, "forest.exr")
WIDTH, HEIGHT = 64, 48
SUNLIT_SAMPLES, CYCLES_SAMPLES = 64, 128  # each split into two halves
GREY = (0.5, 0.5, 0.5)


def build_scene():
    """A 30 m grey ground and a grey sphere of radius 1 resting on it, seen
    from 7.5 m by a 50 mm camera looking 37 deg down: the frame's top edge
    meets the ground 11 m away, inside its edge, so only lit surfaces are
    in the frame."""
    scene = engine_testing.reset()
    grey = car_scene.lambert_material("grey", GREY)
    engine_testing.mesh_object("ground", [(-15, -15, 0), (15, -15, 0), (15, 15, 0), (-15, 15, 0)],
                               [(0, 1, 2, 3)], grey)
    verts, faces = engine_testing.uv_sphere(segments=32, rings=16)
    engine_testing.mesh_object("sphere", verts, faces, grey, location=(0, 0, 1), smooth=True)
    camera = bpy.data.objects.new("camera", bpy.data.cameras.new("camera"))
    camera.data.lens = 50.0
    camera.location = (0.0, -6.0, 4.5)
    camera.rotation_euler = (Vector((0, 0, 0)) - camera.location).to_track_quat(
        "-Z", "Y").to_euler()
    scene.collection.objects.link(camera)
    scene.camera = camera
    scene.render.resolution_x, scene.render.resolution_y = WIDTH, HEIGHT
    scene.render.resolution_percentage = 100
    return scene


def set_sunlit(scene, samples, seed):
    """Sunlit with the comparison's limits; the world's settings are left
    as they are (the defaults)."""
    scene.render.engine = "SUNLIT"
    settings = scene.sunlit
    settings.samples, settings.seed = samples, seed
    settings.max_bounces = car_scene.MAX_BOUNCES
    settings.filter_width = 0.01
    settings.noise_threshold = 0.0
    settings.time_limit_s = 0.0
    scene.render.image_settings.file_format = "OPEN_EXR"


def render_halves(scene, engine, samples, folder, tag):
    images = []
    for half in range(2):
        if engine == "CYCLES":
            car_scene.set_cycles(scene, samples // 2, seed=half)
        else:
            set_sunlit(scene, samples // 2, seed=half)
        rgb, _ = car_scene.render(scene, os.path.join(folder, "%s-%d.exr" % (tag, half)))
        images.append(rgb)
    return compare.Halves(*images)


def main(checks):
    check = checks.check
    if not os.path.exists(INTERIOR) or not os.path.exists(FOREST):
        check("interior.exr and forest.exr present (package blender-data)", False)
        return
    import sunlit

    sunlit.register()
    try:
        with tempfile.TemporaryDirectory() as folder:
            compare_interior(check, folder)
        forest_compensated(check)
    finally:
        sunlit.unregister()


def compare_interior(check, folder):
    scene = build_scene()
    world = car_scene.set_world(scene, INTERIOR, interpolation="Closest")
    s = world.sunlit
    check("the world's defaults: extract, Compensate, Fitted sky, no Force Correction",
          s.extract and s.mode == "COMPENSATE" and s.compensation_ratio == "FITTED"
          and not s.force_correction,
          (s.extract, s.mode, s.compensation_ratio, s.force_correction))
    summary = lighting.world_lighting(world).summary
    check("interior.exr is an interior (confidence %.2f; evidence %s)"
          % (summary["scene_confidence"], ", ".join(summary["scene_evidence"])),
          summary["scene_kind"] == "interior", summary["scene_kind"])
    check("its lamps are left as measured (scale 1)", summary["scale"] == 1.0,
          summary["scale"])
    check("%d lamps extracted as parallel lights" % len(summary["sources"]),
          len(summary["sources"]) >= 2)
    check("the render says why (not_daylight)",
          any("(not_daylight)" in w and "interior" in w for w in summary["warnings"]),
          summary["warnings"][:1])

    cycles = render_halves(scene, "CYCLES", CYCLES_SAMPLES, folder, "cycles")
    sunlit = render_halves(scene, "SUNLIT", SUNLIT_SAMPLES, folder, "sunlit")
    figures = compare.agreement(sunlit, cycles)
    for line in compare.report(figures, "interior.exr, Sunlit defaults vs Cycles"):
        print(line)
    ratio = figures["mean_test"] / figures["mean_reference"]
    sigma = figures["mean_difference_sigma"]
    check("the means' noise is small enough to judge 1%% (sigma %.3f%%)" % (100 * sigma),
          4 * sigma < 0.005, sigma)
    check("Sunlit / Cycles mean = %.4f, within 1%%" % ratio, abs(ratio - 1.0) < 0.01,
          "Sunlit %.5f, Cycles %.5f" % (figures["mean_test"], figures["mean_reference"]))

    # The control: the correction as it was before the classification (the
    # IES ratio, the earlier default, forced onto the interior) scales the
    # lamps, and the same comparison sees it. With the Fitted sky ratio
    # Force Correction would change nothing here: the sky this map fits best
    # is an overcast type, which has no direct sun (no_sun_target).
    s.compensation_ratio = "IES"
    s.force_correction = True
    forced = lighting.world_lighting(world).summary
    check("Force Correction scales the lamps (x%.3g) and keeps the warning" % forced["scale"],
          forced["scale"] > 1.0 and any("(not_daylight)" in w for w in forced["warnings"]),
          forced["warnings"][:1])
    bright = render_halves(scene, "SUNLIT", SUNLIT_SAMPLES // 2, folder, "forced")
    forced_ratio = bright.mean / figures["mean_reference"]
    print("with Force Correction: Sunlit / Cycles mean = %.4f" % forced_ratio)
    check("with Force Correction the image is far brighter than Cycles' (%.3f x)"
          % forced_ratio, forced_ratio > 1.5, forced_ratio)
    s.force_correction = False
    s.compensation_ratio = "FITTED"


def forest_compensated(check):
    scene = bpy.context.scene
    world = blender_probe.show_world(FOREST, name="forest", scene=scene)
    summary = lighting.world_lighting(world).summary
    check("forest.exr is daylight with a sun (confidence %.2f)" % summary["scene_confidence"],
          summary["scene_kind"] == "daylight_sun", summary["scene_kind"])
    check("forest.exr is still compensated by default (x%.4g, fitted CIE type %s)"
          % (summary["scale"], summary.get("sky_cie_type")),
          summary["mode"] == "COMPENSATE" and summary["scale"] > 1.0
          and math.isclose(summary["scale"], summary["scale_asked"]), summary["scale"])
    check("forest.exr: no not_daylight warning",
          not any("not_daylight" in w for w in summary["warnings"]))


if __name__ == "__main__":
    blender_probe.run(main, "interior render")
