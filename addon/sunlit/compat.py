"""What differs between the Blender versions the add-on supports (Debian's
3.4 and current 4.x / 5.x): one small function per difference, each naming
the version that needs its branch. Nothing else in the add-on tests
bpy.app.version. Imports nothing of the add-on's own (docs/addon.md).

Sections per area (each part adds its own): world, materials, meshes, render
results.
"""

import math

import bpy
import numpy as np


def version_at_least(major, minor, patch=0):
    return bpy.app.version >= (major, minor, patch)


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


# ---- materials ----

def _version():
    """Blender's version as a tuple, e.g. (3, 4, 1)."""
    return tuple(bpy.app.version)


# Logical input names of the Principled BSDF -> the socket names of each
# Blender line. Blender 4.0 renamed and re-modelled the node (the OpenPBR-like
# Principled v2): "Subsurface" -> "Subsurface Weight", "Specular" -> "Specular
# IOR Level", "Clearcoat" -> "Coat Weight", "Transmission" -> "Transmission
# Weight", "Emission" -> "Emission Color", "Sheen" -> "Sheen Weight", and
# dropped "Transmission Roughness"; it added "Coat IOR" and "Coat Tint". None:
# the version has no such input (the exporter uses the Cycles default then).
_PRINCIPLED_3 = {
    "base_color": "Base Color", "metallic": "Metallic", "roughness": "Roughness",
    "ior": "IOR", "alpha": "Alpha", "normal": "Normal",
    "subsurface": "Subsurface", "specular": "Specular",
    "specular_tint": "Specular Tint", "anisotropic": "Anisotropic",
    "sheen": "Sheen", "sheen_tint": "Sheen Tint", "transmission": "Transmission",
    "transmission_roughness": "Transmission Roughness",
    "coat_weight": "Clearcoat", "coat_roughness": "Clearcoat Roughness",
    "subsurface_color": "Subsurface Color",
    "coat_ior": None, "coat_tint": None, "coat_normal": "Clearcoat Normal",
    "anisotropic_rotation": "Anisotropic Rotation", "tangent": "Tangent",
    "emission_color": "Emission", "emission_strength": "Emission Strength",
    "thin_film_thickness": None, "diffuse_roughness": None,
}
_PRINCIPLED_4 = {
    "base_color": "Base Color", "metallic": "Metallic", "roughness": "Roughness",
    "ior": "IOR", "alpha": "Alpha", "normal": "Normal",
    "subsurface": "Subsurface Weight", "specular": "Specular IOR Level",
    "specular_tint": "Specular Tint", "anisotropic": "Anisotropic",
    "sheen": "Sheen Weight", "transmission": "Transmission Weight",
    "transmission_roughness": None,
    "coat_weight": "Coat Weight", "coat_roughness": "Coat Roughness",
    "subsurface_color": None,
    "coat_ior": "Coat IOR", "coat_tint": "Coat Tint", "coat_normal": "Coat Normal",
    "anisotropic_rotation": "Anisotropic Rotation", "tangent": "Tangent",
    "emission_color": "Emission Color", "emission_strength": "Emission Strength",
    # 4.2 added thin film, 4.3 diffuse roughness; absent sockets read as
    # missing, so one table serves 4.0 to 5.x.
    "thin_film_thickness": "Thin Film Thickness",
    "diffuse_roughness": "Diffuse Roughness",
}


def principled_socket_names(blender_version=None):
    """{logical name: socket name or None} of the Principled BSDF.
    Blender 4.0 renamed its inputs (see _PRINCIPLED_4); 3.x uses the old
    names. blender_version defaults to the running Blender's."""
    if (blender_version or _version()) >= (4, 0, 0):
        return dict(_PRINCIPLED_4)
    return dict(_PRINCIPLED_3)


def principled_is_layered(blender_version=None):
    """True for Blender 4.0+, whose Principled BSDF (v2) layers its lobes
    energy-conservingly; before, Cycles' Principled (v1) adds a specular
    lobe over its Disney diffuse (kernel/svm/closure.h in 3.x)."""
    return (blender_version or _version()) >= (4, 0, 0)


