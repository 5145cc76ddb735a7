"""Run inside Blender: blender -b --factory-startup --python-exit-code 1 -P this
(or, under the bpy module, PYTHON this).

The Principled BSDF as the running Blender defines it, against Cycles in
the same Blender: under 3.x Cycles' Principled v1 (a Disney diffuse with
its retro-reflection, plus an added GGX specular whose colour runs from
cspec0 to white, plus a clear coat of 0.25 x Clearcoat), under 4.x/5.x the
layered, energy-conserving v2; and Multiscatter GGX metals (Cycles' default
from 4.0 on, and selectable in 3.x).

Cells seen from straight above, each its own material with the node's
default Specular and distribution unless the cell says otherwise, under
the synthetic sky and a sun at 35 degrees (texture_testing): a rough grey
dielectric (the ground of a car shot: in 3.4.1 it rendered 17-25 % darker
in Sunlit before Principled v1 was modelled), a smooth one, a tinted
specular (4.x: the dielectric layer's reflection tint), a Multiscatter
rough metal, a GGX rough metal, a clear-coated blue paint (4.x: Cycles'
layering, the base keeping 1 - E(view) of the light; it rendered 6.7 %
darker with the reciprocal layering). The criterion is the textured tests' (texture_testing: mean
within 1 %, p90 of the 8 x 8 blocks within 4 %, noise a quarter of that).
"""

import math
import os
import sys
import tempfile

import bpy
from mathutils import Vector

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import texture_testing as tt  # noqa: E402  (puts the add-on and helpers on sys.path)
import blender_probe  # noqa: E402

SUNLIT_SAMPLES, CYCLES_SAMPLES = 256, 256  # each in two halves
IS_3X = bpy.app.version < (4, 0, 0)


def principled(name, values, distribution=None):
    material = tt.new_material(name)
    node = material.node_tree.nodes.new("ShaderNodeBsdfPrincipled")
    if distribution:
        node.distribution = distribution
    for socket, value in values.items():
        if socket in node.inputs:
            node.inputs[socket].default_value = value
    material.node_tree.links.new(node.outputs["BSDF"],
                                 tt.output_node(material).inputs["Surface"])
    return material


# Known model differences, checked against their measured size so that they
# cannot grow unnoticed (docs/addon.md, "Materials"): (cell, Blender is 3.x)
# -> the largest |mean error| allowed. Cycles 4's Multiscatter GGX metal is
# its own fit, 1.6 % darker than the library's Turquin compensation here.
# Under 3.x the clear coat renders 1.6 % brighter than Cycles 3.4.1's, and
# a Multiscatter metal (3.x's random walk, which the library renders
# single-scattering) 35 % brighter under this sun.
KNOWN_GAPS = {("multiscatter metal", False): 0.025, ("clear-coated paint", True): 0.025,
              ("multiscatter metal", True): 0.40}


def cells():
    """(name, socket values, distribution or None for the node's default)."""
    coat = "Clearcoat" if IS_3X else "Coat Weight"
    coat_roughness = "Clearcoat Roughness" if IS_3X else "Coat Roughness"
    tint = ("Specular Tint", 0.6) if IS_3X else ("Specular Tint", (1.0, 0.6, 0.3, 1.0))
    return [
        ("rough grey", {"Base Color": (0.5, 0.5, 0.5, 1.0), "Roughness": 0.8}, None),
        ("smooth grey", {"Base Color": (0.4, 0.4, 0.4, 1.0), "Roughness": 0.15}, None),
        ("tinted specular", {"Base Color": (0.6, 0.2, 0.1, 1.0), "Roughness": 0.4,
                             tint[0]: tint[1]}, None),
        ("multiscatter metal", {"Base Color": (0.9, 0.8, 0.6, 1.0), "Metallic": 1.0,
                                "Roughness": 0.7}, "MULTI_GGX"),
        ("GGX metal", {"Base Color": (0.9, 0.8, 0.6, 1.0), "Metallic": 1.0,
                       "Roughness": 0.7}, "GGX"),
        ("clear-coated paint", {"Base Color": (0.05, 0.1, 0.4, 1.0), "Roughness": 0.5,
                                coat: 1.0, coat_roughness: 0.1}, None),
    ]


def main(checks):
    import sunlit

    sunlit.register()
    try:
        run_cells(checks.check)
        run_sheen(checks.check)
    finally:
        sunlit.unregister()


