"""Blender materials -> the library's materials (docs/addon.md, "Materials").

MaterialCache.material_index(scene, blender_material) adds each Blender
material to a native.Scene once per render and returns its index. What a
material becomes depends on material.sunlit.kind:

- AUTO: the node tree feeding the active Material Output's Surface is mapped
  node by node to the nearest library material (Principled, Diffuse,
  Glossy/Anisotropic, Glass, Transparent, Emission, Mix and Add Shader);
  the graphs feeding their inputs (textures, colour and math nodes, normal
  maps) compile into one shading program (compile.py) whose registers the
  material's *_input fields read; what has no exact counterpart is
  approximated with ONE warning per material and node.
- TABULAR: a measured BRDF table read from a DDR or MERL file.
- CAR_PAINT: the library's layered car-paint model baked into a table with
  the parameters of `sunlit brdf bake car-paint`.

Tables are loaded or baked once and kept in a module-level cache across
renders, keyed by (file, mtime, size, resolution) or by the bake's
parameters, so an edited file is read again and an unchanged one never.

The add-on stays thin: this module only reads node sockets and hands
numbers and programs to native.Material; image pixels (packed or generated
images) go through foreach_get into numpy, never a Python loop per pixel.
"""

import collections
import os
import threading

import bpy

from .. import compat, native
from . import compile

# Blender's default surface (an empty slot renders 0.8 grey in Cycles and
# EEVEE) and the library's own Lambert default.
DEFAULT_GREY = (0.8, 0.8, 0.8)

# Library limits (sunlit.h, sunlit_material_params): roughness is a GGX
# alpha, 0 (smooth) or in [0.001, 1]; ior in (1, 4].
_MIN_ALPHA = 0.001
_MIN_IOR, _MAX_IOR = 1.001, 4.0

# Cycles' default IOR of a clear coat whose Blender (3.x) has no Coat IOR
# input: clearcoat F0 = 0.04 (Burley 2012, sec. 5.6), i.e. index 1.5.
_COAT_IOR_3X = 1.5


class MaterialError(native.SunlitError):
    """A material cannot be built (a missing or unreadable BRDF file, bad
    parameters); the message names the material and the file or field. A
    SunlitError, so the engine reports it as it reports the library's own
    failures (in the UI and the log; Blender keeps running)."""

    def __init__(self, message, status="SUNLIT_ERROR_IO"):
        super().__init__(status, message)


def ggx_alpha(blender_roughness):
    """The library's GGX alpha for a Blender roughness r: alpha = r^2.

    The one place where the conventions meet. Blender's roughness sliders
    are perceptual (Burley 2012, "Physically-based shading at Disney",
    sec. 5.4: alpha = roughness^2) and Cycles squares them before its GGX
    (intern/cycles/kernel/svm/closure.h: `roughness = sqr(param)`), while the
    library's `roughness` field is the GGX alpha itself (sunlit.h,
    sunlit_material_params; docs/rendering.md, "Materials"). Alphas below the
    library's smallest rough value (0.001, r < 0.032) become 0, the smooth
    (delta) lobe, which they are indistinguishable from."""
    r = min(1.0, max(0.0, float(blender_roughness)))
    alpha = r * r
    return 0.0 if alpha < _MIN_ALPHA else alpha


def ior_from_f0(f0):
    """The real index whose normal-incidence Fresnel reflectance is f0:
    F0 = ((n - 1) / (n + 1))^2 (Born & Wolf, 1.5.3), solved for n."""
    s = min(0.999, max(0.0, float(f0))) ** 0.5
    return (1.0 + s) / (1.0 - s)


# The final render, the viewport and material previews build materials on
# their own threads; one lock keeps the module's caches consistent (held
# over a load or bake too, so two renders never bake the same paint twice).
_lock = threading.RLock()


_single_scatter = {}


def single_scatter_albedo(alpha):
    """Directional albedo at normal incidence of a white (F = 1) GGX lobe of
    this alpha with single scattering only, as the library renders it
    (sunlit_brdf_model_albedo, a quadrature of ~0.1 s, memoised): 0.988 at
    alpha 0.1, 0.92 at 0.25, 0.69 at 0.5, 0.31 at 1. Cycles' Multiscatter
    GGX keeps the rest (Heitz et al. 2016, "Multiple-scattering microfacet
    BSDFs with the Smith model")."""
    key = round(float(alpha), 3)
    with _lock:
        if key not in _single_scatter:
            params = native.brdf_model_params("ggx-conductor",
                                              roughness=max(key, _MIN_ALPHA),
                                              ior_n=(0.0, 0.0, 0.0), ior_k=(0.0, 0.0, 0.0))
            _single_scatter[key] = float(native.brdf_model_albedo(params, 0.0)[1])
        return _single_scatter[key]


# ---- the table cache (module level: it outlives renders) ----

_TABLE_LIMIT = 8  # a default car paint is 20 MiB; keep at most this many
_tables = collections.OrderedDict()
_table_stats = {"loads": 0, "bakes": 0}


def table_cache_stats():
    """{'loads': files read, 'bakes': car paints baked, 'cached': tables
    held} since the add-on was loaded (or clear_table_cache)."""
    return dict(_table_stats, cached=len(_tables))


def clear_table_cache():
    with _lock:
        _tables.clear()
        _table_stats.update(loads=0, bakes=0)


def _cached_table(key, make):
    with _lock:
        table = _tables.get(key)
        if table is None:
            table = make()
            _tables[key] = table
            while len(_tables) > _TABLE_LIMIT:
                _tables.popitem(last=False)
        else:
            _tables.move_to_end(key)
        return table


def _resolution(material, settings):
    n = int(settings.resolution)
    if n != 0 and not 2 <= n <= 256:
        raise MaterialError("material '%s': table resolution %d, expected 0 (the default) "
                            "or 2..256 nodes per axis" % (material.name, n))
    return n


def _brdf_file_table(material, settings):
    """The measured table of a TABULAR material (DDR, or MERL when the
    name ends in .binary, as `sunlit brdf` decides)."""
    raw = settings.brdf_path
    if not raw:
        raise MaterialError("material '%s' is TABULAR but has no BRDF file (Material "
                            "properties > Sunlit > BRDF file)" % material.name)
    path = os.path.normpath(bpy.path.abspath(raw, library=material.library))
    try:
        stat = os.stat(path)
    except OSError as error:
        raise MaterialError("material '%s': BRDF file '%s' cannot be opened: %s"
                            % (material.name, path, error.strerror or error)) from None
    merl = path.lower().endswith(".binary")
    # A DDR carries its own axes; only MERL is resampled (32 nodes per axis
    # by default, as `sunlit brdf convert`).
    resolution = (_resolution(material, settings) or 32) if merl else 0
    key = ("file", os.path.realpath(path), stat.st_mtime_ns, stat.st_size, resolution)

    def load():
        try:
            table = (native.Brdf.load_merl(path, resolution) if merl
                     else native.Brdf.load_ddr(path))
        except native.SunlitError as error:
            raise MaterialError("material '%s': BRDF file '%s' cannot be read: %s"
                                % (material.name, path, error)) from None
        _table_stats["loads"] += 1
        return table

    return _cached_table(key, load)


# The car-paint parameters of material.sunlit, named as `sunlit brdf bake
# car-paint`'s options, -> sunlit_brdf_model_params fields.
CAR_PAINT_FIELDS = (("albedo", "albedo_rgb"), ("coat_ior", "coat_ior"),
                    ("coat_roughness", "coat_roughness"), ("flake_rgb", "flake_rgb"),
                    ("flake_rgb_far", "flake_rgb_far"),
                    ("flake_roughness", "flake_roughness"),
                    ("flake_weight", "flake_weight"), ("pearlescent", "pearlescent"))


