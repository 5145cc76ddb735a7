"""Sunlit for Blender: a render engine that finds the sun and other bright
sources in the world's HDRI, corrects a sun the photograph underestimated,
and path-traces the scene lit by them as parallel lights and by the
residual map; and, for Cycles and EEVEE users, Sun lamps of the sources'
energy beside the residual map, with the original put back on request.

The add-on is a thin layer: every computation happens in the Sunlit C
library, reached through native.py (the only module that uses ctypes).
Import order: native and compat (nothing of ours) <- world_hdri (bpy
helpers) <- extracted (what Extract adds, how Restore removes it) <- sun
(world.sunlit, the world's lighting, the sun panel) and materials
(material.sunlit, node trees to library materials) <- engine (scene.sunlit,
the SUNLIT render engine) <- operators; batch (headless renders) is
imported by scripts, never registered. Only register() touches Blender's
registry.
"""

bl_info = {
    "name": "Sunlit",
    "description": "Render engine lit by the world's HDRI with its sun found, corrected "
                   "and rendered as a parallel light; Sun lamps of the sources' energy "
                   "for Cycles and EEVEE",
    "author": "Sunlit developers",
    "version": (0, 2, 0),
    "blender": (3, 4, 0),
    "location": "Render properties > Render Engine; Properties > World > Sunlit Sun",
    "category": "Render",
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
