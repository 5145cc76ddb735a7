"""Run inside Blender: blender -b --factory-startup --python-exit-code 1 -P this
(or, under the bpy module, PYTHON this).

The Holdout shader node in Sunlit as in Cycles, in the same Blender, with
Film > Transparent: on a grey ground under the synthetic sky and a Sun
lamp, a sphere whose material is a Holdout alone and a red cube whose
material mixes a Diffuse BSDF with a Holdout (Mix Shader, Fac 0.4 of the
Holdout). Each engine renders two seeded halves.

Checks:
- alpha per pixel as Cycles' but on the outlines (a pixel centre on an
  edge goes either way): 0 on the sphere, 0.6 on the cube, 1 on the ground;
- the same on an opaque film (Film > Transparent off), where Cycles keeps
  the holdouts' alpha and makes the rest 1, the sky included;
- the premultiplied colour against Cycles' on 8 x 8-pixel block means
  (texture_testing: mean within 1 %, p90 within 4 %) over the frame: the
  cube's 0.6 of its light, the sphere black, its shadow on the ground;
- the check can fail: the cube without its Holdout (Fac 0) fails it.
"""

import os
import sys
import tempfile

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import texture_testing as tt  # noqa: E402  (puts the add-on and helpers on sys.path)
import engine_testing  # noqa: E402

WIDTH, HEIGHT = 96, 72
SAMPLES = 128  # per engine, in two seeded halves
OPAQUE_SAMPLES = 16  # alpha alone: a pixel's share of held-out samples
EDGE_SHARE = 0.04  # of the frame's pixels whose alpha may differ (outlines)


def build(folder):
    scene = tt.sunny_ground(folder, 40.0, 200.0)
    hole = tt.new_material("hole")
    holdout = hole.node_tree.nodes.new("ShaderNodeHoldout")
    hole.node_tree.links.new(holdout.outputs[0], tt.output_node(hole).inputs["Surface"])
    bpy.ops.mesh.primitive_uv_sphere_add(radius=0.35, location=(0.5, 0.1, 0.35), segments=32,
                                         ring_count=16)
    bpy.ops.object.shade_smooth()
    bpy.context.active_object.data.materials.append(hole)
    partly = tt.new_material("partly")
    tree = partly.node_tree
    diffuse = tt.diffuse_surface(partly, colour=(0.7, 0.1, 0.08))
    holdout = tree.nodes.new("ShaderNodeHoldout")
    mix = tree.nodes.new("ShaderNodeMixShader")
    mix.name = "mix"
    mix.inputs["Fac"].default_value = 0.4
    tree.links.new(diffuse.outputs["BSDF"], mix.inputs[1])
    tree.links.new(holdout.outputs[0], mix.inputs[2])
    tree.links.new(mix.outputs["Shader"], tt.output_node(partly).inputs["Surface"])
    bpy.ops.mesh.primitive_cube_add(size=0.7, location=(-0.5, 0.2, 0.35))
    bpy.context.active_object.data.materials.append(partly)
    tt.perspective_camera(scene, (0.0, -3.2, 1.7), (0.0, 0.2, 0.3), 40.0, WIDTH, HEIGHT)
    return scene


def halves(scene, folder, engine, tag):
    return tt.transparent_film_halves(scene, folder, engine, tag, SAMPLES)


def opaque_alpha(scene, folder, engine):
    """The alpha (H x W) of an opaque-film render by `engine`."""
    def opaque(scene):
        scene.render.film_transparent = False
    pair = tt.transparent_film_halves(scene, folder, engine, "opaque", OPAQUE_SAMPLES,
                                      setup=opaque)
    return 0.5 * (pair[0][..., 3] + pair[1][..., 3])


def check_alpha(checks, film, alpha_s, alpha_c, levels_wanted):
    """Sunlit's alpha against Cycles' but on the outlines, with Cycles'
    pixels at each of `levels_wanted` (alpha values) present."""
    differ = float(np.mean(np.abs(alpha_s - alpha_c) > 1e-3))
    levels = {value: int(np.sum(np.abs(alpha_c - value) < 1e-6)) for value in levels_wanted}
    print("holdout shader, %s film: alpha differs on %.2f %% of the pixels; Cycles' pixels "
          "at %s: %s" % (film, 100 * differ, " / ".join("%g" % v for v in levels_wanted),
                         levels))
    checks.check("%s film: alpha as Cycles' but on the outlines (at most %.0f %% of the "
                 "pixels), with pixels at 0 (the sphere), 0.6 (the cube) and 1 (the rest)"
                 % (film, 100 * EDGE_SHARE),
                 differ <= EDGE_SHARE and min(levels.values()) > 50,
                 "%.2f %% differ; %s" % (100 * differ, levels))


def main(checks):
    import sunlit

    sunlit.register()
    try:
        with tempfile.TemporaryDirectory() as folder:
            scene = build(folder)
            got = {engine: halves(scene, folder, engine, "holdout")
                   for engine in ("SUNLIT", "CYCLES")}
            alpha_s = 0.5 * (got["SUNLIT"][0][..., 3] + got["SUNLIT"][1][..., 3])
            alpha_c = 0.5 * (got["CYCLES"][0][..., 3] + got["CYCLES"][1][..., 3])
            check_alpha(checks, "transparent", alpha_s, alpha_c, (0.0, 0.6, 1.0))
            check_alpha(checks, "opaque", opaque_alpha(scene, folder, "SUNLIT"),
                        opaque_alpha(scene, folder, "CYCLES"), (0.0, 0.6, 1.0))
            frame = (0, HEIGHT, 0, WIDTH)
            render = {engine: tt.Render(pair[0][..., :3], pair[1][..., :3], pair.seconds)
                      for engine, pair in got.items()}
            tt.check_regions(checks.check, "holdout shader", render["SUNLIT"], render["CYCLES"],
                             [("frame", frame)])
            bpy.data.materials["partly"].node_tree.nodes["mix"].inputs["Fac"].default_value = 0.0
            whole = halves(scene, folder, "SUNLIT", "whole")
            wrong = tt.compare(tt.Render(whole[0][..., :3], whole[1][..., :3], 0.0),
                               render["CYCLES"], frame)
            checks.check("control: the cube without its Holdout fails the comparison",
                         not tt.passes(wrong), tt.describe(wrong))
    finally:
        sunlit.unregister()


if __name__ == "__main__":
    engine_testing.run("holdout shader", main)