def car_paint_params(settings):
    """{sunlit_brdf_model_params field: value} of a CAR_PAINT material."""
    params = {}
    for name, field in CAR_PAINT_FIELDS:
        value = getattr(settings, name)
        if field.endswith("_rgb") or field.endswith("_far"):
            value = tuple(float(c) for c in value)
        elif field == "pearlescent":
            value = int(bool(value))
        else:
            value = float(value)
        params[field] = value
    return params


def _car_paint_table(material, settings):
    params = car_paint_params(settings)
    resolution = _resolution(material, settings)
    key = ("car-paint", tuple(sorted(params.items())), resolution)

    def bake():
        try:
            table = native.Brdf.bake("car-paint", resolution, **params)
        except native.SunlitError as error:
            raise MaterialError("material '%s': the car paint cannot be baked: %s"
                                % (material.name, error)) from None
        _table_stats["bakes"] += 1
        return table

    return _cached_table(key, bake)


# ---- reading node sockets ----

def _link_source(socket):
    """(node, output socket) feeding an input socket, through Reroute
    nodes, or None (compile.link_source)."""
    return compile.link_source(socket)


def _luminance(rgb):
    # Rec.709 weights: Blender converts a colour to a float this way in
    # scene-linear (its default colour management).
    return 0.2126 * rgb[0] + 0.7152 * rgb[1] + 0.0722 * rgb[2]


# The library field each constant field's register input goes to
# (sunlit_material_params, the *_input fields).
_INPUT_FIELDS = {"color_rgb": "color_input", "tint_rgb": "tint_input",
                 "roughness": "roughness_input", "mix_weight": "mix_weight_input"}


def _set_field(fields, name, value):
    """fields[name] = a constant Value's number or colour, or the register
    of a varying one in the field's *_input (the library clamps it at the
    hit to the field's range)."""
    if value.is_constant:
        fields[name] = tuple(value.rgb) if name.endswith("_rgb") else value.scalar
    else:
        fields[_INPUT_FIELDS[name]] = value.register


class _Closure:
    """What a shader socket gives: the spec tree, the emitted radiance (a
    COLOR Value) and the coverage (a FLOAT Value: 1 opaque; below 1 where
    a varying Alpha or a Mix with a Transparent BSDF cuts holes). A white
    Transparent BSDF is marked, so that a Mix Shader whose factor varies
    turns it into coverage (a cut-out) rather than into a mix."""

    __slots__ = ("spec", "emission", "coverage", "transparent")

    def __init__(self, spec, emission=None, coverage=None, transparent=False):
        self.spec = spec
        self.emission = emission if emission is not None else _NO_EMISSION
        self.coverage = coverage if coverage is not None else _OPAQUE
        self.transparent = transparent


_NO_EMISSION = compile.constant(compile.COLOR, (0.0, 0.0, 0.0, 1.0))
_OPAQUE = compile.constant(compile.FLOAT, 1.0)


def _emission_tuple(value):
    return tuple(value.rgb) if value.is_constant else value


