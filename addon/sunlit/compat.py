"""What differs between the Blender versions the add-on supports (3.4 to
5.x): one small function per difference, each naming the version that
needs its branch. Imports nothing of the add-on's own."""

import bpy

# ---- world ----


def id_property_groups(block, name):
    """The ID property groups stored under `name` on the data-block
    `block`, where an add-on's bpy.props values live in a saved file.

    Up to Blender 4.5 they are among the custom properties (block[name]).
    Blender 5.0 keeps bpy.props values apart, in the system properties
    (bl_system_properties_get), and copies an older file's custom
    properties there too, so both may hold them."""
    groups = []
    group = block.get(name)
    if hasattr(group, "keys"):
        groups.append(group)
    if bpy.app.version >= (5, 0, 0):
        system = block.bl_system_properties_get()
        group = system.get(name) if system is not None else None
        if hasattr(group, "keys"):
            groups.append(group)
    return groups


def image_pixels_are_linear(image):
    """Whether image.pixels holds scene-linear values. Float images
    (OpenEXR, Radiance HDR, float generated images) are stored linear in
    every version; byte images hold their colour space's encoded values
    (sRGB), as they did in 3.4 and still do in 5.0."""
    return bool(image.is_float) or image.colorspace_settings.name in {
        "Linear", "Linear Rec.709", "Linear CIE-XYZ E", "Non-Color", "Raw"}


def world_uses_nodes(world):
    """Whether the world's node tree decides its light. Before 5.0 a world
    could switch nodes off (use_nodes False: its plain colour lights the
    scene). Blender 5.0 always uses the node tree (use_nodes is deprecated
    and reading it warns; older files' colour becomes a Background node)."""
    if bpy.app.version >= (5, 0, 0):
        return world.node_tree is not None
    return bool(world.use_nodes) and world.node_tree is not None


# ---- install ----


def has_extensions():
    """Blender 4.2 made add-ons extensions (a blender_manifest.toml, the
    module name bl_ext.<repository>.<id>, Install from Disk). Before 4.2
    only the legacy scripts/addons folder and bl_info exist."""
    return bpy.app.version >= (4, 2, 0)


def is_module_build():
    """True inside the bpy Python module (PyPI's Blender 4.x/5.x wheels),
    which has no Blender executable and does not read the user's
    preferences at import. A build difference, the same in every version."""
    return not bpy.app.binary_path


def load_user_preferences():
    """The user's preferences (their enabled add-ons) into this Blender.
    The executable reads them at start-up (unless --factory-startup); the
    bpy module starts from factory settings and needs the operator."""
    if is_module_build():
        bpy.ops.wm.read_userpref()


def linear_colorspace():
    """The name of the linear Rec.709 colour space of images: 'Linear' up to
    3.6, 'Linear Rec.709' from 4.0 (the OpenColorIO configuration's
    renaming)."""
    return "Linear Rec.709" if bpy.app.version >= (4, 0, 0) else "Linear"
