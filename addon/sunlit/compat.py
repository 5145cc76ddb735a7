"""What differs between the Blender versions the add-on supports (3.4 to 5.x).

Every difference lives here, as one small function per difference whose
docstring names the Blender version that needs the branch, so the rest of
the add-on reads Blender data the same way under every version. Sections per
area keep the helpers' additions apart. Imports nothing of the add-on's.
"""

import bpy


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
    "sheen": "Sheen", "transmission": "Transmission",
    "transmission_roughness": "Transmission Roughness",
    "coat_weight": "Clearcoat", "coat_roughness": "Clearcoat Roughness",
    "coat_ior": None, "coat_tint": None, "coat_normal": "Clearcoat Normal",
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
    "coat_ior": "Coat IOR", "coat_tint": "Coat Tint", "coat_normal": "Coat Normal",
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
