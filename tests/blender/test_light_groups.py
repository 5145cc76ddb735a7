"""Run inside Blender: blender -b --factory-startup --python-exit-code 1 -P this
(or, under the bpy module, PYTHON this).

View Layer > Light Groups in Sunlit as in Cycles, in the same Blender: a
ground, a grey cube and a small glowing box (an Emission shader) under the
synthetic sky (texture_testing.sky_image) with a Sun lamp and a Point lamp;
the view layer's groups "sky" (World > Light Group), "sun" (the Sun lamp),
"lamp" (the Point lamp) and "glow" (the glowing box). Each engine renders
two seeded halves into a multilayer EXR.

Checks:
- the four Combined_<group> passes are in the file, in both engines;
- Sunlit's groups add up to its Combined on every pixel (1e-4 relative):
  every source is in a group;
- each group against Cycles' (texture_testing's criterion on 8 x 8 block
  means: mean within 1 %, p90 within 4 %), over the frame (the glow over
  the blocks its light reaches: three tenths of its brightest or more);
- the check can fail: Sunlit's "sky" pass against Cycles' "sun" fails it;
- the extracted sun apart (world.sunlit.sun_lightgroup): under the CIE
  clear sky with its sun extracted (car_scene.cie_sky), the world in "sky"
  and its sun in "sun", Sunlit alone: the two add up to Combined, the sun's
  pass is black in the cube's shadow and bright beside it, and with the
  sun's group left empty its light is in "sky" (the world's group).
"""

import math
import os
import sys
import tempfile

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import texture_testing as tt  # noqa: E402  (puts the add-on and helpers on sys.path)
import car_scene  # noqa: E402
import engine_testing  # noqa: E402  (puts bench/blender on sys.path)
import exr_layers  # noqa: E402

WIDTH, HEIGHT = 128, 96
SAMPLES = 128  # per engine, in two seeded halves
GROUPS = ("sky", "sun", "lamp", "glow")


def build(folder):
    sky = tt.sky_image(folder)
    scene = tt.reset_scene(sky)
    tt.add_sun(scene, 35.0, 210.0)
    grey = tt.new_material("grey")
    tt.diffuse_surface(grey, colour=(0.6, 0.6, 0.6))
    tt.plane("ground", (0.0, 0.0, 0.0), grey, size=4.0)
    bpy.ops.mesh.primitive_cube_add(size=0.8, location=(-0.4, 0.3, 0.4))
    bpy.context.active_object.name = "cube"
    bpy.context.active_object.data.materials.append(grey)
    glow = tt.new_material("glow")
    tree = glow.node_tree
    emission = tree.nodes.new("ShaderNodeEmission")
    emission.inputs["Color"].default_value = (1.0, 0.5, 0.2, 1.0)
    emission.inputs["Strength"].default_value = 12.0
    tree.links.new(emission.outputs["Emission"], tt.output_node(glow).inputs["Surface"])
    # A closed box: its faces' backs light only its inside (both engines'
    # emission is two-sided).
    bpy.ops.mesh.primitive_cube_add(size=0.5, location=(0.9, 0.2, 0.25))
    card = bpy.context.active_object
    card.name = "card"
    card.data.materials.append(glow)
    point = bpy.data.lights.new("point", "POINT")
    point.energy = 150.0
    point.shadow_soft_size = 0.1
    point.color = (0.6, 0.7, 1.0)
    lamp = bpy.data.objects.new("point", point)
    lamp.location = (1.2, -1.4, 1.6)
    scene.collection.objects.link(lamp)
    layer = scene.view_layers[0]
    for name in GROUPS:
        layer.lightgroups.add(name=name)
    scene.world.lightgroup = "sky"
    bpy.data.objects["sun"].lightgroup = "sun"
    lamp.lightgroup = "lamp"
    card.lightgroup = "glow"
    tt.perspective_camera(scene, (0.6, -4.0, 2.0), (0.2, 0.2, 0.4), 40.0, WIDTH, HEIGHT)
    return scene


