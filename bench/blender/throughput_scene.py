"""bench_throughput's Lambertian scene in Blender, rendered by Cycles or by Sunlit's engine.

    blender -b --factory-startup --python-exit-code 1 -P bench/blender/throughput_scene.py -- \
        SAMPLES OUT.exr CYCLES|SUNLIT
    python bench/blender/throughput_scene.py SAMPLES OUT.exr CYCLES|SUNLIT     (the bpy module)

What bench/bench_scenes.h builds for the throughput goal: a 100 x 100 ground, two UV spheres of
radius 1 (48 rings, 96 segments: 9 024 triangles each, smooth shaded), a box of half-side 0.7,
all a grey Lambert of albedo 0.5, under the CIE clear sky with its sun at 45 degrees (azimuth
180, 1024 x 512, cd/m^2); the camera 8.5 south, 2.5 up, looking at (0, 0, 0.8), 35 mm on a
36 mm sensor; 160 x 90 pixels, 8 bounces, ONE render thread. Each engine is set as the
Cycles comparison sets it (car_scene.set_cycles / set_sunlit: no denoising, no adaptive
sampling, no clamping, a 0.01 px filter); Sunlit's world extracts the sun into a parallel light
and leaves it uncorrected (mode OFF), as bench_throughput renders it. bench/embree_share.sh runs this under
perf (docs/rendering.md, "How much of a path tracer's time is rays").
"""

import os
import sys

import bpy
from mathutils import Vector

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import car_scene  # noqa: E402

WIDTH, HEIGHT = 160, 90
MAX_BOUNCES = 8
SUN_ELEVATION_DEG, SUN_AZIMUTH_DEG = 45.0, 180.0


def build(samples, engine):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    grey = car_scene.lambert_material("grey", (0.5, 0.5, 0.5))
    bpy.ops.mesh.primitive_plane_add(size=100.0, location=(0, 0, 0))
    objects = [bpy.context.object]
    for location in ((0, 0, 1), (-2.4, 0.6, 1)):
        bpy.ops.mesh.primitive_uv_sphere_add(segments=96, ring_count=48, radius=1.0,
                                             location=location)
        bpy.ops.object.shade_smooth()
        objects.append(bpy.context.object)
    bpy.ops.mesh.primitive_cube_add(size=1.4, location=(2.3, 0.8, 0.7))
    objects.append(bpy.context.object)
    for obj in objects:
        obj.data.materials.append(grey)

    camera = bpy.data.objects.new("camera", bpy.data.cameras.new("camera"))
    camera.data.lens = 35.0
    camera.data.sensor_width = 36.0
    camera.data.sensor_fit = "HORIZONTAL"
    scene.collection.objects.link(camera)
    camera.location = (0.0, -8.5, 2.5)
    forward = Vector((0.0, 0.0, 0.8)) - camera.location
    camera.rotation_euler = forward.to_track_quat("-Z", "Y").to_euler()
    scene.camera = camera
    scene.render.resolution_x, scene.render.resolution_y = WIDTH, HEIGHT
    scene.render.resolution_percentage = 100

    sky = car_scene.cie_sky(os.path.join(car_scene.sky_folder(), "cie-clear-%g-%g.exr"
                                         % (SUN_ELEVATION_DEG, SUN_AZIMUTH_DEG)),
                            SUN_ELEVATION_DEG, SUN_AZIMUTH_DEG)
    car_scene.set_world(scene, sky, car_scene.SKY_STRENGTH)
    if engine == "SUNLIT":
        car_scene.enable_sunlit()
        car_scene.set_sunlit(scene, samples, max_bounces=MAX_BOUNCES, mode="OFF", extract=True)
        scene.sunlit.threads = 1
    else:
        car_scene.set_cycles(scene, samples, max_bounces=MAX_BOUNCES)
        scene.render.threads_mode = "FIXED"
        scene.render.threads = 1
        if hasattr(scene.cycles, "use_light_tree"):
            scene.cycles.use_light_tree = False  # 4.0+: the world alone, as in 3.x
    return scene


def main():
    samples, out_path, engine = car_scene.script_arguments()[:3]
    scene = build(int(samples), engine)
    scene.render.filepath = out_path
    bpy.ops.render.render(write_still=True)


if __name__ == "__main__":
    main()
