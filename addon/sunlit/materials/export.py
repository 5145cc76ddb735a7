"""Blender materials -> the library's materials (docs/addon.md, "Materials").

MaterialCache.material_index(scene, blender_material) adds each Blender
material to a native.Scene once per render and returns its index. What a
material becomes depends on material.sunlit.kind:

- AUTO: the node tree feeding the active Material Output's Surface is mapped
  node by node to the nearest library material (Principled, Diffuse,
  Glossy/Anisotropic, Glass, Emission, Mix Shader); what has no exact
  counterpart is approximated with ONE warning per material and node.
- TABULAR: a measured BRDF table read from a DDR or MERL file.
- CAR_PAINT: the library's layered car-paint model baked into a table with
  the parameters of `sunlit brdf bake car-paint`.

Tables are loaded or baked once and kept in a module-level cache across
renders, keyed by (file, mtime, size, resolution) or by the bake's
parameters, so an edited file is read again and an unchanged one never.

The add-on stays thin: this module only reads node sockets and hands
numbers to native.Material; image means are taken with foreach_get into
numpy, never a Python loop per pixel.
"""

import collections
import os
import threading

import bpy
import numpy as np

from .. import compat, native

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


# ---- image means (texture-driven inputs) ----

_image_means = {}


def _srgb_to_linear(values):
    """IEC 61966-2-1 sRGB decoding (the transfer function Blender applies
    to 8-bit sRGB images), elementwise on a numpy array."""
    return np.where(values <= 0.04045, values / 12.92, ((values + 0.055) / 1.055) ** 2.4)


def image_mean_rgb(image):
    """The mean linear RGB of an image's pixels, or None when it has none.
    One foreach_get into a numpy buffer; cached per image (name, file,
    size) unless the image is being painted."""
    key = (image.name_full, image.filepath_raw, tuple(image.size), image.source)
    if not image.is_dirty and key in _image_means:
        return _image_means[key]
    count = len(image.pixels)
    channels = max(1, image.channels)
    if count == 0 or count % channels:
        return None
    pixels = np.empty(count, dtype=np.float32)
    image.pixels.foreach_get(pixels)
    pixels = pixels.reshape(-1, channels)
    rgb = pixels[:, :3] if channels >= 3 else np.repeat(pixels[:, :1], 3, axis=1)
    # Float images hold scene-linear values; byte images hold their colour
    # space's encoding, which for 'sRGB' is decoded here (other spaces, such
    # as Non-Color data, are taken as they are). A byte image has only 256
    # levels: the mean of the decoded values is a histogram of the levels
    # times the decoded level (one bincount per channel, no pow per pixel).
    if not image.is_float and image.colorspace_settings.name == "sRGB":
        levels = np.rint(rgb * 255.0).astype(np.intp)
        np.clip(levels, 0, 255, out=levels)
        decoded = _srgb_to_linear(np.arange(256) / 255.0)
        mean = tuple(float(np.bincount(levels[:, c], minlength=256) @ decoded / len(levels))
                     for c in range(3))
    else:
        mean = tuple(float(c) for c in rgb.mean(axis=0, dtype=np.float64))
    if not image.is_dirty:
        _image_means[key] = mean
    return mean


# ---- reading node sockets ----

def _link_source(socket):
    """(node, output socket) feeding an input socket, through Reroute
    nodes, or None when it is unlinked (or fed by a muted link or by a
    Reroute that leads nowhere)."""
    seen = 0
    while socket is not None and socket.is_linked and seen < 64:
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


def _luminance(rgb):
    # Rec.709 weights: Blender converts a colour to a float this way in
    # scene-linear (its default colour management).
    return 0.2126 * rgb[0] + 0.7152 * rgb[1] + 0.0722 * rgb[2]


