"""Blender shader node graphs -> the library's shading programs (docs/addon.md,
"Node graphs").

A material's inputs (a Principled BSDF's Base Color, Roughness, Normal, ...)
are often fed by node graphs: image textures, Separate Color, Math, Mix,
Normal Map and so on. GraphCompiler turns the graph feeding one input socket
into ops of a native.Shader program (sunlit.h, "textures and shading
programs"), as Cycles' SVM compiler turns nodes into its own program
(intern/cycles/scene/shader_graph.cpp, svm.cpp): `socket_value(socket)`
returns the register that holds the socket's value, or the value itself when
it does not vary over the surface, emitting the ops of the nodes feeding it
once per (node, output socket) and group instance.

Values are float4 registers: colours RGBA, vectors XYZ and 0, numbers in .x.
Between sockets of different types the values convert as Cycles converts
them (intern/cycles/scene/shader_nodes.cpp, ConvertNode): a colour becomes a
number by its Rec.709 luminance (0.2126, 0.7152, 0.0722), a vector by the
average of its components, a number becomes a colour or a vector in every
component, colours and vectors pass unchanged.

Constants fold: an op whose inputs are all constant and which reads nothing
of the hit is run once here by the library itself (native.Shader.evaluate),
so a graph of Value, RGB and Math nodes costs nothing per hit and gives
exactly what the same ops give per hit.

What is not evaluated (a node type, an output, a mode) is noted once per
node through the `note(node_label, text)` callback, and the input it feeds
falls back to its own default value, as the material export did before.
"""

import itertools
import os
import tempfile

import numpy as np

from .. import native

FLOAT, COLOR, VECTOR = "float", "color", "vector"

# Rec.709 luminance (Cycles' linear_rgb_to_gray with its default scene-linear
# space, intern/cycles/kernel/svm/convert.h: colour -> float).
LUMINANCE = (0.2126, 0.7152, 0.0722)
# Cycles' colour for an image it cannot read (TEX_IMAGE_MISSING_R/G/B/A,
# intern/cycles/kernel/types.h): magenta.
MISSING_IMAGE_RGBA = (1.0, 0.0, 1.0, 1.0)
# The attribute name the mesh export gives a mesh's default colour
# attribute (what a Color Attribute node with no name reads in Cycles:
# the render colour attribute). "" names the default UV map (sunlit.h).
DEFAULT_COLOR_ATTRIBUTE = "<default colour attribute>"
# Cycles bakes curves into tables of RAMP_TABLE_SIZE samples
# (intern/cycles/scene/shader_nodes.h); the same resolution here.
CURVE_TABLE_SIZE = 256

# The opcodes that read the hit (never folded).
_READS_THE_HIT = {"input", "attribute", "normal-map", "fresnel", "layer-weight"}


class CompileError(RuntimeError):
    """The program outgrew the library's limits (sunlit.h)."""


class Value:
    """A socket's value: `constant` (4 floats) when it is the same at every
    hit, else `register` (the program's register holding it); `kind` is
    FLOAT, COLOR or VECTOR (a FLOAT register is read in .x only)."""

    __slots__ = ("kind", "register", "constant")

    def __init__(self, kind, register=None, constant=None):
        self.kind = kind
        self.register = register
        self.constant = None if constant is None else tuple(float(c) for c in constant)

    @property
    def is_constant(self):
        return self.register is None

    @property
    def scalar(self):
        """The number of a constant FLOAT."""
        return self.constant[0]

    @property
    def rgb(self):
        return self.constant[:3]

    def __repr__(self):
        if self.is_constant:
            return "Value(%s, %s)" % (self.kind, self.constant)
        return "Value(%s, r%d)" % (self.kind, self.register)


def constant(kind, values):
    """A constant Value of kind from a number or a sequence."""
    if isinstance(values, (int, float)):
        values = (float(values),)
    values = tuple(float(v) for v in values)
    if kind == FLOAT:
        return Value(FLOAT, constant=(values[0], 0.0, 0.0, 0.0))
    if kind == VECTOR:
        padded = (values + (0.0, 0.0, 0.0))[:3]
        return Value(VECTOR, constant=padded + (0.0,))
    padded = (values + (0.0, 0.0, 0.0))[:3] + ((values[3],) if len(values) > 3 else (1.0,))
    return Value(COLOR, constant=padded)


def socket_kind(socket):
    """FLOAT, COLOR, VECTOR, or None for a shader (or other) socket."""
    kind = getattr(socket, "type", "VALUE")
    if kind == "RGBA":
        return COLOR
    if kind == "VECTOR":
        return VECTOR
    if kind in ("VALUE", "INT", "BOOLEAN"):
        return FLOAT
    return None


def _constant_of_socket(socket):
    """An unlinked socket's own value (its default_value)."""
    kind = socket_kind(socket) or FLOAT
    value = getattr(socket, "default_value", None)
    if value is None:
        return constant(kind, (0.0, 0.0, 0.0, 0.0))
    if isinstance(value, (int, float, bool)):
        value = (float(value),)
    values = tuple(float(v) for v in value)
    if kind == FLOAT and len(values) > 1:
        return constant(FLOAT, values[0])
    if kind == COLOR and len(values) == 1:
        return constant(COLOR, values * 3)
    return constant(kind, values)


def link_source(socket):
    """(node, output socket) feeding an input socket, through Reroute nodes,
    or None when it is unlinked (or fed by a muted or invalid link, or a
    Reroute that leads nowhere)."""
    seen = 0
    while socket is not None and getattr(socket, "is_linked", False) and seen < 256:
        links = [link for link in socket.links
                 if getattr(link, "is_valid", True) and not getattr(link, "is_muted", False)]
        if not links:
            return None
        node, output = links[0].from_node, links[0].from_socket
        if node.bl_idname != "NodeReroute":
            return node, output
        socket = node.inputs[0] if len(node.inputs) else None
        seen += 1
    return None


def find_socket(sockets, key):
    """The socket of `sockets` with identifier `key`, else the first of
    that name, else (an int key) the one at that position; None if none.
    Blender 4.x keeps several sockets of one name (the Mix node's A and B of
    each type), told apart by identifier."""
    if isinstance(key, int):
        return sockets[key] if key < len(sockets) else None
    named = None
    for socket in sockets:
        if getattr(socket, "identifier", None) == key:
            return socket
        if named is None and socket.name == key:
            named = socket
    return named


def _pointer(thing):
    try:
        return thing.as_pointer()
    except AttributeError:
        return id(thing)


def _enum(table, name, what):
    return native._enum_value(table, name.lower().replace("_", "-"), what)


