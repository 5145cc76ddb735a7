"""Run inside Blender: blender -b --factory-startup --python-exit-code 1 -P this
(or, under the bpy module, PYTHON this).

Film > Transparent renders in Sunlit as in Cycles, in the same Blender:
the background leaves the combined pass (transparent black, alpha 0) while
the world still lights the scene. The scene, seen in perspective under the
synthetic sky (texture_testing.sky_image) and a Sun lamp, with the world's
background around it: a small ground, a grey cube casting its shadow, and a
red card of coverage 0.5 (Diffuse and Transparent BSDF mixed half and half)
standing against the background, a sphere held out (Object > Visibility
> Holdout) beside the cube, which casts its shadow on the ground all the
same, and a white card the camera does not see (Ray Visibility > Camera
off), which still shades the ground and lights the cube. (That
reflections keep the world is tests/c/test_film_transparent.c's mirror.)

Each engine renders two seeded halves (texture_testing's settings: a
0.01 px pixel filter, so each pixel's samples all go through its centre
and its alpha is 0 or 1 but where a cut-out's coverage averages).

Checks:
- every pixel where Cycles' alpha is 0 is (0, 0, 0, 0) in Sunlit, and
  those are a good share of the frame (the background is in view);
- alpha: per pixel equal to Cycles' but on the outlines (a pixel centre
  on an edge goes either way), and the card's mean alpha 0.5 in both;
- the premultiplied colour against Cycles' on 8 x 8-pixel block means
  (texture_testing: mean within 1 %, p90 within 4 %), over the frame and
  the card;
- Sunlit with the film opaque gives, bit for bit, the same pixels where
  nothing of the background shows (alpha 1): the world lights the scene
  as before;
- the held-out sphere: a hole (0, 0, 0, 0) where Cycles' is, its shadow on
  the ground compared with the rest of the frame, and with the film opaque
  black in both engines;
- the unseen card: its box compared as a region of its own (what lies
  behind it, and its light on the ground), and Sunlit with the card seen
  fails that comparison (the control);
- and the check can fail: the opaque film's image, background in colour,
  fails the first check.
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
import engine_testing  # noqa: E402

WIDTH, HEIGHT = 160, 120
SAMPLES = 128  # per engine, in two seeded halves
EDGE_SHARE = 0.03  # of the frame's pixels whose alpha may differ (outlines)


def build(folder):
    sky = tt.sky_image(folder)
    scene = tt.reset_scene(sky)
    tt.add_sun(scene, 35.0, 210.0)
    grey = tt.new_material("grey")
    tt.diffuse_surface(grey, colour=(0.6, 0.6, 0.6))
    tt.plane("ground", (0.0, 0.0, 0.0), grey, size=3.0)
    bpy.ops.mesh.primitive_cube_add(size=0.8, location=(-0.6, 0.2, 0.4))
    bpy.context.active_object.data.materials.append(grey)
    # Half a Diffuse BSDF, half a Transparent BSDF (a Mix Shader): the
    # coverage of a Principled Alpha 0.5, without Principled v2's own
    # difference on a red card under a grazing sun (1.3 % under 5.0, alpha
    # 1 or not), which is not the film's.
    card = tt.new_material("card")
    tree = card.node_tree
    diffuse = tt.diffuse_surface(card, colour=(0.7, 0.1, 0.08))
    clear = tree.nodes.new("ShaderNodeBsdfTransparent")
    mix = tree.nodes.new("ShaderNodeMixShader")
    mix.inputs["Fac"].default_value = 0.5
    tree.links.new(clear.outputs["BSDF"], mix.inputs[1])
    tree.links.new(diffuse.outputs["BSDF"], mix.inputs[2])
    tree.links.new(mix.outputs["Shader"], tt.output_node(card).inputs["Surface"])
    if hasattr(card, "blend_method"):
        card.blend_method = "BLEND"  # EEVEE's; Cycles and Sunlit take the coverage
    # Beyond the ground from the camera: the world is behind it.
    bpy.ops.mesh.primitive_plane_add(size=1.0, location=(1.0, 1.4, 1.3),
                                     rotation=(math.radians(90.0), 0.0, math.radians(20.0)))
    bpy.context.active_object.name = "card"
    bpy.context.active_object.data.materials.append(card)
    bpy.ops.mesh.primitive_uv_sphere_add(radius=0.35, location=(0.35, -0.5, 0.35),
                                         segments=32, ring_count=16)
    held = bpy.context.active_object
    held.name = "held out"
    held.data.materials.append(grey)
    held.is_holdout = True
    # A white card the camera does not see (Ray Visibility > Camera off):
    # it still shades the ground and lights the cube's side.
    white = tt.new_material("white")
    tt.diffuse_surface(white, colour=(0.9, 0.9, 0.9))
    bpy.ops.mesh.primitive_plane_add(size=0.9, location=(-1.25, -0.9, 0.5),
                                     rotation=(0.0, math.radians(90.0), math.radians(-30.0)))
    unseen = bpy.context.active_object
    unseen.name = "unseen card"
    unseen.data.materials.append(white)
    unseen.visible_camera = False
    tt.perspective_camera(scene, (0.4, -4.2, 1.9), (0.3, 0.2, 0.5), 40.0, WIDTH, HEIGHT)
    return scene


def render(scene, folder, engine, seed, tag, transparent=True):
    if engine == "CYCLES":
        car_scene.set_cycles(scene, SAMPLES // 2, seed=seed, max_bounces=tt.MAX_BOUNCES)
    else:
        car_scene.set_sunlit(scene, SAMPLES // 2, seed=seed, max_bounces=tt.MAX_BOUNCES,
                             mode="OFF", extract=False)
    scene.render.film_transparent = transparent  # after the settings, which clear it
    path = engine_testing.render_to_exr(scene, folder, "%s-%s-%d" % (tag, engine.lower(), seed))
    return engine_testing.exr_rgba(path).astype(np.float64)  # top row first, as the file


def both_halves(scene, folder, engine, tag):
    return tt.seeded_halves(lambda seed: render(scene, folder, engine, seed, tag))


def as_render(halves):
    """texture_testing.Render of the halves' colour (premultiplied)."""
    return tt.Render(halves[0][..., :3], halves[1][..., :3], halves.seconds)