class _Builder:
    """Maps one Blender material's node tree; collects notes per node (one
    warning per node in the end)."""

    def __init__(self, material, blender_version=None):
        self.material = material
        self.version = blender_version
        self.notes = collections.OrderedDict()  # node name -> [text]

    def note(self, node, text):
        name = node.name if node is not None else ""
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

    def value(self, node, socket_name, default, colour=False, label=None):
        """An input's value: its default, or for a linked input the mean of
        the image texture feeding it or, failing that, its default value,
        with a note either way."""
        socket = node.inputs.get(socket_name) if socket_name else None
        if socket is None:
            return default
        own = socket.default_value
        own = tuple(float(c) for c in own)[:3] if colour else float(own)
        source = _link_source(socket)
        if source is None:
            return own
        from_node, from_socket = source
        label = label or socket_name
        if from_node.bl_idname == "ShaderNodeTexImage" and from_node.image is not None:
            mean = image_mean_rgb(from_node.image)
            if mean is not None:
                if from_socket.name == "Alpha":
                    value = None  # the alpha channel's mean is not kept; rare
                elif colour:
                    value = mean
                else:
                    value = _luminance(mean)
                if value is not None:
                    self.note(node, "%s is driven by image '%s': its mean %s used"
                              % (label, from_node.image.name,
                                 "(%.3g, %.3g, %.3g)" % value if colour else "%.3g" % value))
                    return value
        self.note(node, "%s is driven by node '%s' (%s), which Sunlit does not evaluate: "
                  "the input's own value %s used"
                  % (label, from_node.name, from_node.bl_idname,
                     "(%.3g, %.3g, %.3g)" % own if colour else "%.3g" % own))
        return own

    def colour01(self, node, rgb, label):
        clamped = tuple(min(1.0, max(0.0, c)) for c in rgb)
        if clamped != tuple(rgb):
            self.note(node, "%s (%.3g, %.3g, %.3g) clamped to [0, 1]" % ((label,) + tuple(rgb)))
        return clamped

    def ior(self, node, value, label="IOR"):
        clamped = min(_MAX_IOR, max(_MIN_IOR, value))
        if abs(clamped - value) > 1e-6:
            self.note(node, "%s %.4g outside the library's (1, 4]: %.4g used"
                      % (label, value, clamped))
        return clamped

    def multiscatter(self, node, alpha, lobe):
        """Note Cycles' Multiscatter GGX rendered single-scattering where
        that loses more than 2 % (alpha > ~0.15)."""
        if getattr(node, "distribution", None) != "MULTI_GGX" or alpha <= 0.0:
            return
        kept = single_scatter_albedo(alpha)
        if kept < 0.98:
            self.note(node, "Multiscatter GGX rendered single-scattering: the %s keeps "
                      "%.0f %% of a white lobe's energy at this roughness" % (lobe, 100 * kept))

    # -- shaders: each returns (spec, emission rgb) --
    # A spec is a plain tuple tree (kind, {fields}, base, second), turned
    # into native.Material at the end (children are copied by the library).

    def surface(self):
        tree = self.material.node_tree
        output = _active_output(tree)
        if output is None:
            self.note(None, "no Material Output node: rendered black, as Cycles does")
            return _BLACK, (0.0, 0.0, 0.0)
        surface = output.inputs.get("Surface") if hasattr(output.inputs, "get") else None
        return self.shader(surface, output)

    def shader(self, socket, consumer, depth=0):
        source = _link_source(socket) if socket is not None else None
        if source is None:
            # An unconnected shader input is black in Cycles (no closure).
            return _BLACK, (0.0, 0.0, 0.0)
        node = source[0]
        if depth > 32:  # a guard only: spec_from_material limits the depth
            self.note(node, "shader nodes nest too deep: rendered grey Lambert")
            return _lambert(DEFAULT_GREY), (0.0, 0.0, 0.0)
        kind = node.bl_idname
        if node.mute:
            self.note(node, "the node is muted: rendered black")
            return _BLACK, (0.0, 0.0, 0.0)
        if kind == "ShaderNodeBsdfPrincipled":
            return self.principled(node)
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
            return self.add(node, depth)
        if kind == "ShaderNodeBsdfTransparent":
            return self.transparent(node)
        return self.unsupported(node)

    def diffuse(self, node):
        colour = self.colour01(node, self.value(node, "Color", DEFAULT_GREY, colour=True),
                               "Color")
        roughness = self.value(node, "Roughness", 0.0)
        if roughness > 0.0:
            self.note(node, "Oren-Nayar roughness %.3g rendered as Lambert" % roughness)
        return _lambert(colour), (0.0, 0.0, 0.0)

    def glossy(self, node):
        colour = self.colour01(node, self.value(node, "Color", DEFAULT_GREY, colour=True),
                               "Color")
        alpha = ggx_alpha(self.value(node, "Roughness", 0.5))
        if getattr(node, "distribution", "GGX") == "SHARP":
            alpha = 0.0
        elif getattr(node, "distribution", "GGX") not in ("GGX", "MULTI_GGX"):
            self.note(node, "distribution %s rendered as GGX" % node.distribution)
        self.multiscatter(node, alpha, "glossy lobe")
        anisotropy = self.value(node, "Anisotropy", 0.0)
        if anisotropy != 0.0:
            self.note(node, "Anisotropy %.3g rendered isotropic" % anisotropy)
        # Cycles' Glossy has no Fresnel (its colour scales the lobe); the
        # nearest library lobe is a conductor with Schlick's Fresnel of
        # F0 = the colour: equal at and near normal incidence, brighter
        # towards grazing, exact for white.
        return (("conductor", {"fresnel_schlick": 1, "color_rgb": colour,
                               "roughness": alpha}, None, None), (0.0, 0.0, 0.0))

    def glass(self, node):
        colour = self.colour01(node, self.value(node, "Color", (1.0, 1.0, 1.0), colour=True),
                               "Color")
        alpha = ggx_alpha(self.value(node, "Roughness", 0.0))
        if getattr(node, "distribution", "GGX") == "SHARP":
            alpha = 0.0
        elif getattr(node, "distribution", "GGX") not in ("GGX", "MULTI_GGX"):
            self.note(node, "distribution %s rendered as GGX" % node.distribution)
        self.multiscatter(node, alpha, "glass")
        if any(abs(c - 1.0) > 1e-6 for c in colour):
            # Cycles' Glass colour scales reflection and refraction alike;
            # the library's dielectric tints the refracted light only.
            self.note(node, "Color tints the refraction only (Cycles tints the reflection "
                      "too)")
        ior = self.ior(node, self.value(node, "IOR", 1.5))
        return (("dielectric", {"ior": ior, "roughness": alpha, "tint_rgb": colour},
                 None, None), (0.0, 0.0, 0.0))

    def emission(self, node):
        colour = self.value(node, "Color", (1.0, 1.0, 1.0), colour=True)
        strength = self.value(node, "Strength", 1.0)
        # Blender's Emission: radiance = colour x strength (W/(m^2 sr) per
        # unit, the same unit the library's emission_rgb carries).
        return _BLACK, tuple(max(0.0, c * strength) for c in colour)

    def mix(self, node, depth):
        factor = compat.mix_shader_factor_input(node)
        weight = min(1.0, max(0.0, self.value(node, factor.name, 0.5, label="Factor")))
        first, e1 = self.shader(node.inputs[1], node, depth + 1)
        second, e2 = self.shader(node.inputs[2], node, depth + 1)
        emission = tuple((1.0 - weight) * a + weight * b for a, b in zip(e1, e2))
        return _mix(first, second, weight), emission

    def add(self, node, depth):
        first, e1 = self.shader(node.inputs[0], node, depth + 1)
        second, e2 = self.shader(node.inputs[1], node, depth + 1)
        self.note(node, "Add Shader rendered as an equal mix of its shaders (their "
                  "scattering halved; emission summed)")
        return _mix(first, second, 0.5), tuple(a + b for a, b in zip(e1, e2))

    def transparent(self, node):
        colour = self.colour01(node, self.value(node, "Color", (1.0, 1.0, 1.0), colour=True),
                               "Color")
        return _transparent(colour), (0.0, 0.0, 0.0)

    def unsupported(self, node):
        colour = DEFAULT_GREY
        for name in ("Color", "Base Color"):
            if node.inputs.get(name) is not None and \
                    getattr(node.inputs[name], "type", "RGBA") == "RGBA":
                colour = self.colour01(node, self.value(node, name, DEFAULT_GREY,
                                                        colour=True), name)
                break
        self.note(node, "%s is not supported: rendered as a Lambert of colour "
                  "(%.3g, %.3g, %.3g)" % ((node.bl_idname,) + tuple(colour)))
        return _lambert(colour), (0.0, 0.0, 0.0)

    def principled(self, node, names=None):
        """Principled BSDF (either naming; see compat.principled_socket_names)
        -> coat(dielectric F0) over Lambert, mixed with a Schlick conductor
        by Metallic and with a dielectric by Transmission, under an optional
        clear coat; see docs/addon.md, "Materials"."""
        names = names or compat.principled_socket_names(self.version)

        def get(logical, default, colour=False):
            return self.value(node, names.get(logical), default, colour=colour,
                              label=names.get(logical))

        base = self.colour01(node, get("base_color", DEFAULT_GREY, colour=True),
                             names["base_color"])
        metallic = min(1.0, max(0.0, get("metallic", 0.0)))
        roughness = get("roughness", 0.5)
        ior = get("ior", 1.5)
        transmission = min(1.0, max(0.0, get("transmission", 0.0)))
        transmission_roughness = compat.principled_transmission_roughness(
            {"roughness": roughness,
             "transmission_roughness": get("transmission_roughness", 0.0)}, self.version)
        specular = get("specular", 0.5)
        coat_weight = min(1.0, max(0.0, get("coat_weight", 0.0)))
        emission_colour = get("emission_color", (0.0, 0.0, 0.0), colour=True)
        emission_strength = get("emission_strength", 1.0)

        # What the library cannot render, noted once with the value found.
        for logical, neutral, what in _PRINCIPLED_IGNORED:
            socket_name = names.get(logical)
            if not socket_name or node.inputs.get(socket_name) is None:
                continue
            value = get(logical, neutral)
            if abs(value - neutral) > 1e-6:
                self.note(node, "%s %.3g: %s" % (socket_name, value, what))
        tint_socket = node.inputs.get(names.get("specular_tint") or "")
        if tint_socket is not None:
            # 3.x: a float, neutral 0; 4.0+: a colour, neutral white.
            tint = get("specular_tint", 0.0, colour=tint_socket.type == "RGBA")
            neutral = (1.0, 1.0, 1.0) if isinstance(tint, tuple) else 0.0
            if tint != neutral:
                self.note(node, "Specular Tint is not rendered (untinted specular)")
        for logical in ("normal", "coat_normal"):
            socket = node.inputs.get(names.get(logical) or "")
            if socket is not None and _link_source(socket) is not None:
                self.note(node, "%s is linked: normal maps are not rendered" % socket.name)

        diffuse_colour = base
        if names.get("subsurface_color"):
            diffuse_colour = self.colour01(node, compat.principled_diffuse_color(
                {"base_color": base, "subsurface": get("subsurface", 0.0),
                 "subsurface_color": get("subsurface_color", base, colour=True)},
                self.version), "the diffuse colour")
        alpha = ggx_alpha(roughness)
        if metallic > 0.0:
            self.multiscatter(node, alpha, "metal")
        if transmission > 0.0 and metallic < 1.0:
            self.multiscatter(node, ggx_alpha(transmission_roughness), "transmission")
        f0 = compat.principled_dielectric_f0({"specular": specular, "ior": ior}, self.version)
        dielectric = _lambert(diffuse_colour)
        if f0 > 1e-6:
            dielectric = ("coat", {"ior": self.ior(node, ior_from_f0(f0), "specular index"),
                                   "roughness": alpha}, dielectric, None)
        metal = ("conductor", {"fresnel_schlick": 1, "color_rgb": base,
                               "roughness": alpha}, None, None)
        glass_weight = (1.0 - metallic) * transmission
        opaque_weight = 1.0 - glass_weight
        opaque = (_mix(dielectric, metal, metallic / opaque_weight)
                  if opaque_weight > 1e-9 else None)

        if coat_weight > 0.0:
            coat_ior = (get("coat_ior", _COAT_IOR_3X) if names.get("coat_ior")
                        else _COAT_IOR_3X)
            coat_tint = (self.colour01(node, get("coat_tint", (1.0, 1.0, 1.0), colour=True),
                                       names["coat_tint"])
                         if names.get("coat_tint") else (1.0, 1.0, 1.0))
            coat_alpha = ggx_alpha(get("coat_roughness", 0.03))
            if opaque is not None:
                coated = ("coat", {"ior": self.ior(node, coat_ior, "coat IOR"),
                                   "roughness": coat_alpha, "tint_rgb": coat_tint},
                          opaque, None)
                opaque = _mix(opaque, coated, coat_weight)
            if glass_weight > 1e-9:
                self.note(node, "the coat is not applied over the transmitting part "
                          "(the library's coat needs an opaque base)")

        spec = opaque
        if glass_weight > 1e-9:
            glass = ("dielectric", {"ior": self.ior(node, ior),
                                    "roughness": ggx_alpha(transmission_roughness),
                                    "tint_rgb": base}, None, None)
            spec = glass if opaque is None else _mix(opaque, glass, glass_weight)
        emission = tuple(max(0.0, c * emission_strength) for c in emission_colour)
        # Alpha: Cycles mixes the whole closure (emission too) with a
        # Transparent BSDF by 1 - alpha (svm_node_closure_bsdf, Principled).
        alpha_value = min(1.0, max(0.0, get("alpha", 1.0)))
        if alpha_value < 1.0:
            spec = _mix(spec, _transparent((1.0, 1.0, 1.0)), 1.0 - alpha_value)
            emission = tuple(alpha_value * c for c in emission)
        return spec, emission