class GraphCompiler:
    """Compiles the node graphs of one material into one program.

    note(node_label, text) records what is not evaluated (one warning per
    node, the caller's). textures(image, node) -> (key, native.Texture) or
    raises TextureError; the default, image_texture(), reads Blender's
    images. blender_version picks the node semantics of that version (the
    running Blender's by default)."""

    def __init__(self, note, blender_version=None, textures=None):
        self.note = note
        self.version = tuple(blender_version) if blender_version else None
        self._texture_source = textures or image_texture
        self.ops = []
        self.register_count = 0
        self.textures, self.texture_keys, self._texture_index = [], [], {}
        self.attribute_names, self._attribute_index = [], {}
        # (name, "generic" or "tangent") the meshes must provide.
        self.attributes_needed = set()
        self.data = []
        self._memo = {}
        self._constant_registers = {}
        self._in_progress = set()
        # Set when a program would outgrow the library's limits: every
        # input then takes its own value.
        self.disabled = False
        # 0 at the hit; 1 or 2 while a Bump's height is compiled at one of
        # the two surface offsets (its copies' INPUT and ATTRIBUTE ops read
        # there: SUNLIT_OP_BUMP).
        self.shift = 0
        # The program's bump filter width (sunlit_shader_program): the
        # first Bump's, None before one.
        self.bump_filter_width = None

    # ---- the program ----

    @property
    def empty(self):
        return not self.ops

    def program_key(self):
        """What identifies the program (equal graphs, equal keys)."""
        return (tuple(op.key() for op in self.ops), tuple(self.texture_keys),
                tuple(self.attribute_names), tuple(self.data), self.register_count,
                self.bump_filter_width)

    def shader(self):
        """The native.Shader of the ops emitted so far (None if none)."""
        if not self.ops:
            return None
        return native.Shader(self.ops, textures=self.textures,
                             attribute_names=self.attribute_names, data=self.data,
                             register_count=self.register_count,
                             bump_filter_width=self.bump_filter_width or 1.0)

    def _new_register(self):
        if self.register_count >= native.SHADER_MAX_REGISTERS:
            raise CompileError("the node graph needs more than the library's %d registers"
                               % native.SHADER_MAX_REGISTERS)
        self.register_count += 1
        return self.register_count - 1

    def _append(self, op):
        if len(self.ops) >= native.SHADER_MAX_OPS:
            raise CompileError("the node graph needs more than the library's %d ops"
                               % native.SHADER_MAX_OPS)
        self.ops.append(op)

    def register_of(self, value):
        """The register holding `value` (a constant gets one, shared by
        equal constants), or -1 for None."""
        if value is None:
            return -1
        if not value.is_constant:
            return value.register
        register = self._constant_registers.get(value.constant)
        if register is None:
            register = self._new_register()
            self._append(native.ShaderOp("constant", register, constant=value.constant))
            self._constant_registers[value.constant] = register
        return register

    def emit(self, opcode, kind, inputs=(), mode=0, resource=0, constants=(0.0,) * 4,
             texture=None, data=None):
        """The Value of one op: folded to a constant when its inputs are
        constants and it reads nothing of the hit. `texture` (a
        native.Texture) and `data` (floats) are the op's resources: they are
        added to the program and `resource` set to their index unless the
        op folds."""
        inputs = list(inputs)
        if opcode in ("input", "attribute") and self.shift:
            constants = (float(self.shift),) + tuple(constants)[1:]
        if opcode not in _READS_THE_HIT and all(v is None or v.is_constant for v in inputs):
            return Value(kind, constant=self._fold(opcode, kind, inputs, mode, resource,
                                                   constants, texture, data))
        if texture is not None:
            resource = self._add_texture(texture)
        if data is not None:
            resource = len(self.data)
            self.data.extend(float(x) for x in data)
        registers = [self.register_of(v) for v in inputs]
        out = self._new_register()
        self._append(native.ShaderOp(opcode, out, registers, mode=mode, resource=resource,
                                     constant=constants))
        return Value(kind, register=out)

    def _fold(self, opcode, kind, inputs, mode, resource, constants, texture, data):
        ops, registers = [], []
        for value in inputs:
            if value is None:
                registers.append(-1)
                continue
            ops.append(native.ShaderOp("constant", len(ops), constant=value.constant))
            registers.append(len(ops) - 1)
        out = len(ops)
        if texture is not None or data is not None:
            resource = 0
        ops.append(native.ShaderOp(opcode, out, registers, mode=mode, resource=resource,
                                   constant=constants))
        textures = [texture[1]] if texture is not None else []
        shader = native.Shader(ops, textures=textures, data=data)
        try:
            result = tuple(float(x) for x in shader.evaluate()[out])
        finally:
            shader.close()
        if kind == FLOAT:
            return (result[0], 0.0, 0.0, 0.0)
        if kind == VECTOR:
            return result[:3] + (0.0,)
        return result

    def _add_texture(self, texture):
        key, handle = texture
        index = self._texture_index.get(key)
        if index is None:
            index = len(self.textures)
            self.textures.append(handle)
            self.texture_keys.append(key)
            self._texture_index[key] = index
        return index

    def udim(self, vector, mode, tiles):
        """An IMAGE op over UDIM tiles [(number, (key, texture))]: its table
        (count, then tile number and texture index pairs) in the data (never
        folded: the tile depends on the UV)."""
        table = [float(len(tiles))]
        for number, texture in tiles:
            table.extend((float(number), float(self._add_texture(texture))))
        resource = len(self.data)
        self.data.extend(table)
        register = self.register_of(vector)
        out = self._new_register()
        self._append(native.ShaderOp("image", out, [register], mode=mode | 1 << 8,
                                     resource=resource))
        return Value(COLOR, register=out)

    def attribute_index(self, name, kind="generic"):
        """The index of mesh attribute `name` in the program's names (a
        tangent is named by its UV map), noted as needed by the meshes."""
        self.attributes_needed.add((name, kind))
        index = self._attribute_index.get(name)
        if index is None:
            index = len(self.attribute_names)
            self.attribute_names.append(name)
            self._attribute_index[name] = index
        return index

    # ---- values and conversions ----

    def convert(self, value, kind):
        """`value` as a socket of `kind` reads it (Cycles' implicit
        conversions, ConvertNode)."""
        if value is None or kind is None or value.kind == kind:
            return value
        if value.kind == FLOAT:
            if value.is_constant:
                return constant(kind, (value.scalar,) * 3 + ((1.0,) if kind == COLOR else ()))
            return self.emit("swizzle", kind, [value, value, value])
        if kind == FLOAT:
            weights = LUMINANCE if value.kind == COLOR else (1 / 3, 1 / 3, 1 / 3)
            if value.is_constant:
                return constant(FLOAT, sum(w * c for w, c in zip(weights, value.rgb)))
            return self.emit("vector-math", FLOAT,
                             [value, constant(VECTOR, weights)],
                             mode=native.VECTOR_MATH_OPERATIONS["dot-product"])
        # Colour <-> vector: the same three numbers.
        if value.is_constant:
            return constant(kind, value.rgb)
        return Value(kind, register=value.register)

    def component(self, value, index):
        """Component `index` (0..3) of a value, as a FLOAT."""
        if value.is_constant:
            return constant(FLOAT, value.constant[index])
        return self.emit("swizzle", FLOAT, [value], mode=index)

    def pack(self, values, kind=VECTOR):
        """One value whose component k is the FLOAT values[k] (None: 0)."""
        values = list(values) + [None] * (4 - len(values))
        if all(v is None or v.is_constant for v in values):
            return Value(kind, constant=tuple(0.0 if v is None else v.scalar for v in values))
        return self.emit("swizzle", kind, values, mode=0)

    def math(self, operation, a, b=None, c=None, clamp=False):
        """A Math node's operation on FLOAT values (numbers are accepted)."""
        args = [self.convert(v if isinstance(v, Value) or v is None else constant(FLOAT, v),
                             FLOAT) for v in (a, b, c)]
        return self.emit("math", FLOAT, args, mode=native.MATH_OPERATIONS[operation],
                         constants=(1.0 if clamp else 0.0, 0.0, 0.0, 0.0))

    def scale_colour(self, colour, factor):
        """colour x factor (a FLOAT), per component."""
        factor = factor if isinstance(factor, Value) else constant(FLOAT, factor)
        if colour.is_constant and factor.is_constant:
            return constant(COLOR, tuple(c * factor.scalar for c in colour.rgb))
        return self.emit("vector-math", COLOR, [colour, None, None, factor],
                         mode=native.VECTOR_MATH_OPERATIONS["scale"])

    def mix_linear(self, a, b, factor, kind):
        """a + (b - a) factor (factor a FLOAT, or a VECTOR per component)."""
        if factor.kind == FLOAT:
            factor = self.convert(factor, VECTOR)
        return self.emit("mix-linear", kind, [factor, a, b])

    # ---- sockets ----

    def socket_value(self, socket, kind=None, context=()):
        """The value of an input socket as `kind` (default: its own type):
        the graph feeding it, or its own value. None for a shader socket."""
        own = socket_kind(socket)
        kind = kind or own
        if kind is None:
            return None
        source = link_source(socket)
        if source is None or self.disabled:
            return self.convert(_constant_of_socket(socket), kind)
        node, output = source
        value = self.output_value(node, output, context)
        if value is None:
            # Not evaluated (noted): the input's own value.
            return self.convert(_constant_of_socket(socket), kind)
        # Blender converts at the link to the input's type, then the
        # consumer reads that type.
        return self.convert(self.convert(value, own or kind), kind)

    def linked(self, socket):
        return socket is not None and link_source(socket) is not None

    def input(self, node, key, context, kind=None):
        """The value of node's input `key` (identifier, name or index)."""
        socket = find_socket(node.inputs, key)
        if socket is None:
            return None
        return self.socket_value(socket, kind, context)

    def label(self, node, context):
        """The node's name as warnings give it: 'Group > Node' inside groups."""
        return " > ".join([n.name for n in context] + [node.name])

    def output_value(self, node, output, context=()):
        """The Value of a node's output socket (memoised per node, output
        and group instance), or None when it is not evaluated (noted)."""
        key = (tuple(_pointer(n) for n in context), _pointer(node),
               getattr(output, "identifier", output.name), self.shift)
        if key in self._memo:
            return self._memo[key]
        if key in self._in_progress:
            self.note(self.label(node, context), "the node feeds itself: not evaluated")
            return None
        self._in_progress.add(key)
        try:
            value = self._evaluate(node, output, context)
        except native.SunlitError as error:
            self.note(self.label(node, context), "cannot be evaluated: %s" % error)
            value = None
        finally:
            self._in_progress.discard(key)
        self._memo[key] = value
        return value

    def once(self, node, context, name, make):
        """A value shared by several outputs of one node (e.g. an Image
        Texture's lookup, read by Color and Alpha)."""
        key = (tuple(_pointer(n) for n in context), _pointer(node), "#" + name, self.shift)
        if key not in self._memo:
            self._memo[key] = make()
        return self._memo[key]

    def _evaluate(self, node, output, context):
        if getattr(node, "mute", False):
            return self._muted(node, output, context)
        handler = _HANDLERS.get(node.bl_idname)
        if handler is None:
            self.note(self.label(node, context), "%s is not evaluated: the input it feeds "
                      "takes its own value" % node.bl_idname)
            return None
        return handler(self, node, output, context)

    def _muted(self, node, output, context):
        """A muted node passes its internal links through (what Blender and
        Cycles do: an output gets the first input of its type), else its
        output is zero."""
        for link in getattr(node, "internal_links", ()):
            if getattr(link.to_socket, "identifier", None) == output.identifier:
                return self.convert(self.socket_value(link.from_socket, None, context),
                                    socket_kind(output))
        kind = socket_kind(output)
        return constant(kind, (0.0, 0.0, 0.0, 0.0)) if kind else None

    # ---- helpers of the handlers ----

    def unsupported(self, node, context, what):
        self.note(self.label(node, context), what)
        return None

    def hit(self, what):
        """An INPUT op: the hit's value named `what` (SHADER_INPUTS)."""
        kind = FLOAT if what == "backfacing" else VECTOR
        return self.emit("input", kind, mode=native.SHADER_INPUTS[what])

    def vector_or(self, node, context, default, key="Vector"):
        """A texture's Vector input, or the coordinates Cycles gives it
        when unlinked (`default`: "uv" for images, "generated" for
        procedural textures), through the node's texture mapping."""
        socket = find_socket(node.inputs, key)
        if self.linked(socket):
            vector = self.socket_value(socket, VECTOR, context)
        else:
            vector = self.hit(default)
        return self.texture_mapping(node, context, vector)

    def texture_mapping(self, node, context, vector):
        """The texture node's own Mapping panel (node.texture_mapping,
        Cycles TextureMapping::compile): a MAPPING op when it is not the
        identity."""
        mapping = getattr(node, "texture_mapping", None)
        if mapping is None:
            return vector
        translation = tuple(mapping.translation)
        rotation = tuple(mapping.rotation)
        scale = tuple(mapping.scale)
        if (any(abs(c) > 1e-9 for c in translation + rotation)
                or any(abs(c - 1.0) > 1e-9 for c in scale)):
            kind = _MAPPING_TYPES.get(mapping.vector_type, 0)
            vector = self.emit("mapping", VECTOR,
                               [vector, constant(VECTOR, translation),
                                constant(VECTOR, rotation), constant(VECTOR, scale)],
                               mode=kind)
        if (getattr(mapping, "use_min", False) or getattr(mapping, "use_max", False)
                or (mapping.mapping_x, mapping.mapping_y, mapping.mapping_z) != ("X", "Y", "Z")):
            self.note(self.label(node, context), "the texture mapping's axis remapping and "
                      "min/max clamps are not evaluated")
        return vector

    def dimensions_3d(self, node, context, prop):
        dimensions = getattr(node, prop, "3D")
        if dimensions != "3D":
            self.note(self.label(node, context), "%s %s evaluated in 3D (the library's "
                      "procedural textures are 3D): its pattern differs" % (prop, dimensions))


