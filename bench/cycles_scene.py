"""bench_throughput's Lambertian scene, rendered by Cycles (run inside Blender).

    blender -b --factory-startup --python-exit-code 1 -P bench/cycles_scene.py -- \
        SKY.exr SAMPLES OUT.png [CYCLES|SUNLIT]

Builds what bench/bench_scenes.h builds for the throughput goal: a 100 x 100 ground, two UV
spheres of radius 1 (48 rings, 96 segments: 9 024 triangles each), a box of half-side 0.7, all
a grey Lambert (Diffuse BSDF, colour 0.5), under SKY.exr as the world; the camera 8.5 south,
2.5 up, looking at (0, 0, 0.8), 35 mm on a 36 mm sensor; 160 x 90 pixels, SAMPLES per pixel,
8 bounces, one render thread, no denoising, no adaptive sampling, no light tree, so that the
render's time is path tracing alone. SUNLIT renders the same scene with this project's engine
(the add-on from this source tree; 8 bounces, one thread). bench/embree_share.sh runs both under
perf to measure the share of each renderer's per-sample time spent inside Embree, the figure
bench_throughput's throughput_ratio is to be compared with (docs/rendering.md, "How much of a
path tracer's time is rays").
"""
import os
import sys

import bpy
from mathutils import Vector


def build(sky_path, samples, engine):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    grey = bpy.data.materials.new("grey")
    grey.use_nodes = True
    nodes = grey.node_tree.nodes
    nodes.clear()
    diffuse = nodes.new("ShaderNodeBsdfDiffuse")
    diffuse.inputs["Color"].default_value = (0.5, 0.5, 0.5, 1.0)
    output = nodes.new("ShaderNodeOutputMaterial")
    grey.node_tree.links.new(diffuse.outputs["BSDF"], output.inputs["Surface"])

    def add(obj):
        obj.data.materials.append(grey)

    bpy.ops.mesh.primitive_plane_add(size=100.0, location=(0, 0, 0))
    add(bpy.context.object)
    for location in ((0, 0, 1), (-2.4, 0.6, 1)):
        bpy.ops.mesh.primitive_uv_sphere_add(segments=96, ring_count=48, radius=1.0,
                                             location=location)
        bpy.ops.object.shade_smooth()
        add(bpy.context.object)
    bpy.ops.mesh.primitive_cube_add(size=1.4, location=(2.3, 0.8, 0.7))
    add(bpy.context.object)

    camera_data = bpy.data.cameras.new("camera")
    camera_data.lens = 35.0
    camera_data.sensor_width = 36.0
    camera_data.sensor_fit = "HORIZONTAL"
    camera = bpy.data.objects.new("camera", camera_data)
    scene.collection.objects.link(camera)
    camera.location = (0.0, -8.5, 2.5)
    forward = Vector((0.0, 0.0, 0.8)) - camera.location
    camera.rotation_euler = forward.to_track_quat("-Z", "Y").to_euler()
    scene.camera = camera

    world = bpy.data.worlds.new("sky")
    world.use_nodes = True
    wn = world.node_tree.nodes
    wn.clear()
    texture = wn.new("ShaderNodeTexEnvironment")
    texture.image = bpy.data.images.load(sky_path)
    background = wn.new("ShaderNodeBackground")
    world_output = wn.new("ShaderNodeOutputWorld")
    world.node_tree.links.new(texture.outputs["Color"], background.inputs["Color"])
    world.node_tree.links.new(background.outputs["Background"], world_output.inputs["Surface"])
    scene.world = world

    scene.render.engine = "CYCLES"
    scene.render.resolution_x = 160
    scene.render.resolution_y = 90
    scene.render.resolution_percentage = 100
    scene.render.threads_mode = "FIXED"
    scene.render.threads = 1
    cycles = scene.cycles
    cycles.device = "CPU"
    cycles.samples = samples
    cycles.use_adaptive_sampling = False
    cycles.use_denoising = False
    cycles.max_bounces = 8
    cycles.diffuse_bounces = 8
    cycles.glossy_bounces = 8
    cycles.transmission_bounces = 8
    cycles.min_light_bounces = 0
    cycles.sample_clamp_direct = 0.0
    cycles.sample_clamp_indirect = 0.0
    if hasattr(cycles, "use_light_tree"):
        cycles.use_light_tree = False
    if engine == "SUNLIT":
        scene.render.engine = "SUNLIT"
        scene.sunlit.samples = samples
        scene.sunlit.max_bounces = 8
        scene.sunlit.threads = 1
    # The map is in cd/m^2 (a clear sky of about 3 000 at the zenith): an exposure that
    # shows the picture, which changes nothing of the render's work.
    scene.view_settings.view_transform = "Standard"
    scene.view_settings.exposure = -13.0


def main():
    argv = sys.argv[sys.argv.index("--") + 1:]
    sky_path, samples, out_path = argv[0], int(argv[1]), argv[2]
    engine = argv[3] if len(argv) > 3 else "CYCLES"
    if engine == "SUNLIT":
        root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
        sys.path.insert(0, os.path.join(root, "addon"))
        import sunlit
        sunlit.register()
    build(sky_path, samples, engine)
    bpy.context.scene.render.filepath = out_path
    bpy.ops.render.render(write_still=True)


if __name__ == "__main__":
    main()
