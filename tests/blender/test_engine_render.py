"""Run inside Blender: blender -b --factory-startup --python-exit-code 1 -P this
(or ~/.cache/sunlit/bpy-5.0.1/bin/python this, Blender 5.0 as a module).

The engine against the library itself. The test scene (engine_testing.py:
flat and smooth meshes, a mixed smooth/flat mesh, a flat panel with
custom normals, a two-slot cube, a mesh shared by two objects, a collection
instanced three times, point, spot, area and sun lamps, a uniform world) is
rendered through
bpy.ops.render.render with Sunlit, and again by the library from a
native.Scene the test builds from the same Blender data read with plain
Python loops. The tracer is deterministic per pixel (docs/rendering.md,
"Determinism"), so with the same seed the two agree to float rounding: any
difference is an export error (a lost normal, a wrong transform, a flipped
image, a wrong material or camera).

Also: the add-on registers and unregisters twice; instances are library
instances of one mesh (scene info); a border render, cropped or not, holds
exactly the full render's pixels; the Denoising Albedo and Normal passes
exist and hold the materials' colours and the ground's normal; hair
particles and geometry-nodes instances are instances too; two view layers
give two result layers; scene.sunlit's settings reach the library.
"""

import os
import sys
import time

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import engine_testing as et  # noqa: E402
from engine_testing import sunlit  # noqa: E402
from sunlit.engine import session  # noqa: E402

# Float rounding only: the same arrays, the same seed, the same library.
# Radiance here is O(1); 1e-4 allows summation-order differences (the two
# scenes list their instances in different orders).
TOLERANCE = 1e-4


def case_register(checks):
    for round_ in range(2):
        sunlit.register()
        ok = "SUNLIT" in {getattr(e, "bl_idname", None) for e in bpy.types.RenderEngine.__subclasses__()} and \
            hasattr(bpy.types.Scene, "sunlit")
        sunlit.unregister()
        gone = not hasattr(bpy.types.Scene, "sunlit") and not hasattr(bpy.types, "SunlitRenderEngine")
        checks.check("register/unregister round %d" % (round_ + 1), ok and gone)
    sunlit.register()


def case_pixels(checks, folder):
    scene = et.build_scene()
    path = et.render_to_exr(scene, folder, "full")
    blender = et.exr_rgba(path)
    reference, info = et.reference_render(scene)
    ref = reference["combined"]
    difference = float(np.max(np.abs(blender[..., :3] - ref[..., :3])))
    checks.check("bpy.ops.render.render equals the library's render of the same arrays",
                 difference <= TOLERANCE * max(1.0, float(ref[..., :3].max())),
                 "max |difference| %.2e, image mean %.4f vs %.4f"
                 % (difference, blender[..., :3].mean(), ref[..., :3].mean()))
    checks.check("alpha is 1 without Film Transparent", np.all(blender[..., 3] == 1.0))
    # Not a blank image: the lamp, the world and the objects all show.
    checks.check("the image has structure", float(ref[..., 1].std()) > 0.05,
                 "green std %.3f" % ref[..., 1].std())
    return scene, blender, info


def case_instances(checks, scene, reference_info):
    depsgraph = bpy.context.evaluated_depsgraph_get()
    frame = session.FrameRender(depsgraph).prepare()
    info, stats = frame.native_scene.info, frame.export_stats
    frame.close()
    # ground, cube, mixed, panel, sphere (shared by two objects), block
    # (three instances)
    checks.check("one library mesh per distinct mesh", info["mesh_count"] == 6,
                 "mesh_count %d" % info["mesh_count"])
    checks.check("instances are placed, not copied", info["instance_count"] == 9,
                 "instance_count %d" % info["instance_count"])
    checks.check("the same triangles as the reference",
                 info["triangle_count"] == reference_info["triangle_count"] and
                 info["instanced_triangle_count"] == reference_info["instanced_triangle_count"],
                 "%d / %d placed, reference %d / %d"
                 % (info["triangle_count"], info["instanced_triangle_count"],
                    reference_info["triangle_count"], reference_info["instanced_triangle_count"]))
    checks.check("export stats agree with the library", stats.meshes == 6 and stats.instances == 9
                 and stats.lamps == 4 and info["lamp_count"] == 4)