def principled_dielectric_f0(values, blender_version=None):
    """Normal-incidence reflectance F0 of the Principled BSDF's dielectric
    specular layer, from its logical input values (a dict).

    Blender 3.x (Disney 2012 convention, Burley "Physically-based shading at
    Disney", sec. 5.3): F0 = 0.08 x Specular, whatever the IOR (which only
    drives transmission). Blender 4.0+: F0 = ((ior - 1) / (ior + 1))^2
    scaled by 2 x Specular IOR Level (0.5 = the IOR's own reflectance; the
    4.0 manual, Principled BSDF)."""
    specular = float(values.get("specular", 0.5))
    if (blender_version or _version()) >= (4, 0, 0):
        ior = float(values.get("ior", 1.5))
        f0 = ((ior - 1.0) / (ior + 1.0)) ** 2 if ior > 0 else 0.0
        return min(1.0, max(0.0, f0 * 2.0 * specular))
    return min(1.0, max(0.0, 0.08 * specular))


def principled_diffuse_color(values, blender_version=None):
    """The colour of the Principled BSDF's diffuse (and subsurface) base.
    Blender 3.x blends Base Color towards Subsurface Color by Subsurface
    (Cycles 3.x, svm_node_closure_bsdf: mixed_ss_base_color); Blender 4.0
    dropped Subsurface Color and uses Base Color."""
    base = tuple(values["base_color"])
    if (blender_version or _version()) >= (4, 0, 0):
        return base
    weight = min(1.0, max(0.0, float(values.get("subsurface", 0.0))))
    other = tuple(values.get("subsurface_color", base))
    return tuple((1.0 - weight) * b + weight * o for b, o in zip(base, other))


def principled_transmission_roughness(values, blender_version=None):
    """The (perceptual) roughness of the Principled BSDF's refraction lobe.
    Blender 3.x has a Transmission Roughness input that Cycles combines with
    Roughness as 1 - (1 - r)(1 - r_t) (intern/cycles/kernel/svm/closure.h,
    Principled, 3.x); Blender 4.0 dropped the input and refracts with
    Roughness."""
    roughness = float(values.get("roughness", 0.5))
    if (blender_version or _version()) >= (4, 0, 0):
        return roughness
    extra = float(values.get("transmission_roughness", 0.0))
    return 1.0 - (1.0 - roughness) * (1.0 - extra)


def mix_shader_factor_input(node):
    """The Mix Shader's factor socket: named "Fac" in 3.x and "Factor" in
    5.0; it is the first input in every version, so take it by position."""
    return node.inputs[0]


def glossy_node_ids():
    """bl_idnames that mean a Glossy BSDF. Blender 4.0 merged the Glossy and
    Anisotropic BSDF nodes: new "Glossy" nodes are ShaderNodeBsdfAnisotropic
    (with an Anisotropy input); 3.x has both ids."""
    return ("ShaderNodeBsdfGlossy", "ShaderNodeBsdfAnisotropic")


def material_uses_nodes(material):
    """Whether the material is shaded by its node tree. Blender 5.0
    deprecates Material.use_nodes (node trees are always used; reading it
    warns), so from 5.0 a material with a node tree uses it."""
    if material.node_tree is None:
        return False
    if _version() >= (5, 0, 0):
        return True
    return bool(material.use_nodes)


# ---- meshes ----
# Blender 4.1 replaced auto smooth and split normals (`mesh.use_auto_smooth`,
# `calc_normals_split()`, `loop.normal`) by `mesh.corner_normals` and
# `mesh.normals_domain`; 3.5 added `mesh.vertex_normals` beside
# `vertex.normal`, which 3.4 has alone.


def normals_domain(mesh):
    """Where the mesh's shading normals live: 'FACE' (all flat: the library
    uses the face normal), 'POINT' (all smooth, no sharp edges or custom
    normals: one normal per vertex) or 'CORNER' (mixed, sharp edges, auto
    smooth or custom normals: one per face corner).

    4.1+: `mesh.normals_domain` says it. 3.4 (before 4.1): worked out from
    the faces' smooth flags, auto smooth and custom normals, which is what
    4.1's property replaced."""
    if version_at_least(4, 1):
        return mesh.normals_domain
    count = len(mesh.polygons)
    if count == 0:
        return "FACE"
    if mesh.use_auto_smooth and mesh.has_custom_normals:
        return "CORNER"  # custom normals shade flat faces too
    smooth = np.empty(count, dtype=bool)
    mesh.polygons.foreach_get("use_smooth", smooth)
    if not smooth.any():
        return "FACE"
    if mesh.use_auto_smooth or not smooth.all():
        return "CORNER"
    return "POINT"


