"""Run inside Blender: blender -b --factory-startup --python-exit-code 1 -P this
(or, under the bpy module, PYTHON this).

View Layer > Passes > Light in Sunlit as in Cycles, in the same Blender:
Diffuse / Glossy / Transmission Direct, Indirect and Color, Emission and
Environment. A ground and a red cube (Diffuse BSDF), a metal sphere (Glossy
BSDF, GGX), a glowing box and a glass sphere (Glass BSDF) under the
synthetic sky (texture_testing.sky_image) with a Sun lamp. Each engine
renders two seeded halves into a multilayer EXR.

Checks:
- the eleven passes are in the file under the running Blender's names, in
  both engines;
- Sunlit's passes add up to its Combined on every pixel (1e-4 relative):
  sum over the kinds of (Direct + Indirect) x Color + Emission + Environment;
  Cycles' own sum is printed beside it;
- against Cycles (texture_testing's criterion on 8 x 8 block means: mean
  within 1 %, p90 within 4 %), the light of each kind as the compositor
  rebuilds it, (Direct + Indirect) x Color, and the direct part alone,
  Direct x Color, of the diffuse and the glossy kinds over the ground, the
  red cube and the white metal sphere (the left of the frame, away from
  the glass, whose light each engine books by its own closures); Emission
  over the glowing box, Environment over the whole frame;
- the check can fail: Sunlit's diffuse light against Cycles' direct part
  alone fails it;
- the glass sphere's transmitted light is in the Transmission passes.
"""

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
KINDS = (("DiffDir", "DiffInd", "DiffCol"), ("GlossDir", "GlossInd", "GlossCol"),
         ("TransDir", "TransInd", "TransCol"))
FLAGS = ("use_pass_diffuse_direct", "use_pass_diffuse_indirect", "use_pass_diffuse_color",
         "use_pass_glossy_direct", "use_pass_glossy_indirect", "use_pass_glossy_color",
         "use_pass_transmission_direct", "use_pass_transmission_indirect",
         "use_pass_transmission_color", "use_pass_emit", "use_pass_environment")


def names():
    """The passes' names in this Blender: {pre-5.0 name: name}."""
    pre = [n for kind in KINDS for n in kind] + ["Emit", "Env"]
    return {n: engine_testing.compat.pass_name(n) for n in pre}


def build(folder):
    scene = tt.sunny_ground(folder, 35.0, 210.0)
    red = tt.new_material("red")
    tt.diffuse_surface(red, colour=(0.7, 0.15, 0.1))
    bpy.ops.mesh.primitive_cube_add(size=0.6, location=(-0.9, 0.4, 0.3))
    bpy.context.active_object.data.materials.append(red)
    # White, so that only the passes differ between the engines.
    tt.white_metal_sphere("metal", (-0.1, 0.2, 0.4), 0.4, 0.3)
    glow = tt.new_material("glow")
    emission = glow.node_tree.nodes.new("ShaderNodeEmission")
    emission.inputs["Color"].default_value = (1.0, 0.5, 0.2, 1.0)
    emission.inputs["Strength"].default_value = 6.0
    glow.node_tree.links.new(emission.outputs["Emission"],
                             tt.output_node(glow).inputs["Surface"])
    # A closed box: its faces' backs light only its inside.
    bpy.ops.mesh.primitive_cube_add(size=0.35, location=(0.55, -0.6, 0.175))
    bpy.context.active_object.data.materials.append(glow)
    glass = tt.new_material("glass")
    bsdf = glass.node_tree.nodes.new("ShaderNodeBsdfGlass")
    bsdf.distribution = "GGX"
    bsdf.inputs["Roughness"].default_value = 0.1
    glass.node_tree.links.new(bsdf.outputs["BSDF"], tt.output_node(glass).inputs["Surface"])
    bpy.ops.mesh.primitive_uv_sphere_add(radius=0.35, location=(1.3, 0.9, 0.35),
                                         segments=48, ring_count=24)
    bpy.ops.object.shade_smooth()
    bpy.context.active_object.data.materials.append(glass)
    layer = scene.view_layers[0]
    for flag in FLAGS:
        setattr(layer, flag, True)
    tt.perspective_camera(scene, (0.3, -4.0, 2.0), (0.2, 0.2, 0.4), 40.0, WIDTH, HEIGHT)
    return scene


