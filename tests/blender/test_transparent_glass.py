"""Run inside Blender: blender -b --factory-startup --python-exit-code 1 -P this
(or, under the bpy module, PYTHON this).

Film > Transparent > Transparent Glass in Sunlit as in Cycles, in the same
Blender: a smooth glass sphere (Glass BSDF, roughness 0) and a frosted one
(roughness 0.5: a GGX alpha of 0.25, above the 0.1 threshold) in front of
the background, beside a grey cube, under the synthetic sky alone (a sun
through smooth glass casts caustics that only BSDF sampling finds, issue
of its own), with the film transparent. Each engine renders two seeded halves.

Checks:
- with Transparent Glass on, alpha against Cycles' on 8 x 8-pixel block
  means (within 0.03): the background seen through the smooth sphere
  leaves alpha, the frosted sphere stays opaque;
- the premultiplied colour against Cycles' (texture_testing: mean within
  1 %, p90 within 4 %) over the frame;
- the smooth sphere's alpha is below 0.5 in its middle and the frosted
  one's 1 (the setting and its threshold act);
- the check can fail: Transparent Glass off (the glass opaque, the
  background in its colour) fails the alpha comparison.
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
SAMPLES = 256  # per engine, in two seeded halves
ALPHA_TOLERANCE = 0.03  # on 8 x 8 block means


def glass_sphere(name, location, roughness):
    material = tt.new_material(name)
    bsdf = material.node_tree.nodes.new("ShaderNodeBsdfGlass")
    bsdf.distribution = "GGX"
    bsdf.inputs["Roughness"].default_value = roughness
    material.node_tree.links.new(bsdf.outputs["BSDF"],
                                 tt.output_node(material).inputs["Surface"])
    bpy.ops.mesh.primitive_uv_sphere_add(radius=0.3, location=location, segments=48,
                                         ring_count=24)
    bpy.ops.object.shade_smooth()
    bpy.context.active_object.name = name
    bpy.context.active_object.data.materials.append(material)


def build(folder):
    scene = tt.sunny_ground(folder, 40.0, 200.0)
    # The sky alone: a sun through smooth glass makes caustics on the
    # ground that only BSDF sampling finds, whose noise is not this test's.
    bpy.data.objects.remove(bpy.data.objects["sun"], do_unlink=True)
    grey = bpy.data.materials["grey"]
    bpy.ops.mesh.primitive_cube_add(size=0.5, location=(0.0, 0.6, 0.25))
    bpy.context.active_object.data.materials.append(grey)
    glass_sphere("clear", (-0.45, 0.0, 0.9), 0.0)
    glass_sphere("frosted", (0.45, 0.0, 0.9), 0.5)
    tt.perspective_camera(scene, (0.0, -3.0, 1.0), (0.0, 0.2, 0.7), 40.0, WIDTH, HEIGHT)
    return scene


def halves(scene, folder, engine, tag, glass=True):
    def transparent_glass(scene):
        scene.cycles.film_transparent_glass = glass
        scene.cycles.film_transparent_roughness = 0.1
    return tt.transparent_film_halves(scene, folder, engine, tag, SAMPLES, transparent_glass)


def block_alpha(pair):
    alpha = 0.5 * (pair[0][..., 3] + pair[1][..., 3])
    rows, cols = HEIGHT // tt.BLOCK, WIDTH // tt.BLOCK
    return alpha[:rows * tt.BLOCK, :cols * tt.BLOCK].reshape(
        rows, tt.BLOCK, cols, tt.BLOCK).mean(axis=(1, 3)), alpha


def main(checks):
    import sunlit

    sunlit.register()
    try:
        with tempfile.TemporaryDirectory() as folder:
            scene = build(folder)
            got = {engine: halves(scene, folder, engine, "glass")
                   for engine in ("SUNLIT", "CYCLES")}
            blocks = {engine: block_alpha(pair) for engine, pair in got.items()}
            worst = float(np.abs(blocks["SUNLIT"][0] - blocks["CYCLES"][0]).max())
            checks.check("Transparent Glass: alpha as Cycles' on 8 x 8 block means (within %.2f)"
                         % ALPHA_TOLERANCE, worst <= ALPHA_TOLERANCE, "worst block %.4f" % worst)
            render = {engine: tt.Render(pair[0][..., :3], pair[1][..., :3], pair.seconds)
                      for engine, pair in got.items()}
            frame = (0, HEIGHT, 0, WIDTH)
            tt.check_regions(checks.check, "Transparent Glass", render["SUNLIT"],
                             render["CYCLES"], [("frame", frame)])
            alpha = blocks["SUNLIT"][1]
            # The spheres' middles: where each centre projects (the camera
            # looks along +y at the spheres' height, a third of the frame in).
            row = HEIGHT // 2 - 2
            clear, frosted = alpha[row, WIDTH * 29 // 100], alpha[row, WIDTH * 71 // 100]
            print("transparent glass: alpha in the clear sphere's middle %.3f (Cycles %.3f), "
                  "the frosted one's %.3f (Cycles %.3f)"
                  % (clear, blocks["CYCLES"][1][row, WIDTH * 29 // 100], frosted,
                     blocks["CYCLES"][1][row, WIDTH * 71 // 100]))
            checks.check("the clear sphere lets the background through (alpha < 0.5), the "
                         "frosted one stays opaque (alpha 1)", clear < 0.5 and frosted == 1.0,
                         "clear %.3f, frosted %.3f" % (clear, frosted))
            off = block_alpha(halves(scene, folder, "SUNLIT", "opaque-glass", glass=False))[0]
            wrong = float(np.abs(off - blocks["CYCLES"][0]).max())
            checks.check("control: Transparent Glass off fails the alpha comparison",
                         wrong > ALPHA_TOLERANCE, "worst block %.4f" % wrong)
    finally:
        sunlit.unregister()


if __name__ == "__main__":
    engine_testing.run("transparent glass", main)