class _Builder:
    """Maps one Blender material's node tree; collects notes per node (one
    warning per node in the end). Inputs fed by node graphs compile into
    one shading program (compile.GraphCompiler) for the whole tree."""

    def __init__(self, material, blender_version=None):
        self.material = material
        self.version = blender_version
        self.notes = collections.OrderedDict()  # node name -> [text]
        self.compiler = compile.GraphCompiler(self.note_named, blender_version)
        # The root's shading normal (a VECTOR Value) and the node that set it.
        self.normal, self.normal_node = None, None
        # Cycles' default tangent (Geometry > Tangent), made once.
        self._default_tangent = None
        # The group nodes around the shader node being mapped (its inputs
        # are read in that context).
        self.context = ()

    def note(self, node, text):
        self.note_named(node.name if node is not None else "", text)

    def note_named(self, name, text):
        texts = self.notes.setdefault(name, [])
        if text not in texts:
            texts.append(text)

    def warnings(self):
        out = []
        for node_name, texts in self.notes.items():
            where = ("material '%s', node '%s'" % (self.material.name, node_name)
                     if node_name else "material '%s'" % self.material.name)
            out.append("%s: %s" % (where, "; ".join(texts)))
        return out

    # -- values --

    def input(self, node, socket_name, default, kind):
        """An input's Value (compile.Value): its own value, or what the
        graph feeding it computes (a constant when it does not vary)."""
        socket = node.inputs.get(socket_name) if socket_name else None
        if socket is None:
            return compile.constant(kind, default)
        return self.compiler.socket_value(socket, kind, self.context)

    def value(self, node, socket_name, default, colour=False, label=None):
        """An input the library can only take as a constant (an IOR, a
        Specular level): its value, or for a graph that varies over the
        surface the input's own value, with a note."""
        kind = compile.COLOR if colour else compile.FLOAT
        value = self.input(node, socket_name, default, kind)
        if not value.is_constant:
            socket = node.inputs.get(socket_name)
            value = compile.constant(kind, socket.default_value
                                     if hasattr(socket, "default_value") else default)
            self.note(node, "%s varies over the surface, which the library cannot render: "
                      "its own value %s used"
                      % (label or socket_name, "(%.3g, %.3g, %.3g)" % value.rgb if colour
                         else "%.3g" % value.scalar))
        return tuple(value.rgb) if colour else value.scalar

    def colour01(self, node, rgb, label):
        clamped = tuple(min(1.0, max(0.0, c)) for c in rgb)
        if clamped != tuple(rgb):
            self.note(node, "%s (%.3g, %.3g, %.3g) clamped to [0, 1]" % ((label,) + tuple(rgb)))
        return clamped

    def colour_input(self, node, socket_name, default, label=None):
        """A colour input as a Value, a constant clamped to [0, 1] with a
        note (the library clamps a varying one at the hit)."""
        value = self.input(node, socket_name, default, compile.COLOR)
        if value.is_constant:
            return compile.constant(compile.COLOR, self.colour01(
                node, value.rgb, label or socket_name))
        return value

    def factor_input(self, node, socket_name, default):
        """A weight in [0, 1] as a Value (a varying one clamped by an op,
        since it also enters arithmetic)."""
        value = self.input(node, socket_name, default, compile.FLOAT)
        if value.is_constant:
            return compile.constant(compile.FLOAT, min(1.0, max(0.0, value.scalar)))
        return self.compiler.math("add", value, 0.0, clamp=True)

    def alpha_of(self, roughness):
        """The GGX alpha of a Blender roughness Value: ggx_alpha for a
        constant; r clamped to [0, 1] and squared by ops for a varying one
        (the library makes alphas below 0.001 smooth at the hit, as
        ggx_alpha does)."""
        if roughness.is_constant:
            return compile.constant(compile.FLOAT, ggx_alpha(roughness.scalar))
        clamped = self.compiler.math("add", roughness, 0.0, clamp=True)
        return self.compiler.math("multiply", clamped, clamped)

    # Arithmetic on FLOAT Values: Python for constants (the same numbers the
    # mapping gave before node graphs were compiled), ops otherwise.
    def _arith(self, operation, a, b, python):
        if a.is_constant and b.is_constant:
            return compile.constant(compile.FLOAT, python(a.scalar, b.scalar))
        return self.compiler.math(operation, a, b)

    # The identities keep a varying value out of what a constant decides
    # (a varying Metallic times a Transmission of 0 is no glass at all).
    def mul(self, a, b):
        for x, y in ((a, b), (b, a)):
            if x.is_constant and x.scalar == 0.0:
                return x
            if x.is_constant and x.scalar == 1.0:
                return y
        return self._arith("multiply", a, b, lambda x, y: x * y)

    def sub(self, a, b):
        if b.is_constant and b.scalar == 0.0:
            return a
        return self._arith("subtract", a, b, lambda x, y: x - y)

    def add(self, a, b):
        for x, y in ((a, b), (b, a)):
            if x.is_constant and x.scalar == 0.0:
                return y
        return self._arith("add", a, b, lambda x, y: x + y)

    def div(self, a, b):
        if b.is_constant and b.scalar == 1.0:
            return a
        # Cycles' safe_divide: 0 where the divisor is 0.
        return self._arith("divide", a, b, lambda x, y: x / y if y != 0.0 else 0.0)

    def set_normal(self, node, socket_name):
        """A BSDF's Normal input: the VECTOR Value of a linked one, else
        None (the interpolated normal, as Cycles). The first linked one
        found becomes the root's shading normal; a lobe whose normal
        differs from it gets its own (_resolve_normals)."""
        socket = node.inputs.get(socket_name or "")
        if socket is None or _link_source(socket) is None:
            return None
        value = self.compiler.socket_value(socket, compile.VECTOR, self.context)
        if value.is_constant:
            self.note(node, "%s is a constant vector: the interpolated normal used"
                      % socket.name)
            return None
        if self.normal is None:
            self.normal, self.normal_node = value, node
        return value

    def anisotropy(self, node, fields, aspect, rotation, tangent_socket="Tangent"):
        """Give a GGX lobe's fields Cycles' anisotropy: the library's
        aspect (alpha / aspect along the tangent, alpha x aspect across),
        the rotation in turns, and the tangent: the node's Tangent input,
        or unlinked Cycles' default (Geometry > Tangent, radial about the
        object's Z axis)."""
        if abs(aspect - 1.0) < 1e-6:
            return
        fields["anisotropy_aspect"] = min(100.0, max(0.01, aspect))
        fields["anisotropic_rotation"] = rotation
        socket = node.inputs.get(tangent_socket)
        tangent = None
        if socket is not None and _link_source(socket) is not None:
            tangent = self.compiler.socket_value(socket, compile.VECTOR, self.context)
        if tangent is None:
            if self._default_tangent is None:
                self._default_tangent = compile.default_tangent(self.compiler)
            tangent = self._default_tangent
        fields["tangent_input"] = self.compiler.register_of(tangent)

    def multiscatter(self, node, alpha, lobe):
        """Note Cycles' Multiscatter GGX rendered single-scattering where
        that loses more than 2 % (alpha > ~0.15)."""
        if isinstance(alpha, compile.Value):
            if not alpha.is_constant:
                return
            alpha = alpha.scalar
        if getattr(node, "distribution", None) != "MULTI_GGX" or alpha <= 0.0:
            return
        kept = single_scatter_albedo(alpha)
        if kept < 0.98:
            self.note(node, "Multiscatter GGX rendered single-scattering: the %s keeps "
                      "%.0f %% of a white lobe's energy at this roughness" % (lobe, 100 * kept))

    def mix_closures(self, first, second, weight, node=None):
        """The Mix Shader of two closures by a FLOAT weight Value (of the
        second). Where one side is a white Transparent BSDF, that side
        becomes coverage: the other material with a cut-out of 1 - its
        weight, which the library's shadow rays see through (a mix with a
        transparent sheet they would not)."""
        if (first.transparent or second.transparent) and \
                not (first.transparent and second.transparent):
            # The library passes a hole with probability 1 - coverage, so
            # the emission seen where it does not is the solid side's own.
            solid, visible = ((second, weight) if first.transparent else
                              (first, self.sub(_OPAQUE, weight)))
            return _Closure(solid.spec, solid.emission, self.mul(solid.coverage, visible))
        if first.coverage.is_constant and second.coverage.is_constant and \
                first.coverage.scalar == 1.0 and second.coverage.scalar == 1.0:
            return _Closure(_mix(first.spec, second.spec, weight),
                            self.mix_emission(first.emission, second.emission, weight))
        # Coverage mixes; the covered part's mix weight is renormalised to
        # it: c = (1 - w) c1 + w c2, w' = w c2 / c (each side's transparent
        # share leaves through the hole, the rest scatters and emits), so
        # that c x the covered part is Cycles' (1 - w) c1 A + w c2 B.
        coverage = self.add(self.mul(self.sub(_OPAQUE, weight), first.coverage),
                            self.mul(weight, second.coverage))
        inner = self.div(self.mul(weight, second.coverage), coverage)
        return _Closure(_mix(first.spec, second.spec, inner),
                        self.mix_emission(first.emission, second.emission, inner), coverage)

    def mix_emission(self, first, second, weight):
        """(1 - w) E1 + w E2 (Python for constants, as before)."""
        if weight.is_constant and first.is_constant and second.is_constant:
            w = weight.scalar
            return compile.constant(compile.COLOR, tuple((1.0 - w) * a + w * b
                                                         for a, b in zip(first.rgb,
                                                                         second.rgb)))
        return self.compiler.mix_linear(first, second, weight, compile.COLOR)

    # -- shaders: each returns a _Closure --
    # A spec is a plain tuple tree (kind, {fields}, base, second), turned
    # into native.Material at the end (children are copied by the library).

    def surface(self):
        tree = self.material.node_tree
        output = _active_output(tree)
        if output is None:
            self.note(None, "no Material Output node: rendered black, as Cycles does")
            return _Closure(_BLACK)
        surface = output.inputs.get("Surface") if hasattr(output.inputs, "get") else None
        return self.shader(surface, output)

    def shader(self, socket, consumer, depth=0):
        source = _link_source(socket) if socket is not None else None
        if source is None:
            # An unconnected shader input is black in Cycles (no closure).
            return _Closure(_BLACK)
        node, output = source
        if node.bl_idname == "NodeGroupInput":
            # A shader handed into the group: the group node's input, outside.
            if not self.context:
                return _Closure(_BLACK)
            group, outer = self.context[-1], self.context[:-1]
            inner = compile.find_socket(group.inputs, output.identifier)
            saved, self.context = self.context, outer
            try:
                return self.shader(inner, consumer, depth + 1)
            finally:
                self.context = saved
        if depth > 32:  # a guard only: spec_from_material limits the depth
            self.note(node, "shader nodes nest too deep: rendered grey Lambert")
            return _Closure(_lambert(DEFAULT_GREY))
        kind = node.bl_idname
        if node.mute:
            self.note(node, "the node is muted: rendered black")
            return _Closure(_BLACK)
        if kind == "ShaderNodeGroup" and node.node_tree is not None:
            return self.group_shader(node, output, depth)
        if kind == "ShaderNodeBsdfPrincipled":
            return self._principled(node)
        if kind == "ShaderNodeBsdfDiffuse":
            return self.diffuse(node)
        if kind in compat.glossy_node_ids():
            return self.glossy(node)
        if kind == "ShaderNodeBsdfGlass":
            return self.glass(node)
        if kind == "ShaderNodeEmission":
            return self.emission(node)
        if kind == "ShaderNodeMixShader":
            return self.mix(node, depth)
        if kind == "ShaderNodeAddShader":
            return self.add_shader(node, depth)
        if kind == "ShaderNodeBsdfTransparent":
            return self.transparent(node)
        if kind == "ShaderNodeHoldout":
            return _Closure(_HOLDOUT)
        return self.unsupported(node)

    def group_shader(self, node, output, depth):
        """A shader coming out of a node group: the Group Output's input of
        the same identifier, its nodes read in the group's context (nested
        groups too)."""
        tree = node.node_tree
        outputs = [n for n in tree.nodes if n.bl_idname == "NodeGroupOutput"]
        active = [n for n in outputs if getattr(n, "is_active_output", False)]
        group_output = (active or outputs or [None])[0]
        inner = (compile.find_socket(group_output.inputs, output.identifier)
                 if group_output is not None else None)
        saved, self.context = self.context, self.context + (node,)
        try:
            return self.shader(inner, node, depth + 1)
        finally:
            self.context = saved

    def diffuse(self, node):
        colour = self.colour_input(node, "Color", DEFAULT_GREY)
        roughness = self.input(node, "Roughness", 0.0, compile.FLOAT)
        if not roughness.is_constant or roughness.scalar > 0.0:
            self.note(node, "Oren-Nayar roughness %s rendered as Lambert"
                      % ("%.3g" % roughness.scalar if roughness.is_constant else "(varying)"))
        normal = self.set_normal(node, "Normal")
        return _Closure(_with_normal(_lambert(colour), normal))

    def glossy(self, node):
        colour = self.colour_input(node, "Color", DEFAULT_GREY)
        alpha = self.alpha_of(self.input(node, "Roughness", 0.5, compile.FLOAT))
        if getattr(node, "distribution", "GGX") == "SHARP":
            alpha = compile.constant(compile.FLOAT, 0.0)
        elif getattr(node, "distribution", "GGX") not in ("GGX", "MULTI_GGX"):
            self.note(node, "distribution %s rendered as GGX" % node.distribution)
        normal = self.set_normal(node, "Normal")
        # Cycles' Glossy has no Fresnel (its colour scales the lobe); the
        # nearest library lobe is a conductor with Schlick's Fresnel of
        # F0 = the colour: equal at and near normal incidence, brighter
        # towards grazing, exact for white.
        fields = {"fresnel_schlick": 1, "multiscatter": _multiscatter(node)}
        _set_field(fields, "color_rgb", colour)
        _set_field(fields, "roughness", alpha)
        # Anisotropy (Blender 4.0+'s Glossy, 3.x's Anisotropic BSDF):
        # Cycles' svm_node_closure_bsdf, a clamped to [-0.99, 0.99]:
        # alpha_x = alpha (1 - a), alpha_y = alpha / (1 - a) for a >= 0,
        # alpha / (1 + a) and alpha (1 + a) below.
        if node.inputs.get("Anisotropy") is not None:
            a = max(-0.99, min(0.99, self.value(node, "Anisotropy", 0.0)))
            if abs(a) > 1e-4 and not (isinstance(alpha, compile.Value) and alpha.is_constant
                                      and alpha.scalar <= 0.0):
                aspect = 1.0 / (1.0 - a) if a >= 0.0 else 1.0 + a
                self.anisotropy(node, fields, aspect, self.value(node, "Rotation", 0.0))
        return _Closure(_with_normal(("conductor", fields, None, None), normal))

    def glass(self, node):
        colour = self.colour_input(node, "Color", (1.0, 1.0, 1.0))
        alpha = self.alpha_of(self.input(node, "Roughness", 0.0, compile.FLOAT))
        if getattr(node, "distribution", "GGX") == "SHARP":
            alpha = compile.constant(compile.FLOAT, 0.0)
        elif getattr(node, "distribution", "GGX") not in ("GGX", "MULTI_GGX"):
            self.note(node, "distribution %s rendered as GGX" % node.distribution)
        self.multiscatter(node, alpha, "glass")
        if not colour.is_constant or any(abs(c - 1.0) > 1e-6 for c in colour.rgb):
            # Cycles' Glass colour scales reflection and refraction alike;
            # the library's dielectric tints the refracted light only.
            self.note(node, "Color tints the refraction only (Cycles tints the reflection "
                      "too)")
        ior = self.ior(node, self.value(node, "IOR", 1.5))
        normal = self.set_normal(node, "Normal")
        fields = {"ior": ior}
        _set_field(fields, "roughness", alpha)
        _set_field(fields, "tint_rgb", colour)
        return _Closure(_with_normal(("dielectric", fields, None, None), normal))

    def emission(self, node):
        colour = self.input(node, "Color", (1.0, 1.0, 1.0), compile.COLOR)
        strength = self.input(node, "Strength", 1.0, compile.FLOAT)
        # Blender's Emission: radiance = colour x strength (W/(m^2 sr) per
        # unit, the same unit the library's emission_rgb carries).
        return _Closure(_BLACK, self._radiance(colour, strength))

    def _radiance(self, colour, strength):
        if colour.is_constant and strength.is_constant:
            return compile.constant(compile.COLOR, tuple(max(0.0, c * strength.scalar)
                                                         for c in colour.rgb))
        return self.compiler.scale_colour(colour, strength)

    def mix(self, node, depth):
        factor = compat.mix_shader_factor_input(node)
        weight = self.factor_input(node, factor.name, 0.5)
        first = self.shader(node.inputs[1], node, depth + 1)
        second = self.shader(node.inputs[2], node, depth + 1)
        return self.mix_closures(first, second, weight, node)

    def add_shader(self, node, depth):
        first = self.shader(node.inputs[0], node, depth + 1)
        second = self.shader(node.inputs[1], node, depth + 1)
        self.note(node, "Add Shader rendered as an equal mix of its shaders (their "
                  "scattering halved; emission summed)")
        half = compile.constant(compile.FLOAT, 0.5)
        mixed = self.mix_closures(first, second, half, node)
        if first.emission.is_constant and second.emission.is_constant:
            mixed.emission = compile.constant(compile.COLOR, tuple(
                a + b for a, b in zip(first.emission.rgb, second.emission.rgb)))
        else:
            mixed.emission = self.compiler.emit(
                "vector-math", compile.COLOR, [first.emission, second.emission],
                mode=native.VECTOR_MATH_OPERATIONS["add"])
        return mixed

    def transparent(self, node):
        colour = self.colour_input(node, "Color", (1.0, 1.0, 1.0))
        white = colour.is_constant and all(c >= 1.0 - 1e-6 for c in colour.rgb)
        if colour.is_constant:
            return _Closure(_transparent(colour.rgb), transparent=white)
        fields = {"ior": _TRANSPARENT_IOR, "tint_rgb": (1.0, 1.0, 1.0)}
        _set_field(fields, "tint_rgb", colour)
        return _Closure(("thin-glass", fields, None, None))

    def unsupported(self, node):
        colour = compile.constant(compile.COLOR, DEFAULT_GREY)
        for name in ("Color", "Base Color"):
            if node.inputs.get(name) is not None and \
                    getattr(node.inputs[name], "type", "RGBA") == "RGBA":
                colour = self.colour_input(node, name, DEFAULT_GREY)
                break
        described = ("(%.3g, %.3g, %.3g)" % colour.rgb if colour.is_constant
                     else "(its Color input's graph)")
        self.note(node, "%s is not supported: rendered as a Lambert of colour %s"
                  % (node.bl_idname, described))
        return _Closure(_lambert(colour))

    def ior(self, node, value, label="IOR"):
        clamped = min(_MAX_IOR, max(_MIN_IOR, value))
        if abs(clamped - value) > 1e-6:
            self.note(node, "%s %.4g outside the library's (1, 4]: %.4g used"
                      % (label, value, clamped))
        return clamped

    def principled(self, node, names=None):
        """(spec, emission) of a Principled BSDF; the emission a tuple when
        constant (see _principled)."""
        closure = self._principled(node, names)
        spec = _resolve_normals(closure.spec, self.normal, lambda: self.compiler.hit("normal"))
        return spec, _emission_tuple(closure.emission)

    def _principled(self, node, names=None):
        """Principled BSDF (either naming; see compat.principled_socket_names)
        -> coat(dielectric F0) over Lambert, mixed with a Schlick conductor
        by Metallic and with a dielectric by Transmission, under an optional
        clear coat; see docs/addon.md, "Materials". Inputs fed by graphs
        that vary over the surface become the library's *_input registers:
        Base Color the Lambert's and the conductor's colour and the glass
        tint, Roughness (squared) their roughness, Metallic, Transmission
        and Coat Weight the mixes' weights, Coat Roughness and Coat Tint the
        coat's, Emission Color x Strength the emission, Normal the shading
        normal, Alpha the coverage."""
        names = names or compat.principled_socket_names(self.version)
        F, C = compile.FLOAT, compile.COLOR

        def constant_of(logical, default, colour=False):
            return self.value(node, names.get(logical), default, colour=colour,
                              label=names.get(logical))

        base = self.colour_input(node, names["base_color"], DEFAULT_GREY)
        metallic = self.factor_input(node, names["metallic"], 0.0)
        roughness = self.input(node, names["roughness"], 0.5, F)
        ior = constant_of("ior", 1.5)
        transmission = self.factor_input(node, names["transmission"], 0.0)
        specular = constant_of("specular", 0.5)
        coat_weight = self.factor_input(node, names["coat_weight"], 0.0)
        emission_colour = self.input(node, names["emission_color"], (0.0, 0.0, 0.0), C)
        emission_strength = self.input(node, names["emission_strength"], 1.0, F)
        alpha_value = self.factor_input(node, names["alpha"], 1.0)

        # The refraction's roughness: 3.x combines Roughness with
        # Transmission Roughness (compat.principled_transmission_roughness);
        # 4.0+ has no such input and refracts with Roughness.
        if names.get("transmission_roughness"):
            extra = self.input(node, names["transmission_roughness"], 0.0, F)
            if extra.is_constant and extra.scalar == 0.0 and not roughness.is_constant:
                transmission_roughness = roughness  # 1 - (1 - r)(1 - 0) = r
            elif roughness.is_constant and extra.is_constant:
                transmission_roughness = compile.constant(
                    F, compat.principled_transmission_roughness(
                        {"roughness": roughness.scalar,
                         "transmission_roughness": extra.scalar}, self.version))
            else:
                # 1 - (1 - r)(1 - r_t), by ops.
                transmission_roughness = self.sub(_OPAQUE, self.mul(
                    self.sub(_OPAQUE, roughness), self.sub(_OPAQUE, extra)))
        else:
            transmission_roughness = roughness

        # What the library cannot render, noted once with the value found.
        for logical, neutral, what in _PRINCIPLED_IGNORED:
            socket_name = names.get(logical)
            if not socket_name or node.inputs.get(socket_name) is None:
                continue
            if logical == "sheen" and not compat.principled_is_layered(self.version):
                continue  # 3.x's sheen is rendered (_principled_3x)
            value = constant_of(logical, neutral)
            if abs(value - neutral) > 1e-6:
                self.note(node, "%s %.3g: %s" % (socket_name, value, what))
        # 4.0+: Specular Tint colours the dielectric layer's reflection
        # (Cycles' dielectric tint Fresnel), the coat's reflection_tint_rgb.
        specular_tint = (1.0, 1.0, 1.0)
        tint_socket = node.inputs.get(names.get("specular_tint") or "")
        if tint_socket is not None and compat.principled_is_layered(self.version) and \
                tint_socket.type == "RGBA":
            specular_tint = self.colour01(node, constant_of("specular_tint", (1.0, 1.0, 1.0),
                                                            colour=True), "Specular Tint")
        normal = self.set_normal(node, names.get("normal"))
        # The coat's own normal: Coat Normal (3.x Clearcoat Normal) when
        # linked, else the interpolated normal, not the base's map (Cycles).
        coat_normal = None
        coat_socket = node.inputs.get(names.get("coat_normal") or "")
        if coat_socket is not None and _link_source(coat_socket) is not None:
            coat_normal = self.compiler.socket_value(coat_socket, compile.VECTOR, self.context)
            if coat_normal.is_constant:
                coat_normal = None
        # Anisotropic and its rotation (both Principled versions): Cycles'
        # aspect sqrt(1 - 0.9 a), alpha_x = alpha / aspect along the
        # tangent, on the specular and metallic lobes.
        anisotropic = min(1.0, max(0.0, constant_of("anisotropic", 0.0)))
        aspect = (1.0 - 0.9 * anisotropic) ** 0.5
        rotation = constant_of("anisotropic_rotation", 0.0) if names.get(
            "anisotropic_rotation") else 0.0

        def anisotropic_lobe(fields):
            if anisotropic > 0.0 and not (alpha.is_constant and alpha.scalar <= 0.0):
                self.anisotropy(node, fields, aspect, rotation, names.get("tangent") or "Tangent")
            return fields

        diffuse_colour = base
        if names.get("subsurface_color"):
            subsurface = self.factor_input(node, names["subsurface"], 0.0)
            other = self.input(node, names["subsurface_color"], base.rgb if base.is_constant
                               else DEFAULT_GREY, C)
            if subsurface.is_constant and subsurface.scalar == 0.0 and not base.is_constant:
                pass  # no blend: the diffuse colour is Base Color
            elif base.is_constant and subsurface.is_constant and other.is_constant:
                diffuse_colour = compile.constant(C, self.colour01(
                    node, compat.principled_diffuse_color(
                        {"base_color": base.rgb, "subsurface": subsurface.scalar,
                         "subsurface_color": other.rgb}, self.version), "the diffuse colour"))
            else:
                # Cycles 3.x: mix(Base Color, Subsurface Color, Subsurface).
                diffuse_colour = self.compiler.mix_linear(base, other, subsurface, C)
        alpha = self.alpha_of(roughness)
        if not compat.principled_is_layered(self.version):
            spec = self._principled_3x(node, names, base, diffuse_colour, metallic, transmission,
                                       transmission_roughness, alpha, ior, coat_weight,
                                       normal, coat_normal, anisotropic_lobe)
            return self._principled_closure(spec, emission_colour, emission_strength,
                                            alpha_value)
        if not transmission.is_constant or (transmission.scalar > 0.0
                                            and not (metallic.is_constant
                                                     and metallic.scalar >= 1.0)):
            self.multiscatter(node, self.alpha_of(transmission_roughness), "transmission")
        f0 = compat.principled_dielectric_f0({"specular": specular, "ior": ior}, self.version)
        dielectric = _with_normal(_lambert(diffuse_colour), normal)
        if f0 > 1e-6:
            # Cycles 4's layering: the diffuse keeps 1 - E(wo) of the light
            # (closure_layering_weight), which the library's coat_layering 1
            # is.
            fields = {"ior": self.ior(node, ior_from_f0(f0), "specular index"),
                      "coat_layering": 1, "reflection_tint_rgb": tuple(specular_tint)}
            _set_field(fields, "roughness", alpha)
            dielectric = _with_normal(("coat", anisotropic_lobe(fields), dielectric, None),
                                      normal)
        metal_fields = {"fresnel_schlick": 1, "multiscatter": _multiscatter(node)}
        _set_field(metal_fields, "color_rgb", base)
        _set_field(metal_fields, "roughness", alpha)
        metal = _with_normal(("conductor", anisotropic_lobe(metal_fields), None, None), normal)
        glass_weight = self.mul(self.sub(_OPAQUE, metallic), transmission)
        opaque_weight = self.sub(_OPAQUE, glass_weight)
        opaque = (_mix(dielectric, metal, self.div(metallic, opaque_weight))
                  if not opaque_weight.is_constant or opaque_weight.scalar > 1e-9 else None)

        if not coat_weight.is_constant or coat_weight.scalar > 0.0:
            coat_ior = (constant_of("coat_ior", _COAT_IOR_3X) if names.get("coat_ior")
                        else _COAT_IOR_3X)
            coat_tint = (self.colour_input(node, names["coat_tint"], (1.0, 1.0, 1.0))
                         if names.get("coat_tint") else compile.constant(C, (1.0, 1.0, 1.0)))
            coat_alpha = self.alpha_of(self.input(node, names["coat_roughness"], 0.03, F))
            if opaque is not None:
                fields = {"ior": self.ior(node, coat_ior, "coat IOR"), "coat_layering": 1}
                _set_field(fields, "roughness", coat_alpha)
                _set_field(fields, "tint_rgb", coat_tint)
                opaque = _mix(opaque, _with_normal(("coat", fields, opaque, None), coat_normal),
                              coat_weight)
            if not glass_weight.is_constant or glass_weight.scalar > 1e-9:
                self.note(node, "the coat is not applied over the transmitting part "
                          "(the library's coat needs an opaque base)")

        spec = opaque
        if not glass_weight.is_constant or glass_weight.scalar > 1e-9:
            fields = {"ior": self.ior(node, ior)}
            _set_field(fields, "roughness", self.alpha_of(transmission_roughness))
            _set_field(fields, "tint_rgb", base)
            glass = _with_normal(("dielectric", fields, None, None), normal)
            spec = glass if opaque is None else _mix(opaque, glass, glass_weight)
        return self._principled_closure(spec, emission_colour, emission_strength, alpha_value)

    def _principled_closure(self, spec, emission_colour, emission_strength, alpha_value):
        """The Principled's closure from its BSDF tree, its emission and its
        alpha."""
        F, C = compile.FLOAT, compile.COLOR
        emission = self._radiance(emission_colour, emission_strength)
        # Alpha: Cycles mixes the whole closure (emission too) with a
        # Transparent BSDF by 1 - alpha (svm_node_closure_bsdf, Principled).
        # Constant or varying, it is the material's coverage: the library
        # passes its holes stochastically (the emission with them), and its
        # shadow rays keep 1 - alpha of the light, as Cycles' transparent
        # shadows do (a mix with a transparent sheet would block them).
        if alpha_value.is_constant and alpha_value.scalar >= 1.0:
            return _Closure(spec, emission)
        return _Closure(spec, emission, alpha_value)


    def _principled_3x(self, node, names, base, diffuse_colour, metallic, transmission,
                       transmission_roughness, alpha, ior, coat_weight, normal, coat_normal,
                       anisotropic_lobe):
        """Cycles 3.x's Principled BSDF (kernel/svm/closure.h,
        CLOSURE_BSDF_PRINCIPLED_ID, Blender before 4.0), whose lobes are
        added, not layered: the principled diffuse (with its
        retro-reflection) of Base Color x (1 - Metallic)(1 - Transmission),
        plus x (1 - Transmission) a GGX specular whose colour runs from
        cspec0 = mix(0.08 Specular tint, Base Color, Metallic) at normal
        incidence to white (interpolate_fresnel_color, index
        2 / (1 - sqrt(0.08 Specular)) - 1), plus 0.25 Clearcoat x a GGX
        clear coat (cspec0 0.04, index 1.5), plus (1 - Metallic)
        Transmission x glass. Multiscatter GGX where the node asks for it
        (Cycles 3.x uses it above roughness 0.075 only)."""
        F, C = compile.FLOAT, compile.COLOR
        one = _OPAQUE
        specular = self.value(node, names.get("specular"), 0.5, label=names.get("specular"))
        specular = min(1.0, max(0.0, specular))
        tint = self.value(node, names.get("specular_tint"), 0.0,
                          label=names.get("specular_tint")) if names.get("specular_tint") else 0.0
        tint = min(1.0, max(0.0, float(tint)))
        diffuse_weight = self.mul(self.sub(one, metallic), self.sub(one, transmission))
        if diffuse_colour.is_constant and diffuse_weight.is_constant:
            diffuse_rgb = compile.constant(C, tuple(c * diffuse_weight.scalar
                                                    for c in diffuse_colour.rgb))
        else:
            diffuse_rgb = self.compiler.scale_colour(diffuse_colour, diffuse_weight)
        fields = {}
        _set_field(fields, "color_rgb", diffuse_rgb)
        _set_field(fields, "roughness", alpha)
        tree = _with_normal(("disney-diffuse", fields, None, None), normal)

        # The sheen: Sheen x (1 - Metallic)(1 - Transmission) x a lobe of
        # mix(white, Base Color / its luminance, Sheen Tint), added.
        sheen = min(1.0, max(0.0, self.value(node, names.get("sheen"), 0.0,
                                             label=names.get("sheen"))))
        if sheen > 0.0:
            sheen_tint = min(1.0, max(0.0, self.value(node, names.get("sheen_tint"), 0.5,
                                                      label=names.get("sheen_tint"))))
            hue = (1.0, 1.0, 1.0)
            if sheen_tint > 0.0 and base.is_constant:
                r, g, b = base.rgb[:3]
                lum = 0.3 * r + 0.6 * g + 0.1 * b
                hue = tuple(c / lum for c in (r, g, b)) if lum > 0.0 else hue
            elif sheen_tint > 0.0:
                self.note(node, "Sheen Tint with a varying Base Color rendered untinted")
            colour = tuple((1.0 - sheen_tint) + h * sheen_tint for h in hue)
            # The library's colours are in [0, 1]: the largest channel goes
            # into the add's weight.
            top = max(colour)
            weight = self.mul(compile.constant(F, sheen * top), diffuse_weight)
            tree = _add(tree, _with_normal(("sheen-3x", {"color_rgb": tuple(
                c / top for c in colour)}, None, None), normal), weight)

        # The specular lobe's colour at normal incidence.
        if tint > 0.0:
            if base.is_constant:
                r, g, b = base.rgb[:3]
                lum = 0.3 * r + 0.6 * g + 0.1 * b
                hue = tuple(c / lum for c in (r, g, b)) if lum > 0.0 else (1.0, 1.0, 1.0)
                tint_rgb = tuple((1.0 - tint) + h * tint for h in hue)
            else:
                self.note(node, "Specular Tint with a varying Base Color rendered untinted")
                tint_rgb = (1.0, 1.0, 1.0)
        else:
            tint_rgb = (1.0, 1.0, 1.0)
        dielectric_spec = compile.constant(C, tuple(min(1.0, specular * 0.08 * t)
                                                    for t in tint_rgb))
        if metallic.is_constant and base.is_constant:
            m = metallic.scalar
            cspec0 = compile.constant(C, tuple((1.0 - m) * d + m * b for d, b in
                                               zip(dielectric_spec.rgb, base.rgb)))
        else:
            cspec0 = self.compiler.mix_linear(dielectric_spec, base, metallic, C)
        has_specular = specular > 0.0 or not metallic.is_constant or metallic.scalar > 0.0
        specular_weight = self.sub(one, transmission)
        if has_specular and (not specular_weight.is_constant or specular_weight.scalar > 0.0):
            index = 2.0 / (1.0 - (0.08 * max(specular, 1e-6)) ** 0.5) - 1.0
            # Cycles 3.x's Multiscatter GGX is a random walk (Heitz 2016)
            # whose lobe shape the library's energy compensation does not
            # follow: under a sun it renders darker than its own single
            # scattering where the compensation renders brighter
            # (tests/blender/test_principled_versions.py). Single
            # scattering, which matches Cycles 3.x's GGX, is kept, noted.
            self.multiscatter(node, alpha, "specular lobe (Cycles 3.x's random walk)")
            fields = {"fresnel_schlick": native.FRESNEL_MODELS["principled-3x"],
                      "ior": self.ior(node, index, "specular index")}
            _set_field(fields, "color_rgb", cspec0)
            _set_field(fields, "roughness", alpha)
            tree = _add(tree, _with_normal(("conductor", anisotropic_lobe(fields), None, None),
                                           normal), specular_weight)

        if not coat_weight.is_constant or coat_weight.scalar > 0.0:
            coat_alpha = self.alpha_of(self.input(node, names["coat_roughness"], 0.03, F))
            fields = {"fresnel_schlick": native.FRESNEL_MODELS["principled-3x"], "ior": 1.5,
                      "color_rgb": (0.04, 0.04, 0.04)}
            _set_field(fields, "roughness", coat_alpha)
            tree = _add(tree, _with_normal(("conductor", fields, None, None), coat_normal),
                        self.mul(compile.constant(F, 0.25), coat_weight))

        glass_weight = self.mul(self.sub(one, metallic), transmission)
        if not glass_weight.is_constant or glass_weight.scalar > 1e-9:
            self.multiscatter(node, self.alpha_of(transmission_roughness), "transmission")
            fields = {"ior": self.ior(node, ior)}
            _set_field(fields, "roughness", self.alpha_of(transmission_roughness))
            _set_field(fields, "tint_rgb", base)
            tree = _add(tree, _with_normal(("dielectric", fields, None, None), normal),
                        glass_weight)
        return tree


