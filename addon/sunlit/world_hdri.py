"""Where a world's panorama is and how it is turned: the Environment
Texture node feeding the world output, the vector nodes before it (Mapping
nodes of every type, Vector Rotate, Texture Coordinate) and its
interpolation (Blender's convention: with a Mapping Z rotation theta the
map's pixel at direction d is seen in the world at R_z(-theta) d; see
tests/blender/test_equirect_convention.py)."""

import math
from typing import NamedTuple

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


def _mapping_node(node):
    """The Mapping node feeding `node`'s Vector (through Reroutes), or None."""
    links = _live_links(node.inputs["Vector"])
    while links and links[0].from_node.type == "REROUTE":
        links = _live_links(links[0].from_node.inputs[0])
    if links and links[0].from_node.type == "MAPPING" and not links[0].from_node.mute:
        return links[0].from_node
    return None


def rotation_z_deg(node):
    """The HDRI azimuth (degrees) of the Mapping node feeding `node`: its Z
    rotation, negated for a Mapping of type Texture (which applies the
    inverse transform); 0 if none. With X or Y rotations too, this is the
    turn of the panorama about its own vertical (Point, Vector, Normal:
    Blender's Euler XYZ applies Z to the map's directions before the
    tilt) or about the world's (Texture): world_mapping(node).tilted says
    whether the notion of a level azimuth applies at all."""
    source = _mapping_node(node)
    if source is None:
        return 0.0
    angle = math.degrees(source.inputs["Rotation"].default_value[2])
    return -angle if source.vector_type == "TEXTURE" else angle


# ---- the full vector chain before the Environment Texture -------------------------
#
# Cycles evaluates the world's Environment Texture at the vector its Vector
# input receives, normalised (kernel/svm/image.h); with nothing linked that
# is the ray's direction d, and Texture Coordinate's Generated and Object
# (with no object) outputs are d as well for the world (the background's
# position is its direction; scene/shader_nodes.cpp, TextureCoordinateNode).
# Every node the add-on follows is affine in its vector, v -> A v + b, so
# the chain is one affine map and the texture reads normalize(A d + b).

def _matmul(a, b):
    return tuple(tuple(sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3))
                 for i in range(3))


def _apply(a, v):
    return tuple(sum(a[i][k] * v[k] for k in range(3)) for i in range(3))


def _transpose(a):
    return tuple(tuple(a[j][i] for j in range(3)) for i in range(3))


_IDENTITY = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
IDENTITY = _IDENTITY


def euler_xyz(rotation):
    """Blender's Euler XYZ rotation matrix R = Rz Ry Rx (radians), as
    Cycles' euler_to_transform builds it."""
    x, y, z = (float(a) for a in rotation)
    cx, sx, cy, sy, cz, sz = (math.cos(x), math.sin(x), math.cos(y), math.sin(y),
                              math.cos(z), math.sin(z))
    return ((cy * cz, sy * sx * cz - cx * sz, sy * cx * cz + sx * sz),
            (cy * sz, sy * sx * sz + cx * cz, sy * cx * sz - sx * cz),
            (-sy, cy * sx, cy * cx))


def _axis_angle(axis, angle):
    """Rotation by `angle` (radians, right-handed) about `axis` (Rodrigues'
    formula), the identity for a zero axis as Cycles' Vector Rotate."""
    n = math.sqrt(sum(a * a for a in axis))
    if n == 0.0:
        return _IDENTITY
    x, y, z = (a / n for a in axis)
    c, s = math.cos(angle), math.sin(angle)
    t = 1.0 - c
    return ((t * x * x + c, t * x * y - s * z, t * x * z + s * y),
            (t * x * y + s * z, t * y * y + c, t * y * z - s * x),
            (t * x * z - s * y, t * y * z + s * x, t * z * z + c))


def _safe_inverse(values):
    """1 / s per component, 0 where s is 0 (Cycles' safe_divide)."""
    return tuple(1.0 / v if v != 0.0 else 0.0 for v in values)


def _diagonal(values):
    return tuple(tuple(values[i] if i == j else 0.0 for j in range(3)) for i in range(3))


