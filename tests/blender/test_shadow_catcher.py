"""Run inside Blender: blender -b --factory-startup --python-exit-code 1 -P this
(or, under the bpy module, PYTHON this).

The shadow catcher in Sunlit as in Cycles, in the same Blender: a car-like
body (a box with a cabin and four wheels, grey and red Diffuse) and a ball
that casts no shadow (Ray Visibility > Shadow off) on a ground plane marked
Object > Visibility > Shadow Catcher, under the synthetic sky
(texture_testing.sky_image) and a Sun lamp that throws the car's shadow
towards the camera, with Film > Transparent on: the car over a transparent
ground that keeps the shadow, the shot an artist composites over the
backplate.

Each engine renders two seeded halves in each of Cycles' two workflows
(texture_testing's settings: a 0.01 px pixel filter, no denoising):
- View Layer > Passes > Shadow Catcher off (the default): Combined is the
  approximate shadow catcher, the car over black whose alpha on the ground
  is the shadow's density;
- the pass on: Combined is the matte (the ground transparent black) and
  the Shadow Catcher pass holds the ratio to multiply the backplate by,
  per colour channel.

Checks (the issue's criterion: 8 x 8-pixel block means within 0.03 of
Cycles', on values that live in 0..1):
- the approximate Combined's alpha over the frame and over the shadow's
  box, and its premultiplied colour in the whole blocks inside the car's
  projected bounding box (texture_testing's criterion, mean within 1 %, p90
  within 4 %);
- the Shadow Catcher pass over the frame and the shadow's box, and the
  shadow is there (its box's mean ratio under 0.6);
- with the pass on, the ground is (0, 0, 0, 0) in Combined wherever it is
  in Cycles' (the matte), and the pass is in the result (the multilayer
  EXR) under Cycles' name;
- the check can fail: a ratio of 1 everywhere (no shadow) fails it, and so
  does the ball casting its shadow (its Shadow visibility not exported:
  worst block 0.64, found by hand);
- and Sunlit's own advantage, printed: the pass's noise in the shadow (the
  halves' spread) beside Cycles', at the wall time each took.
"""

import math
import os
import sys
import tempfile

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import texture_testing as tt  # noqa: E402  (puts the add-on and helpers on sys.path)
import blender_probe  # noqa: E402
import car_scene  # noqa: E402
import engine_testing  # noqa: E402  (puts bench/blender on sys.path)
import exr_layers  # noqa: E402

WIDTH, HEIGHT = 128, 96
SAMPLES = 128  # per engine and workflow, in two seeded halves
BLOCK = 8
BLOCK_TOLERANCE = 0.03  # absolute, on alpha and the ratio


def box(name, size, location, material):
    bpy.ops.mesh.primitive_cube_add(size=1.0, location=location)
    obj = bpy.context.active_object
    obj.name = name
    obj.scale = size
    obj.data.materials.append(material)
    return obj


def build(folder):
    sky = tt.sky_image(folder)
    scene = tt.reset_scene(sky)
    # The sun behind the car and to its left as the camera sees it: the
    # shadow falls on the ground in front, clear of the car.
    tt.add_sun(scene, 40.0, 60.0, strength=4.0, angle_deg=1.0)
    grey = tt.new_material("ground grey")
    tt.diffuse_surface(grey, colour=(0.5, 0.5, 0.5))
    ground = tt.plane("ground", (0.0, 0.0, 0.0), grey, size=6.0)
    ground.is_shadow_catcher = True
    paint = tt.new_material("paint")
    tt.diffuse_surface(paint, colour=(0.6, 0.08, 0.06))
    dark = tt.new_material("tyre")
    tt.diffuse_surface(dark, colour=(0.05, 0.05, 0.05))
    box("body", (1.8, 0.8, 0.35), (0.0, 0.0, 0.42), paint)
    box("cabin", (0.9, 0.7, 0.3), (-0.1, 0.0, 0.75), paint)
    for k, (x, y) in enumerate(((0.6, 0.42), (0.6, -0.42), (-0.6, 0.42), (-0.6, -0.42))):
        bpy.ops.mesh.primitive_cylinder_add(radius=0.22, depth=0.16, location=(x, y, 0.22),
                                            rotation=(math.radians(90.0), 0.0, 0.0),
                                            vertices=24)
        wheel = bpy.context.active_object
        wheel.name = "wheel %d" % k
        wheel.data.materials.append(dark)
    # A ball above the ground beside the car that casts no shadow (Ray
    # Visibility > Shadow off): where its sun shadow would fall the ratio
    # stays the lit ground's, as in Cycles. It floats a metre up: near the
    # ground it would also hide sky from the ground's bounce rays but not
    # from its shadow rays, which the two engines weigh differently (their
    # estimators disagree by design there: 3-6 % in a test of this scene).
    bpy.ops.mesh.primitive_uv_sphere_add(radius=0.25, location=(1.6, -1.0, 1.1), segments=24,
                                         ring_count=12)
    ball = bpy.context.active_object
    ball.name = "shadowless ball"
    ball.data.materials.append(paint)
    ball.visible_shadow = False
    tt.perspective_camera(scene, (1.2, -5.5, 2.4), (0.0, -0.6, 0.3), 40.0, WIDTH, HEIGHT)
    return scene