def _with_normal(spec, normal):
    """A lobe's spec marked with its BSDF's normal (a VECTOR Value, or None
    for the interpolated one), which _resolve_normals turns into its own
    normal where it differs from the root's."""
    kind, fields, base, second = spec
    return (kind, dict(fields, _normal=normal), base, second)


def _resolve_normals(spec, root, interpolated):
    """The spec without _normal marks: a lobe whose normal is not the
    root's (`root`, a Value or None) reads its own (node_normal_input; the
    interpolated normal from `interpolated()` for an unlinked one)."""
    if spec is None:
        return None
    kind, fields, base, second = spec
    if "_normal" in fields:
        fields = dict(fields)
        own = fields.pop("_normal")
        if own is not None and (root is None or own.register != root.register):
            fields["node_normal_input"] = own.register
        elif own is None and root is not None:
            fields["node_normal_input"] = interpolated().register
    return (kind, fields, _resolve_normals(base, root, interpolated),
            _resolve_normals(second, root, interpolated))


def _multiscatter(node):
    """1 for a node whose distribution is Cycles' Multiscatter GGX."""
    return 1 if getattr(node, "distribution", None) == "MULTI_GGX" else 0


def _add(first, second, weight):
    """first + weight x second (the library's ADD), the weight a number or a
    compile.Value (varying: the add's mix_weight_input)."""
    if isinstance(weight, compile.Value):
        if not weight.is_constant:
            return ("add", {"mix_weight_input": weight.register}, first, second)
        weight = weight.scalar
    if weight <= 1e-9:
        return first
    return ("add", {"mix_weight": float(min(_MAX_ADD_SCALE, weight))}, first, second)


