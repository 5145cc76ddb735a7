"""Run inside Blender: blender -b --factory-startup --python-exit-code 1 -P this
(or, under the bpy module, PYTHON this).

View Layer > Passes > Cryptomatte (Object, Material, Asset; Levels 6) in
Sunlit as in Cycles, in the same Blender, decoded by Blender's own
Cryptomatte node: a ground, a red cube "cube_a", a blue cube "cube_b" and a
blue "wheel" parented to cube_b (so cube_b is the wheel's asset), under the
synthetic sky with a Sun lamp.

Checks:
- CryptoObject00 .. 02, CryptoMaterial00 .. 02 and CryptoAsset00 .. 02 are
  in the multilayer EXR of both engines, with the manifest in its header
  (cryptomatte/<key>/name, hash, conversion, manifest); Sunlit's manifests
  name every object, asset and material of the scene with Cycles' hashes
  (Cycles' list more: its default shaders, and under 5.0 its lamps);
- the coverages of a pixel add up to at most 1 and are ranked;
- Blender's Cryptomatte node, given a name, decodes the same matte from
  Sunlit's passes as from Cycles': the object cube_a, the asset cube_b (the
  wheel in it) and the material "red", each 1 where Cycles' is 1 and 0
  where Cycles' is 0, its area (the sum of the matte) within 1 pixel or
  1 % of Cycles' (the edge pixels are each engine's estimate from its own
  samples);
- the check can fail: cube_b's matte against cube_a's fails it.
"""

import json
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

WIDTH, HEIGHT = 96, 72
SAMPLES = 32
TYPES = ("CryptoObject", "CryptoMaterial", "CryptoAsset")


def build(folder):
    scene = tt.sunny_ground(folder, 40.0, 150.0)
    red = tt.new_material("red")
    tt.diffuse_surface(red, colour=(0.8, 0.1, 0.05))
    blue = tt.new_material("blue")
    tt.diffuse_surface(blue, colour=(0.1, 0.2, 0.8))
    bpy.ops.mesh.primitive_cube_add(size=0.7, location=(-0.6, 0.2, 0.35))
    bpy.context.active_object.name = "cube_a"
    bpy.context.active_object.data.materials.append(red)
    bpy.ops.mesh.primitive_cube_add(size=0.6, location=(0.5, 0.3, 0.3))
    cube_b = bpy.context.active_object
    cube_b.name = "cube_b"
    cube_b.data.materials.append(blue)
    bpy.ops.mesh.primitive_cylinder_add(radius=0.2, depth=0.15, location=(0.5, -0.05, 0.2),
                                        rotation=(1.5708, 0.0, 0.0))
    wheel = bpy.context.active_object
    wheel.name = "wheel"
    wheel.data.materials.append(blue)
    wheel.parent = cube_b
    wheel.matrix_parent_inverse = cube_b.matrix_world.inverted()
    layer = scene.view_layers[0]
    layer.use_pass_cryptomatte_object = True
    layer.use_pass_cryptomatte_material = True
    layer.use_pass_cryptomatte_asset = True
    layer.pass_cryptomatte_depth = 6
    tt.perspective_camera(scene, (0.0, -3.2, 1.8), (0.0, 0.2, 0.3), 40.0, WIDTH, HEIGHT)
    return scene


def set_engine(scene, engine):
    engine_testing.compat.use_multilayer_exr(scene.render.image_settings, False)
    if engine == "CYCLES":
        car_scene.set_cycles(scene, SAMPLES, seed=0, max_bounces=tt.MAX_BOUNCES)
    else:
        car_scene.set_sunlit(scene, SAMPLES, seed=0, max_bounces=tt.MAX_BOUNCES, mode="OFF",
                             extract=False)


def render_passes(scene, folder, engine):
    """({pass: H x W x 4}, {header name: text}) of a multilayer render."""
    set_engine(scene, engine)
    scene.render.use_compositing = False
    path = engine_testing.render_to_exr(scene, folder, "crypto-%s" % engine.lower(),
                                        multilayer=True)
    # Lower-case channels, as the Cryptomatte specification and Blender
    # name them.
    wanted = [("%s%02d" % (t, i), "rgba") for t in TYPES for i in range(3)]
    return (exr_layers.passes(engine_testing.read_exr(path), scene.view_layers[0].name, wanted),
            exr_layers.header_strings(path))


def composite_output(tree, socket):
    """Link `socket` to what the compositor writes (3.4: a Composite node;
    5.0: the node group's output)."""
    if engine_testing.compat.version_at_least(5, 0):
        if not any(item.in_out == "OUTPUT" for item in tree.interface.items_tree):
            tree.interface.new_socket(name="Image", in_out="OUTPUT",
                                      socket_type="NodeSocketColor")
        out = tree.nodes.new("NodeGroupOutput")
        tree.links.new(socket, out.inputs[0])
    else:
        out = tree.nodes.new("CompositorNodeComposite")
        tree.links.new(socket, out.inputs["Image"])


def matte(scene, folder, engine, layer_type, name):
    """Blender's Cryptomatte node's matte (H x W) of `name` in `layer_type`
    of a render by `engine`."""
    set_engine(scene, engine)
    tree = engine_testing.compat.compositor_tree(scene)
    for node in list(tree.nodes):
        tree.nodes.remove(node)
    layers = tree.nodes.new("CompositorNodeRLayers")
    layers.scene = scene
    crypto = tree.nodes.new("CompositorNodeCryptomatteV2")
    crypto.source = "RENDER"
    crypto.scene = scene
    crypto.layer_name = "%s.%s" % (scene.view_layers[0].name, layer_type)
    crypto.matte_id = name
    tree.links.new(layers.outputs["Image"], crypto.inputs["Image"])
    composite_output(tree, crypto.outputs["Matte"])
    scene.render.use_compositing = True
    path = engine_testing.render_to_exr(scene, folder, "matte-%s-%s-%s"
                                        % (engine.lower(), layer_type, name))
    scene.render.use_compositing = False
    return engine_testing.exr_rgba(path)[..., 0].astype(np.float64)