def vertex_normals(mesh):
    """Per-vertex normals as a float32 (vertex count x 3) array.

    3.5+ has `mesh.vertex_normals` (the normals `vertex.normal` computes);
    3.4 reads `vertex.normal`."""
    out = np.empty(3 * len(mesh.vertices), dtype=np.float32)
    if version_at_least(3, 5):
        mesh.vertex_normals.foreach_get("vector", out)
    else:
        mesh.vertices.foreach_get("normal", out)
    return out.reshape(-1, 3)


def corner_normals(mesh):
    """Per-corner (loop) normals as a float32 (loop count x 3) array: the
    normals Blender shades with, custom and split normals included.

    4.1+: `mesh.corner_normals` (computed on demand). Before 4.1 (3.4):
    `calc_normals_split()` fills `loop.normal`; without auto smooth it
    still gives smooth faces their vertex normal and flat faces their face
    normal."""
    out = np.empty(3 * len(mesh.loops), dtype=np.float32)
    if version_at_least(4, 1):
        mesh.corner_normals.foreach_get("vector", out)
    else:
        mesh.calc_normals_split()
        mesh.loops.foreach_get("normal", out)
    return out.reshape(-1, 3)


def render_uv_layer(mesh):
    """The UV map Cycles renders with by default (an Image Texture with no
    Vector, a Normal Map with no UV map): the one marked for rendering
    (active_render, the camera icon), else the active one; None without
    UV maps. The same in every version."""
    for layer in mesh.uv_layers:
        if layer.active_render:
            return layer
    return mesh.uv_layers.active


def uv_corners(layer, loop_count):
    """A UV map's coordinates per corner (loop count x 2 float32).

    3.5+ stores UVs as a float2 attribute, `uv_layer.uv[i].vector`; 3.4
    has only `uv_layer.data[i].uv` (which 3.5+ still offers, slower)."""
    out = np.empty(2 * loop_count, dtype=np.float32)
    if version_at_least(3, 5):
        layer.uv.foreach_get("vector", out)
    else:
        layer.data.foreach_get("uv", out)
    return out.reshape(-1, 2)


def active_uv_corners(mesh):
    """The render UV map's coordinates per corner (loop count x 2
    float32), or None without a UV map (render_uv_layer, uv_corners)."""
    layer = render_uv_layer(mesh)
    if layer is None:
        return None
    return uv_corners(layer, len(mesh.loops))


def default_color_attribute_name(mesh):
    """The colour attribute a Color Attribute node without a name reads
    (Cycles: the render colour attribute), or None.

    3.4 has `color_attributes.render_color_index`; 3.5+ adds
    `default_color_name` (the same attribute by name); before 3.2 the
    layers were `vertex_colors`, the active_render one."""
    attributes = getattr(mesh, "color_attributes", None)
    if attributes is None:
        layers = [layer for layer in mesh.vertex_colors if layer.active_render]
        return layers[0].name if layers else None
    name = getattr(attributes, "default_color_name", "") or ""
    if name:
        return name
    index = getattr(attributes, "render_color_index", -1)
    if 0 <= index < len(attributes):
        return attributes[index].name
    return attributes[0].name if len(attributes) else None


# Generic attribute data types -> (their foreach_get property, components).
_ATTRIBUTE_PROPERTIES = {"FLOAT": ("value", 1), "FLOAT2": ("vector", 2),
                         "FLOAT_VECTOR": ("vector", 3), "FLOAT_COLOR": ("color", 4),
                         "BYTE_COLOR": ("color", 4), "INT": ("value", 1),
                         "BOOLEAN": ("value", 1)}


def attribute_values(mesh, name):
    """(values, domain) of mesh attribute `name`: values an N x C float32
    array over its domain ('POINT', 'CORNER' or 'FACE'), colours
    scene-linear (a byte colour's `color` is decoded from sRGB in every
    version), or None when the mesh has no such float attribute.

    3.2+: the generic `mesh.attributes` hold colour attributes too (3.5+
    also UV maps); before 3.2 the colours are `vertex_colors` (per corner,
    as stored)."""
    attributes = getattr(mesh, "attributes", None)
    attribute = attributes.get(name) if attributes is not None else None
    if attribute is None:
        layers = getattr(mesh, "vertex_colors", None)
        layer = layers.get(name) if layers is not None and not hasattr(
            mesh, "color_attributes") else None
        if layer is None:
            return None
        out = np.empty(4 * len(mesh.loops), dtype=np.float32)
        layer.data.foreach_get("color", out)
        return out.reshape(-1, 4), "CORNER"
    found = _ATTRIBUTE_PROPERTIES.get(attribute.data_type)
    if found is None or attribute.domain not in ("POINT", "CORNER", "FACE"):
        return None
    prop, components = found
    dtype = {"INT": np.int32, "BOOLEAN": bool}.get(attribute.data_type, np.float32)
    out = np.empty(components * len(attribute.data), dtype=dtype)
    attribute.data.foreach_get(prop, out)
    return out.astype(np.float32, copy=False).reshape(-1, components), attribute.domain