# The library's largest ADD scale (sunlit.h, mix_weight).
_MAX_ADD_SCALE = 16.0


# (logical input, value at which it has no effect, what Sunlit does instead)
_PRINCIPLED_IGNORED = (
    ("subsurface", 0.0, "subsurface scattering is rendered as diffuse"),
    ("sheen", 0.0, "sheen is not rendered"),
    ("thin_film_thickness", 0.0, "thin-film interference is not rendered"),
    ("diffuse_roughness", 0.0, "rendered as Lambert"),
)

# Black and scattering nothing: the library's EMISSION type with no
# emission (an unconnected shader socket in Cycles).
_BLACK = ("emission", {}, None, None)
# Blender's Holdout shader: the library's HOLDOUT type (black to every
# ray; where the camera sees it, its weight leaves the pixel's alpha).
_HOLDOUT = ("holdout", {}, None, None)


def _lambert(colour):
    """A Lambert of a colour (a tuple, or a compile.Value)."""
    if not isinstance(colour, compile.Value):
        return ("lambert", {"color_rgb": tuple(colour)}, None, None)
    fields = {}
    _set_field(fields, "color_rgb", colour)
    return ("lambert", fields, None, None)


# A Transparent BSDF: the library's thin glass at the smallest index it takes,
# whose reflectance 2F/(1 + F), F = ((n - 1)/(n + 1))^2 = 2.5e-7 at normal
# incidence, leaves light going straight through, tinted.
_TRANSPARENT_IOR = _MIN_IOR