def manifest(header, layer_name):
    key = next((k for k, v in header.items() if k.endswith("/name") and v == layer_name), None)
    if key is None:
        return None
    prefix = key[:-len("name")]
    return {field: header.get(prefix + field) for field in ("hash", "conversion", "manifest")}


def main(checks):
    import sunlit

    sunlit.register()
    try:
        with tempfile.TemporaryDirectory() as folder:
            scene = build(folder)
            layer = scene.view_layers[0].name
            got = {engine: render_passes(scene, folder, engine) for engine in ("SUNLIT", "CYCLES")}
            for engine, (passes, header) in got.items():
                names = ["%s%02d" % (t, i) for t in TYPES for i in range(3)]
                checks.check("%s: CryptoObject, CryptoMaterial and CryptoAsset 00 .. 02 in the "
                             "multilayer EXR" % engine, all(n in passes for n in names),
                             ", ".join(sorted(passes)))
            sunlit_passes, sunlit_header = got["SUNLIT"]
            cycles_header = got["CYCLES"][1]
            for layer_type in TYPES:
                ours = manifest(sunlit_header, "%s.%s" % (layer, layer_type))
                theirs = manifest(cycles_header, "%s.%s" % (layer, layer_type))
                ok = ours is not None and theirs is not None and \
                    ours["hash"] == "MurmurHash3_32" and ours["conversion"] == "uint32_to_float32"
                if ok:
                    mine, cycles = json.loads(ours["manifest"]), json.loads(theirs["manifest"])
                    # Cycles lists more: its default shaders, and under 5.0
                    # its lamps as objects.
                    must = {"CryptoObject": {"ground", "cube_a", "cube_b", "wheel"},
                            "CryptoAsset": {"ground", "cube_a", "cube_b"},
                            "CryptoMaterial": {"grey", "red", "blue"}}[layer_type]
                    ok = mine.items() <= cycles.items() and must <= set(mine)
                checks.check("%s: the manifest in the EXR header, its names' hashes Cycles'"
                             % layer_type, ok,
                             "Sunlit %s; Cycles %s" % (ours, theirs))
            object_passes = [sunlit_passes.get("CryptoObject%02d" % i) for i in range(3)]
            if all(p is not None for p in object_passes):
                coverage = np.concatenate([p[..., 1::2] for p in object_passes], axis=-1)
                checks.check("Sunlit: a pixel's coverages add up to at most 1 and are ranked",
                             float(coverage.sum(axis=-1).max()) <= 1.0 + 1e-5 and
                             bool(np.all(np.diff(coverage, axis=-1) <= 1e-7)),
                             "largest sum %.6f" % float(coverage.sum(axis=-1).max()))
            mattes = {}
            for layer_type, name in (("CryptoObject", "cube_a"), ("CryptoAsset", "cube_b"),
                                     ("CryptoMaterial", "red"), ("CryptoObject", "cube_b")):
                ours = matte(scene, folder, "SUNLIT", layer_type, name)
                theirs = matte(scene, folder, "CYCLES", layer_type, name)
                mattes[(layer_type, name)] = (ours, theirs)
                inside, outside = theirs >= 0.999, theirs <= 0.0
                edge = ~inside & ~outside
                # The edge pixels' coverage is each engine's estimate from
                # its own samples: compared as the matte's area.
                area, area_cycles = float(ours.sum()), float(theirs.sum())
                print("cryptomatte: %s %s: %d pixels inside, %d on the edge; Sunlit inside "
                      "min %.4f, outside max %.4f; area %.2f px, Cycles' %.2f px"
                      % (layer_type, name, int(inside.sum()), int(edge.sum()),
                         float(ours[inside].min()) if inside.any() else -1.0,
                         float(ours[outside].max()) if outside.any() else -1.0, area,
                         area_cycles))
                checks.check("Blender's Cryptomatte node decodes %s '%s' from Sunlit's passes "
                             "as from Cycles' (1 inside, 0 outside, the area within 1 px or 1 %%)"
                             % (layer_type, name),
                             inside.sum() > 20 and float(ours[inside].min()) >= 0.999
                             and float(ours[outside].max()) <= 0.0
                             and abs(area - area_cycles) <= max(1.0, 0.01 * area_cycles),
                             "area %.2f against %.2f px" % (area, area_cycles))
            asset, wheel_alone = mattes[("CryptoAsset", "cube_b")][0], \
                mattes[("CryptoObject", "cube_b")][0]
            checks.check("the asset cube_b holds its wheel (more pixels than the cube alone)",
                         float(asset.sum()) > float(wheel_alone.sum()) + 10.0,
                         "asset %.1f, the cube alone %.1f" % (float(asset.sum()),
                                                               float(wheel_alone.sum())))
            wrong = float(np.abs(mattes[("CryptoObject", "cube_b")][0]
                                 - mattes[("CryptoObject", "cube_a")][1]).mean())
            checks.check("control: cube_b's matte against Cycles' cube_a differs", wrong > 0.02,
                         "mean difference %.4f" % wrong)
    finally:
        sunlit.unregister()


if __name__ == "__main__":
    engine_testing.run("cryptomatte", main)