def _vector_input(node, name, warnings):
    """A vector input's constant value; a linked one is warned about (by
    node name) and its unlinked value used."""
    socket = node.inputs[name]
    if _live_links(socket):
        warnings.append("the %s of node '%s' is linked; Sunlit uses its unlinked value"
                        % (name, node.name))
    return tuple(float(v) for v in socket.default_value)


def _float_input(node, name, warnings):
    socket = node.inputs[name]
    if _live_links(socket):
        warnings.append("the %s of node '%s' is linked; Sunlit uses its unlinked value"
                        % (name, node.name))
    return float(socket.default_value)


def _mapping_affine(node, warnings):
    """(A, b, normalises) of a Mapping node (Cycles' svm_mapping)."""
    kind = node.vector_type
    rotation = euler_xyz(_vector_input(node, "Rotation", warnings))
    scale = _vector_input(node, "Scale", warnings)
    location = ((0.0, 0.0, 0.0) if kind in ("VECTOR", "NORMAL")
                else _vector_input(node, "Location", warnings))
    if kind == "POINT":
        return _matmul(rotation, _diagonal(scale)), location, False
    if kind == "TEXTURE":
        a = _matmul(_diagonal(_safe_inverse(scale)), _transpose(rotation))
        return a, tuple(-v for v in _apply(a, location)), False
    if kind == "VECTOR":
        return _matmul(rotation, _diagonal(scale)), (0.0, 0.0, 0.0), False
    return _matmul(rotation, _diagonal(_safe_inverse(scale))), (0.0, 0.0, 0.0), True


def _vector_rotate_affine(node, warnings):
    """(A, b) of a Vector Rotate node: R (v - c) + c, R^T with Invert."""
    kind = node.rotation_type
    if kind == "EULER_XYZ":
        rotation = euler_xyz(_vector_input(node, "Rotation", warnings))
    else:
        axis = {"X_AXIS": (1.0, 0.0, 0.0), "Y_AXIS": (0.0, 1.0, 0.0),
                "Z_AXIS": (0.0, 0.0, 1.0)}.get(kind)
        if axis is None:
            axis = _vector_input(node, "Axis", warnings)
        rotation = _axis_angle(axis, _float_input(node, "Angle", warnings))
    if node.invert:
        rotation = _transpose(rotation)
    centre = _vector_input(node, "Center", warnings)
    moved = _apply(rotation, centre)
    return rotation, tuple(c - m for c, m in zip(centre, moved))


class WorldMapping(NamedTuple):
    """How the world shows its panorama: the texture reads the map at
    normalize(linear @ d + offset) for world direction d. rotation: when
    that is a rotation of the map (linear a positive multiple of one,
    offset without effect), world = rotation @ image direction (3 x 3
    tuples), else None: the map must be resampled (native.equirect_remap).
    tilted: the rotation moves the vertical (X/Y rotations), so the HDRI
    azimuth tools and the correction's level-horizon frame do not apply as
    such. Hashable (a cache key)."""
    linear: tuple
    offset: tuple
    rotation: tuple
    interpolation: str
    azimuth_deg: float
    tilted: bool
    warnings: tuple


def _rigid_rotation(linear, offset):
    """The rotation Q with linear = c Q (c > 0) when offset is 0, else None."""
    if max(abs(v) for v in offset) > 1e-9:
        return None
    gram = _matmul(_transpose(linear), linear)
    c2 = (gram[0][0] + gram[1][1] + gram[2][2]) / 3.0
    if not c2 > 1e-18:
        return None
    if max(abs(gram[i][j] - (c2 if i == j else 0.0)) for i in range(3) for j in range(3)) \
            > 1e-6 * c2:
        return None
    a = linear
    det = (a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1])
           - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
           + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]))
    if not det > 0.0:
        return None  # a mirror: no rotation shows it
    c = math.sqrt(c2)
    return tuple(tuple(v / c for v in row) for row in a)


