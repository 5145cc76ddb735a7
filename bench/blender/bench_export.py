"""Run inside Blender: blender -b --factory-startup -P bench/blender/bench_export.py
(or ~/.cache/sunlit/bpy-5.0.1/bin/python bench/blender/bench_export.py).

The engine's export of a scene of about a million triangles: subdivided
meshes (Subdivision Surface modifiers, smooth shading, UVs) and a mesh
instanced 200 times through collection instances. Prints, each measured
once after a warm-up export:

- export_scene (foreach_get into numpy, the library's copies) and the
  library's commit (Embree BVHs), with the triangles stored and placed;
- the peak resident memory of the process;
- the whole bpy.ops.render.render at 320 x 240 and 4 samples, wall time
  (Blender evaluates a render depsgraph of its own, modifiers included,
  then the engine exports, commits and renders).

Then the cost of instances alone: 20 000 hair particles, each an instance
of one small mesh, on an emitter plane (export_scene and commit, measured
once after a warm-up export).

Goal (issue 9): export < 2 s. Not a test; docs/addon.md records the figures.
"""

import os
import resource
import sys
import tempfile
import time

import bpy

ROOT = os.environ.get("SUNLIT_ROOT", os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                                  "..", ".."))
sys.path.insert(0, os.path.join(ROOT, "addon"))
import sunlit  # noqa: E402
from sunlit import native  # noqa: E402
from sunlit.engine import export, session  # noqa: E402


def peak_rss_mib():
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def build():
    for collection in (bpy.data.objects, bpy.data.meshes, bpy.data.lights, bpy.data.cameras):
        for block in list(collection):
            collection.remove(block)
    scene = bpy.context.scene
    scene.render.engine = "SUNLIT"
    # Five subdivided bodies: 6 x 4^7 = 98 304 quads (196 608 triangles) each.
    for index in range(5):
        bpy.ops.mesh.primitive_cube_add(location=(3.0 * index, 0.0, 1.0))
        body = bpy.context.active_object
        body.name = "body-%d" % index
        modifier = body.modifiers.new("subdivision", "SUBSURF")
        modifier.levels = modifier.render_levels = 7
        bpy.ops.object.shade_smooth()
    # A wheel-like part of 2 x 64 x 80 triangles, instanced 200 times.
    parts = bpy.data.collections.new("parts")
    bpy.ops.mesh.primitive_uv_sphere_add(segments=64, ring_count=80, radius=0.3)
    part = bpy.context.active_object
    for collection in list(part.users_collection):
        collection.objects.unlink(part)
    parts.objects.link(part)
    for index in range(200):
        empty = bpy.data.objects.new("wheel-%d" % index, None)
        empty.instance_type = "COLLECTION"
        empty.instance_collection = parts
        empty.location = ((index % 20) * 0.8 - 8.0, (index // 20) * 0.8 + 3.0, 0.3)
        scene.collection.objects.link(empty)
    bpy.ops.object.light_add(type="SUN", location=(0, 0, 10))
    bpy.ops.object.camera_add(location=(6, -14, 7), rotation=(1.15, 0.0, 0.4))
    scene.camera = bpy.context.active_object
    scene.render.resolution_x, scene.render.resolution_y = 320, 240
    scene.render.resolution_percentage = 100
    scene.sunlit.samples = 4
    return scene


PARTICLES = 20000


def build_particles():
    """A plane emitting PARTICLES hair particles rendered as one small mesh
    (an icosphere of 80 triangles): as many instances of one mesh."""
    for collection in (bpy.data.objects, bpy.data.meshes, bpy.data.particles):
        for block in list(collection):
            collection.remove(block)
    bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=2, radius=0.02, location=(0, 0, -5))
    pebble = bpy.context.active_object
    bpy.ops.mesh.primitive_plane_add(size=20.0)
    emitter = bpy.context.active_object
    modifier = emitter.modifiers.new("hair", "PARTICLE_SYSTEM")
    settings = modifier.particle_system.settings
    settings.type = "HAIR"
    settings.count = PARTICLES
    settings.hair_length = 0.1
    settings.render_type = "OBJECT"
    settings.instance_object = pebble
    return emitter


def export_once(depsgraph):
    scene_native = native.Scene(session.device(0))
    start = time.perf_counter()
    stats = export.export_scene(depsgraph, scene_native, session.material_cache())
    exported = time.perf_counter() - start
    start = time.perf_counter()
    scene_native.commit()
    committed = time.perf_counter() - start
    info = scene_native.info
    scene_native.close()
    return stats, exported, committed, info


def main():
    sunlit.register()
    scene = build()
    depsgraph = bpy.context.evaluated_depsgraph_get()
    export_once(depsgraph)  # warm-up (first library calls, Embree device)
    stats, exported, committed, info = export_once(depsgraph)
    print("Blender %s" % bpy.app.version_string)
    print("export_scene: %.3f s (%d meshes, %d instances, %d triangles stored, "
          "%d placed)" % (exported, info["mesh_count"], info["instance_count"],
                          info["triangle_count"], info["instanced_triangle_count"]))
    print("commit (Embree BVHs): %.3f s" % committed)
    print("peak RSS after export: %.0f MiB" % peak_rss_mib())
    scene.render.filepath = os.path.join(tempfile.gettempdir(), "bench-export.png")
    start = time.perf_counter()
    bpy.ops.render.render(write_still=False)
    print("bpy.ops.render.render 320 x 240, 4 samples: %.2f s wall" % (time.perf_counter() - start))
    print("peak RSS after render: %.0f MiB" % peak_rss_mib())
    build_particles()
    depsgraph = bpy.context.evaluated_depsgraph_get()
    export_once(depsgraph)  # warm-up
    stats, exported, committed, info = export_once(depsgraph)
    print("%d hair particles of one mesh: export_scene %.3f s (%d instances), commit %.3f s"
          % (PARTICLES, exported, info["instance_count"], committed))
    sunlit.unregister()


main()
