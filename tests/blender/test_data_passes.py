"""Run inside Blender: blender -b --factory-startup --python-exit-code 1 -P this
(or ~/.cache/sunlit/bpy-5.0.1/bin/python this, Blender 5.0 as a module).

View Layer > Passes > Data: Z, Object Index and Material Index (Blender's
own ViewLayer.use_pass_z, _object_index, _material_index) in Sunlit as in
Cycles, in the same Blender: engine_testing's scene (a ground, a two-slot
cube, spheres, a panel, a collection instanced three times, four lamps)
with pass indices on its objects (the instanced block's too) and materials,
both engines with a 0.01 px pixel filter (each pixel's first sample through
its centre), written by bpy.ops.render.render into a multilayer EXR.

Checks:
- the Depth, IndexOB and IndexMA passes are in the file under Cycles'
  names in both engines (5.0's "Object Index" and "Material Index");
- IndexOB and IndexMA equal Cycles' on every pixel but the outlines (a
  pixel whose 3 x 3 neighbourhood holds one index only, in both engines),
  and every index the scene sets shows;
- Normal (the first surface's shading normal): within 1e-2 of Cycles' on
  99 % of those pixels (Cycles 4+ bends the normal at grazing rims), 0
  where the world is seen;
- AO (World > Ambient Occlusion > Distance 1): the surfaces' mean within
  2 % of Cycles', 0 where the world is seen;
- UV (the render UV map, and the share of samples on a surface with UVs;
  the cube has one, the rest none): within 1e-2 of Cycles' on those
  pixels (the cube's UVs change by 0.1 a pixel);
- Mist (World > Mist Pass, linear from 2 over 8 units): within 2e-3 of
  Cycles' on those pixels (the depth's spread below over the mist's 8
  units), 1 where the world is seen;
- Depth: within 1e-3 relative of Cycles' on those pixels (the first
  samples of the two engines land apart within the filter's 0.01 px at
  grazing angles), and the same
  "nothing" value (1e10) where the world is seen;
- the check can fail: IndexOB with the cube's pass index changed after
  Cycles rendered differs on the cube's pixels.
"""

import os
import sys
import tempfile

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import engine_testing as et  # noqa: E402
from engine_testing import sunlit  # noqa: E402

sys.path.insert(0, os.path.join(et.ROOT, "bench", "blender"))
import car_scene  # noqa: E402

OBJECT_INDICES = {"ground": 1, "cube": 3, "sphere": 5, "sphere-twin": 6, "block": 7,
                  "mixed": 8, "panel": 9}
MATERIAL_INDICES = {"grey": 10, "red": 11, "yellow": 12, "green": 13, "blue": 14}


def build():
    scene = et.build_scene(width=96, height=72, samples=4, seed=2)
    for name, index in OBJECT_INDICES.items():
        bpy.data.objects[name].pass_index = index
    for name, index in MATERIAL_INDICES.items():
        bpy.data.materials[name].pass_index = index
    layer = scene.view_layers[0]
    layer.use_pass_z = True
    layer.use_pass_object_index = True
    layer.use_pass_material_index = True
    layer.use_pass_mist = True
    layer.use_pass_uv = True
    layer.use_pass_ambient_occlusion = True
    layer.use_pass_normal = True
    scene.world.light_settings.distance = 1.0
    # A UV map on the cube (Blender's default: each face the unit square);
    # the other meshes have none, where both engines give 0.
    bpy.data.objects["cube"].data.uv_layers.new(name="UVMap")
    # World > Mist Pass: a linear falloff from 2 over 8 scene units.
    mist = scene.world.mist_settings
    mist.start, mist.depth, mist.falloff = 2.0, 8.0, "LINEAR"
    return scene