_MAPPING_TYPES = {"POINT": 0, "TEXTURE": 1, "VECTOR": 2, "NORMAL": 3}


# ---- node handlers: (compiler, node, output socket, context) -> Value or None ----

def _value_node(c, node, output, context):
    return _constant_of_socket(node.outputs[0])


def _rgb_node(c, node, output, context):
    return _constant_of_socket(node.outputs[0])


def _group(c, node, output, context):
    tree = getattr(node, "node_tree", None)
    if tree is None:
        return c.unsupported(node, context, "the group has no node tree: the input it "
                             "feeds takes its own value")
    outputs = [n for n in tree.nodes if n.bl_idname == "NodeGroupOutput"]
    active = [n for n in outputs if getattr(n, "is_active_output", False)]
    group_output = (active or outputs or [None])[0]
    if group_output is None:
        return c.unsupported(node, context, "the group has no Group Output")
    socket = find_socket(group_output.inputs, output.identifier)
    if socket is None:
        index = list(node.outputs).index(output)
        socket = group_output.inputs[index] if index < len(group_output.inputs) else None
    if socket is None:
        return None
    return c.socket_value(socket, None, context + (node,))


def _group_input(c, node, output, context):
    if not context:
        return None
    group = context[-1]
    socket = find_socket(group.inputs, output.identifier)
    if socket is None:
        index = list(node.outputs).index(output)
        socket = group.inputs[index] if index < len(group.inputs) else None
    if socket is None:
        return None
    return c.socket_value(socket, None, context[:-1])


_INTERPOLATIONS = {"Linear": 0, "Closest": 1, "Cubic": 2, "Smart": 3}
_EXTENSIONS = {"REPEAT": 0, "EXTEND": 1, "CLIP": 2, "MIRROR": 3}


def _image(c, node, output, context):
    def lookup():
        image = getattr(node, "image", None)
        label = c.label(node, context)
        if image is None:
            c.note(label, "no image: rendered magenta, as Cycles renders a missing image")
            return constant(COLOR, MISSING_IMAGE_RGBA)
        try:
            texture = c._texture_source(image, node, lambda text: c.note(label, text))
        except TextureError as error:
            c.note(label, "%s: rendered magenta, as Cycles renders a missing image" % error)
            return constant(COLOR, MISSING_IMAGE_RGBA)
        projection = getattr(node, "projection", "FLAT")
        if projection != "FLAT":
            c.note(label, "projection %s is not evaluated: FLAT used" % projection)
        vector = c.vector_or(node, context, "uv")
        mode = (_INTERPOLATIONS.get(getattr(node, "interpolation", "Linear"), 0)
                | _EXTENSIONS.get(getattr(node, "extension", "REPEAT"), 0) << 4)
        if isinstance(texture, list):
            return c.udim(vector, mode, texture)
        return c.emit("image", COLOR, [vector], mode=mode, texture=texture)

    rgba = c.once(node, context, "image", lookup)
    if output.identifier == "Alpha":
        return c.component(rgba, 3)
    return rgba


def _uv_map(c, node, output, context):
    if getattr(node, "from_instancer", False):
        c.note(c.label(node, context), "From Instancer is not evaluated: the object's own "
               "UV map used")
    name = getattr(node, "uv_map", "")
    if not name:
        return c.hit("uv")
    return c.emit("attribute", VECTOR, resource=c.attribute_index(name), mode=0)


