"""Where a world's panorama is and how it is turned: the Environment
Texture node feeding the world output, and the Z rotation of the Mapping
node before it (Blender's convention: with rotation theta the map's pixel
at direction d is seen in the world at R_z(-theta) d; see
tests/blender/test_equirect_convention.py)."""

import math

import bpy


class WorldHdriError(RuntimeError):
    """The world has no usable panorama; the message says why."""


class UnevaluableWorld(WorldHdriError):
    """The world's nodes scale the panorama by something the add-on cannot
    evaluate (a Strength driven by a Light Path, a texture, ...): no lamp
    of constant strength would carry the same energy."""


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


def set_rotation_z_deg(world, node, rotation_deg):
    """Make the world show `node`'s panorama rotated by rotation_deg about
    Z, as rotation_z_deg reads it: the Mapping node before the texture gets
    that Z rotation (negated for a Mapping of type Texture, which applies
    the inverse). With nothing linked to the texture's Vector, a Texture
    Coordinate (Generated) and a Mapping node of type Point are added, the
    set-up Blender's own equirectangular lookup expects. Raises
    WorldHdriError when something else feeds the texture's Vector."""
    links = node.inputs["Vector"].links
    if links:
        mapping = links[0].from_node
        if mapping.type != "MAPPING" or mapping.vector_type not in {"POINT", "TEXTURE"}:
            raise WorldHdriError("the Environment Texture of world '%s' gets its vector from "
                                 "'%s' (%s), not a Mapping node of type Point or Texture: "
                                 "turn it by hand" % (world.name, mapping.name, mapping.type))
    else:
        tree = world.node_tree
        coordinates = tree.nodes.new("ShaderNodeTexCoord")
        mapping = tree.nodes.new("ShaderNodeMapping")
        mapping.vector_type = "POINT"
        coordinates.location = (node.location.x - 400.0, node.location.y)
        mapping.location = (node.location.x - 200.0, node.location.y)
        tree.links.new(coordinates.outputs["Generated"], mapping.inputs["Vector"])
        tree.links.new(mapping.outputs["Vector"], node.inputs["Vector"])
    angle = math.radians(rotation_deg)
    rotation = mapping.inputs["Rotation"].default_value
    rotation[2] = -angle if mapping.vector_type == "TEXTURE" else angle
    return mapping


def world_direction(direction, rotation_deg):
    """The world direction of a direction of the unrotated map."""
    t = math.radians(-rotation_deg)
    x, y, z = direction
    return (x * math.cos(t) - y * math.sin(t), x * math.sin(t) + y * math.cos(t), z)


# ---- how strongly the panorama lights the scene --------------------------------
#
# A Sun lamp standing in for a source must carry what the world gave that
# source: the map's radiance times every factor between the Environment
# Texture and the World Output (the Background's Strength, the weights of
# Add and Mix Shaders). Cycles and EEVEE emit a Background of colour C and
# strength s as radiance s * C, so the factors multiply the map linearly.
# The factors are those seen by the rays that light the scene (not the
# camera's): what the lamps replace.

# Math node operations with a closed form on two constant inputs.
_MATH = {
    "ADD": lambda a, b: a + b,
    "SUBTRACT": lambda a, b: a - b,
    "MULTIPLY": lambda a, b: a * b,
    "DIVIDE": lambda a, b: a / b if b != 0.0 else 0.0,  # Cycles' safe division
}


def _live_links(socket):
    """The links into or out of `socket` that carry a value (muted and
    invalid links behave as absent in Blender's shader compiler)."""
    return [link for link in socket.links if link.is_valid and not link.is_muted]


def _constant(socket, what):
    """The value of a float input socket, following links through Value,
    Reroute and simple Math nodes; raise WorldHdriError on anything else."""
    links = _live_links(socket)
    if not links:
        return float(socket.default_value)
    node = links[0].from_node
    if node.mute:
        raise UnevaluableWorld("%s comes from the muted node '%s'; unmute or remove it"
                             % (what, node.name))
    if node.type == "VALUE":
        return float(node.outputs[0].default_value)
    if node.type == "LIGHT_PATH" and links[0].from_socket.identifier == "Is Camera Ray":
        # The lamps stand in for the map where it lights the scene, on every
        # ray but the camera's (Sun lamps are not seen by the camera): the
        # common "camera sees another background" set-up evaluates to 0.
        return 0.0
    if node.type == "REROUTE":
        return _constant(node.inputs[0], what)
    if node.type == "MATH" and node.operation in _MATH:
        value = _MATH[node.operation](_constant(node.inputs[0], what),
                                      _constant(node.inputs[1], what))
        return min(max(value, 0.0), 1.0) if node.use_clamp else value
    raise UnevaluableWorld("%s is driven by output '%s' of node '%s' (%s), which the add-on "
                           "cannot evaluate: the lamps' strength would be wrong; use a "
                           "constant or a Value node" % (what, links[0].from_socket.name,
                                                         node.name, node.type))


def _shader_weight(node, socket_index, world):
    """The weight with which a shader arriving at input `socket_index` of
    `node` reaches the world's active output."""
    if node.type == "OUTPUT_WORLD":
        return 1.0 if node.is_active_output and socket_index == 0 else 0.0
    if node.type == "REROUTE":
        return _output_weight(node.outputs[0], world)
    if node.type == "ADD_SHADER":
        return _output_weight(node.outputs[0], world)
    if node.type == "MIX_SHADER" and socket_index in (1, 2):
        fac = _constant(node.inputs[0], "the Fac of Mix Shader '%s'" % node.name)
        fac = min(max(fac, 0.0), 1.0)  # Cycles clamps the mix factor
        share = 1.0 - fac if socket_index == 1 else fac
        return share * _output_weight(node.outputs[0], world)
    raise UnevaluableWorld("the world '%s' passes the panorama's Background through node "
                         "'%s' (%s), which the add-on cannot evaluate" % (world.name, node.name,
                                                                           node.type))


def _output_weight(socket, world):
    total = 0.0
    for link in _live_links(socket):
        index = list(link.to_node.inputs).index(link.to_socket)
        total += _shader_weight(link.to_node, index, world)
    return total


def _colour_scale(socket, world):
    """The factor from the colour leaving `socket` to the radiance the
    world emits: a Background's strength times its weight at the output,
    summed over every Background the colour reaches."""
    total = 0.0
    for link in _live_links(socket):
        node = link.to_node
        if node.type == "REROUTE":
            total += _colour_scale(node.outputs[0], world)
        elif node.type == "BACKGROUND" and link.to_socket.name == "Color":
            if node.mute:
                continue
            strength = _constant(node.inputs["Strength"],
                                 "the Strength of Background '%s'" % node.name)
            total += strength * _output_weight(node.outputs[0], world)
        else:
            raise UnevaluableWorld("the panorama's colour passes through node '%s' (%s) before "
                                 "the Background, which the add-on cannot evaluate"
                                 % (node.name, node.type))
    return total


def map_scale(world, node):
    """How many units of world radiance one unit of the panorama's pixels
    gives: 1 for a plain Background of Strength 1, 2 at Strength 2. Raise
    UnevaluableWorld when a node on the way cannot be evaluated, and
    WorldHdriError when the panorama does not light the world."""
    scale = _colour_scale(node.outputs["Color"], world)
    if not scale > 0.0:
        raise WorldHdriError("the panorama of world '%s' does not reach its active World "
                             "Output with a positive strength" % world.name)
    return scale
