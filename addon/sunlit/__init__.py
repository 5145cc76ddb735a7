"""Sunlit for Blender: find the sun and other bright sources in the world's
HDRI, take them out of the map and light the scene with them as Sun lamps
of the same energy; put the original back on request.

The add-on is a thin layer: every computation happens in the Sunlit C
library, reached through native.py (the only module that uses ctypes).
Import order: native and compat (nothing of ours) <- world_hdri (bpy
helpers) <- extracted (what Extract adds, how Restore removes it) <- sun
(world.sunlit, the world's lighting, the sun panel) <- operators; only
register() touches Blender's registry.
"""

bl_info = {
    "name": "Sunlit",
    "description": "Sun recovery from HDR panoramas: detection, analysis, Sun lamps of "
                   "the sources' energy and the residual map",
    "author": "Sunlit developers",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "Properties > World > Sunlit",
    "category": "Lighting",
}

try:
    import bpy  # noqa: F401  (absent when native.py is used on its own)
except ImportError:
    bpy = None

if bpy is not None:
    from . import engine, materials, operators, sun

    # The agreed order: materials, sun, engine, operators.
    _modules = (materials, sun, engine, operators)

    def register():
        for module in _modules:
            module.register()

    def unregister():
        for module in reversed(_modules):
            module.unregister()