def _transparent(colour):
    return ("thin-glass", {"ior": _TRANSPARENT_IOR, "tint_rgb": tuple(colour)}, None, None)


def _mix(first, second, weight):
    """(1 - weight) first + weight second, with the trivial ends folded; a
    weight that varies (a compile.Value register) is the mix's
    mix_weight_input."""
    if isinstance(weight, compile.Value):
        if not weight.is_constant:
            return ("mix", {"mix_weight_input": weight.register}, first, second)
        weight = weight.scalar
    if weight <= 1e-9:
        return first
    if weight >= 1.0 - 1e-9:
        return second
    return ("mix", {"mix_weight": float(weight)}, first, second)


def _active_output(tree):
    """The Material Output that Cycles would use: the active one for target
    ALL or CYCLES (ShaderNodeTree.get_output_node), else any."""
    if tree is None:
        return None
    try:
        output = tree.get_output_node("CYCLES")
    except (AttributeError, TypeError):
        output = None
    if output is None:
        outputs = [n for n in tree.nodes if n.bl_idname == "ShaderNodeOutputMaterial"
                   and getattr(n, "target", "ALL") in ("ALL", "CYCLES")]
        active = [n for n in outputs if getattr(n, "is_active_output", False)]
        output = (active or outputs or [None])[0]
    return output