# (logical input, value at which it has no effect, what Sunlit does instead)
_PRINCIPLED_IGNORED = (
    ("subsurface", 0.0, "subsurface scattering is rendered as diffuse"),
    ("sheen", 0.0, "sheen is not rendered"),
    ("anisotropic", 0.0, "rendered isotropic"),
    ("alpha", 1.0, "rendered as a mix with a transparent sheet, whose shadows the "
              "tracer finds by BSDF rays only (slow to converge under a sun)"),
    ("thin_film_thickness", 0.0, "thin-film interference is not rendered"),
    ("diffuse_roughness", 0.0, "rendered as Lambert"),
)

# Black and scattering nothing: the library's EMISSION type with no
# emission (an unconnected shader socket in Cycles).
_BLACK = ("emission", {}, None, None)


def _lambert(colour):
    return ("lambert", {"color_rgb": tuple(colour)}, None, None)


# A Transparent BSDF: the library's thin glass at the smallest index it takes,
# whose reflectance 2F/(1 + F), F = ((n - 1)/(n + 1))^2 = 2.5e-7 at normal
# incidence, leaves light going straight through, tinted.
_TRANSPARENT_IOR = _MIN_IOR


def _transparent(colour):
    return ("thin-glass", {"ior": _TRANSPARENT_IOR, "tint_rgb": tuple(colour)}, None, None)