def render(scene, folder, engine):
    """{"Depth", "IndexOB", "IndexMA": H x W float64 or missing}."""
    et.compat.use_multilayer_exr(scene.render.image_settings, False)
    if engine == "CYCLES":
        car_scene.set_cycles(scene, 4, seed=2, max_bounces=2)
    else:
        car_scene.set_sunlit(scene, 4, seed=2, max_bounces=2, mode="OFF", extract=False)
    channels = et.read_exr(et.render_to_exr(scene, folder, "data-%s" % engine.lower(),
                                            multilayer=True))
    layer = scene.view_layers[0].name
    out = {}
    for name, channel in (("Depth", "Z"), ("IndexOB", "X"), ("IndexMA", "X"), ("Mist", "Z")):
        key = "%s.%s.%s" % (layer, et.compat.pass_name(name), channel)
        if key in channels:
            out[name] = channels[key].astype(np.float64)
    keys = ["%s.%s.%s" % (layer, et.compat.pass_name("AO"), c) for c in "RGB"]
    if all(key in channels for key in keys):
        out["AO"] = np.stack([channels[key] for key in keys], axis=-1).astype(np.float64)
    keys = ["%s.Normal.%s" % (layer, c) for c in "XYZ"]
    if all(key in channels for key in keys):
        out["Normal"] = np.stack([channels[key] for key in keys], axis=-1).astype(np.float64)
    keys = ["%s.UV.%s" % (layer, c) for c in "UVA"]
    if all(key in channels for key in keys):
        out["UV"] = np.stack([channels[key] for key in keys], axis=-1).astype(np.float64)
    return out


def uniform(image):
    """Pixels whose 3 x 3 neighbourhood holds one value (frame edges out)."""
    ok = np.zeros(image.shape, bool)
    centre = image[1:-1, 1:-1]
    same = np.ones(centre.shape, bool)
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            same &= image[1 + dy:image.shape[0] - 1 + dy, 1 + dx:image.shape[1] - 1 + dx] == \
                centre
    ok[1:-1, 1:-1] = same
    return ok