def _texture_coordinate(c, node, output, context):
    label = c.label(node, context)
    which = output.identifier
    if which == "Generated":
        return c.hit("generated")
    if which == "UV":
        return c.hit("uv")
    if which == "Normal":
        # Cycles' texco Normal: the shading normal in the object's frame.
        return c.hit("object-normal")
    if which == "Object":
        target = getattr(node, "object", None)
        if target is None:
            return c.hit("object")
        # Another object's frame: the world position through the inverse of
        # its transform, which is the Mapping node's TEXTURE type with that
        # object's location, rotation and scale (Cycles svm_mapping:
        # inverse_rotate(v - location) / scale).
        location, rotation, scale = target.matrix_world.decompose()
        return c.emit("mapping", VECTOR,
                      [c.hit("position"), constant(VECTOR, tuple(location)),
                       constant(VECTOR, tuple(rotation.to_euler("XYZ"))),
                       constant(VECTOR, tuple(scale))], mode=1)
    if which == "Reflection":
        # Cycles' texco Reflection: the view direction mirrored about the
        # normal, world frame: 2 (N.I) N - I = reflect(-I, N).
        incoming = c.hit("incoming")
        reverse = c.emit("vector-math", VECTOR, [incoming, None, None, constant(FLOAT, -1.0)],
                         mode=native.VECTOR_MATH_OPERATIONS["scale"])
        return c.emit("vector-math", VECTOR, [reverse, c.hit("normal")],
                      mode=native.VECTOR_MATH_OPERATIONS["reflect"])
    return c.unsupported(node, context, "output %s is not evaluated: the input it feeds "
                         "takes its own value" % which)


def default_tangent(c):
    """Cycles' Geometry > Tangent, what an unlinked Tangent input of an
    anisotropic BSDF reads (ShaderGraph's LINK_TANGENT default;
    primitive_tangent): radial about the object's Z axis through the
    generated coordinates."""
    return c.emit("tangent", VECTOR, [c.hit("generated")], mode=2)


_TANGENT_AXES = {"X": 0, "Y": 1, "Z": 2}


def _tangent(c, node, output, context):
    """Cycles' Tangent node (svm_node_tangent): radial about an object
    axis through the generated coordinates, or a UV map's tangent."""
    if getattr(node, "direction_type", "RADIAL") == "UV_MAP":
        name = getattr(node, "uv_map", "")
        tangent = c.emit("attribute", VECTOR, resource=c.attribute_index(name, "tangent"),
                         mode=1)
        return c.emit("tangent", VECTOR, [tangent], mode=3)
    return c.emit("tangent", VECTOR, [c.hit("generated")],
                  mode=_TANGENT_AXES.get(getattr(node, "axis", "Z"), 2))


def _geometry(c, node, output, context):
    which = output.identifier
    inputs = {"Position": "position", "Normal": "normal", "True Normal": "geometric-normal",
              "Incoming": "incoming", "Backfacing": "backfacing"}
    if which in inputs:
        return c.hit(inputs[which])
    if which == "Tangent":
        return default_tangent(c)
    return c.unsupported(node, context, "output %s is not evaluated: the input it feeds "
                         "takes its own value" % which)


def _attribute_outputs(c, value, output):
    """The outputs of an attribute read (Cycles svm_node_attr, and the
    GLSL node_attribute): Color and Vector its xyz, Fac their average,
    Alpha its w."""
    which = output.identifier
    if which == "Color":
        return value
    if which == "Vector":
        return c.convert(value, VECTOR)
    if which == "Fac":
        return c.convert(c.convert(value, VECTOR), FLOAT)
    if which == "Alpha":
        return c.component(value, 3)
    return None


def _attribute(c, node, output, context):
    kind = getattr(node, "attribute_type", "GEOMETRY")
    if kind != "GEOMETRY":
        return c.unsupported(node, context, "%s attributes are not evaluated: the input it "
                             "feeds takes its own value" % kind)
    name = node.attribute_name
    value = c.once(node, context, "attribute", lambda: c.emit(
        "attribute", COLOR, resource=c.attribute_index(name), mode=0))
    return _attribute_outputs(c, value, output)


def _color_attribute(c, node, output, context):
    name = getattr(node, "layer_name", "") or DEFAULT_COLOR_ATTRIBUTE
    value = c.once(node, context, "attribute", lambda: c.emit(
        "attribute", COLOR, resource=c.attribute_index(name), mode=0))
    if output.identifier == "Alpha":
        return c.component(value, 3)
    return value


def _mapping(c, node, output, context):
    kind = _MAPPING_TYPES.get(getattr(node, "vector_type", "POINT"), 0)
    vector = c.input(node, "Vector", context, VECTOR)
    location = c.input(node, "Location", context, VECTOR) if kind in (0, 1) else None
    rotation = c.input(node, "Rotation", context, VECTOR)
    scale = c.input(node, "Scale", context, VECTOR)
    return c.emit("mapping", VECTOR, [vector, location, rotation, scale], mode=kind)


# COLOR_MODEL modes (sunlit.h): RGB -> HSV, HSV -> RGB, RGB -> HSL, HSL -> RGB.
_TO_MODEL = {"HSV": 0, "HSL": 2}
_FROM_MODEL = {"HSV": 1, "HSL": 3}


def _separate(c, node, output, context, model="RGB", kind=COLOR):
    source = c.input(node, 0, context, kind)
    if model != "RGB":
        source = c.once(node, context, "model", lambda: c.emit(
            "color-model", COLOR, [source], mode=_TO_MODEL[model]))
    index = list(node.outputs).index(output)
    return c.component(source, index)


def _combine(c, node, output, context, model="RGB", kind=COLOR):
    parts = [c.input(node, i, context, FLOAT) for i in range(3)]
    packed = c.pack(parts + ([constant(FLOAT, 1.0)] if kind == COLOR else []), kind)
    if model != "RGB":
        packed = c.emit("color-model", COLOR, [packed], mode=_FROM_MODEL[model])
    return packed


def _separate_color(c, node, output, context):
    return _separate(c, node, output, context, getattr(node, "mode", "RGB"))


def _combine_color(c, node, output, context):
    return _combine(c, node, output, context, getattr(node, "mode", "RGB"))


def _math(c, node, output, context):
    values = [c.input(node, i, context, FLOAT) for i in range(3)]
    return c.emit("math", FLOAT, values,
                  mode=_enum(native.MATH_OPERATIONS, node.operation, "Math operation"),
                  constants=(1.0 if getattr(node, "use_clamp", False) else 0.0, 0, 0, 0))


# The Vector Math operations whose result is a number (Cycles
# svm_node_vector_math: the others give a vector and Value 0).
_VECTOR_MATH_VALUES = {"DOT_PRODUCT", "DISTANCE", "LENGTH"}


def _vector_math(c, node, output, context):
    operation = node.operation
    gives_value = operation in _VECTOR_MATH_VALUES
    wants_value = output.identifier == "Value"
    if gives_value != wants_value:
        return constant(FLOAT if wants_value else VECTOR, (0.0, 0.0, 0.0))

    def run():
        values = [c.input(node, i, context, VECTOR) for i in range(3)]
        values.append(c.input(node, "Scale", context, FLOAT))
        return c.emit("vector-math", FLOAT if gives_value else VECTOR, values,
                      mode=_enum(native.VECTOR_MATH_OPERATIONS, operation,
                                 "Vector Math operation"))

    return c.once(node, context, "vector-math", run)


def _clamp01(c, value):
    return c.math("add", value, 0.0, clamp=True)


def _mix_colour(c, factor, a, b, blend, clamp_factor, clamp_result):
    return c.emit("mix-color", COLOR, [factor, a, b],
                  mode=_enum(native.BLEND_MODES, blend, "blend mode"),
                  constants=(1.0 if clamp_factor else 0.0, 1.0 if clamp_result else 0.0,
                             0.0, 0.0))