def case_geometry_nodes(checks, scene):
    """Geometry nodes' Instance on Points (the block through Object Info on
    20 points): 20 instances of one library mesh. Object Info hands the
    instances a copy of the block's geometry, so that is one mesh more than
    the collection's block (6 + 1), never one per instance."""
    points = et.mesh_object("scatter", [(x, y, 3.0) for x in range(-2, 3) for y in range(-2, 2)],
                            [], bpy.data.materials["grey"])
    bpy.context.view_layer.objects.active = points
    with bpy.context.temp_override(object=points, active_object=points):
        bpy.ops.node.new_geometry_nodes_modifier()
    tree = points.modifiers[-1].node_group
    nodes, links = tree.nodes, tree.links
    group_in = next(n for n in nodes if n.type == "GROUP_INPUT")
    group_out = next(n for n in nodes if n.type == "GROUP_OUTPUT")
    on_points = nodes.new("GeometryNodeInstanceOnPoints")
    info = nodes.new("GeometryNodeObjectInfo")
    info.inputs["Object"].default_value = bpy.data.objects["block"]
    links.new(group_in.outputs[0], on_points.inputs["Points"])
    links.new(info.outputs["Geometry"], on_points.inputs["Instance"])
    links.new(on_points.outputs["Instances"], group_out.inputs[0])
    depsgraph = bpy.context.evaluated_depsgraph_get()
    depsgraph.update()
    frame = session.FrameRender(depsgraph).prepare()
    info = frame.native_scene.info
    frame.close()
    checks.check("geometry-nodes instances share one library mesh",
                 info["mesh_count"] == 7 and info["instance_count"] == 9 + 20,
                 "%d meshes, %d instances" % (info["mesh_count"], info["instance_count"]))
    bpy.data.objects.remove(points)


def case_settings(checks, scene):
    """scene.sunlit reaches the library: threads (the device's pool), the
    time limit (a million samples stop after the pass that passes 0.4 s),
    the noise threshold (pixels stop early) and the seed (another seed,
    other pixels; the same seed, the same)."""
    settings = scene.sunlit
    saved = {name: getattr(settings, name) for name in
             ("samples", "threads", "time_limit_s", "noise_threshold", "seed")}
    depsgraph = bpy.context.evaluated_depsgraph_get()
    settings.threads = 1
    frame = session.render_frame(depsgraph)
    checks.check("threads: the device's pool", session.device(1).thread_count == 1)
    settings.threads = 0
    settings.samples, settings.time_limit_s = 1000000, 0.4
    start = time.perf_counter()
    frame = session.render_frame(depsgraph)
    took = time.perf_counter() - start
    progress = frame.final_progress
    # Stopped on the limit (past it, far from the million samples asked);
    # how long it took is printed, never judged: a shared machine's time is
    # a benchmark's figure.
    checks.check("time_limit_s stops the render", frame.status == "finished" and
                 progress["elapsed_s"] >= 0.4 and
                 progress["samples_done"] > 0 and progress["fraction_done"] < 0.01,
                 "%.2f s in the library, %.2f s in all, %d samples"
                 % (progress["elapsed_s"], took, progress["samples_done"]))
    settings.time_limit_s, settings.samples, settings.noise_threshold = 0.0, 256, 0.05
    progress = session.render_frame(depsgraph).final_progress
    checks.check("noise_threshold stops converged pixels",
                 0 < progress["pixels_converged"] <= progress["pixels"],
                 "%d of %d pixels stopped" % (progress["pixels_converged"], progress["pixels"]))
    settings.noise_threshold, settings.samples = 0.0, 4
    images = []
    for seed in (1, 2, 1):
        settings.seed = seed
        images.append(session.render_frame(depsgraph).sink.passes["Combined"])
    checks.check("seed: the same seed the same pixels, another seed others",
                 np.array_equal(images[0], images[2]) and not np.array_equal(images[0], images[1]))
    for name, value in saved.items():
        setattr(settings, name, value)


def case_layers(checks, scene, folder):
    """Two view layers, the second without the spheres (their collection
    excluded): each layer is rendered into its own result layer. (Blender
    itself decides which layers to render: use_single_layer is an
    interface setting, ignored by command-line renders.)"""
    spheres = bpy.data.collections.new("spheres")
    scene.collection.children.link(spheres)
    for name in ("sphere", "sphere-twin"):
        obj = bpy.data.objects[name]
        scene.collection.objects.unlink(obj)
        spheres.objects.link(obj)
    second = scene.view_layers.new("Second")
    second.layer_collection.children["spheres"].exclude = True
    first = bpy.context.view_layer.name
    for single in (False,):
        channels = et.read_exr(et.render_to_exr(scene, folder, "layers-%d" % single,
                                                multilayer=True))
        layers = sorted({name.split(".")[0] for name in channels})
        want = [first] if single else sorted([first, "Second"])
        ok = layers == want
        if ok and not single:
            a = np.stack([channels["%s.Combined.%s" % (first, c)] for c in "RGB"], -1)
            b = np.stack([channels["Second.Combined.%s" % c] for c in "RGB"], -1)
            ok = float(np.abs(a - b).max()) > 0.05  # the spheres are gone in one
        checks.check("render layers: each view layer rendered", ok, ", ".join(layers))
    scene.view_layers.remove(second)


def case_compositor(checks, scene):
    """The passes registered in update_render_passes are outputs of the
    compositor's Render Layers node (what the Denoise node takes)."""
    tree = et.compat.compositor_tree(scene)
    node = tree.nodes.new("CompositorNodeRLayers")
    node.scene = scene
    outputs = {o.name for o in node.outputs if o.enabled}
    checks.check("the compositor's Render Layers node offers the Denoising passes",
                 {"Image", "Denoising Albedo", "Denoising Normal"} <= outputs,
                 ", ".join(sorted(outputs)))
    tree.nodes.remove(node)