def render(scene, folder, engine, seed, tag, samples=SAMPLES // 2, extract=False):
    """{pass name: H x W x 3 float64, top row first} of one render."""
    engine_testing.compat.use_multilayer_exr(scene.render.image_settings, False)
    if engine == "CYCLES":
        car_scene.set_cycles(scene, samples, seed=seed, max_bounces=tt.MAX_BOUNCES)
    else:
        car_scene.set_sunlit(scene, samples, seed=seed, max_bounces=tt.MAX_BOUNCES,
                             mode="OFF", extract=extract)
    path = engine_testing.render_to_exr(scene, folder, "%s-%s-%d" % (tag, engine.lower(), seed),
                                        multilayer=True)
    names = ("Combined",) + tuple("Combined_%s" % g for g in GROUPS)
    return exr_layers.passes(engine_testing.read_exr(path), scene.view_layers[0].name,
                             [(name, "RGB") for name in names])


def halves(scene, folder, engine, tag):
    return tt.seeded_halves(lambda seed: render(scene, folder, engine, seed, tag))


def lit_region(image, block=8):
    """(top, bottom, left, right), whole blocks, around the pixels that get
    three tenths or more of the image's 99th-percentile light."""
    grey = image.mean(axis=-1)
    rows, cols = np.nonzero(grey >= 0.3 * float(np.percentile(grey, 99)))
    top, bottom = rows.min() // block * block, (rows.max() // block + 1) * block
    left, right = cols.min() // block * block, (cols.max() // block + 1) * block
    return (int(top), int(min(bottom, HEIGHT)), int(left), int(min(right, WIDTH)))


def sums_to_combined(check, what, passes, groups):
    total = sum(passes["Combined_%s" % g] for g in groups)
    combined = passes["Combined"]
    worst = float(np.max(np.abs(total - combined) / np.maximum(combined, 1e-3)))
    check("%s: the groups add up to Combined (1e-4 relative)" % what, worst <= 1e-4,
          "worst %.2e" % worst)


def main(checks):
    import sunlit

    sunlit.register()
    try:
        with tempfile.TemporaryDirectory() as folder:
            scene = build(folder)
            got = {engine: halves(scene, folder, engine, "groups")
                   for engine in ("SUNLIT", "CYCLES")}
            for engine, pair in got.items():
                present = all("Combined_%s" % g in half for half in pair for g in GROUPS)
                check = checks.check
                check("%s: Combined_sky, _sun, _lamp and _glow in the multilayer EXR" % engine,
                      present, ", ".join(sorted(pair[0])))
                if not present:
                    return
            sums_to_combined(checks.check, "Sunlit", got["SUNLIT"][0], GROUPS)
            frame = (0, HEIGHT, 0, WIDTH)
            for group in GROUPS:
                name = "Combined_%s" % group
                sunlit_render = tt.Render(got["SUNLIT"][0][name], got["SUNLIT"][1][name],
                                          got["SUNLIT"].seconds)
                cycles_render = tt.Render(got["CYCLES"][0][name], got["CYCLES"][1][name],
                                          got["CYCLES"].seconds)
                # The glow lights its own neighbourhood only: compared where
                # its light is (elsewhere its few, faint samples are noise).
                region = frame if group != "glow" else lit_region(cycles_render.image)
                tt.check_regions(checks.check, "light group %s" % group, sunlit_render,
                                 cycles_render, [("where it lights", region)])
            wrong = tt.compare(tt.Render(got["SUNLIT"][0]["Combined_sky"],
                                         got["SUNLIT"][1]["Combined_sky"], 0.0),
                               tt.Render(got["CYCLES"][0]["Combined_sun"],
                                         got["CYCLES"][1]["Combined_sun"], 0.0), frame)
            checks.check("control: Sunlit's sky against Cycles' sun fails the comparison",
                         not tt.passes(wrong), tt.describe(wrong))
            extracted_sun(checks, scene, folder)
    finally:
        sunlit.unregister()


def extracted_sun(checks, scene, folder):
    """The world's own sun, extracted, in a group of its own."""
    bpy.data.objects.remove(bpy.data.objects["sun"], do_unlink=True)
    hdri = car_scene.cie_sky(os.path.join(folder, "cie-clear.exr"), 35.0, 210.0,
                             width=256)
    world = car_scene.set_world(scene, hdri, car_scene.SKY_STRENGTH)
    world.lightgroup = "sky"
    world.sunlit.sun_lightgroup = "sun"
    apart = render(scene, folder, "SUNLIT", 0, "extracted", samples=32, extract=True)
    sums_to_combined(checks.check, "extracted sun apart", apart, GROUPS)
    sun = apart["Combined_sun"].mean(axis=-1)
    cube_shadow = sun[HEIGHT // 2:, :][apart["Combined_sky"].mean(axis=-1)[HEIGHT // 2:, :] > 0]
    print("light groups: extracted sun: the sun's pass from %.4f to %.4f on the lower half; "
          "the sky's mean %.4f" % (float(cube_shadow.min()), float(cube_shadow.max()),
                                   float(apart["Combined_sky"].mean())))
    checks.check("extracted sun apart: the sun's pass is black in a shadow and lit beside it",
                 float(cube_shadow.min()) == 0.0 and float(cube_shadow.max()) > 0.1)
    world.sunlit.sun_lightgroup = ""
    together = render(scene, folder, "SUNLIT", 0, "together", samples=32, extract=True)
    checks.check("the sun's group left empty: its light in the world's group ('sun' black)",
                 float(np.abs(together["Combined_sun"]).max()) == 0.0)
    difference = float(np.max(np.abs(together["Combined_sky"]
                                     - (apart["Combined_sky"] + apart["Combined_sun"]))))
    checks.check("the sun's group left empty: 'sky' is the two of them, bit for bit close "
                 "(1e-4)", difference <= 1e-4 * float(together["Combined_sky"].max()),
                 "largest difference %.2e" % difference)


if __name__ == "__main__":
    engine_testing.run("light groups", main)