def corner_tangents(mesh, uv_name):
    """MikkTSpace tangents of UV map `uv_name` per corner: (loop count x 4
    float32: the tangent, object frame, and the bitangent's sign), or None
    when Blender cannot compute them (faces of more than four corners;
    calc_tangents raises), the same call in every version."""
    try:
        mesh.calc_tangents(uvmap=uv_name)
    except RuntimeError:
        return None
    count = len(mesh.loops)
    tangents = np.empty(3 * count, dtype=np.float32)
    signs = np.empty(count, dtype=np.float32)
    mesh.loops.foreach_get("tangent", tangents)
    mesh.loops.foreach_get("bitangent_sign", signs)
    return np.concatenate([tangents.reshape(-1, 3), signs[:, np.newaxis]], axis=1)


def texture_space(mesh):
    """(location, size) of the mesh's texture space, which Generated
    coordinates map to [0, 1]: `texspace_location` and `texspace_size` in
    3.x to 5.x (an auto texture space is computed on reading); None when a
    version lacks them."""
    if not hasattr(mesh, "texspace_location") or not hasattr(mesh, "texspace_size"):
        return None
    return tuple(mesh.texspace_location), tuple(mesh.texspace_size)


# ---- objects ----

# Blender's defaults of the shadow terminator settings (Object properties >
# Shading > Shadow Terminator), what Cycles renders where neither property
# exists.
SHADOW_TERMINATOR_DEFAULTS = (0.1, 0.0)


def holdout(obj, view_layer):
    """Whether Cycles holds `obj` out: its own Holdout (Object.is_holdout,
    Visibility panel) or its collection's in `view_layer` (LayerCollection.
    holdout, which Object.holdout_get reads through the view layer's bases;
    it takes the original object, not the evaluated one)."""
    if getattr(obj, "is_holdout", False):
        return True
    original = getattr(obj, "original", obj)
    try:
        return bool(original.holdout_get(view_layer=view_layer))
    except (AttributeError, RuntimeError, TypeError):
        return False  # not in that view layer (a depsgraph of another)


def light_group_indices(view_layer):
    """{light group name: index} of the view layer's Light Groups (3.2+:
    ViewLayer.lightgroups), in their order, at most the library's
    MAX_LIGHT_GROUPS; {} before 3.2."""
    from . import native

    groups = getattr(view_layer, "lightgroups", None) or []
    names = [group.name for group in groups][:native.MAX_LIGHT_GROUPS]
    return {name: index for index, name in enumerate(names)}


def light_group_of(block, indices):
    """The index of `block`'s Light Group (Object.lightgroup,
    World.lightgroup, 3.2+) in `indices`; -1 when it has none or the view
    layer has no such group (Cycles then leaves it in Combined only)."""
    name = getattr(block, "lightgroup", "") or ""
    return indices.get(name, -1)


def shadow_visible(obj):
    """Whether `obj` casts shadows: Object.visible_shadow (2.91+, Ray
    Visibility > Shadow, which Cycles reads; the Cycles add-on's
    cycles_visibility.shadow before it)."""
    if hasattr(obj, "visible_shadow"):
        return bool(obj.visible_shadow)
    visibility = getattr(obj, "cycles_visibility", None)
    return bool(getattr(visibility, "shadow", True))


def shadow_catcher(obj):
    """Whether `obj` is a shadow catcher: Object.is_shadow_catcher (3.0+,
    Object properties > Visibility, which Cycles reads; the Cycles add-on's
    Object.cycles.is_shadow_catcher before it)."""
    if hasattr(obj, "is_shadow_catcher"):
        return bool(obj.is_shadow_catcher)
    return bool(getattr(getattr(obj, "cycles", None), "is_shadow_catcher", False))