def _mix(c, node, output, context):
    """The Mix node (Blender 3.4+, ShaderNodeMix; Cycles MixFloatNode,
    MixVectorNode, MixVectorNonUniformNode, MixColorNode)."""
    data_type = getattr(node, "data_type", "RGBA")
    clamp_factor = getattr(node, "clamp_factor", True)
    if data_type == "RGBA":
        factor = c.input(node, "Factor_Float", context, FLOAT)
        return _mix_colour(c, factor, c.input(node, "A_Color", context, COLOR),
                           c.input(node, "B_Color", context, COLOR), node.blend_type,
                           clamp_factor, getattr(node, "clamp_result", False))
    if data_type == "FLOAT":
        factor = c.input(node, "Factor_Float", context, FLOAT)
        if clamp_factor:
            factor = _clamp01(c, factor)
        return c.convert(c.mix_linear(c.input(node, "A_Float", context, FLOAT),
                                      c.input(node, "B_Float", context, FLOAT),
                                      factor, FLOAT), FLOAT)
    if data_type == "VECTOR":
        a = c.input(node, "A_Vector", context, VECTOR)
        b = c.input(node, "B_Vector", context, VECTOR)
        if getattr(node, "factor_mode", "UNIFORM") == "NON_UNIFORM":
            factor = c.input(node, "Factor_Vector", context, VECTOR)
            if clamp_factor:
                factor = c.emit("vector-math", VECTOR, [factor, constant(VECTOR, (0, 0, 0))],
                                mode=native.VECTOR_MATH_OPERATIONS["maximum"])
                factor = c.emit("vector-math", VECTOR, [factor, constant(VECTOR, (1, 1, 1))],
                                mode=native.VECTOR_MATH_OPERATIONS["minimum"])
        else:
            factor = c.input(node, "Factor_Float", context, FLOAT)
            if clamp_factor:
                factor = _clamp01(c, factor)
        return c.mix_linear(a, b, factor, VECTOR)
    return c.unsupported(node, context, "Mix of %s is not evaluated" % data_type)


def _mix_rgb(c, node, output, context):
    """MixRGB (Blender 3.x, and old files later): the factor is clamped
    (Cycles MixNode, svm_node_mix: saturatef(fac)), Clamp clamps the
    result."""
    factor = c.input(node, 0, context, FLOAT)
    return _mix_colour(c, factor, c.input(node, 1, context, COLOR),
                       c.input(node, 2, context, COLOR), node.blend_type, True,
                       getattr(node, "use_clamp", False))


def _invert(c, node, output, context):
    return c.emit("invert", COLOR, [c.input(node, "Fac", context, FLOAT),
                                    c.input(node, "Color", context, COLOR)])


def _color_ramp(c, node, output, context):
    """ColorRamp as Cycles compiles it (intern/cycles/blender/shader.cpp,
    color_ramp_to_array, and kernel/svm/ramp.h): Blender's own
    ColorRamp.evaluate tabulated at CURVE_TABLE_SIZE positions over [0, 1],
    so every interpolation and colour mode (HSV, HSL hue paths) is Blender's,
    looked up linearly, or as steps for Constant."""

    def run():
        ramp = node.color_ramp
        positions = np.linspace(0.0, 1.0, CURVE_TABLE_SIZE)
        table = [x for p in positions for x in tuple(ramp.evaluate(float(p)))[:4]]
        return c.emit("color-ramp", COLOR, [c.input(node, "Fac", context, FLOAT)],
                      mode=1 if ramp.interpolation == "CONSTANT" else 0,
                      constants=(float(CURVE_TABLE_SIZE), 0.0, 0.0, 0.0), data=table)

    rgba = c.once(node, context, "ramp", run)
    if output.identifier == "Alpha":
        return c.component(rgba, 3)
    return rgba


def _curve_tables(mapping, channels, combined):
    """Tables of a CurveMapping as Cycles bakes them
    (intern/cycles/blender/util.h, curvemapping_color_to_array and
    curvemapping_minmax): CURVE_TABLE_SIZE samples over the x range of all
    the curves' points; with `combined` (RGB Curves) each channel's curve
    applied after the combined curve C (curves[3]), as
    BKE_curvemapping_evaluate_premulRGBF does."""
    mapping.initialize()
    used = list(range(channels)) + ([3] if combined else [])
    xs = [p.location[0] for i in used for p in mapping.curves[i].points]
    low, high = (min(xs), max(xs)) if xs else (0.0, 1.0)
    if high - low < 1e-9:
        low, high = 0.0, 1.0
    samples = np.linspace(low, high, CURVE_TABLE_SIZE)
    # Sample by sample, four channels each (the library's table layout).
    table = np.zeros((CURVE_TABLE_SIZE, 4))
    for channel in range(channels):
        curve = mapping.curves[channel]
        for i, x in enumerate(samples):
            if combined:
                x = mapping.evaluate(mapping.curves[3], float(x))
            table[i, channel] = mapping.evaluate(curve, float(x))
    return table, low, high


def _curves(c, node, output, context, channels, combined, kind, factor_key, value_key):
    tables, low, high = _curve_tables(node.mapping, channels, combined)
    return c.emit("curves", kind, [c.input(node, factor_key, context, FLOAT),
                                   c.input(node, value_key, context, kind)],
                  constants=(float(CURVE_TABLE_SIZE), low, high, 0.0),
                  data=tables.reshape(-1))


def _rgb_curves(c, node, output, context):
    return _curves(c, node, output, context, 3, True, COLOR, "Fac", "Color")


def _vector_curves(c, node, output, context):
    return _curves(c, node, output, context, 3, False, VECTOR, "Fac", "Vector")


def _float_curve(c, node, output, context):
    return c.convert(_curves(c, node, output, context, 1, False, FLOAT, "Factor", "Value"),
                     FLOAT)


def _hue_saturation(c, node, output, context):
    parameters = c.pack([c.input(node, key, context, FLOAT)
                         for key in ("Hue", "Saturation", "Value", "Fac")])
    return c.emit("hue-saturation", COLOR, [parameters, c.input(node, "Color", context, COLOR)])


def _bright_contrast(c, node, output, context):
    parameters = c.pack([c.input(node, "Bright", context, FLOAT),
                         c.input(node, "Contrast", context, FLOAT)])
    return c.emit("bright-contrast", COLOR, [c.input(node, "Color", context, COLOR),
                                             parameters])


def _gamma(c, node, output, context):
    return c.emit("gamma", COLOR, [c.input(node, "Color", context, COLOR),
                                   c.input(node, "Gamma", context, FLOAT)])


_MAP_RANGE_MODES = {"LINEAR": 0, "STEPPED": 1, "SMOOTHSTEP": 2, "SMOOTHERSTEP": 3}


def _map_range(c, node, output, context):
    mode = _MAP_RANGE_MODES.get(getattr(node, "interpolation_type", "LINEAR"), 0)
    clamp = 1.0 if getattr(node, "clamp", True) and mode in (0, 1) else 0.0
    if getattr(node, "data_type", "FLOAT") == "FLOAT":
        bounds = c.pack([c.input(node, key, context, FLOAT)
                         for key in ("From Min", "From Max", "To Min", "To Max")])
        return c.emit("map-range", FLOAT, [c.input(node, "Value", context, FLOAT), bounds,
                                           c.input(node, "Steps", context, FLOAT)],
                      mode=mode, constants=(clamp, 0.0, 0.0, 0.0))
    # FLOAT_VECTOR: the float map per component (Cycles
    # svm_node_vector_map_range does the same per component).
    vectors = [c.input(node, key, context, VECTOR) for key in (
        "Vector", "From_Min_FLOAT3", "From_Max_FLOAT3", "To_Min_FLOAT3", "To_Max_FLOAT3",
        "Steps_FLOAT3")]
    parts = []
    for axis in range(3):
        value, from_min, from_max, to_min, to_max, steps = [c.component(v, axis)
                                                            for v in vectors]
        bounds = c.pack([from_min, from_max, to_min, to_max])
        parts.append(c.emit("map-range", FLOAT, [value, bounds, steps], mode=mode,
                            constants=(clamp, 0.0, 0.0, 0.0)))
    return c.pack(parts, VECTOR)


