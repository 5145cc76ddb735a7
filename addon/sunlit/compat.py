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


def linear_colorspace():
    """The name of the linear Rec.709 colour space: "Linear" up to 3.6,
    "Linear Rec.709" from Blender 4.0 (its OpenColorIO configuration
    renamed the spaces)."""
    return "Linear Rec.709" if bpy.app.version >= (4, 0, 0) else "Linear"


def image_pixels_are_linear(image):
    """Whether image.pixels holds scene-linear values. Float images
    (OpenEXR, Radiance HDR, float generated images) are stored linear in
    every version; byte images hold their colour space's encoded values
    (sRGB) unless that space is linear or data."""
    return bool(image.is_float) or image.colorspace_settings.name in {
        linear_colorspace(), "Non-Color", "Raw"}


def world_uses_nodes(world):
    """Whether the world's node tree decides its light. Before 5.0 a world
    could switch nodes off (use_nodes False: its plain colour lights the
    scene). Blender 5.0 always uses the node tree (use_nodes is deprecated
    and reading it warns; older files' colour becomes a Background node)."""
    if bpy.app.version >= (5, 0, 0):
        return world.node_tree is not None
    return bool(world.use_nodes) and world.node_tree is not None