def transparent_glass(scene):
    """(on, roughness threshold) of Film > Transparent > Transparent Glass,
    which the Cycles add-on keeps (scene.cycles.film_transparent_glass and
    film_transparent_roughness, 3.x to 5.0; Cycles compares the threshold
    with the closure's GGX alpha). (False, 0.1) without the Cycles add-on."""
    cycles = getattr(scene, "cycles", None)
    return (bool(getattr(cycles, "film_transparent_glass", False)),
            float(getattr(cycles, "film_transparent_roughness", 0.1)))


# Cycles' Light Paths > Clamping and Caustics defaults (its
# CyclesRenderSettings: sample_clamp_direct, sample_clamp_indirect,
# blur_glossy, caustics_reflective, caustics_refractive), where a Blender
# runs without the Cycles add-on.
CYCLES_LIGHT_PATH_DEFAULTS = (("sample_clamp_direct", 0.0), ("sample_clamp_indirect", 10.0),
                              ("blur_glossy", 1.0), ("caustics_reflective", True),
                              ("caustics_refractive", True))


def light_path_settings(scene):
    """{name: value} of Cycles' Light Paths > Clamping (Direct, Indirect)
    and Caustics (Filter Glossy, Reflective, Refractive) as the Cycles
    add-on keeps them in scene.cycles (so that both engines render a scene
    with the same ones), Cycles' defaults without it."""
    cycles = getattr(scene, "cycles", None)
    return {name: type(default)(getattr(cycles, name, default))
            for name, default in CYCLES_LIGHT_PATH_DEFAULTS}


def area_lamp_power_scale(light, area):
    """What a Blender area lamp's Power is multiplied by for the library,
    whose area lamp has Cycles 3.x's radiance L = power / (4 area)
    (kernel/light/area.h, eval_fac = 0.25 / area; docs/rendering.md,
    "Lamps"). Cycles 4+ emits L = power / (pi area), and with the light's
    Normalize off (4.0+) L = power / pi whatever its size: measured in
    5.0.1 against 3.4.1, one 0.4 m lamp over a grey ground (4 / pi = 1.2732
    brighter, uniformly over the image; 0.16 = its area darker with
    Normalize off). The boundary is placed at 4.0, the version that brought
    Normalize and the lights' new conventions; no 4.x Blender was run."""
    if bpy.app.version < (4, 0, 0):
        return 1.0
    scale = 4.0 / math.pi
    if not getattr(light, "normalize", True):
        scale *= area
    return scale


def light_tree(scene):
    """Cycles' Sampling > Lights > Light Tree (scene.cycles.use_light_tree,
    3.5+, on by default): whether a light sample picks a lamp or emissive
    triangle by the light tree. On where the setting does not exist
    (Blender 3.4 has no light tree; the library's default is the tree)."""
    return bool(getattr(getattr(scene, "cycles", None), "use_light_tree", True))


def bounce_visible(obj):
    """{"diffuse": bool, "glossy": bool, "transmission": bool}: which bounce
    rays see `obj` (Object.visible_diffuse, _glossy, _transmission, 2.91+,
    Ray Visibility, which Cycles reads; the Cycles add-on's
    cycles_visibility before it)."""
    visibility = getattr(obj, "cycles_visibility", None)
    return {ray: bool(getattr(obj, "visible_" + ray, getattr(visibility, ray, True)))
            for ray in ("diffuse", "glossy", "transmission")}


def indirect_only(obj, view_layer):
    """Whether `obj`'s collection is Indirect Only in `view_layer`
    (LayerCollection.indirect_only, read through Object.indirect_only_get
    as holdout() reads Holdout)."""
    original = getattr(obj, "original", obj)
    try:
        return bool(original.indirect_only_get(view_layer=view_layer))
    except (AttributeError, RuntimeError, TypeError):
        return False


def camera_visible(obj):
    """Whether camera rays see `obj`: Object.visible_camera (2.91+, which
    Cycles reads; the Cycles add-on's cycles_visibility.camera before it)."""
    if hasattr(obj, "visible_camera"):
        return bool(obj.visible_camera)
    visibility = getattr(obj, "cycles_visibility", None)
    return bool(getattr(visibility, "camera", True))