def case_particles(checks, scene):
    """Hair particles rendered as the collection's block: 50 more instances
    of the block's library mesh, no new mesh but the emitter's; with the
    emitter hidden (show_instancer_for_render), not even that."""
    emitter = et.mesh_object("emitter", [(-1, -1, 0), (1, -1, 0), (1, 1, 0), (-1, 1, 0)],
                             [(0, 1, 2, 3)], bpy.data.materials["grey"], location=(0, 0, 3))
    settings = emitter.modifiers.new("particles", "PARTICLE_SYSTEM").particle_system.settings
    settings.type, settings.count, settings.hair_length = "HAIR", 50, 0.3
    settings.render_type, settings.instance_object = "OBJECT", bpy.data.objects["block"]
    for shown, meshes, instances in ((True, 7, 60), (False, 6, 59)):
        # This depsgraph is the viewport's, which reads the viewport flag;
        # a render's reads show_instancer_for_render.
        emitter.show_instancer_for_render = emitter.show_instancer_for_viewport = shown
        depsgraph = bpy.context.evaluated_depsgraph_get()
        depsgraph.update()
        frame = session.FrameRender(depsgraph).prepare()
        info = frame.native_scene.info
        frame.close()
        checks.check("particles are instances of the block's mesh (emitter %s)"
                     % ("shown" if shown else "hidden"),
                     info["mesh_count"] == meshes and info["instance_count"] == instances,
                     "%d meshes, %d instances" % (info["mesh_count"], info["instance_count"]))
    bpy.data.objects.remove(emitter)


def case_border(checks, scene, full, folder):
    render = scene.render
    render.use_border = True
    render.border_min_x, render.border_max_x = 0.25, 0.7
    render.border_min_y, render.border_max_y = 0.2, 0.6
    width, height = render.resolution_x, render.resolution_y
    x0, x1 = int(0.25 * width), int(0.7 * width)
    y0, y1 = int(0.2 * height), int(0.6 * height)
    # Blender's rows count from the bottom; the EXR's from the top.
    rows = slice(height - y1, height - y0)
    for crop in (True, False):
        render.use_crop_to_border = crop
        image = et.exr_rgba(et.render_to_exr(scene, folder, "border-%d" % crop))
        if crop:
            ok = image.shape[:2] == (y1 - y0, x1 - x0) and \
                np.array_equal(image[..., :3], full[rows, x0:x1, :3])
        else:
            inside = np.zeros(image.shape[:2], dtype=bool)
            inside[rows, x0:x1] = True
            ok = image.shape == full.shape and \
                np.array_equal(image[inside][:, :3], full[inside][:, :3]) and \
                not image[~inside][:, 3].any()
        checks.check("border render (crop %s) holds the full render's pixels" % crop, ok,
                     "shape %s" % (image.shape,))
    render.use_border = False


def case_denoising_passes(checks, scene, folder):
    path = et.render_to_exr(scene, folder, "passes", multilayer=True)
    channels = et.read_exr(path)
    layer = bpy.context.view_layer.name
    names = ["%s.Denoising Albedo.%s" % (layer, c) for c in "RGB"] + \
        ["%s.Denoising Normal.%s" % (layer, c) for c in "XYZ"]
    present = all(name in channels for name in names)
    checks.check("Denoising Albedo and Normal passes in the result", present,
                 ", ".join(sorted(k for k in channels if "Denoising" in k)))
    if not present:
        return
    albedo = np.stack([channels[n] for n in names[:3]], axis=-1)
    normal = np.stack([channels[n] for n in names[3:]], axis=-1)
    # The bottom centre of the frame looks at the ground: grey 0.5, normal +Z.
    h, w = albedo.shape[:2]
    patch = (slice(h - 4, h), slice(w // 2 - 2, w // 2 + 2))
    checks.check("albedo holds the ground's colour",
                 np.allclose(albedo[patch], 0.5, atol=1e-3),
                 "%s" % albedo[patch].reshape(-1, 3).mean(axis=0))
    checks.check("normal holds the ground's normal",
                 np.allclose(normal[patch], (0, 0, 1), atol=1e-3),
                 "%s" % normal[patch].reshape(-1, 3).mean(axis=0))
    for label, rgb in (("red", (0.8, 0.2, 0.2)), ("yellow (second slot)", (0.9, 0.8, 0.1))):
        count = np.all(np.abs(albedo - rgb) < 1e-3, axis=-1).sum()
        checks.check("albedo holds the cube's %s" % label, count >= 4, "%d pixels" % count)


def main(checks):
    case_register(checks)
    folder = et.temp_folder()
    scene, full, info = case_pixels(checks, folder)
    case_instances(checks, scene, info)
    case_border(checks, scene, full, folder)
    case_denoising_passes(checks, scene, folder)
    case_particles(checks, scene)
    case_geometry_nodes(checks, scene)
    case_settings(checks, scene)
    case_layers(checks, scene, folder)
    case_compositor(checks, scene)  # last: it turns the compositor on
    sunlit.unregister()


et.run("test_engine_render", main)
