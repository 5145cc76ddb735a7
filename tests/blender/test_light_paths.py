"""Run inside Blender: blender -b --factory-startup --python-exit-code 1 -P this
(or, under the bpy module, PYTHON this).

Light Paths > Caustics (Filter Glossy, Reflective, Refractive) in Sunlit as
in Cycles, in the same Blender: Sunlit renders with the scene's own Cycles
settings (session.light_path_params). A grey ground (Diffuse BSDF) beside a
standing near-mirror card (a white Glossy BSDF, GGX, roughness 0.05: GGX
alpha 0.0025) and a rough glass sphere, under the synthetic sky
(texture_testing.sky_image) with a Sun lamp of 1 degree: the card throws
the sun onto the ground, a bright patch that only BSDF sampling finds
unless the lobe is blurred, the glass bends the sun under it. Each case is
rendered by both engines in two seeded halves, clamping off.

Checks, each against Cycles (texture_testing's criterion on 8 x 8 block
means: mean within 1 %, p90 within 4 %) over the frame:
- Filter Glossy 1.0 (Cycles' default): the caustic blurred the same way;
- Caustics Reflective and Refractive off: the caustics gone the same way;
- each case differs from Sunlit's render with the controls off (it fails
  the comparison, or its worst block differs three times as much as the
  engines' do), so the checks see the setting.
"""

import math
import os
import sys
import tempfile

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import texture_testing as tt  # noqa: E402  (puts the add-on and helpers on sys.path)
import engine_testing  # noqa: E402

WIDTH, HEIGHT = 96, 72
SAMPLES = 128  # per engine, in two seeded halves


def build(folder):
    scene = tt.sunny_ground(folder, 50.0, 200.0)
    mirror = tt.new_material("mirror")
    glossy = mirror.node_tree.nodes.new("ShaderNodeBsdfGlossy")
    glossy.distribution = "GGX"
    glossy.inputs["Color"].default_value = (1.0, 1.0, 1.0, 1.0)
    glossy.inputs["Roughness"].default_value = 0.05
    mirror.node_tree.links.new(glossy.outputs["BSDF"], tt.output_node(mirror).inputs["Surface"])
    # Facing -x (the plane's +z turned by -90 degrees about y), towards the
    # sun's side: the patch it throws lies on the ground in front of it.
    bpy.ops.mesh.primitive_plane_add(size=0.6, location=(0.5, 0.1, 0.3),
                                     rotation=(0.0, -math.pi / 2, 0.0))
    bpy.context.active_object.data.materials.append(mirror)
    glass = tt.new_material("glass")
    bsdf = glass.node_tree.nodes.new("ShaderNodeBsdfGlass")
    bsdf.distribution = "GGX"
    bsdf.inputs["Roughness"].default_value = 0.15
    glass.node_tree.links.new(bsdf.outputs["BSDF"], tt.output_node(glass).inputs["Surface"])
    bpy.ops.mesh.primitive_uv_sphere_add(radius=0.3, location=(-0.6, 0.3, 0.3), segments=48,
                                         ring_count=24)
    bpy.ops.object.shade_smooth()
    bpy.context.active_object.data.materials.append(glass)
    tt.perspective_camera(scene, (0.1, -3.0, 1.7), (0.1, 0.0, 0.2), 40.0, WIDTH, HEIGHT)
    return scene


CASES = (("filter", "Filter Glossy 1.0", {"blur_glossy": 1.0}),
         ("caustics", "Caustics Reflective and Refractive off",
          {"caustics_reflective": False, "caustics_refractive": False}))


def apply(scene, settings):
    for name, value in settings.items():
        setattr(scene.cycles, name, value)


def render_both(scene, folder, tag, settings):
    """(sunlit, cycles) Renders with the agreement settings, then the
    case's Light Paths on both engines' shared scene.cycles."""
    return tt.render_both(scene, folder, tag, SAMPLES, SAMPLES,
                          setup=lambda scene: apply(scene, settings))


def main(checks):
    import sunlit

    sunlit.register()
    try:
        with tempfile.TemporaryDirectory() as folder:
            scene = build(folder)
            frame = (0, HEIGHT, 0, WIDTH)
            sunlit_plain, _ = render_both(scene, folder, "plain", {})
            for tag, what, settings in CASES:
                sunlit_render, cycles_render = render_both(scene, folder, tag, settings)
                tt.check_regions(checks.check, what, sunlit_render, cycles_render,
                                 [("frame", frame)])
                tt.check_setting_seen(checks.check, what, sunlit_plain, sunlit_render,
                                      cycles_render, frame, "Sunlit with the controls off")
    finally:
        sunlit.unregister()


if __name__ == "__main__":
    engine_testing.run("light paths", main)