def object_region(scene, name):
    """(top, bottom, left, right) pixels of an object's projected bounding
    box, whole blocks inside the frame."""
    from bpy_extras.object_utils import world_to_camera_view
    from mathutils import Vector

    bpy.context.view_layer.update()  # the new camera's matrix_world
    obj = bpy.data.objects[name]
    corners = [world_to_camera_view(scene, scene.camera, obj.matrix_world @ Vector(c))
               for c in obj.bound_box]
    xs = [c.x * WIDTH for c in corners]
    ys = [(1.0 - c.y) * HEIGHT for c in corners]
    left, right = max(0, int(min(xs))), min(WIDTH, int(math.ceil(max(xs))))
    top, bottom = max(0, int(min(ys))), min(HEIGHT, int(math.ceil(max(ys))))
    return (top, bottom, left, right)


def main(checks):
    import sunlit

    sunlit.register()
    try:
        with tempfile.TemporaryDirectory() as folder:
            scene = build(folder)
            sunlit_halves = both_halves(scene, folder, "SUNLIT", "transparent")
            cycles_halves = both_halves(scene, folder, "CYCLES", "transparent")
            opaque = render(scene, folder, "SUNLIT", 0, "opaque", transparent=False)
            cycles_opaque = render(scene, folder, "CYCLES", 0, "opaque", transparent=False)
            bpy.data.objects["unseen card"].visible_camera = True
            seen = render(scene, folder, "SUNLIT", 0, "seen")
            bpy.data.objects["unseen card"].visible_camera = False
            compare(checks.check, scene, sunlit_halves, cycles_halves, opaque, cycles_opaque)
            compare_holdout(checks.check, scene, sunlit_halves, cycles_halves, opaque,
                            cycles_opaque)
            compare_unseen(checks.check, scene, sunlit_halves, cycles_halves, seen)
    finally:
        sunlit.unregister()