def render(scene, folder, engine, seed):
    """{pre-5.0 pass name: H x W x 3 float64, top row first} of one render."""
    engine_testing.compat.use_multilayer_exr(scene.render.image_settings, False)
    if engine == "CYCLES":
        car_scene.set_cycles(scene, SAMPLES // 2, seed=seed, max_bounces=tt.MAX_BOUNCES)
    else:
        car_scene.set_sunlit(scene, SAMPLES // 2, seed=seed, max_bounces=tt.MAX_BOUNCES,
                             mode="OFF", extract=False)
    path = engine_testing.render_to_exr(scene, folder, "passes-%s-%d" % (engine.lower(), seed),
                                        multilayer=True)
    here = names()
    read = exr_layers.passes(engine_testing.read_exr(path), scene.view_layers[0].name,
                             [("Combined", "RGB")] + [(n, "RGB") for n in here.values()])
    back = {v: k for k, v in here.items()}
    return {back.get(name, name): image for name, image in read.items()}


def light(passes, kind, direct_only=False):
    """A kind's light as the compositor rebuilds it: (Direct [+ Indirect])
    x Color."""
    direct, indirect, colour = KINDS[kind]
    total = passes[direct] + (0.0 if direct_only else passes[indirect])
    return total * passes[colour]


def rebuilt(passes):
    return sum(light(passes, k) for k in range(3)) + passes["Emit"] + passes["Env"]


def render_of(pair, make):
    return tt.Render(make(pair[0]), make(pair[1]), pair.seconds)


def region_where(image, within, fraction=0.3, block=8):
    """(top, bottom, left, right), whole blocks inside `within`, around the
    pixels there that reach `fraction` of its 99th-percentile value."""
    top0, bottom0, left0, right0 = within
    grey = image[top0:bottom0, left0:right0].mean(axis=-1)
    rows, cols = np.nonzero(grey >= fraction * float(np.percentile(grey, 99)))
    top = top0 + rows.min() // block * block
    bottom = min(top0 + (rows.max() // block + 1) * block, bottom0 // block * block)
    left = left0 + cols.min() // block * block
    right = min(left0 + (cols.max() // block + 1) * block, right0 // block * block)
    return (int(top), int(bottom), int(left), int(right))


def main(checks):
    import sunlit

    sunlit.register()
    try:
        with tempfile.TemporaryDirectory() as folder:
            scene = build(folder)
            got = {engine: tt.seeded_halves(lambda seed, e=engine: render(scene, folder, e, seed))
                   for engine in ("SUNLIT", "CYCLES")}
            wanted = list(names())
            for engine, pair in got.items():
                present = all(n in half for half in pair for n in wanted)
                checks.check("%s: the eleven light passes in the multilayer EXR (%s)"
                             % (engine, ", ".join(names().values())), present,
                             ", ".join(sorted(pair[0])))
                if not present:
                    return
            for engine, pair in got.items():
                combined = pair[0]["Combined"]
                worst = float(np.max(np.abs(rebuilt(pair[0]) - combined)
                                     / np.maximum(combined, 1e-3)))
                print("light passes: %s: the passes rebuild Combined to %.2e (relative)"
                      % (engine, worst))
                if engine == "SUNLIT":
                    checks.check("Sunlit: (Direct + Indirect) x Color + Emission + Environment "
                                 "= Combined (1e-4 relative)", worst <= 1e-4,
                                 "worst %.2e" % worst)
            sunlit_pair, cycles_pair = got["SUNLIT"], got["CYCLES"]
            # The left of the frame (the ground, the cube, the metal sphere),
            # away from the glass sphere's light, which each engine books by
            # its own closures.
            left = (0, HEIGHT, 0, WIDTH * 5 // 8 // 8 * 8)
            frame = (0, HEIGHT, 0, WIDTH)
            cycles_emission = render_of(cycles_pair, lambda p: p["Emit"])
            cases = [
                ("diffuse light", lambda p: light(p, 0), left),
                ("diffuse direct", lambda p: light(p, 0, direct_only=True), left),
                ("glossy light", lambda p: light(p, 1), left),
                ("glossy direct", lambda p: light(p, 1, direct_only=True), left),
                ("emission (glowing box)", lambda p: p["Emit"],
                 region_where(cycles_emission.image, frame)),
                ("environment", lambda p: p["Env"], frame)]
            for name, make, region in cases:
                tt.check_regions(checks.check, "light passes: %s" % name,
                                 render_of(sunlit_pair, make), render_of(cycles_pair, make),
                                 [("region %s" % (region,), region)])
            wrong = tt.compare(render_of(sunlit_pair, lambda p: light(p, 0)),
                               render_of(cycles_pair, lambda p: light(p, 0, direct_only=True)),
                               left)
            checks.check("control: Sunlit's diffuse light against Cycles' direct part alone "
                         "fails the comparison", not tt.passes(wrong), tt.describe(wrong))
            glass = float(light(sunlit_pair[0], 2)[:, WIDTH * 5 // 8:].sum())
            checks.check("the glass sphere's transmitted light is in the Transmission passes",
                         glass > 0.0, "its sum %.3f" % glass)
    finally:
        sunlit.unregister()


if __name__ == "__main__":
    engine_testing.run("light passes", main)