def set_pass(scene, on):
    layer = scene.view_layers[0]
    layer.cycles.use_pass_shadow_catcher = on
    layer.sunlit.use_pass_shadow_catcher = on


def render(scene, folder, engine, seed, tag):
    """{pass name: H x W x C float64, top row first} of one render."""
    # The settings below write a plain EXR, which 5.0 refuses while the
    # multilayer format of the last render is still chosen.
    engine_testing.compat.use_multilayer_exr(scene.render.image_settings, False)
    if engine == "CYCLES":
        car_scene.set_cycles(scene, SAMPLES // 2, seed=seed, max_bounces=tt.MAX_BOUNCES)
    else:
        car_scene.set_sunlit(scene, SAMPLES // 2, seed=seed, max_bounces=tt.MAX_BOUNCES,
                             mode="OFF", extract=False)
    scene.render.film_transparent = True  # after the settings, which clear it
    path = engine_testing.render_to_exr(scene, folder, "%s-%s-%d" % (tag, engine.lower(), seed),
                                        multilayer=True)
    return exr_layers.passes(engine_testing.read_exr(path), scene.view_layers[0].name,
                             (("Combined", "RGBA"), ("Shadow Catcher", "RGB")))


def both_halves(scene, folder, engine, tag):
    return tt.seeded_halves(lambda seed: render(scene, folder, engine, seed, tag))


def mean_of(halves, name, channels=slice(None)):
    return 0.5 * (halves[0][name][..., channels] + halves[1][name][..., channels])


def block_means(image, region):
    top, bottom, left, right = region
    rows, cols = (bottom - top) // BLOCK, (right - left) // BLOCK
    part = image[top:top + rows * BLOCK, left:left + cols * BLOCK]
    return part.reshape(rows, BLOCK, cols, BLOCK, -1).mean(axis=(1, 3))


def block_difference(test, reference, region):
    """The largest absolute difference of 8 x 8 block means (any channel)
    over `region`, and the mean one."""
    difference = np.abs(block_means(test, region) - block_means(reference, region))
    return float(difference.max()), float(difference.mean())


def shadow_box(ratio):
    """(top, bottom, left, right): whole blocks around Cycles' shadow (mean
    ratio below 0.7), grown by a block."""
    rows, cols = np.nonzero(ratio.mean(axis=-1) < 0.7)
    top = max(0, (rows.min() // BLOCK - 1) * BLOCK)
    bottom = min(HEIGHT, (rows.max() // BLOCK + 2) * BLOCK)
    left = max(0, (cols.min() // BLOCK - 1) * BLOCK)
    right = min(WIDTH, (cols.max() // BLOCK + 2) * BLOCK)
    return (int(top), int(bottom), int(left), int(right))


def car_region():
    """(top, bottom, left, right): whole blocks inside the car's projected
    bounding box (body, cabin, wheels; not the ball)."""
    from bpy_extras.object_utils import world_to_camera_view
    from mathutils import Vector

    scene = bpy.context.scene
    bpy.context.view_layer.update()  # the new camera's matrix_world
    xs, ys = [], []
    for obj in scene.objects:
        if obj.name in ("body", "cabin") or obj.name.startswith("wheel"):
            for corner in obj.bound_box:
                p = world_to_camera_view(scene, scene.camera, obj.matrix_world @ Vector(corner))
                xs.append(p.x * WIDTH)
                ys.append((1.0 - p.y) * HEIGHT)
    top = int(math.ceil(max(0.0, min(ys)) / BLOCK)) * BLOCK
    bottom = int(min(HEIGHT, max(ys)) // BLOCK) * BLOCK
    left = int(math.ceil(max(0.0, min(xs)) / BLOCK)) * BLOCK
    right = int(min(WIDTH, max(xs)) // BLOCK) * BLOCK
    return (top, bottom, left, right)


def check_blocks(check, what, test, reference, regions):
    for region_name, region in regions:
        worst, mean = block_difference(test, reference, region)
        print("shadow catcher: %s / %s: block means differ by %.4f at most, %.4f on average"
              % (what, region_name, worst, mean))
        check("%s / %s: 8x8 block means within %.2f of Cycles'" % (what, region_name,
                                                                 BLOCK_TOLERANCE),
              worst <= BLOCK_TOLERANCE, "worst %.4f" % worst)


def main(checks):
    import sunlit

    sunlit.register()
    try:
        with tempfile.TemporaryDirectory() as folder:
            scene = build(folder)
            set_pass(scene, False)
            approximate = {engine: both_halves(scene, folder, engine, "approximate")
                           for engine in ("SUNLIT", "CYCLES")}
            set_pass(scene, True)
            separate = {engine: both_halves(scene, folder, engine, "separate")
                        for engine in ("SUNLIT", "CYCLES")}
            set_pass(scene, False)
            compare(checks.check, approximate, separate)
    finally:
        sunlit.unregister()


def compare(check, approximate, separate):
    sunlit_ratio = None
    for engine in ("SUNLIT", "CYCLES"):
        present = all("Shadow Catcher" in half for half in separate[engine])
        check("%s: the Shadow Catcher pass is in the multilayer EXR" % engine, present)
        if not present:
            return
    sunlit_ratio = mean_of(separate["SUNLIT"], "Shadow Catcher")
    cycles_ratio = mean_of(separate["CYCLES"], "Shadow Catcher")
    region = shadow_box(cycles_ratio)
    frame = (0, HEIGHT, 0, WIDTH)
    top, bottom, left, right = region
    umbra = cycles_ratio.mean(axis=-1) < 0.7
    share, shade = float(umbra.mean()), float(cycles_ratio[umbra].mean())
    print("shadow catcher: the shadow's box %s; Cycles' ratio under 0.7 on %.1f%% of the "
          "frame, %.3f there on average" % (region, 100 * share, shade))
    check("the shadow is in view (2% of the frame or more, its mean ratio under 0.5)",
          share >= 0.02 and shade < 0.5, "%.1f%%, %.3f" % (100 * share, shade))
    regions = [("the frame", frame), ("the shadow", region)]
    check_blocks(check, "Shadow Catcher pass", sunlit_ratio, cycles_ratio, regions)
    worst, _ = block_difference(np.ones_like(cycles_ratio), cycles_ratio, region)
    check("control: a ratio of 1 everywhere fails the comparison", worst > BLOCK_TOLERANCE,
          "worst %.4f" % worst)

    # The approximate workflow's Combined: alpha carries the shadow.
    sunlit_alpha = mean_of(approximate["SUNLIT"], "Combined", slice(3, 4))
    cycles_alpha = mean_of(approximate["CYCLES"], "Combined", slice(3, 4))
    check_blocks(check, "approximate Combined's alpha", sunlit_alpha, cycles_alpha, regions)
    car_box = car_region()
    tt.check_regions(check, "approximate Combined",
                     tt.Render(approximate["SUNLIT"][0]["Combined"][..., :3],
                               approximate["SUNLIT"][1]["Combined"][..., :3],
                               approximate["SUNLIT"].seconds),
                     tt.Render(approximate["CYCLES"][0]["Combined"][..., :3],
                               approximate["CYCLES"][1]["Combined"][..., :3],
                               approximate["CYCLES"].seconds),
                     [("the car", car_box)])

    # The separate workflow's Combined is the matte: the ground transparent.
    ground = np.ones((HEIGHT, WIDTH), bool)
    for half in separate["CYCLES"]:
        ground &= np.all(half["Combined"] == 0.0, axis=-1)
    share = float(ground.mean())
    check("the matte's transparent ground is in view (a quarter of the frame or more)",
          share > 0.25, "%.1f%%" % (100 * share))
    for seed, half in enumerate(separate["SUNLIT"]):
        clear = np.all(half["Combined"][ground] == 0.0, axis=-1)
        check("Sunlit seed %d: the matte is (0, 0, 0, 0) wherever Cycles' is" % seed,
              bool(clear.all()), "%d of %d pixels not" % (int((~clear).sum()), clear.size))

    # The noise of the pass in the shadow: the halves' spread (the standard
    # error of their mean), per engine, and the time each took.
    for engine in ("SUNLIT", "CYCLES"):
        a = separate[engine][0]["Shadow Catcher"][top:bottom, left:right]
        b = separate[engine][1]["Shadow Catcher"][top:bottom, left:right]
        noise = float(np.sqrt(np.mean((a - b) ** 2 / 4.0)))
        print("shadow catcher: %s: the pass's per-pixel noise in the shadow's box %.4f "
              "(%d samples, %.1f s for both halves)"
              % (engine.title(), noise, SAMPLES, separate[engine].seconds))


if __name__ == "__main__":
    blender_probe.run(main, "shadow catcher")
