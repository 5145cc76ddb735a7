"""Run inside Blender: blender -b --factory-startup --python-exit-code 1 -P this
(or, under the bpy module, PYTHON this).

The shadow terminator settings of an object (Object properties > Shading >
Shadow Terminator: Geometry Offset, Shading Offset; Object.cycles.* in
3.4, Object.* in 5.0) render in Sunlit as in Cycles, in the same Blender.
Two low-poly smooth-shaded bodies under a low Sun lamp and the synthetic
sky of texture_testing: a 12 x 6 UV sphere and a car-like body (a 16 x 8
sphere scaled 1.3 x 0.75 x 0.55 by its object transform, so the offset
goes through a non-uniform instance transform too). Cases: geometry
offset 0, 0.1 (Blender's default) and 0.5, and 0.1 with a shading offset
of 0.5.

Per case and body, texture_testing's criterion on 8 x 8-pixel blocks (mean
within 1 %, p90 of the blocks' relative error within 4 %, noise a quarter
of that). And the pattern itself: with the offset at 0 the flat triangles
shadow one another's lit side, a staircase of dark triangles along the
terminator, which the offset removes. Its measure, "faceting", is the
light the default offset brings back to each body (the case's mean over
the body minus the offset-0 mean, relative): Cycles shows it, Sunlit must
show it too and by the same amount (within 1 % of the body's mean), and
the faceted image's worst block against the smooth one (the pattern at the
block scale) must be far outside the criterion in both engines, so that
agreeing at offset 0 and at 0.1 is two different pictures matched. The
shading offset darkens the bodies towards the terminator: by as much in
Sunlit as in Cycles (within 1 % of the body's light).

The regions are the rectangles inscribed in the bodies' silhouettes (the
sky seen by camera rays is not what this test compares). The script takes
about 10 s per lane on 2 cores (Sunlit 1 s, Cycles 0.7 s per case).
"""

import math
import os
import sys
import tempfile

import bpy
import numpy as np
from bpy_extras.object_utils import world_to_camera_view
from mathutils import Vector

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import texture_testing as tt  # noqa: E402  (puts the add-on and helpers on sys.path)
import blender_probe  # noqa: E402
import engine_testing  # noqa: E402

SAMPLES = 64  # per engine, in two halves
WIDTH, HEIGHT = 160, 96

CASES = [("offset 0", 0.0, 0.0), ("offset 0.1 (default)", 0.1, 0.0),
         ("offset 0.5", 0.5, 0.0), ("offset 0.1, shading 0.5", 0.1, 0.5)]


def set_terminator(obj, geometry, shading):
    """Both settings where this Blender keeps them (the names
    compat.shadow_terminator reads)."""
    if hasattr(obj, "shadow_terminator_geometry_offset"):
        obj.shadow_terminator_geometry_offset = geometry
        obj.shadow_terminator_shading_offset = shading
    else:
        obj.cycles.shadow_terminator_geometry_offset = geometry
        obj.cycles.shadow_terminator_offset = shading


def body(name, segments, rings, location, scale, material):
    verts, faces = engine_testing.uv_sphere(segments=segments, rings=rings)
    obj = engine_testing.mesh_object(name, verts, faces, material, location=location,
                                     smooth=True)
    obj.scale = scale
    return obj


def pixel_region(scene, obj):
    """(top, bottom, left, right) pixels inside the object's silhouette: its
    projected bounding box shrunk about its centre by 1 / sqrt 2 (the
    rectangle inscribed in an ellipse), whole blocks only. The background
    stays out (camera rays see the sky map itself, which is not what this
    test compares)."""
    depsgraph = bpy.context.evaluated_depsgraph_get()
    depsgraph.update()
    xs, ys = [], []
    for corner in obj.bound_box:
        co = world_to_camera_view(scene, scene.camera, obj.matrix_world @ Vector(corner))
        xs.append(co.x * WIDTH)
        ys.append((1.0 - co.y) * HEIGHT)
    cx, cy = 0.5 * (min(xs) + max(xs)), 0.5 * (min(ys) + max(ys))
    hx, hy = 0.5 * (max(xs) - min(xs)) / math.sqrt(2.0), 0.5 * (max(ys) - min(ys)) / math.sqrt(2.0)
    block = tt.BLOCK
    left = int(math.ceil(max(cx - hx, 0) / block)) * block
    right = int(math.floor(min(cx + hx, WIDTH) / block)) * block
    top = int(math.ceil(max(cy - hy, 0) / block)) * block
    bottom = int(math.floor(min(cy + hy, HEIGHT) / block)) * block
    return (top, bottom, left, right)


