"""Differences between the Blender versions the add-on supports (Debian's
3.4 and current 4.x/5.x), in one place.

One small function per difference; each says which Blender needs which
branch. Sections per area (meshes, materials, world, install) keep the
helpers' additions apart. This module imports nothing of the add-on's and
imports bpy lazily, so it loads outside Blender too (pure-Python tests).
"""


def _version():
    import bpy

    return bpy.app.version


# ---- install ----


def has_extensions():
    """Blender 4.2 made add-ons extensions (a blender_manifest.toml, the
    bl_ext.<repository>.<id> module name, Install from Disk). Before 4.2
    only the legacy scripts/addons folder and bl_info exist."""
    return _version() >= (4, 2, 0)


def is_module_build():
    """True inside the `bpy` Python module (PyPI's Blender), which has no
    Blender executable and does not read the user's preferences at import:
    `bpy.ops.wm.read_userpref()` loads them. Not a version difference but a
    build one; the same in every version."""
    import bpy

    return not bpy.app.binary_path


def load_user_preferences():
    """The user's preferences (enabled add-ons) into a running Blender. The
    executable read them at start-up (unless --factory-startup); the bpy
    module (4.x/5.x wheels) starts from factory settings and needs the
    operator."""
    import bpy

    if is_module_build():
        bpy.ops.wm.read_userpref()


def linear_colorspace():
    """The name of the linear Rec.709 colour space of images: 'Linear' up to
    3.6, 'Linear Rec.709' from 4.0 (the OpenColorIO configuration's
    renaming)."""
    return "Linear Rec.709" if _version() >= (4, 0, 0) else "Linear"


def addon_module_name(package):
    """The module name Blender knows an add-on by, from its package's
    __name__: 'sunlit' as a legacy add-on (all versions), or
    'bl_ext.<repository>.sunlit' as an extension (4.2+). addon_utils and
    bpy.context.preferences.addons take this name."""
    return package.rpartition(".")[0] if package.endswith(".batch") else package