def compare(check, scene, sunlit_halves, cycles_halves, opaque, cycles_opaque):
    cycles_alpha = 0.5 * (cycles_halves[0][..., 3] + cycles_halves[1][..., 3])
    background = (cycles_halves[0][..., 3] == 0.0) & (cycles_halves[1][..., 3] == 0.0)
    share = float(background.mean())
    print("film transparent: background %.1f%% of the frame" % (100 * share))
    check("the background is in view (a quarter of the frame or more)", share > 0.25,
          "%.1f%%" % (100 * share))
    for seed, half in enumerate(sunlit_halves):
        clear = np.all(half[background] == 0.0, axis=-1)
        check("Sunlit seed %d: (0, 0, 0, 0) wherever Cycles' alpha is 0" % seed,
              bool(clear.all()), "%d of %d pixels not" % (int((~clear).sum()), clear.size))
    # Where Cycles' opaque film shows the world (not the held-out sphere's
    # black), so does Sunlit's.
    world = background & ~np.all(cycles_opaque[..., :3] == 0.0, axis=-1)
    clear_opaque = np.all(opaque[world][..., :3] == 0.0, axis=-1)
    check("control: the opaque film shows the background there", not clear_opaque.any(),
          "%d of %d pixels black" % (int(clear_opaque.sum()), clear_opaque.size))

    sunlit_alpha = 0.5 * (sunlit_halves[0][..., 3] + sunlit_halves[1][..., 3])
    card = object_region(scene, "card")
    solid = ((cycles_alpha == 1.0) | (cycles_alpha == 0.0))
    top, bottom, left, right = card
    solid[top:bottom, left:right] = False  # the card's coverage is a mean, compared below
    differ = solid & (sunlit_alpha != cycles_alpha)
    check("alpha as Cycles' but on the outlines (<= %.0f%% of the frame)" % (100 * EDGE_SHARE),
          float(differ.mean()) <= EDGE_SHARE,
          "%.2f%% of the pixels differ" % (100 * float(differ.mean())))
    covered = cycles_alpha[top:bottom, left:right] > 0.0
    card_alpha = (float(sunlit_alpha[top:bottom, left:right][covered].mean()),
                  float(cycles_alpha[top:bottom, left:right][covered].mean()))
    print("film transparent: the card's mean alpha: Sunlit %.3f, Cycles %.3f" % card_alpha)
    check("the card's alpha is 0.5 in both (within 0.03)",
          all(abs(a - 0.5) <= 0.03 for a in card_alpha), "%.3f / %.3f" % card_alpha)

    tt.check_regions(check, "film transparent", as_render(sunlit_halves),
                     as_render(cycles_halves),
                     [("the whole frame", (0, HEIGHT, 0, WIDTH)), ("the card", card)])

    inside = (sunlit_halves[0][..., 3] == 1.0)
    # The opaque film's alpha reads 1 everywhere; the colour is what counts.
    same_colour = np.all(opaque[inside][..., :3] == sunlit_halves[0][inside][..., :3], axis=-1)
    check("where alpha is 1 the opaque film's colour is the same, bit for bit",
          bool(same_colour.all()), "%d of %d pixels differ" % (int((~same_colour).sum()),
                                                              same_colour.size))


def compare_holdout(check, scene, sunlit_halves, cycles_halves, opaque, cycles_opaque):
    top, bottom, left, right = object_region(scene, "held out")
    cycles_alpha = np.minimum(cycles_halves[0][..., 3], cycles_halves[1][..., 3])
    hole = np.zeros(cycles_alpha.shape, bool)
    hole[top:bottom, left:right] = cycles_alpha[top:bottom, left:right] == 0.0
    # The hole within the sphere's box: Cycles' pixels of alpha 0 there that
    # are not background (the ground or the cube behind it in the opaque
    # render: lit, not black, in Cycles' opaque image too would be the
    # background; the held-out sphere is black there).
    black = np.all(cycles_opaque[..., :3] == 0.0, axis=-1)
    hole &= black
    count = int(hole.sum())
    check("the held-out sphere makes a hole in Cycles' image (100 pixels or more)",
          count >= 100, "%d pixels" % count)
    for seed, half in enumerate(sunlit_halves):
        clear = np.all(half[hole] == 0.0, axis=-1)
        check("Sunlit seed %d: the held-out sphere is (0, 0, 0, 0) where Cycles' is" % seed,
              bool(clear.all()), "%d of %d pixels not" % (int((~clear).sum()), clear.size))
    opaque_black = np.all(opaque[hole][..., :3] == 0.0, axis=-1)
    check("with the film opaque the held-out sphere is black in Sunlit as in Cycles",
          bool(opaque_black.all()), "%d of %d pixels not" % (int((~opaque_black).sum()),
                                                             opaque_black.size))


def compare_unseen(check, scene, sunlit_halves, cycles_halves, seen):
    region = object_region(scene, "unseen card")
    tt.check_regions(check, "camera-invisible card", as_render(sunlit_halves),
                     as_render(cycles_halves), [("its box", region)])
    # The control: the card seen, as the camera would without the setting.
    seen_render = tt.Render(seen[..., :3], seen[..., :3], 0.0)  # its figures only
    figures = tt.compare(seen_render, as_render(cycles_halves), region)
    check("control: the card seen fails the comparison", not tt.passes(figures),
          tt.describe(figures))


if __name__ == "__main__":
    blender_probe.run(main, "film transparent")