def _clamp(c, node, output, context):
    bounds = c.pack([c.input(node, "Min", context, FLOAT), c.input(node, "Max", context, FLOAT)])
    return c.emit("clamp", FLOAT, [c.input(node, "Value", context, FLOAT), bounds],
                  mode=1 if getattr(node, "clamp_type", "MINMAX") == "RANGE" else 0)


def _normal_input(c, node, context, key="Normal"):
    """A Normal input: the graph feeding it, or None (the op then uses the
    shading normal, as an unlinked Normal does in Cycles)."""
    socket = find_socket(node.inputs, key)
    if not c.linked(socket):
        return None
    return c.socket_value(socket, VECTOR, context)


def _fresnel(c, node, output, context):
    return c.emit("fresnel", FLOAT, [c.input(node, "IOR", context, FLOAT),
                                     _normal_input(c, node, context)])


def _layer_weight(c, node, output, context):
    weights = c.once(node, context, "layer", lambda: c.emit(
        "layer-weight", VECTOR, [c.input(node, "Blend", context, FLOAT),
                                 _normal_input(c, node, context)]))
    return c.component(weights, 0 if output.identifier == "Fresnel" else 1)


_NORMAL_MAP_SPACES = {"TANGENT": 0, "OBJECT": 1, "WORLD": 2, "BLENDER_OBJECT": 3,
                      "BLENDER_WORLD": 4}


def _normal_map(c, node, output, context):
    space = _NORMAL_MAP_SPACES.get(getattr(node, "space", "TANGENT"), 0)
    resource = c.attribute_index(getattr(node, "uv_map", ""), "tangent") if space == 0 else 0
    return c.emit("normal-map", VECTOR, [c.input(node, "Color", context, COLOR),
                                         c.input(node, "Strength", context, FLOAT)],
                  mode=space, resource=resource)


def _bump(c, node, output, context):
    """Cycles' Bump (svm_node_set_bump): the Height graph compiled three
    times, at the hit and at the library's two surface offsets (the filter
    width times a pixel's footprint along the surface, where Cycles uses
    the ray differentials), and the surface gradient of those samples
    bends the Normal input."""
    normal = _normal_input(c, node, context)
    socket = find_socket(node.inputs, "Height")
    if not c.linked(socket) or c.shift:
        # No height: the normal passes (a nested Bump inside a height is
        # compiled at the hit only).
        return normal
    heights, outer = [], c.shift
    try:
        for shift in (0, 1, 2):
            c.shift = shift
            heights.append(c.socket_value(socket, FLOAT, context))
    finally:
        c.shift = outer
    if all(h.is_constant for h in heights):
        return normal
    if getattr(node, "use_object_space", False):
        c.note(c.label(node, context), "object-space Bump rendered in world space")
    # The offsets: Blender 4.1+'s Filter Width (default 0.1) of the
    # footprint, the whole footprint before (Cycles' differential).
    width_socket = find_socket(node.inputs, "Filter Width")
    width = 1.0
    if width_socket is not None:
        width = 0.1
        if c.linked(width_socket):
            c.note(c.label(node, context), "Filter Width varies: 0.1 used")
        else:
            width = min(1.0, max(1e-3, float(width_socket.default_value)))
    if c.bump_filter_width is None:
        c.bump_filter_width = width
    elif abs(c.bump_filter_width - width) > 1e-6:
        c.note(c.label(node, context), "Filter Width %.3g differs from the material's first "
               "Bump's: %.3g used" % (width, c.bump_filter_width))
    strength = c.input(node, "Strength", context, FLOAT)
    distance = c.input(node, "Distance", context, FLOAT)
    return c.emit("bump", VECTOR, [c.pack(heights), c.pack([strength, distance]), normal],
                  mode=1 if getattr(node, "invert", False) else 0)


def _checker(c, node, output, context):
    rgba = c.once(node, context, "checker", lambda: c.emit(
        "checker", COLOR, [c.vector_or(node, context, "generated"),
                           c.input(node, "Color1", context, COLOR),
                           c.input(node, "Color2", context, COLOR),
                           c.input(node, "Scale", context, FLOAT)]))
    return c.component(rgba, 3) if output.identifier == "Fac" else rgba


_GRADIENTS = {"LINEAR": 0, "QUADRATIC": 1, "EASING": 2, "DIAGONAL": 3, "SPHERICAL": 4,
              "QUADRATIC_SPHERE": 5, "RADIAL": 6}


def _gradient(c, node, output, context):
    factor = c.once(node, context, "gradient", lambda: c.emit(
        "gradient", FLOAT, [c.vector_or(node, context, "generated")],
        mode=_GRADIENTS.get(node.gradient_type, 0)))
    # Cycles svm_node_tex_gradient: Color = (f, f, f).
    return factor if output.identifier == "Fac" else c.convert(factor, COLOR)


def _noise_fractal(c, node, output, context, noise_type):
    """Blender 4.1+'s Noise of another fractal type than fBM: the former
    Musgrave's formulas (Cycles 4.1 noise_select), whose Roughness r is
    Musgrave's lacunarity^-Dimension, so Dimension = -log_lacunarity(r)."""
    label = c.label(node, context)

    def run():
        c.dimensions_3d(node, context, "noise_dimensions")
        distortion = c.input(node, "Distortion", context, FLOAT)
        if not distortion.is_constant or distortion.scalar != 0.0:
            c.note(label, "Distortion of a %s Noise is not evaluated (0 used)" % noise_type)
        lacunarity = c.input(node, "Lacunarity", context, FLOAT)
        dimension = c.math("multiply", c.math("logarithm",
                                              c.input(node, "Roughness", context, FLOAT),
                                              lacunarity), -1.0)
        first = c.pack([c.input(node, "Scale", context, FLOAT),
                        c.input(node, "Detail", context, FLOAT), dimension, lacunarity])
        second = c.pack([c.input(node, "Offset", context, FLOAT),
                         c.input(node, "Gain", context, FLOAT)])
        return c.emit("musgrave", FLOAT, [c.vector_or(node, context, "generated"), first,
                                          second], mode=_MUSGRAVE_TYPES[noise_type])

    fac = c.once(node, context, "noise-fractal", run)
    if output.identifier != "Fac":
        c.note(label, "the Color of a %s Noise is its Fac in grey" % noise_type)
        return c.convert(fac, COLOR)
    return fac


def _noise(c, node, output, context):
    noise_type = getattr(node, "noise_type", "FBM")
    if noise_type in _MUSGRAVE_TYPES and noise_type != "FBM":
        return _noise_fractal(c, node, output, context, noise_type)

    def run():
        c.dimensions_3d(node, context, "noise_dimensions")
        parameters = c.pack([c.input(node, key, context, FLOAT)
                             for key in ("Scale", "Detail", "Roughness", "Distortion")])
        # Lacunarity: an input from Blender 4.1, 2 before; Normalize: a
        # property from 4.1, always on before (sunlit.h, SUNLIT_OP_NOISE).
        socket = find_socket(node.inputs, "Lacunarity")
        lacunarity = (c.socket_value(socket, FLOAT, context) if socket is not None
                      else constant(FLOAT, 2.0))
        normalize = bool(getattr(node, "normalize", True))
        return c.emit("noise", COLOR, [c.vector_or(node, context, "generated"), parameters,
                                       lacunarity], mode=int(normalize))

    rgba = c.once(node, context, "noise", run)
    return c.component(rgba, 3) if output.identifier == "Fac" else rgba


_VORONOI_METRICS = {"EUCLIDEAN": 0, "MANHATTAN": 1, "CHEBYCHEV": 2, "MINKOWSKI": 3}


def _running_version():
    import bpy  # only inside Blender

    return tuple(bpy.app.version)