# Built materials by their spec: a library material is immutable and may be
# shared by scenes (each retains it), and building one costs up to ~10 ms (a
# rough coat tabulates its albedo at create), so a re-export (the viewport
# restarts on every edit) reuses what an unchanged node tree gave before.
_BUILT_LIMIT = 256
_built = collections.OrderedDict()


def _spec_key(spec):
    kind, fields, base, second = spec
    return (kind, tuple(sorted(fields.items())),
            _spec_key(base) if base is not None else None,
            _spec_key(second) if second is not None else None)


def build_material(spec, emission=(0.0, 0.0, 0.0)):
    """A native.Material from a spec tree (shared with earlier calls for an
    equal spec); emission goes on the root (the library takes a material's
    emission from its top node only)."""
    key = (_spec_key(spec), tuple(float(c) for c in emission))
    with _lock:
        material = _built.get(key)
        if material is None:
            material = _build(spec, emission)
            _built[key] = material
            while len(_built) > _BUILT_LIMIT:
                _built.popitem(last=False)
        else:
            _built.move_to_end(key)
        return material


def _build(spec, emission=(0.0, 0.0, 0.0)):
    kind, fields, base, second = spec
    fields = dict(fields)
    if base is not None:
        fields["base"] = _build(base)
    if second is not None:
        fields["second"] = _build(second)
    if any(c > 0.0 for c in emission):
        fields["emission_rgb"] = tuple(emission)
        # Cycles' Emission lights both sides of a surface.
        fields["emission_two_sided"] = 1
    return native.Material(kind, **fields)