def region_mean(render, region):
    top, bottom, left, right = region
    return float(render.image[top:bottom, left:right].mean())


def main(checks):
    import sunlit

    sunlit.register()
    try:
        with tempfile.TemporaryDirectory() as folder:
            compare_cases(checks.check, folder)
    finally:
        sunlit.unregister()


def compare_cases(check, folder):
    from sunlit import compat

    sky = tt.sky_image(folder)
    scene = tt.reset_scene(sky)
    # A low sun from the right and a little behind: the terminator runs down
    # the middle of both bodies as the camera sees them.
    tt.add_sun(scene, elevation_deg=12.0, azimuth_deg=20.0, strength=10.0, angle_deg=1.0)
    material = tt.new_material("grey")
    tt.diffuse_surface(material, colour=(0.7, 0.7, 0.7))
    sphere = body("sphere", 12, 6, (-1.5, 0.0, 0.0), (1.0, 1.0, 1.0), material)
    car = body("car", 16, 8, (1.55, 0.0, 0.0), (1.3, 0.75, 0.55), material)
    tt.perspective_camera(scene, (0.0, -9.0, 0.6), (0.0, 0.0, 0.0), 55.0, WIDTH, HEIGHT)
    regions = [("sphere", pixel_region(scene, sphere)), ("car", pixel_region(scene, car))]

    # What the add-on reads is what Blender shows, in either lane.
    set_terminator(sphere, 0.3, 0.2)
    read = compat.shadow_terminator(sphere)
    check("export reads the object's two settings", abs(read[0] - 0.3) < 1e-6
          and abs(read[1] - 0.2) < 1e-6, "read %r" % (read,))

    renders = {}
    for case, geometry, shading in CASES:
        with tt.Timer(case):
            for obj in (sphere, car):
                set_terminator(obj, geometry, shading)
            sunlit, cycles = tt.render_both(scene, folder, case.replace(" ", "_"), SAMPLES,
                                            SAMPLES)
            renders[case] = (sunlit, cycles)
            tt.check_regions(check, case, sunlit, cycles, regions)

    # The faceted pattern, and its removal, in both engines alike; and the
    # shading offset's darkening of the terminator.
    faceted, smooth, shaded = CASES[0][0], CASES[1][0], CASES[3][0]
    for name, region in regions:
        darkening = [region_mean(renders[shaded][e], region)
                     / region_mean(renders[smooth][e], region) - 1.0 for e in (0, 1)]
        print("%s: the shading offset 0.5 changes the light by %+.2f%% (Sunlit), %+.2f%% "
              "(Cycles)" % (name, 100 * darkening[0], 100 * darkening[1]))
        check("%s: Cycles' shading offset darkens the body (by > 2%%)" % name,
              darkening[1] < -0.02, "%+.2f%%" % (100 * darkening[1]))
        check("%s: Sunlit's by as much (within 1%% of the body's light)" % name,
              abs(darkening[0] - darkening[1]) <= 0.01,
              "Sunlit %+.2f%%, Cycles %+.2f%%" % (100 * darkening[0], 100 * darkening[1]))
        gains = []
        for engine in (0, 1):
            before = region_mean(renders[faceted][engine], region)
            after = region_mean(renders[smooth][engine], region)
            gains.append(after / before - 1.0)
        print("%s: the default offset brings back %+.2f%% of the light (Sunlit), %+.2f%% "
              "(Cycles)" % (name, 100 * gains[0], 100 * gains[1]))
        check("%s: Cycles' offset removes a visible pattern (> 1%% of the light)" % name,
              gains[1] > 0.01, "%.2f%%" % (100 * gains[1]))
        check("%s: Sunlit's removes the same (within 1%% of the body's light)" % name,
              abs(gains[0] - gains[1]) <= 0.01,
              "Sunlit %+.2f%%, Cycles %+.2f%%" % (100 * gains[0], 100 * gains[1]))
        for engine, label in ((0, "Sunlit"), (1, "Cycles")):
            pattern = tt.block_figures(renders[faceted][engine].image,
                                       renders[faceted][engine].variance,
                                       renders[smooth][engine].image,
                                       renders[smooth][engine].variance, region)
            print("%s / %s: faceted against smooth: %s" % (name, label, tt.describe(pattern)))
            check("%s / %s: the faceted terminator's blocks are far from the smooth one's "
                  "(worst > 2 x the criterion)" % (name, label),
                  pattern["worst"] > 2 * tt.BLOCK_P90_TOLERANCE,
                  "worst %.1f%%" % (100 * pattern["worst"]))

if __name__ == "__main__":
    blender_probe.run(main, "shadow terminator")
