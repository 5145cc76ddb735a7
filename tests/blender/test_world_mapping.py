"""Run inside Blender: blender -b --factory-startup --python-exit-code 1 -P this
(or, under the bpy module, PYTHON this).

The world's vector nodes and its Environment Texture's interpolation
render in Sunlit as in Cycles, in the same Blender (texture_testing's
criterion: mean within 1 %, the p90 of 8 x 8 blocks' relative error within
4 %, noise a quarter of that). The panorama is a small float EXR the test
writes: a sky gradient, a few bright blobs and a small sun-like spot, so
that a wrong turn, tilt or warp moves light the comparison sees.

1. lit scenes (a diffuse sphere, a mirror sphere, a grey ground, seen in
   perspective with the sky behind), the world's panorama behind:
   - a Mapping of type Point with X, Y and Z rotations (a rotation);
   - a Mapping of type Texture with X, Y and Z rotations and a uniform
     scale (still a rotation: the texture normalises its vector);
   - a Mapping of type Point with a location and a non-uniform scale (a
     warp: Sunlit resamples the panorama into the world frame);
2. the background alone (camera rays only) through a coarse panorama
   under Closest, Linear and Cubic: each against Cycles, and Closest
   against Cycles' Linear, which must fail the criterion (the test sees
   the interpolation);
3. a Vector Rotate node (inverted axis-angle about an off-centre point)
   from Texture Coordinate Object, the background alone against Cycles,
   and a linked Scale warned about by name;
4. the sun tools under a tilted Mapping: Extract Sun's lamp where Cycles
   shows the sun, the HDRI azimuth written into Z with X and Y kept, and
   Extract refused under a warp.
The add-on's own reading of each world is checked too (rotation or
resampling, the warnings). About 30 s per lane on 2 cores.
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

SUNLIT_SAMPLES, CYCLES_SAMPLES = 192, 192  # each in two halves


def directions(width, height):
    """World directions of pixel centres (Blender's equirectangular)."""
    col, row = np.meshgrid(np.arange(width) + 0.5, np.arange(height) + 0.5)
    azimuth = (0.5 - col / width) * 2.0 * math.pi
    elevation = (0.5 - row / height) * math.pi
    return np.stack([np.cos(elevation) * np.cos(azimuth),
                     np.cos(elevation) * np.sin(azimuth), np.sin(elevation)], axis=-1)


def unit(elevation_deg, azimuth_deg):
    e, a = math.radians(elevation_deg), math.radians(azimuth_deg)
    return np.array([math.cos(e) * math.cos(a), math.cos(e) * math.sin(a), math.sin(e)])


def blob_sky(width, height):
    """A sky gradient over a dark ground, three coloured blobs (about 20
    degrees wide) and a sun-like spot (about 6 degrees wide, 40 times the
    sky), smooth enough that both engines' importance sampling converge."""
    d = directions(width, height)
    z = d[..., 2:3]
    sky = np.where(z > 0.0, 0.3 + 0.5 * z, 0.12) * np.array([0.6, 0.75, 1.0])
    for (el, az), colour, width_deg in (((20.0, 40.0), (3.0, 1.2, 0.4), 20.0),
                                        ((50.0, 160.0), (0.4, 1.5, 2.5), 25.0),
                                        ((-10.0, 260.0), (2.0, 2.0, 0.5), 20.0),
                                        ((35.0, -60.0), (40.0, 36.0, 30.0), 6.0)):
        cos_t = d @ unit(el, az)
        spread = 1.0 - math.cos(math.radians(width_deg / 2.0))
        sky = sky + np.exp((cos_t - 1.0) / spread)[..., None] * np.array(colour)
    return sky


def world_with_mapping(scene, image, vector_type, location=(0.0, 0.0, 0.0),
                       rotation_deg=(0.0, 0.0, 0.0), scale=(1.0, 1.0, 1.0),
                       interpolation="Linear"):
    world = blender_probe.show_world(image, interpolation=interpolation, name="mapped",
                                     scene=scene)
    world.sunlit.extract = False
    world.sunlit.mode = "OFF"
    world.cycles.sampling_method = "MANUAL"
    world.cycles.sample_map_resolution = image.size[0]
    mapping = next(n for n in world.node_tree.nodes if n.type == "MAPPING")
    mapping.vector_type = vector_type
    if vector_type not in ("VECTOR", "NORMAL"):
        mapping.inputs["Location"].default_value = location
    mapping.inputs["Rotation"].default_value = tuple(math.radians(a) for a in rotation_deg)
    mapping.inputs["Scale"].default_value = scale
    return world


def lit_scene(image, **mapping):
    scene = tt.reset_scene(image)
    world_with_mapping(scene, image, **mapping)
    ground = tt.new_material("ground")
    tt.diffuse_surface(ground, colour=(0.45, 0.45, 0.45))
    tt.plane("ground", (0.0, 0.0, 0.0), ground, size=8.0)
    diffuse = tt.new_material("diffuse")
    tt.diffuse_surface(diffuse, colour=(0.8, 0.8, 0.8))
    mirror = tt.new_material("mirror")
    tt.principled_surface(mirror, {"Base Color": (0.95, 0.95, 0.95, 1.0), "Metallic": 1.0,
                                   "Roughness": 0.0})
    for name, material, x in (("diffuse", diffuse, -0.6), ("mirror", mirror, 0.6)):
        bpy.ops.mesh.primitive_uv_sphere_add(segments=48, ring_count=24, radius=0.5,
                                             location=(x, 0.0, 0.5))
        sphere = bpy.context.active_object
        sphere.name = name
        bpy.ops.object.shade_smooth()
        sphere.data.materials.append(material)
    tt.perspective_camera(scene, (0.0, -3.6, 1.3), (0.0, 0.0, 0.55), 32.0, 128, 80)
    return scene


def check_reading(check, scene, case, rigid, warned=()):
    """The add-on reads the world as intended: a rotation (rigid) or a
    resampling, and the warnings it must give."""
    from sunlit import world_hdri

    node = world_hdri.environment_node(scene.world)
    mapping = world_hdri.world_mapping(node)
    check("%s: the add-on reads the mapping as %s" % (case, "a rotation" if rigid else
                                                       "a warp (resampled)"),
          (mapping.rotation is not None) == rigid, str(mapping))
    for text in warned:
        check("%s: warns '%s'" % (case, text), any(text in w for w in mapping.warnings),
              str(mapping.warnings))
    return mapping


def case_lit(check, folder, image, case, rigid, **mapping):
    scene = lit_scene(image, **mapping)
    reading = check_reading(check, scene, case, rigid)
    if rigid:
        # The rotation the add-on hands the library is the node's: the
        # texture reads the map at (rotation^T) d.
        from sunlit import world_hdri
        kind = mapping["vector_type"]
        r = np.array(world_hdri.euler_xyz([math.radians(a) for a in mapping["rotation_deg"]]))
        expected = r.T if kind != "TEXTURE" else r
        check("%s: the library's rotation is the Euler XYZ matrix's %s" % (
            case, "transpose" if kind != "TEXTURE" else "own"),
            np.allclose(np.array(reading.rotation), expected, atol=1e-9), str(reading.rotation))
    sunlit, cycles = tt.render_both(scene, folder, case.replace(" ", "-"), SUNLIT_SAMPLES,
                                    CYCLES_SAMPLES)
    width, height = scene.render.resolution_x, scene.render.resolution_y
    tt.check_regions(check, case, sunlit, cycles, [
        ("the whole frame", (0, height, 0, width)),
        ("the diffuse sphere", (16, 64, 16, 56)),
        ("the mirror sphere", (16, 64, 72, 112))])


def case_background(check, folder):
    """The sky alone through a coarse (32 x 16) panorama, seen by a wide
    camera: the interpolation shows over many pixels per texel."""
    image = tt.write_image(folder, "coarse-sky", blob_sky(32, 16), float_exr=True)
    results = {}
    for interpolation in ("Closest", "Linear", "Cubic"):
        scene = tt.reset_scene(image)
        world_with_mapping(scene, image, "POINT", rotation_deg=(10.0, -15.0, 30.0),
                           interpolation=interpolation)
        tt.perspective_camera(scene, (0.0, 0.0, 0.0), (0.3, 1.0, 0.35), 14.0, 96, 64)
        sunlit, cycles = tt.render_both(scene, folder, "background-%s" % interpolation, 16, 16)
        results[interpolation] = (sunlit, cycles)
        tt.check_regions(check, "background, %s" % interpolation, sunlit, cycles,
                         [("the whole frame", (0, 64, 0, 96))])
    # Closest against Cycles' Linear: the comparison must see the
    # difference, or the three checks above prove nothing.
    figures = tt.compare(results["Closest"][0], results["Linear"][1], (0, 64, 0, 96))
    check("background: Sunlit Closest differs from Cycles Linear beyond the criterion",
          not tt.passes(figures), tt.describe(figures))
    figures = tt.compare(results["Cubic"][0], results["Linear"][1], (0, 64, 0, 96))
    check("background: Sunlit Cubic differs from Cycles Linear beyond the criterion",
          not tt.passes(figures), tt.describe(figures))


def case_vector_rotate(check, folder):
    """A Vector Rotate node (axis and angle, inverted, off-centre: a
    rotation plus an offset, so a warp) between Texture Coordinate Object
    and the texture: the background alone against Cycles; and a linked
    Scale on a Mapping is a warning naming the node."""
    from sunlit import world_hdri

    image = tt.write_image(folder, "coarse-sky-2", blob_sky(32, 16), float_exr=True)
    scene = tt.reset_scene(image)
    world = world_with_mapping(scene, image, "POINT", interpolation="Cubic")
    tree = world.node_tree
    mapping = next(n for n in tree.nodes if n.type == "MAPPING")
    texture = next(n for n in tree.nodes if n.type == "TEX_ENVIRONMENT")
    coordinates = next(n for n in tree.nodes if n.type == "TEX_COORD")
    rotate = tree.nodes.new("ShaderNodeVectorRotate")
    rotate.name = "turn"
    rotate.rotation_type = "AXIS_ANGLE"
    rotate.invert = True
    rotate.inputs["Axis"].default_value = (1.0, 1.0, 0.5)
    rotate.inputs["Angle"].default_value = math.radians(50.0)
    rotate.inputs["Center"].default_value = (0.15, 0.0, -0.1)
    tree.nodes.remove(mapping)
    tree.links.new(coordinates.outputs["Object"], rotate.inputs["Vector"])
    tree.links.new(rotate.outputs["Vector"], texture.inputs["Vector"])
    reading = world_hdri.world_mapping(texture)
    check("vector rotate: read as a warp (the centre offsets the vector)",
          reading.rotation is None and not reading.warnings, str(reading))
    tt.perspective_camera(scene, (0.0, 0.0, 0.0), (-0.4, 1.0, 0.2), 14.0, 96, 64)
    sunlit, cycles = tt.render_both(scene, folder, "vector-rotate", 16, 16)
    tt.check_regions(check, "vector rotate, Cubic", sunlit, cycles,
                     [("the whole frame", (0, 64, 0, 96))])
    # A linked Scale: the warning names the node.
    scene = tt.reset_scene(image)
    world = world_with_mapping(scene, image, "POINT")
    mapping = next(n for n in world.node_tree.nodes if n.type == "MAPPING")
    value = world.node_tree.nodes.new("ShaderNodeCombineXYZ")
    world.node_tree.links.new(value.outputs[0], mapping.inputs["Scale"])
    node = world_hdri.environment_node(world)
    warned = world_hdri.world_mapping(node).warnings
    check("linked Scale: a warning naming the Mapping node",
          any("Scale" in w and mapping.name in w for w in warned), str(warned))


def case_sun_tools(check, folder):
    """Extract Sun under a tilted Mapping puts the lamp where Cycles shows
    the sun (the full rotation, not its Z part); under a warp it is refused;
    setting the HDRI azimuth writes Z and keeps X and Y."""
    from mathutils import Vector
    from sunlit import world_hdri

    sky = blob_sky(128, 64)
    d = directions(128, 64)
    sun_image_dir = unit(35.0, -60.0)  # one pixel there becomes a sun
    sky[np.unravel_index(np.argmax(d @ sun_image_dir), d.shape[:2])] = (6.0e4, 5.6e4, 5.0e4)
    image = tt.write_image(folder, "sun-sky", sky, float_exr=True)
    scene = tt.reset_scene(image)
    rotation_deg = (20.0, -15.0, 40.0)
    world = world_with_mapping(scene, image, "POINT", rotation_deg=rotation_deg)
    world.sunlit.extract = True
    world.sunlit.mode = "OFF"
    check("sun tools: Extract Sun under an X/Y/Z rotation finishes",
          bpy.ops.sunlit.extract_sun() == {"FINISHED"})
    lamps = [o for o in scene.objects if o.type == "LIGHT" and o.name.startswith("Sunlit")]
    q = np.array(world_hdri.euler_xyz([math.radians(a) for a in rotation_deg]))
    expected = q.T @ sun_image_dir  # the texture reads the map at q d
    z_only = np.array(world_hdri.euler_xyz([0.0, 0.0, math.radians(rotation_deg[2])])).T \
        @ sun_image_dir
    if lamps:
        towards = np.array(lamps[0].matrix_world.to_3x3() @ Vector((0.0, 0.0, 1.0)))
        off = math.degrees(math.acos(min(1.0, float(towards @ expected))))
        check("sun tools: the lamp comes from where Cycles shows the sun (%.2f deg off)" % off,
              off < 1.0)
        wrong = math.degrees(math.acos(min(1.0, float(z_only @ expected))))
        check("sun tools: ... which the Z rotation alone misses by %.1f deg" % wrong,
              wrong > 10.0)
    else:
        check("sun tools: Extract Sun added a lamp", False)
    bpy.ops.sunlit.restore_world()
    node = world_hdri.environment_node(world)
    mapping = next(n for n in world.node_tree.nodes if n.type == "MAPPING")
    world_hdri.set_rotation_z_deg(world, node, 55.0)
    x, y, z = mapping.inputs["Rotation"].default_value
    check("sun tools: setting the HDRI azimuth writes Z (55 deg) and keeps X and Y",
          abs(math.degrees(z) - 55.0) < 1e-4 and abs(math.degrees(x) - 20.0) < 1e-4
          and abs(math.degrees(y) + 15.0) < 1e-4)
    mapping.inputs["Scale"].default_value = (1.0, 1.5, 1.0)
    try:
        refused = bpy.ops.sunlit.extract_sun() == {"CANCELLED"}
    except RuntimeError as error:  # the operator's ERROR report
        refused = "warp" in str(error)
    check("sun tools: Extract Sun under a warping Mapping is refused", refused)


def main(checks):
    import sunlit

    sunlit.register()
    try:
        with tempfile.TemporaryDirectory() as folder:
            image = tt.write_image(folder, "blob-sky", blob_sky(128, 64), float_exr=True)
            with tt.Timer("background"):
                case_background(checks.check, folder)
            with tt.Timer("vector rotate"):
                case_vector_rotate(checks.check, folder)
            with tt.Timer("sun tools"):
                case_sun_tools(checks.check, folder)
            for case, rigid, mapping in (
                    ("point rotation xyz", True,
                     dict(vector_type="POINT", rotation_deg=(25.0, -30.0, 70.0))),
                    ("texture rotation xyz, scale 2", True,
                     dict(vector_type="TEXTURE", rotation_deg=(-20.0, 15.0, -110.0),
                          scale=(2.0, 2.0, 2.0))),
                    ("point location and scale", False,
                     dict(vector_type="POINT", location=(0.2, -0.1, 0.25),
                          rotation_deg=(0.0, 0.0, 40.0), scale=(1.0, 1.6, 0.8)))):
                with tt.Timer(case):
                    case_lit(checks.check, folder, image, case, rigid, **mapping)
    finally:
        sunlit.unregister()


if __name__ == "__main__":
    blender_probe.run(main, "world mapping")
