"""Run inside Blender: blender -b --factory-startup --python-exit-code 1 -P this
(or, under the bpy module, PYTHON this).

Area lamps in Sunlit as in Cycles, in the same Blender, under many lamps at
once: a grey ground and a box in a black world, lit by a rectangle and a
disk lamp, a square lamp with the light's Normalize off (Blender 4.0+; on
elsewhere) on an object scaled by 2, a ring of 20 small square lamps
(the light tree's work: most are far from any given point) and an
emissive card facing up, which lights the ground from its back (Cycles'
Emission is two-sided: the export's emission_two_sided). Cycles 3.x
emits L = power / (4 area), Cycles 4+ power / (pi area), and power / pi
with Normalize off (compat.area_lamp_power_scale); Sunlit renders with the
light tree (Cycles' Light Tree in 4+; Cycles 3.4 has none).

Checks, against Cycles (texture_testing's criterion on 8 x 8 block means:
mean within 1 %, p90 within 4 %) over the frame, and a control: the same
scene with every lamp's power scaled by the other Blender's convention
(pi / 4 here under 4+, 4 / pi under 3.x) fails it, so the check sees the
conversion. Also: the render takes Cycles' Light Tree switch where it
exists (session.light_path_params: on, then off), the tree where it does
not (3.4), and the Sampling > Lights panel is registered.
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
SAMPLES = 256  # per engine, in two seeded halves (Cycles 3.4 samples the card by power)


def area_lamp(scene, name, shape, size, power, location, rotation=(0.0, 0.0, 0.0), scale=1.0,
              size_y=None):
    data = bpy.data.lights.new(name, "AREA")
    data.shape, data.size, data.energy = shape, size, power
    if size_y is not None:
        data.size_y = size_y
    obj = bpy.data.objects.new(name, data)
    obj.location, obj.rotation_euler = location, rotation
    obj.scale = (scale, scale, scale)
    scene.collection.objects.link(obj)
    return data


def build():
    scene = engine_testing.reset()
    world = bpy.data.worlds.new("black")
    world.use_nodes = True
    world.node_tree.nodes["Background"].inputs["Color"].default_value = (0.0, 0.0, 0.0, 1.0)
    world.sunlit.extract = False
    world.sunlit.mode = "OFF"
    scene.world = world
    grey = tt.new_material("grey")
    tt.diffuse_surface(grey, colour=(0.5, 0.5, 0.5))
    tt.plane("ground", (0.0, 0.0, 0.0), grey, size=8.0)
    bpy.ops.mesh.primitive_cube_add(size=0.8, location=(0.0, 0.3, 0.4))
    bpy.context.active_object.data.materials.append(grey)
    area_lamp(scene, "rectangle", "RECTANGLE", 1.0, 150.0, (-1.5, 0.0, 2.0),
              rotation=(0.3, 0.2, 0.0), size_y=0.5)
    area_lamp(scene, "disk", "DISK", 0.6, 100.0, (1.5, 0.5, 1.8), rotation=(-0.2, -0.3, 0.0))
    square = area_lamp(scene, "unnormalized", "SQUARE", 0.5, 60.0, (0.0, 1.6, 2.2), scale=2.0)
    if hasattr(square, "normalize"):
        square.normalize = False
    # An emissive card facing up: the ground sees its back, which Cycles'
    # Emission lights as its front (emission_two_sided).
    card = tt.new_material("card")
    emission = card.node_tree.nodes.new("ShaderNodeEmission")
    emission.inputs["Strength"].default_value = 6.0
    card.node_tree.links.new(emission.outputs["Emission"], tt.output_node(card).inputs["Surface"])
    tt.plane("card", (1.2, -1.0, 1.4), card, size=0.8)
    for k in range(20):
        angle = 2.0 * math.pi * k / 20
        area_lamp(scene, "ring%d" % k, "SQUARE", 0.2, 5.0,
                  (3.0 * math.cos(angle), 3.0 * math.sin(angle), 1.2))
    tt.perspective_camera(scene, (0.0, -5.5, 4.5), (0.0, 0.3, 0.0), 30.0, WIDTH, HEIGHT)
    return scene


def main(checks):
    import sunlit
    from sunlit import compat

    sunlit.register()
    try:
        with tempfile.TemporaryDirectory() as folder:
            scene = build()
            frame = [("frame", (0, HEIGHT, 0, WIDTH))]
            sunlit_render, cycles_render = tt.render_both(scene, folder, "lamps", SAMPLES,
                                                          SAMPLES)
            tt.check_regions(checks.check, "area lamps (%s)"
                             % ("Cycles 4+: power / (pi area)" if compat.version_at_least(4, 0)
                                else "Cycles 3.x: power / (4 area)"),
                             sunlit_render, cycles_render, frame)
            from sunlit.engine import session

            if hasattr(scene.cycles, "use_light_tree"):
                scene.cycles.use_light_tree = True
                on = session.light_path_params(scene)["light_tree"]
                scene.cycles.use_light_tree = False
                off = session.light_path_params(scene)["light_tree"]
                scene.cycles.use_light_tree = True
                checks.check("Cycles' Light Tree switch drives the render's light_tree",
                             (on, off) == (1, 0), "on -> %d, off -> %d" % (on, off))
            else:
                tree = session.light_path_params(scene)["light_tree"]
                checks.check("no Light Tree setting in this Blender: the tree", tree == 1,
                             "light_tree %d" % tree)
            checks.check("the Sampling > Lights panel is registered",
                         hasattr(bpy.types, "RENDER_PT_sunlit_lights"), "")
            # The control: Sunlit under the other convention.
            other = math.pi / 4 if compat.version_at_least(4, 0) else 4 / math.pi
            for obj in scene.objects:
                if obj.type == "LIGHT":
                    obj.data.energy *= other
            emission = bpy.data.materials["card"].node_tree.nodes["Emission"]
            emission.inputs["Strength"].default_value *= other
            wrong, _ = tt.render_both(scene, folder, "control", SAMPLES, 2)
            figures = tt.compare(wrong, cycles_render, frame[0][1])
            checks.check("the other Blender's area-lamp convention fails the comparison",
                         not tt.passes(figures), tt.describe(figures))
    finally:
        sunlit.unregister()


if __name__ == "__main__":
    engine_testing.run("area lamps", main)
