"""Where a world's panorama is and how it is turned: the Environment
Texture node feeding the world output, and the Z rotation of the Mapping
node before it (Blender's convention: with rotation theta the map's pixel
at direction d is seen in the world at R_z(-theta) d; see
tests/blender/test_equirect_convention.py)."""

import math

import bpy


class WorldHdriError(RuntimeError):
    """The world has no usable panorama; the message says why."""


def environment_node(world):
    """The Environment Texture node of `world` (the first one linked to
    the output through the node tree), or raise WorldHdriError."""
    if world is None:
        raise WorldHdriError("the scene has no world")
    if not world.use_nodes or world.node_tree is None:
        raise WorldHdriError("world '%s' does not use nodes" % world.name)
    nodes = [n for n in world.node_tree.nodes if n.type == "TEX_ENVIRONMENT"]
    if not nodes:
        raise WorldHdriError("world '%s' has no Environment Texture node" % world.name)
    node = nodes[0]
    if node.image is None:
        raise WorldHdriError("the Environment Texture of world '%s' has no image" % world.name)
    if node.projection != "EQUIRECTANGULAR":
        raise WorldHdriError("the Environment Texture of world '%s' is not equirectangular"
                             % world.name)
    return node


def image_path(node):
    """The absolute file path of the node's image, or raise WorldHdriError
    (packed and generated images have no file the library can read)."""
    image = node.image
    if image.packed_file is not None:
        raise WorldHdriError("image '%s' is packed in the .blend file; unpack it first"
                             % image.name)
    if image.source != "FILE":
        raise WorldHdriError("image '%s' is not read from a file" % image.name)
    return bpy.path.abspath(image.filepath, library=image.library)


def rotation_z_deg(node):
    """Z rotation (degrees) of the Mapping node feeding `node`, 0 if none."""
    link = node.inputs["Vector"].links
    if not link:
        return 0.0
    source = link[0].from_node
    if source.type != "MAPPING":
        return 0.0
    if source.vector_type not in {"POINT", "TEXTURE"}:
        return 0.0
    angle = math.degrees(source.inputs["Rotation"].default_value[2])
    # TEXTURE mapping applies the inverse transform.
    return -angle if source.vector_type == "TEXTURE" else angle


def world_direction(direction, rotation_deg):
    """The world direction of a direction of the unrotated map."""
    t = math.radians(-rotation_deg)
    x, y, z = direction
    return (x * math.cos(t) - y * math.sin(t), x * math.sin(t) + y * math.cos(t), z)