def _mix(first, second, weight):
    """(1 - weight) first + weight second, with the trivial ends folded."""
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
    return native.Material(kind, **fields)


def spec_from_material(material, blender_version=None):
    """(spec, emission, warnings) of an AUTO material: its node tree, or
    without one its viewport colour as a Lambert (what Cycles renders)."""
    builder = _Builder(material, blender_version)
    if not compat.material_uses_nodes(material):
        colour = builder.colour01(None, tuple(material.diffuse_color)[:3], "Viewport colour")
        return _lambert(colour), (0.0, 0.0, 0.0), builder.warnings()
    spec, emission = builder.surface()
    if _depth(spec) > _MAX_DEPTH:
        spec = _limit_depth(spec, _MAX_DEPTH)
        builder.note(None, "the node tree nests deeper than the library's %d levels of "
                     "mixes and coats: the lighter branch of the deepest ones is dropped"
                     % _MAX_DEPTH)
    return spec, emission, builder.warnings()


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
        keep = second if kind == "mix" and fields["mix_weight"] >= 0.5 else base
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

    def _warn(self, text):
        if text not in self._seen_warnings:
            self._seen_warnings.add(text)
            self.warnings.append(text)

    def material_index(self, scene, blender_material):
        if scene is not self._scene:
            self._scene, self._indices = scene, {}
        key = _material_key(blender_material)
        index = self._indices.get(key)
        if index is None:
            native_material = self.native_material(blender_material)
            index = scene.add_material(native_material)
            self._indices[key] = index
        return index

    def native_material(self, blender_material):
        """The native.Material of a Blender material (None: default grey)."""
        if blender_material is None:
            return native.Material("lambert", color_rgb=DEFAULT_GREY)
        material = getattr(blender_material, "original", None) or blender_material
        settings = getattr(material, "sunlit", None)
        kind = settings.kind if settings is not None else "AUTO"
        if kind == "TABULAR":
            return native.Material("table", table=_brdf_file_table(material, settings))
        if kind == "CAR_PAINT":
            return native.Material("table", table=_car_paint_table(material, settings))
        spec, emission, warnings = spec_from_material(material)
        for text in warnings:
            self._warn(text)
        try:
            return build_material(spec, emission)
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