def run_cells(check):
    with tempfile.TemporaryDirectory() as folder, tt.Timer("principled cells"):
        sky = tt.sky_image(folder)
        scene = tt.reset_scene(sky)
        tt.add_sun(scene, 35.0, 30.0)
        layout = cells()
        grid = tt.Grid(scene, 3, 2)
        regions = []
        for k, (name, values, distribution) in enumerate(layout):
            row, col = divmod(k, 3)
            material = principled(name, values, distribution)
            tt.plane(name, grid.centre(row, col), material, size=1.0)
            top, bottom, left, right = grid.region(row, col)
            # The cell's inner part (its edge pixels mix with the next).
            regions.append((name, (top + 8, bottom - 8, left + 8, right - 8)))
        sunlit, cycles = tt.render_both(scene, folder, "principled", SUNLIT_SAMPLES,
                                        CYCLES_SAMPLES)
        case = "Principled (%s)" % ("v1, Blender 3.x" if IS_3X else "v2")
        exact = [(n, r) for n, r in regions if (n, IS_3X) not in KNOWN_GAPS]
        tt.check_regions(check, case, sunlit, cycles, exact)
        for name, region in regions:
            bound = KNOWN_GAPS.get((name, IS_3X))
            if bound is None:
                continue
            figures = tt.compare(sunlit, cycles, region)
            print("%s / %s (a known model difference): %s"
                  % (case, name, tt.describe(figures)))
            check("%s / %s: within its known difference (|mean| <= %.1f%%)"
                  % (case, name, 100 * bound), abs(figures["mean_error"]) <= bound,
                  tt.describe(figures))


def run_sheen(check):
    """Principled v1's sheen (Blender 3.x): cloth seen at grazing and lit
    from behind, where the lobe (1 - wi.h)^5 is strong, against the same
    cloth without sheen. 4.0+'s sheen (Zeltner et al. 2022's microfibre
    model) is not rendered: its node warns, checked here."""
    from bpy_extras.object_utils import world_to_camera_view

    with tempfile.TemporaryDirectory() as folder, tt.Timer("sheen"):
        sky = tt.sky_image(folder)
        scene = tt.reset_scene(sky)
        tt.add_sun(scene, 12.0, 90.0, strength=3.0)  # in front of the camera
        tt.perspective_camera(scene, (0.0, -5.0, 1.4), (0.0, 0.5, 0.0), 35.0, 192, 96)
        regions, materials = [], []
        for name, x, sheen in (("cloth with sheen", -1.1, 1.0), ("cloth without", 1.1, 0.0)):
            values = {"Base Color": (0.05, 0.08, 0.25, 1.0), "Roughness": 0.9,
                      "Specular": 0.0, "Specular IOR Level": 0.0}
            values["Sheen" if IS_3X else "Sheen Weight"] = sheen
            material = principled(name, values)
            materials.append(material)
            bpy.ops.mesh.primitive_plane_add(size=2.0, location=(x, 0.5, 0.0))
            cloth = bpy.context.active_object
            cloth.scale = (1.0, 2.5, 1.0)  # 2 m wide, 5 m deep
            cloth.data.materials.append(material)
            # The plane's middle in pixels, whole blocks.
            corners = [world_to_camera_view(scene, scene.camera, Vector((x + dx, dy, 0.0)))
                       for dx in (-0.7, 0.7) for dy in (-1.0, 2.0)]
            w, h = scene.render.resolution_x, scene.render.resolution_y
            left = int(math.ceil(min(c.x for c in corners) * w / 8.0)) * 8
            right = int(math.floor(max(c.x for c in corners) * w / 8.0)) * 8
            top = int(math.ceil((1.0 - max(c.y for c in corners)) * h / 8.0)) * 8
            bottom = int(math.floor((1.0 - min(c.y for c in corners)) * h / 8.0)) * 8
            regions.append((name, (top, bottom, left, right)))
        if not IS_3X:
            from sunlit.materials import export
            warnings = " ".join(export.compile_material(materials[0]).warnings)
            check("4.0+: Sheen Weight warns (not rendered)", "heen" in warnings, warnings)
            return
        sunlit, cycles = tt.render_both(scene, folder, "sheen", SUNLIT_SAMPLES, CYCLES_SAMPLES)
        tt.check_regions(check, "sheen (v1)", sunlit, cycles, regions)
        with_sheen = tt.compare(sunlit, cycles, regions[0][1])
        plain = cycles.image[slice(*regions[1][1][:2]), slice(*regions[1][1][2:])].mean()
        shiny = cycles.image[slice(*regions[0][1][:2]), slice(*regions[0][1][2:])].mean()
        print("sheen: Cycles' cloth %.4f with sheen, %.4f without" % (shiny, plain))
        check("sheen (v1): Cycles' sheen brightens the cloth by more than the tolerance "
              "(%.1f x)" % (shiny / plain), shiny > 1.2 * plain, tt.describe(with_sheen))


if __name__ == "__main__":
    blender_probe.run(main, "Principled as the running Blender defines it")
