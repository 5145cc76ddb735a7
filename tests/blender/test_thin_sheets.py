"""Run inside Blender: blender -b --factory-startup --python-exit-code 1 -P this
(or, under the bpy module, PYTHON this).

Light through a thin sheet in Sunlit as in Cycles, in the same Blender: a
grey ground (Diffuse BSDF) under a sheet of an orange Transparent BSDF held
0.6 m up, under the synthetic sky (texture_testing.sky_image) with a Sun
lamp. Cycles' shadow rays pass a Transparent BSDF tinted by its colour
(transparent shadows); Sunlit's pass the sheet the add-on makes of it (the
library's thin glass at the smallest index) by its straight transmission
(docs/rendering.md, "Light through thin sheets"), so the sheet's shadow is
the sun tinted, not a dark patch. Each engine renders two seeded halves.

Checks, against Cycles (texture_testing's criterion on 8 x 8 block means:
mean within 1 %, p90 within 4 %):
- the frame, the sheet's tinted shadow on the ground in it;
- the check can fail: with the sheet white in Sunlit's render (the same
  sheet, another tint), the shadow's colour differs and the comparison
  fails.
"""

import os
import sys
import tempfile

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import texture_testing as tt  # noqa: E402  (puts the add-on and helpers on sys.path)
import car_scene  # noqa: E402
import engine_testing  # noqa: E402

WIDTH, HEIGHT = 96, 72
SAMPLES = 128  # per engine, in two seeded halves
TINT = (0.9, 0.45, 0.15, 1.0)


def build(folder):
    scene = tt.sunny_ground(folder, 55.0, 240.0)
    sheet = tt.new_material("sheet")
    transparent = sheet.node_tree.nodes.new("ShaderNodeBsdfTransparent")
    transparent.inputs["Color"].default_value = TINT
    sheet.node_tree.links.new(transparent.outputs["BSDF"],
                              tt.output_node(sheet).inputs["Surface"])
    bpy.ops.mesh.primitive_plane_add(size=1.2, location=(0.0, 0.0, 0.6))
    bpy.context.active_object.data.materials.append(sheet)
    tt.perspective_camera(scene, (0.4, -3.2, 1.5), (0.0, 0.2, 0.1), 40.0, WIDTH, HEIGHT)
    return scene, transparent


def main(checks):
    import sunlit

    sunlit.register()
    try:
        with tempfile.TemporaryDirectory() as folder:
            scene, transparent = build(folder)
            frame = (0, HEIGHT, 0, WIDTH)
            sunlit_render, cycles_render = tt.render_both(scene, folder, "sheet", SAMPLES,
                                                          SAMPLES)
            tt.check_regions(checks.check, "a Transparent BSDF sheet's shadow", sunlit_render,
                             cycles_render, [("frame", frame)])
            # The control: Sunlit with the sheet white.
            transparent.inputs["Color"].default_value = (1.0, 1.0, 1.0, 1.0)
            white = tt.Render(*tt.seeded_halves(lambda seed: sunlit_half(scene, folder, seed)),
                              0.0)
            changed = tt.compare(white, cycles_render, frame)
            checks.check("the sheet white in Sunlit's render fails the comparison",
                         not tt.passes(changed), tt.describe(changed))
    finally:
        sunlit.unregister()


def sunlit_half(scene, folder, seed):
    car_scene.set_sunlit(scene, SAMPLES // 2, seed=seed, max_bounces=tt.MAX_BOUNCES,
                         mode="OFF", extract=False)
    rgb, _ = car_scene.render(scene, os.path.join(folder, "white-sunlit-%d.exr" % seed))
    return rgb


if __name__ == "__main__":
    engine_testing.run("thin sheets", main)