class MaterialBuild:
    """What an AUTO material maps to: the spec tree (the root's fields
    holding the shading program and its normal, coverage and emission
    registers when its graphs vary over the surface), the constant
    emission, the warnings, and the mesh attributes its program reads
    ((name, "generic" or "tangent"): UV maps, their tangents, colour
    attributes) that the meshes using it must provide."""

    def __init__(self, spec, emission, warnings, attributes=frozenset()):
        self.spec, self.emission, self.warnings = spec, emission, warnings
        self.attributes = frozenset(attributes)


def compile_material(material, blender_version=None):
    """The MaterialBuild of an AUTO material: its node tree, or without
    one its viewport colour as a Lambert (what Cycles renders)."""
    builder = _Builder(material, blender_version)
    if not compat.material_uses_nodes(material):
        colour = builder.colour01(None, tuple(material.diffuse_color)[:3], "Viewport colour")
        return MaterialBuild(_lambert(colour), (0.0, 0.0, 0.0), builder.warnings())
    try:
        closure = builder.surface()
    except compile.CompileError as error:
        # Too large a program: the inputs' own values, as before graphs
        # were compiled.
        builder = _Builder(material, blender_version)
        builder.compiler.disabled = True
        closure = builder.surface()
        builder.note(None, "%s: rendered with the inputs' own values" % error)
    spec = closure.spec
    if _depth(spec) > _MAX_DEPTH:
        spec = _limit_depth(spec, _MAX_DEPTH)
        builder.note(None, "the node tree nests deeper than the library's %d levels of "
                     "mixes and coats: the lighter branch of the deepest ones is dropped"
                     % _MAX_DEPTH)
    interpolated = []

    def interpolated_normal():
        if not interpolated:
            interpolated.append(builder.compiler.hit("normal"))
        return interpolated[0]

    spec = _resolve_normals(spec, builder.normal, interpolated_normal)
    emission = (0.0, 0.0, 0.0)
    root = {}
    if closure.emission.is_constant:
        emission = tuple(closure.emission.rgb)
    else:
        root["emission_input"] = closure.emission.register
        root["emission_two_sided"] = 1  # Cycles' Emission lights both sides
    coverage = closure.coverage
    if not coverage.is_constant or coverage.scalar < 1.0:
        root["alpha_input"] = builder.compiler.register_of(coverage)
    if builder.normal is not None:
        root["normal_input"] = builder.normal.register
        # Cycles shadows diffuse light under a bent normal against the true
        # surface (the bump terminator): 3.x with Chiang et al. 2019, 4.0+
        # with Estevez et al. 2019 (the library's bump_shadowing 1 and 2).
        root["bump_shadowing"] = 2 if compat.principled_is_layered(builder.version) else 1
    attributes = frozenset()
    if root or _reads_registers(spec):
        root["shader"] = _cached_shader(builder.compiler)
        kind, fields, base, second = spec
        spec = (kind, dict(fields, **root), base, second)
        attributes = builder.compiler.attributes_needed
    return MaterialBuild(spec, emission, builder.warnings(), attributes)


def spec_from_material(material, blender_version=None):
    """(spec, emission, warnings) of an AUTO material (compile_material)."""
    build = compile_material(material, blender_version)
    return build.spec, build.emission, build.warnings


def _reads_registers(spec):
    kind, fields, base, second = spec
    return (any(name.endswith("_input") for name in fields)
            or any(child is not None and _reads_registers(child) for child in (base, second)))


# Compiled programs by their ops, textures, attribute names and data: an
# unchanged node tree gives the same native.Shader, so the material built
# from it (keyed by its fields, the shader among them) is reused too.
_SHADER_LIMIT = 64
_shaders = collections.OrderedDict()


def _cached_shader(compiler):
    key = compiler.program_key()
    with _lock:
        shader = _shaders.get(key)
        if shader is None:
            shader = compiler.shader()
            _shaders[key] = shader
            while len(_shaders) > _SHADER_LIMIT:
                _shaders.popitem(last=False)
        else:
            _shaders.move_to_end(key)
        return shader


# The library's limit on nested materials (native/src/material/api.c,
# MAX_DEPTH): a leaf is 1 level, a mix or coat one more than its deepest
# child.
_MAX_DEPTH = 8


def _depth(spec):
    _, _, base, second = spec
    children = [c for c in (base, second) if c is not None]
    return 1 + max((_depth(c) for c in children), default=0)


def _limit_depth(spec, budget):
    """The spec cut to `budget` levels: where no level is left for
    children, a mix keeps its heavier side and a coat its base (the nearest
    material that fits)."""
    kind, fields, base, second = spec
    if base is None:
        return spec
    if budget <= 1:
        keep = second if kind == "mix" and fields.get("mix_weight", 0.5) >= 0.5 else base
        return _limit_depth(keep, budget)
    return (kind, fields, _limit_depth(base, budget - 1),
            _limit_depth(second, budget - 1) if second is not None else None)


class MaterialCache:
    """Blender materials added to one native.Scene, each once per render.

    material_index(scene, blender_material) -> int; None (an empty slot)
    gives the default grey Lambert. `warnings` lists what was approximated,
    each text once, naming the material and the node. Raises MaterialError
    for a material that cannot be built (the engine reports it)."""

    def __init__(self):
        self.warnings = []
        self._seen_warnings = set()
        self._indices = {}
        self._scene = None
        # Library material index -> the mesh attributes its program reads.
        self._attributes = {}
        self._last_attributes = frozenset()
        # Library material index -> its Blender material's pass index, and
        # its name (Cryptomatte Material; "" for the default material).
        self.pass_indices = {}
        self.names = {}

    def _warn(self, text):
        if text not in self._seen_warnings:
            self._seen_warnings.add(text)
            self.warnings.append(text)

    def material_index(self, scene, blender_material):
        if scene is not self._scene:
            self._scene, self._indices, self.pass_indices, self.names = scene, {}, {}, {}
        key = _material_key(blender_material)
        index = self._indices.get(key)
        if index is None:
            native_material = self.native_material(blender_material)
            index = scene.add_material(native_material)
            self._indices[key] = index
            self._attributes[index] = self._last_attributes
            # Material > Settings > Pass Index, for the IndexMA pass.
            self.pass_indices[index] = int(getattr(blender_material, "pass_index", 0) or 0)
            self.names[index] = blender_material.name if blender_material is not None else ""
        return index

    def attributes(self, index):
        """The mesh attributes ((name, "generic" or "tangent")) that the
        library material `index` of the current scene reads."""
        return self._attributes.get(index, frozenset())

    def native_material(self, blender_material):
        """The native.Material of a Blender material (None: default grey)."""
        if blender_material is None:
            return native.Material("lambert", color_rgb=DEFAULT_GREY)
        self._last_attributes = frozenset()
        material = getattr(blender_material, "original", None) or blender_material
        settings = getattr(material, "sunlit", None)
        kind = settings.kind if settings is not None else "AUTO"
        if kind == "TABULAR":
            return native.Material("table", table=_brdf_file_table(material, settings))
        if kind == "CAR_PAINT":
            return native.Material("table", table=_car_paint_table(material, settings))
        build = compile_material(material)
        for text in build.warnings:
            self._warn(text)
        self._last_attributes = build.attributes
        try:
            return build_material(build.spec, build.emission)
        except (native.SunlitError, ValueError) as error:
            raise MaterialError("material '%s' cannot be built: %s"
                                % (material.name, error)) from None


def _material_key(blender_material):
    if blender_material is None:
        return None
    material = getattr(blender_material, "original", None) or blender_material
    try:
        return material.as_pointer()
    except AttributeError:
        return id(material)