def main(checks):
    sunlit.register()
    try:
        scene = build()
        with tempfile.TemporaryDirectory() as folder:
            got = {engine: render(scene, folder, engine) for engine in ("SUNLIT", "CYCLES")}
            bpy.data.objects["cube"].pass_index = 4
            changed = render(scene, folder, "SUNLIT")
            bpy.data.objects["cube"].pass_index = OBJECT_INDICES["cube"]
        for engine in ("SUNLIT", "CYCLES"):
            checks.check("%s: Depth, IndexOB, IndexMA, Mist, UV, AO and Normal in the multilayer "
                         "EXR" % engine, len(got[engine]) == 7, ", ".join(sorted(got[engine])))
        if any(len(got[e]) != 7 for e in got):
            return
        sunlit_, cycles = got["SUNLIT"], got["CYCLES"]
        inside = np.ones(cycles["IndexOB"].shape, bool)
        for image in (sunlit_["IndexOB"], cycles["IndexOB"], sunlit_["IndexMA"],
                      cycles["IndexMA"]):
            inside &= uniform(image)
        share = float(inside.mean())
        print("data passes: %.1f%% of the pixels away from the outlines" % (100 * share))
        for name, indices in (("IndexOB", OBJECT_INDICES), ("IndexMA", MATERIAL_INDICES)):
            differ = inside & (sunlit_[name] != cycles[name])
            checks.check("%s: as Cycles' away from the outlines" % name, not differ.any(),
                         "%d of %d pixels differ" % (int(differ.sum()), int(inside.sum())))
            shown = set(np.unique(sunlit_[name][inside]).astype(int))
            expected = set(indices.values())
            checks.check("%s: the scene's indices show (%s)" % (name, sorted(expected)),
                         expected <= shown, "shown %s" % sorted(shown))
        world = inside & (cycles["Depth"] >= 1e9)
        surface = inside & ~world
        relative = np.abs(sunlit_["Depth"][surface] - cycles["Depth"][surface]) / \
            cycles["Depth"][surface]
        worst = float(relative.max()) if relative.size else float("nan")
        print("data passes: Depth: %d surface pixels, worst relative difference %.2e; %d world "
              "pixels, Cycles' value there %s" % (int(surface.sum()), worst, int(world.sum()),
                                                  np.unique(cycles["Depth"][world])[:3]))
        checks.check("Depth: within 1e-3 of Cycles' on the surfaces", worst <= 1e-3,
                     "worst %.2e" % worst)
        checks.check("Depth: the world's value as Cycles' (1e10)",
                     bool(world.any()) and bool(np.all(sunlit_["Depth"][world] ==
                                                       cycles["Depth"][world])),
                     "%d pixels" % int(world.sum()))
        # Mist: the mean over each pixel's samples in both engines (their
        # own 4 samples within the 0.01 px filter), so away from the
        # outlines within what the depth's spread gives.
        mist_error = float(np.abs(sunlit_["Mist"] - cycles["Mist"])[inside].max())
        print("data passes: Mist: from %.3f to %.3f, worst difference %.2e away from the "
              "outlines" % (float(cycles["Mist"].min()), float(cycles["Mist"].max()),
                            mist_error))
        # The depth's 1e-3 (of about 10 units) over the mist's 8 units.
        checks.check("Mist: within 2e-3 of Cycles' away from the outlines, 1 on the world, a "
                     "range of values", mist_error <= 2e-3 and
                     bool(np.all(sunlit_["Mist"][world] == 1.0)) and
                     float(cycles["Mist"][inside].max() - cycles["Mist"][inside].min()) > 0.2,
                     "worst %.2e" % mist_error)
        # UV: the render UV map's coordinates and the share of samples on
        # a surface with UVs, as Cycles' (0 where the world is seen).
        uv_error = float(np.abs(sunlit_["UV"] - cycles["UV"])[inside].max())
        with_uv = inside & (cycles["UV"][..., 2] == 1.0)
        print("data passes: UV: %d pixels on surfaces with UVs, worst difference %.2e away "
              "from the outlines" % (int(with_uv.sum()), uv_error))
        # The cube's faces span about 10 pixels: its UVs change by 0.1 a
        # pixel, and the two engines' first samples land apart within the
        # filter's reach (the depth's 1e-3 above).
        checks.check("UV: within 1e-2 of Cycles' away from the outlines, surfaces with UVs in "
                     "view", uv_error <= 1e-2 and int(with_uv.sum()) > 40,
                     "worst %.2e" % uv_error)
        # AO (World > Ambient Occlusion > Distance 1): 4 samples a pixel, so
        # compared as the frame's mean over the surfaces (about 25 000 rays)
        # and 0 where the world is seen.
        ao_s = float(sunlit_["AO"][..., 0][surface].mean())
        ao_c = float(cycles["AO"][..., 0][surface].mean())
        print("data passes: AO: the surfaces' mean %.4f, Cycles' %.4f" % (ao_s, ao_c))
        checks.check("AO: the surfaces' mean within 2 % of Cycles', occlusion in view, 0 on "
                     "the world", abs(ao_s / ao_c - 1.0) <= 0.02 and ao_c < 0.98 and
                     bool(np.all(sunlit_["AO"][world] == 0.0)),
                     "%.4f against %.4f" % (ao_s, ao_c))
        # Normal: the first surface's shading normal (the spheres are
        # smooth-shaded: it turns within each pixel), 0 on the world.
        # Cycles 4+ writes the closures' normals, which it bends where a
        # smooth normal would reflect below the surface (at the spheres'
        # grazing rims): those few pixels may differ.
        differences = np.abs(sunlit_["Normal"] - cycles["Normal"]).max(axis=-1)[inside]
        normal_error = float(differences.max())
        off = float(np.mean(differences > 1e-2))
        print("data passes: Normal: worst difference %.2e away from the outlines, %.2f %% of "
              "those pixels beyond 1e-2" % (normal_error, 100 * off))
        checks.check("Normal: within 1e-2 of Cycles' on 99 % of the pixels away from the "
                     "outlines, 0 on the world",
                     off <= 0.01 and bool(np.all(sunlit_["Normal"][world] == 0.0)),
                     "worst %.2e, %.2f %% beyond 1e-2" % (normal_error, 100 * off))
        cube = inside & (cycles["IndexOB"] == OBJECT_INDICES["cube"])
        checks.check("control: the cube's pass index changed shows as 4 on its pixels",
                     bool(cube.any()) and bool(np.all(changed["IndexOB"][cube] == 4)))
    finally:
        sunlit.unregister()


if __name__ == "__main__":
    et.run("data passes", main)