def _voronoi(c, node, output, context):
    which = output.identifier
    if which not in ("Distance", "Color", "Position"):
        return c.unsupported(node, context, "output %s is not evaluated" % which)
    label = c.label(node, context)

    def run(position):
        c.dimensions_3d(node, context, "voronoi_dimensions")
        feature = getattr(node, "feature", "F1")
        if feature != "F1":
            c.note(label, "feature %s evaluated as F1" % feature)
        detail = find_socket(node.inputs, "Detail")
        if detail is not None:
            value = c.socket_value(detail, FLOAT, context)
            if not value.is_constant or value.scalar > 0.0:
                c.note(label, "Detail (fractal Voronoi, Blender 4.0+) is not evaluated: "
                       "detail 0 used")
        parameters = c.pack([c.input(node, key, context, FLOAT)
                             for key in ("Scale", "Randomness", "Exponent")])
        # Blender 5.0 changed the cells' hash (sunlit.h, SUNLIT_OP_VORONOI).
        version = c.version or _running_version()
        mode = (_VORONOI_METRICS.get(node.distance, 0) | (1 if position else 0) << 4
                | (1 if version >= (5, 0, 0) else 0) << 8)
        return c.emit("voronoi", COLOR, [c.vector_or(node, context, "generated"),
                                         parameters], mode=mode)

    if which == "Position":
        return c.convert(c.once(node, context, "voronoi-position", lambda: run(True)), VECTOR)
    rgba = c.once(node, context, "voronoi", lambda: run(False))
    return c.component(rgba, 3) if which == "Distance" else rgba


_WAVE_TYPES = {"BANDS": 0, "RINGS": 1}
_BANDS = {"X": 0, "Y": 1, "Z": 2, "DIAGONAL": 3}
_RINGS = {"X": 0, "Y": 1, "Z": 2, "SPHERICAL": 3}
_PROFILES = {"SIN": 0, "SAW": 1, "TRI": 2}


def _wave(c, node, output, context):
    def run():
        kind = _WAVE_TYPES.get(node.wave_type, 0)
        direction = (_BANDS.get(node.bands_direction, 0) if kind == 0
                     else _RINGS.get(node.rings_direction, 3))
        mode = kind | direction << 4 | _PROFILES.get(node.wave_profile, 0) << 8
        first = c.pack([c.input(node, key, context, FLOAT)
                        for key in ("Scale", "Distortion", "Detail", "Detail Scale")])
        second = c.pack([c.input(node, key, context, FLOAT)
                         for key in ("Detail Roughness", "Phase Offset")])
        return c.emit("wave", COLOR, [c.vector_or(node, context, "generated"), first, second],
                      mode=mode)

    rgba = c.once(node, context, "wave", run)
    return c.component(rgba, 3) if output.identifier == "Fac" else rgba


def _brick(c, node, output, context):
    label = c.label(node, context)

    def run():
        data = []
        for key in ("Scale", "Mortar Size", "Mortar Smooth", "Bias", "Brick Width",
                    "Row Height"):
            value = c.input(node, key, context, FLOAT)
            if not value.is_constant:
                c.note(label, "a varying %s is not evaluated: its own value used" % key)
                value = _constant_of_socket(find_socket(node.inputs, key))
            data.append(value.scalar)
        return c.emit("brick", COLOR, [c.vector_or(node, context, "generated"),
                                       c.input(node, "Color1", context, COLOR),
                                       c.input(node, "Color2", context, COLOR),
                                       c.input(node, "Mortar", context, COLOR)],
                      constants=(node.offset, float(node.offset_frequency), node.squash,
                                 float(node.squash_frequency)), data=data)

    rgba = c.once(node, context, "brick", run)
    return c.component(rgba, 3) if output.identifier == "Fac" else rgba


_MUSGRAVE_TYPES = {"FBM": 0, "MULTIFRACTAL": 1, "RIDGED_MULTIFRACTAL": 2,
                   "HYBRID_MULTIFRACTAL": 3, "HETERO_TERRAIN": 4}


def _musgrave(c, node, output, context):
    c.dimensions_3d(node, context, "musgrave_dimensions")
    first = c.pack([c.input(node, key, context, FLOAT)
                    for key in ("Scale", "Detail", "Dimension", "Lacunarity")])
    second = c.pack([c.input(node, key, context, FLOAT) for key in ("Offset", "Gain")])
    return c.emit("musgrave", FLOAT, [c.vector_or(node, context, "generated"), first, second],
                  mode=_MUSGRAVE_TYPES.get(node.musgrave_type, 0))


_HANDLERS = {
    "ShaderNodeValue": _value_node,
    "ShaderNodeRGB": _rgb_node,
    "ShaderNodeGroup": _group,
    "NodeGroupInput": _group_input,
    "ShaderNodeTexImage": _image,
    "ShaderNodeUVMap": _uv_map,
    "ShaderNodeTexCoord": _texture_coordinate,
    "ShaderNodeNewGeometry": _geometry,
    "ShaderNodeTangent": _tangent,
    "ShaderNodeAttribute": _attribute,
    "ShaderNodeVertexColor": _color_attribute,
    "ShaderNodeMapping": _mapping,
    "ShaderNodeSeparateColor": _separate_color,
    "ShaderNodeCombineColor": _combine_color,
    "ShaderNodeSeparateRGB": lambda c, n, o, x: _separate(c, n, o, x, "RGB"),
    "ShaderNodeCombineRGB": lambda c, n, o, x: _combine(c, n, o, x, "RGB"),
    "ShaderNodeSeparateHSV": lambda c, n, o, x: _separate(c, n, o, x, "HSV"),
    "ShaderNodeCombineHSV": lambda c, n, o, x: _combine(c, n, o, x, "HSV"),
    "ShaderNodeSeparateXYZ": lambda c, n, o, x: _separate(c, n, o, x, "RGB", VECTOR),
    "ShaderNodeCombineXYZ": lambda c, n, o, x: _combine(c, n, o, x, "RGB", VECTOR),
    "ShaderNodeMath": _math,
    "ShaderNodeVectorMath": _vector_math,
    "ShaderNodeMix": _mix,
    "ShaderNodeMixRGB": _mix_rgb,
    "ShaderNodeInvert": _invert,
    "ShaderNodeValToRGB": _color_ramp,
    "ShaderNodeRGBCurve": _rgb_curves,
    "ShaderNodeVectorCurve": _vector_curves,
    "ShaderNodeFloatCurve": _float_curve,
    "ShaderNodeHueSaturation": _hue_saturation,
    "ShaderNodeBrightContrast": _bright_contrast,
    "ShaderNodeGamma": _gamma,
    "ShaderNodeMapRange": _map_range,
    "ShaderNodeClamp": _clamp,
    "ShaderNodeFresnel": _fresnel,
    "ShaderNodeLayerWeight": _layer_weight,
    "ShaderNodeNormalMap": _normal_map,
    "ShaderNodeBump": _bump,
    "ShaderNodeTexChecker": _checker,
    "ShaderNodeTexGradient": _gradient,
    "ShaderNodeTexNoise": _noise,
    "ShaderNodeTexVoronoi": _voronoi,
    "ShaderNodeTexWave": _wave,
    "ShaderNodeTexBrick": _brick,
    "ShaderNodeTexMusgrave": _musgrave,
}

# The node types the compiler evaluates (docs/addon.md lists the same).
EVALUATED_NODES = frozenset(_HANDLERS) | {"NodeReroute"}


# ---- image textures ----

class TextureError(RuntimeError):
    """An image that cannot become a texture (missing file, no pixels)."""


_TEXTURE_LIMIT = 64
_textures = {}
_texture_order = []
_edit_counter = itertools.count()


def clear_texture_cache():
    _textures.clear()
    del _texture_order[:]