def world_mapping(node):
    """The WorldMapping of Environment Texture `node`: its interpolation and
    the affine chain of the nodes feeding its Vector (Mapping of any type,
    Vector Rotate, Reroute, Texture Coordinate Generated or Object). A node
    Sunlit does not follow ends the chain there with a warning naming it
    (the world then shows what the nodes after it do to the ray
    direction)."""
    warnings = []
    linear, offset = _IDENTITY, (0.0, 0.0, 0.0)
    normalised_before = False
    socket = node.inputs["Vector"]
    on_chain = False  # past the texture: an unlinked Vector there is a constant
    while True:
        links = _live_links(socket)
        if not links:
            if on_chain:
                # An unlinked vector input of a node on the chain: a constant.
                constant = tuple(float(v) for v in socket.default_value)
                offset = tuple(o + v for o, v in zip(offset, _apply(linear, constant)))
                linear = ((0.0,) * 3,) * 3
                warnings.append("the Vector of node '%s' is not linked: the world shows one "
                                "colour of the panorama" % socket.node.name)
            break
        source = links[0].from_node
        if source.mute:
            warnings.append("node '%s' before the Environment Texture is muted; Sunlit "
                            "stops following the vector there" % source.name)
            break
        if source.type == "REROUTE":
            socket = source.inputs[0]
            continue
        if source.type == "MAPPING":
            a, b, normalises = _mapping_affine(source, warnings)
            if normalised_before and max(abs(v) for v in offset) > 0.0:
                warnings.append("Mapping '%s' (Normal) normalises a vector that is then "
                                "offset; Sunlit ignores that normalisation" % source.name)
            normalised_before = normalises
        elif source.type == "VECTOR_ROTATE":
            a, b = _vector_rotate_affine(source, warnings)
        elif source.type == "TEX_COORD":
            output = links[0].from_socket.identifier
            if output == "Generated" or (output == "Object" and source.object is None):
                break
            if output == "Object":
                # Cycles transforms the direction as a point by the object's
                # inverse matrix.
                inverse = source.object.matrix_world.inverted()
                a = tuple(tuple(float(inverse[i][j]) for j in range(3)) for i in range(3))
                b = tuple(float(inverse[i][3]) for i in range(3))
                offset = tuple(o + v for o, v in zip(offset, _apply(linear, b)))
                linear = _matmul(linear, a)
                break
            warnings.append("the Environment Texture's vector comes from output '%s' of "
                            "Texture Coordinate '%s', which is not a direction in the world; "
                            "Sunlit uses the ray direction" % (output, source.name))
            break
        else:
            warnings.append("the Environment Texture's vector passes through node '%s' (%s), "
                            "which Sunlit does not follow; it uses the vector as if that node "
                            "passed the ray direction" % (source.name, source.type))
            break
        # texture vector = linear (a v + b) + offset
        offset = tuple(o + v for o, v in zip(offset, _apply(linear, b)))
        linear = _matmul(linear, a)
        socket = source.inputs["Vector"]
        on_chain = True
    q = _rigid_rotation(linear, offset)
    # The texture reads the map at q d: world = q^T image.
    rotation = _transpose(q) if q is not None else None
    tilted = rotation is None or abs(rotation[2][2] - 1.0) > 1e-9
    interpolation = getattr(node, "interpolation", "Linear").upper()
    return WorldMapping(linear, offset, rotation, interpolation, rotation_z_deg(node), tilted,
                        tuple(warnings))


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
        mapping = _mapping_node(node)
        if mapping is None:
            source = links[0].from_node
            raise WorldHdriError("the Environment Texture of world '%s' gets its vector from "
                                 "'%s' (%s), not a Mapping node: turn it by hand"
                                 % (world.name, source.name, source.type))
    else:
        tree = world.node_tree
        coordinates = tree.nodes.new("ShaderNodeTexCoord")
        mapping = tree.nodes.new("ShaderNodeMapping")
        mapping.vector_type = "POINT"
        coordinates.location = (node.location.x - 400.0, node.location.y)
        mapping.location = (node.location.x - 200.0, node.location.y)
        tree.links.new(coordinates.outputs["Generated"], mapping.inputs["Vector"])
        tree.links.new(mapping.outputs["Vector"], node.inputs["Vector"])
    # Only Z changes: X and Y rotations, location and scale are kept.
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


def constant(socket, what):
    """The constant value of a float input socket (followed through Value,
    Reroute and simple Math nodes), or raise UnevaluableWorld naming
    `what`."""
    return _constant(socket, what)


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