def shadow_terminator(obj):
    """(geometry offset, shading offset) of `obj`, where Cycles reads them:
    Object.shadow_terminator_geometry_offset / _shading_offset in current
    Blender (5.0; hard range 0 .. FLT_MAX, soft 0 .. 1), the Cycles
    add-on's Object.cycles.shadow_terminator_geometry_offset /
    shadow_terminator_offset in 3.x (0 .. 1; 5.0 still registers these, but
    its Cycles reads the Object's). Found by attribute rather than version:
    the release that moved them is not pinned here. Negative values (no UI
    allows them) become 0."""
    geometry, shading = SHADOW_TERMINATOR_DEFAULTS
    if hasattr(obj, "shadow_terminator_geometry_offset"):
        geometry = obj.shadow_terminator_geometry_offset
        shading = obj.shadow_terminator_shading_offset
    else:
        cycles = getattr(obj, "cycles", None)
        if cycles is not None and hasattr(cycles, "shadow_terminator_geometry_offset"):
            geometry = cycles.shadow_terminator_geometry_offset
            shading = getattr(cycles, "shadow_terminator_offset", shading)
    return max(float(geometry), 0.0), max(float(shading), 0.0)


# ---- render results ----


def set_pass_pixels(render_pass, pixels):
    """Copy an (H x W x C) float32 array into a RenderPass's rect in one
    call (no per-pixel Python).

    3.4 (before 4.0): `rect.foreach_set` counts the array's first
    dimension (pixels, each a C-vector), so it takes the (H*W) x C array;
    4.0+ takes the flat H*W*C floats. Assigning `rect = ...` works in both
    but goes through a Python sequence per pixel (0.9 s at 1920 x 1080)."""
    channels = pixels.shape[-1]
    flat = np.ascontiguousarray(pixels, dtype=np.float32)
    forms = [flat.reshape(-1), flat.reshape(-1, channels)]
    if not version_at_least(4, 0):
        forms.reverse()
    try:
        render_pass.rect.foreach_set(forms[0])
    except (TypeError, ValueError):
        # Measured: 3.4.1 wants the 2-D form, 5.0.1 the flat one; the
        # version in between that switched is not pinned down here.
        render_pass.rect.foreach_set(forms[1])


def compositor_tree(scene):
    """The scene's compositor node tree, made when missing.

    5.0 keeps it as a node group, `scene.compositing_node_group`; before
    5.0 (3.4) it is `scene.node_tree`, made by `scene.use_nodes = True`."""
    if version_at_least(5, 0):
        if scene.compositing_node_group is None:
            scene.compositing_node_group = bpy.data.node_groups.new(
                "Compositing", "CompositorNodeTree")
        return scene.compositing_node_group
    scene.use_nodes = True
    return scene.node_tree


# Render pass names that Blender 5.0 spelled out (its release notes: the
# passes got readable names, "IndexOB" became "Object Index"); the engine
# registers the ones of the running Blender, as Cycles does.
_PASS_NAMES_5_0 = {"IndexOB": "Object Index", "IndexMA": "Material Index",
                   "DiffDir": "Diffuse Direct", "DiffInd": "Diffuse Indirect",
                   "DiffCol": "Diffuse Color", "GlossDir": "Glossy Direct",
                   "GlossInd": "Glossy Indirect", "GlossCol": "Glossy Color",
                   "TransDir": "Transmission Direct", "TransInd": "Transmission Indirect",
                   "TransCol": "Transmission Color", "Emit": "Emission",
                   "Env": "Environment", "AO": "Ambient Occlusion"}


def pass_name(name):
    """A render pass's name in this Blender (given its pre-5.0 name)."""
    if version_at_least(5, 0):
        return _PASS_NAMES_5_0.get(name, name)
    return name


def use_multilayer_exr(image_settings, multilayer=True):
    """Make image settings write OpenEXR, one layer per pass (multilayer)
    or the Combined pass alone.

    5.0 moved the choice into `media_type` ('MULTI_LAYER_IMAGE' | 'IMAGE');
    before 5.0 (3.4) it is the file format 'OPEN_EXR_MULTILAYER'."""
    if version_at_least(5, 0):
        image_settings.media_type = "MULTI_LAYER_IMAGE" if multilayer else "IMAGE"
        image_settings.file_format = "OPEN_EXR_MULTILAYER" if multilayer else "OPEN_EXR"
    else:
        image_settings.file_format = "OPEN_EXR_MULTILAYER" if multilayer else "OPEN_EXR"


# ---- install ----


def has_extensions():
    """Blender 4.2 made add-ons extensions (a blender_manifest.toml, the
    module name bl_ext.<repository>.<id>, Install from Disk). Before 4.2
    only the legacy scripts/addons folder and bl_info exist."""
    return bpy.app.version >= (4, 2, 0)