def image_colorspace(image, note):
    """The library's colour space of a Blender image, from its colour
    space name (OpenColorIO's names in Blender 3.x and 4.x+): sRGB is
    decoded, the linear Rec.709 spaces read as stored, Non-Color and Raw as
    data. Other spaces are read as linear with a note (no gamut
    conversion)."""
    name = image.colorspace_settings.name
    if name == "sRGB":
        return "srgb"
    if name in ("Non-Color", "Raw"):
        return "data"
    if name in ("Linear", "Linear Rec.709", "scene_linear", "Scene Linear"):
        return "linear"
    note("colour space '%s' is not converted: read as %s" % (
        name, "linear" if image.is_float else "sRGB"))
    return "linear" if image.is_float else "srgb"


_ALPHA_MODES = {"STRAIGHT": "straight", "PREMUL": "premultiplied",
                "CHANNEL_PACKED": "channel-packed", "NONE": "ignore"}


def _cached_texture(key, make):
    texture = _textures.get(key)
    if texture is None:
        texture = make()
        _textures[key] = texture
        _texture_order.append(key)
        while len(_texture_order) > _TEXTURE_LIMIT:
            _textures.pop(_texture_order.pop(0), None)
    return texture


def _file_texture(image, key, path, colorspace, alpha):
    """(key, native.Texture) of an image's file, or of its packed bytes
    written to one, read by the library through the cache; a file the
    library refuses raises TextureError naming the image."""
    def load():
        try:
            return native.Texture.load(path, colorspace=colorspace, alpha=alpha)
        except native.SunlitError as error:
            raise TextureError("image '%s': %s" % (image.name, error)) from None

    return key, _cached_texture(key, load)


def _unpacked_file(image, packed, filepath=None):
    """The path of a packed image's bytes written once to Blender's session
    temporary folder (bpy.app.tempdir, removed when Blender exits), named by
    their hash, with the extension of the image's file (`filepath`'s when
    given: a packed UDIM tile's own) so that the format is recognised; None
    when they cannot be read or written (the pixels path is taken then)."""
    import hashlib

    import bpy  # only inside Blender

    try:
        data = bytes(packed.data)
    except (AttributeError, TypeError, ValueError):
        return None
    if not data:
        return None
    extension = os.path.splitext(filepath or image.filepath_raw or image.name)[1].lower() \
        or ".png"
    folder = os.path.join(bpy.app.tempdir or tempfile.gettempdir(), "sunlit-packed")
    path = os.path.join(folder, hashlib.sha1(data).hexdigest()[:20] + extension)
    if not os.path.exists(path):
        try:
            os.makedirs(folder, exist_ok=True)
            partial = path + ".part"
            with open(partial, "wb") as out:
                out.write(data)
            os.replace(partial, path)
        except OSError:
            return None
    return path


def _packed_tiles(image):
    """{tile number: its bytes' path in the session folder} of a tiled
    image's packed tiles (Image.packed_files, one per tile since Blender
    3.0, each with its tile_number)."""
    found = {}
    for entry in getattr(image, "packed_files", ()):
        number = getattr(entry, "tile_number", 0)
        if number and number not in found:
            path = _unpacked_file(image, entry.packed_file, entry.filepath)
            if path is not None:
                found[number] = path
    return found


def _udim_tiles(image, path, alpha, note):
    """[(tile number, (key, native.Texture))] of a tiled (UDIM) image: each
    tile packed in the .blend from its bytes (written once to the session
    folder, as a packed image's), else its file, the path from the image's
    with <UDIM> (1001, 1002, ...) or <UVTILE> (u1_v1, ...) replaced
    (Blender's two tokens)."""
    import bpy  # only inside Blender

    colorspace = image_colorspace(image, note)
    packed = _packed_tiles(image)
    tiles = []
    for tile in image.tiles:
        if tile.number in packed:
            unpacked = packed[tile.number]
            tiles.append((tile.number, _file_texture(
                image, ("packed", unpacked, colorspace, alpha), unpacked, colorspace, alpha)))
            continue
        offset = tile.number - 1001
        tile_path = path.replace("<UDIM>", str(tile.number)).replace(
            "<UVTILE>", "u%d_v%d" % (offset % 10 + 1, offset // 10 + 1))
        tile_path = os.path.normpath(bpy.path.abspath(tile_path, library=image.library))
        try:
            stat = os.stat(tile_path)
        except OSError:
            note("UDIM tile %d: file '%s' not found (the tile reads black)"
                 % (tile.number, tile_path))
            continue
        key = ("file", tile_path, stat.st_mtime_ns, stat.st_size, colorspace, alpha)
        tiles.append((tile.number, _file_texture(image, key, tile_path, colorspace, alpha)))
    if not tiles:
        raise TextureError("image '%s': none of its UDIM tiles' files was found" % image.name)
    return tiles


def image_texture(image, node, note):
    """(key, native.Texture) of the image an Image Texture node shows.

    A file on disk is read by the library on demand (its path through
    bpy.path.abspath with the image's library; a sequence's or movie's
    frame through filepath_from_user with the node's image user). Packed,
    generated and edited-but-unsaved images go from image.pixels (one
    foreach_get): a byte image back to its exact bytes (image.pixels holds
    byte / 255), a float image as float32. Blender keeps float buffers
    premultiplied and byte buffers as the file has them (IMB_imbuf,
    imb_alpha), which the alpha mode follows."""
    import bpy  # only inside Blender

    source = image.source
    alpha = _ALPHA_MODES.get(image.alpha_mode, "straight")
    packed = image.packed_file
    if packed is not None and not image.is_dirty and source in ("FILE", "SEQUENCE"):
        # A packed file (a .glb's images, a packed .blend): its own encoded
        # bytes into the session's temporary folder, read there like any
        # file, so that the texture costs the cache's one decoded copy
        # (image.pixels would make Blender decode it as well, and the
        # library would hold a second copy).
        path = _unpacked_file(image, packed)
        if path is not None:
            colorspace = image_colorspace(image, note)
            return _file_texture(image, ("packed", path, colorspace, alpha), path, colorspace,
                                 alpha)
    # A tiled image's packed tiles are read tile by tile (_udim_tiles).
    in_memory = (source == "GENERATED" or (packed is not None and source != "TILED")
                 or image.is_dirty or source == "VIEWER")
    if not in_memory:
        if source in ("SEQUENCE", "MOVIE"):
            path = image.filepath_from_user(image_user=node.image_user)
        else:
            path = image.filepath
        if source == "TILED":
            return _udim_tiles(image, path, alpha, note)
        path = os.path.normpath(bpy.path.abspath(path, library=image.library))
        try:
            stat = os.stat(path)
        except OSError:
            raise TextureError("image '%s': file '%s' not found" % (image.name, path)) from None
        colorspace = image_colorspace(image, note)
        key = ("file", path, stat.st_mtime_ns, stat.st_size, colorspace, alpha)
        return _file_texture(image, key, path, colorspace, alpha)

    width, height = image.size
    channels = image.channels
    count = len(image.pixels)
    if count == 0 or width * height * channels != count:
        raise TextureError("image '%s' has no pixels" % image.name)
    if image.is_float:
        colorspace = "data" if image.colorspace_settings.name in ("Non-Color", "Raw") \
            else "linear"
        alpha = {"straight": "premultiplied"}.get(alpha, alpha)
    else:
        colorspace = image_colorspace(image, note)
    cacheable = not image.is_dirty
    key = ("pixels", image.name_full, source, width, height, channels, bool(image.is_float),
           getattr(image.packed_file, "size", 0), colorspace, alpha)

    def load():
        flat = np.empty(count, dtype=np.float32)
        image.pixels.foreach_get(flat)
        pixels = flat.reshape(height, width, channels)  # bottom row first
        if not image.is_float:
            pixels = np.rint(np.clip(pixels, 0.0, 1.0) * 255.0).astype(np.uint8)
        return native.Texture.from_pixels(pixels, colorspace=colorspace, alpha=alpha)

    if not cacheable:
        # Being painted: read again every time, under a key of its own so
        # that no program made from older pixels is reused.
        return key + ("edited", next(_edit_counter)), load()
    return key, _cached_texture(key, load)
