"""Run inside Blender: blender -b --factory-startup --python-exit-code 1 -P this
(Blender 3.4), or python this (the bpy 5.x module).

The material export (addon/sunlit/materials/export.py) against materials
built directly with the library. Two materials are "the same" when
evaluate, pdf, sample and emission agree at fixed directions and random
numbers (the library is deterministic, so identical parameters give
identical numbers; the tolerance only absorbs float32 rounding of
parameters that went through a different arithmetic path). A negative
control shows the comparison separates close materials (roughness r against
r^2). Cases:

- nodes: Principled (dielectric, metal, partial metal, glass, emission,
  coat, alpha), Diffuse, Glossy, Glass (rough and smooth), Transparent,
  Emission, Mix Shader (of two BSDFs, of emission and a BSDF), Reroute, the
  Cycles output over the ALL one, an empty slot, no Material Output, a tree
  nested deeper than the library allows; an unchanged material is shared
  by the next render, an edited one rebuilt;
- naming: the Principled BSDF with Blender 3.x socket names and semantics
  and with 4.x/5.x ones (stub nodes) give the material the real node gives;
  3.x's Subsurface Color blend;
- textures: an input driven by an image reads it at the hit's UV (float,
  sRGB and Non-Color byte images); a node the compiler does not evaluate
  gives its own warning and the input its own value;
- warnings: an approximated node gives one warning naming the material and
  the node, once per cache (render), however often the material is used;
- tables: TABULAR from a DDR written by Brdf.save_ddr and from a MERL file,
  CAR_PAINT baked; loaded/baked once across caches, again when the file's
  mtime or a parameter changes, made once when four threads ask at once; a
  missing, a corrupt and an empty BRDF path raise MaterialError naming the
  material and the file;
- the add-on: fixed enum numbers, the panel's poll and draw, unregister and
  register twice, material.sunlit through a saved and reopened .blend.
"""

import math
import os
import sys
import tempfile
import threading
import time

import bpy
import numpy as np

ROOT = os.environ.get("SUNLIT_ROOT", os.path.join(os.path.dirname(__file__), "..", ".."))
sys.path.insert(0, os.path.join(ROOT, "addon"))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_probe  # noqa: E402
import sunlit  # noqa: E402
from sunlit import compat, native  # noqa: E402
from sunlit.materials import export  # noqa: E402

CHECKS = blender_probe.Checks("materials")


check = CHECKS.check


def _unit(v):
    v = np.asarray(v, dtype=float)
    return tuple(v / np.linalg.norm(v))


# (wo, wi) pairs in the local frame (normal +z): normal, oblique, grazing,
# and wi below the surface (transmission).
PAIRS = [(_unit(a), _unit(b)) for a, b in [
    ((0, 0, 1), (0, 0, 1)), ((0.3, 0.1, 0.9), (-0.5, 0.2, 0.8)),
    ((0.7, -0.2, 0.4), (-0.6, 0.1, 0.5)), ((0.95, 0, 0.1), (0.2, 0.9, 0.3)),
    ((0.2, 0.3, 0.9), (-0.1, -0.2, -0.95)), ((0.5, 0.5, 0.6), (-0.4, -0.4, -0.7))]]
UNIFORMS = [(0.1, 0.2, 0.3), (0.7, 0.4, 0.9), (0.5, 0.5, 0.05), (0.9, 0.05, 0.6),
            (0.33, 0.81, 0.45), (0.02, 0.98, 0.75)]


def behaviour(material):
    """Every number the tracer would get from the material, flattened."""
    out = []
    for wo, wi in PAIRS:
        out.extend(material.evaluate(wo, wi))
        out.append(material.pdf(wo, wi))
    for wo, _ in PAIRS:
        for u in UNIFORMS:
            s = material.sample(wo, *u)
            out.extend(s["wi"])
            out.extend(s["weight"])
            out.extend((s["pdf_w"], float(s["flags"])))
        out.extend(material.emission(wo))
    return np.array(out)


def difference(a, b):
    """Largest relative difference of two materials' behaviours."""
    x, y = behaviour(a), behaviour(b)
    return float(np.max(np.abs(x - y) / np.maximum(1e-3, np.abs(y))))


# Blender stores socket values as float32 (1.45 -> 1.4500000477), which the
# samplers' arithmetic amplifies to ~1e-5 relative; a real mapping error
# is orders of magnitude larger (the negative control: ~1e2).
TOLERANCE = 1e-4


def same(name, built, expected):
    d = difference(built, expected)
    check(name, d < TOLERANCE, "max relative difference %.2g" % d)


def new_material(name):
    material = bpy.data.materials.new(name)
    if material.node_tree is None:  # 3.x: no tree until use_nodes (5.0 always has one)
        material.use_nodes = True
    return material


def node_material(name, idname, values=None, names=None):
    """A material whose output's Surface is one node of type idname with
    the given input values (by socket name); returns (material, node)."""
    material = new_material(name)
    nodes, links = material.node_tree.nodes, material.node_tree.links
    for node in list(nodes):
        if node.bl_idname != "ShaderNodeOutputMaterial":
            nodes.remove(node)
    output = [n for n in nodes if n.bl_idname == "ShaderNodeOutputMaterial"][0]
    node = nodes.new(idname)
    for socket, value in (values or {}).items():
        node.inputs[socket].default_value = value
    links.new(node.outputs[0], output.inputs["Surface"])
    return material, node


P = compat.principled_socket_names()


def principled(name, **logical):
    values = {}
    for key, value in logical.items():
        if isinstance(value, tuple) and len(value) == 3 and P[key] in (
                P["base_color"], P["emission_color"], P["coat_tint"] or ""):
            value = value + (1.0,)
        values[P[key]] = value
    # The IOR default differs (3.4: 1.45, 4.0+: 1.5); pin it so every case
    # means the same in both Blenders. Specular (3.x) 0.5 and Specular IOR
    # Level (4.x) 0.5 are both F0 = 0.04 at IOR 1.5.
    values.setdefault(P["ior"], 1.5)
    return node_material(name, "ShaderNodeBsdfPrincipled", values)


def lam(c):
    return native.Material("lambert", color_rgb=c)


def _default_distribution(idname):
    """The distribution a new node of this kind starts with (4.0+: Multiscatter
    GGX for Principled and Glossy; 3.x: GGX)."""
    material = new_material("probe " + idname)
    node = material.node_tree.nodes.new(idname)
    distribution = node.distribution
    bpy.data.materials.remove(material)
    return distribution


PRINCIPLED_MS = 1 if _default_distribution("ShaderNodeBsdfPrincipled") == "MULTI_GGX" else 0
GLOSSY_MS = 1 if _default_distribution("ShaderNodeBsdfGlossy") == "MULTI_GGX" else 0


def _layered(version=None):
    return compat.principled_is_layered(version)


def specular_3x(cspec0, alpha, ior=1.5):
    """Cycles 3.x Principled's specular lobe: the interpolated Fresnel from
    cspec0 to white, of index `ior`."""
    return native.Material("conductor", fresnel_schlick=native.FRESNEL_MODELS["principled-3x"],
                           ior=ior, color_rgb=cspec0, roughness=alpha)


def plastic(base, alpha, ior=1.5, version=None, **root):
    """A Principled dielectric of Base Color `base`, Specular 0.5 (F0 of
    `ior`): 4.0+ a coat with Cycles 4's layering over Lambert; 3.x the
    Disney diffuse plus the specular lobe (Cycles' Principled v1)."""
    if _layered(version):
        return native.Material("coat", base=lam(base), ior=ior, roughness=alpha, coat_layering=1,
                               **root)
    f0 = ((ior - 1.0) / (ior + 1.0)) ** 2
    return native.Material("add", base=native.Material("disney-diffuse", color_rgb=base,
                                                       roughness=alpha),
                           second=specular_3x((f0,) * 3, alpha, ior), mix_weight=1.0, **root)


def case_nodes(cache, scene):
    base = (0.7, 0.2, 0.1)
    m, _ = principled("P dielectric", base_color=base, roughness=0.6)
    built = cache.native_material(m)
    same("Principled dielectric -> coat(F0 0.04) over Lambert, alpha = r^2", built,
         plastic(base, 0.36))
    wrong = difference(built, plastic(base, 0.6))
    check("negative control: alpha = r (not r^2) is told apart", wrong > 100 * TOLERANCE,
          "difference %.2g" % wrong)
    again = export.MaterialCache().native_material(m)
    check("an unchanged material is not built again by the next render (shared)",
          again is built)
    m.node_tree.nodes["Principled BSDF"].inputs["Roughness"].default_value = 0.3
    same("... and an edited one is (roughness 0.6 -> 0.3)",
         export.MaterialCache().native_material(m), plastic(base, 0.09))

    m, _ = principled("P metal", base_color=base, roughness=0.3, metallic=1.0)
    if _layered():
        metal = native.Material("conductor", fresnel_schlick=1, color_rgb=base, roughness=0.09,
                                multiscatter=PRINCIPLED_MS)
        partial = native.Material("mix", base=plastic(base, 0.09), second=metal, mix_weight=0.4)
    else:
        # 3.x: the diffuse weighs (1 - Metallic); the specular's cspec0 runs
        # from 0.08 Specular to Base Color with Metallic.
        metal = native.Material("add", base=native.Material(
            "disney-diffuse", color_rgb=(0.0, 0.0, 0.0), roughness=0.09),
            second=specular_3x(base, 0.09), mix_weight=1.0)
        partial = native.Material("add", base=native.Material(
            "disney-diffuse", color_rgb=tuple(0.6 * c for c in base), roughness=0.09),
            second=specular_3x(tuple(0.6 * 0.04 + 0.4 * c for c in base), 0.09),
            mix_weight=1.0)
    same("Principled metallic 1 -> Schlick conductor (3.x: the v1 specular)",
         cache.native_material(m), metal)

    m, _ = principled("P partial metal", base_color=base, roughness=0.3, metallic=0.4)
    same("Principled metallic 0.4 -> mix(dielectric, conductor, 0.4) (3.x: v1's lobes)",
         cache.native_material(m), partial)

    m, _ = principled("P glass", base_color=(0.9, 0.95, 1.0), roughness=0.2,
                      transmission=1.0, ior=1.45)
    glass = native.Material("dielectric", ior=1.45, roughness=0.04, tint_rgb=(0.9, 0.95, 1.0))
    if not _layered():  # 3.x: the (black) diffuse plus the glass lobe
        glass = native.Material("add", base=native.Material(
            "disney-diffuse", color_rgb=(0.0, 0.0, 0.0), roughness=0.04), second=glass,
            mix_weight=1.0)
    same("Principled transmission 1 -> rough dielectric, tint = base colour",
         cache.native_material(m), glass)

    m, _ = principled("P emission", base_color=base, roughness=0.5,
                      emission_color=(1.0, 0.5, 0.25), emission_strength=3.0)
    same("Principled emission = colour x strength on the material",
         cache.native_material(m), plastic(base, 0.25, emission_rgb=(3.0, 1.5, 0.75)))

    m, _ = principled("P coat", base_color=base, roughness=0.5, coat_weight=1.0,
                      coat_roughness=0.2)
    if _layered():
        coated = native.Material("coat", base=plastic(base, 0.25), ior=1.5, roughness=0.04,
                                 coat_layering=1)
    else:  # 3.x: 0.25 Clearcoat x a GGX lobe of cspec0 0.04
        coated = native.Material("add", base=plastic(base, 0.25),
                                 second=specular_3x((0.04,) * 3, 0.04), mix_weight=0.25)
    same("Principled coat 1 -> coat(1.5, alpha 0.04) over the dielectric (3.x: added)",
         cache.native_material(m), coated)

    m, _ = principled("P half coat", base_color=base, roughness=0.5, coat_weight=0.5,
                      coat_roughness=0.0)
    under = plastic(base, 0.25)
    if _layered():
        half = native.Material("mix", base=under, mix_weight=0.5,
                               second=native.Material("coat", base=under, ior=1.5,
                                                      roughness=0.0, coat_layering=1))
    else:
        half = native.Material("add", base=under, second=specular_3x((0.04,) * 3, 0.0),
                               mix_weight=0.125)
    same("Principled coat 0.5 -> mix(base, smooth coat over base, 0.5) (3.x: added)",
         cache.native_material(m), half)

    m, _ = node_material("Diffuse", "ShaderNodeBsdfDiffuse",
                         {"Color": (0.3, 0.6, 0.9, 1.0)})
    same("Diffuse -> Lambert", cache.native_material(m), lam((0.3, 0.6, 0.9)))

    m, _ = node_material("Glossy", "ShaderNodeBsdfGlossy",
                         {"Color": (0.9, 0.8, 0.5, 1.0), "Roughness": 0.4})
    same("Glossy -> Schlick conductor, F0 = colour, alpha = r^2", cache.native_material(m),
         native.Material("conductor", fresnel_schlick=1, color_rgb=(0.9, 0.8, 0.5),
                         roughness=0.16, multiscatter=GLOSSY_MS))

    m, _ = node_material("Glass rough", "ShaderNodeBsdfGlass",
                         {"Color": (0.8, 1.0, 0.9, 1.0), "Roughness": 0.3, "IOR": 1.33})
    same("Glass -> rough dielectric", cache.native_material(m),
         native.Material("dielectric", ior=1.33, roughness=0.09, tint_rgb=(0.8, 1.0, 0.9)))

    m, _ = node_material("Glass smooth", "ShaderNodeBsdfGlass",
                         {"Color": (1.0, 1.0, 1.0, 1.0), "Roughness": 0.0, "IOR": 1.5})
    same("Glass roughness 0 -> smooth (delta) dielectric", cache.native_material(m),
         native.Material("dielectric", ior=1.5, roughness=0.0, tint_rgb=(1, 1, 1)))

    m, _ = node_material("Transparent", "ShaderNodeBsdfTransparent",
                         {"Color": (0.9, 0.7, 0.5, 1.0)})
    same("Transparent BSDF -> thin glass of index 1.001 (R 2.5e-7), tint = colour",
         cache.native_material(m),
         native.Material("thin-glass", ior=1.001, tint_rgb=(0.9, 0.7, 0.5)))

    m, _ = principled("P alpha", base_color=base, roughness=0.5, alpha=0.4,
                      emission_color=(1.0, 1.0, 1.0), emission_strength=2.0)
    # The surface where it is there, and a coverage of 0.4: the library
    # passes the holes (emission with them) and its shadow rays keep 0.6.
    same("Principled Alpha 0.4 -> the material, its emission whole, where it covers",
         cache.native_material(m), plastic(base, 0.25, emission_rgb=(2.0, 2.0, 2.0)))
    root = export.compile_material(m).spec[1]
    coverage = (root["shader"].evaluate()[root["alpha_input"]][0]
                if "alpha_input" in root and root.get("shader") is not None else None)
    check("... with a coverage of 0.4 (the root's alpha input)",
          coverage is not None and abs(coverage - 0.4) < 1e-6, "coverage %s" % coverage)

    m, _ = node_material("Emission", "ShaderNodeEmission",
                         {"Color": (1.0, 0.9, 0.8, 1.0), "Strength": 5.0})
    same("Emission -> black emitter of colour x strength", cache.native_material(m),
         native.Material("emission", emission_rgb=(5.0, 4.5, 4.0)))

    # Mix Shader of Diffuse and Glossy, through a Reroute.
    m = new_material("Mix")
    nodes, links = m.node_tree.nodes, m.node_tree.links
    for node in list(nodes):
        if node.bl_idname != "ShaderNodeOutputMaterial":
            nodes.remove(node)
    output = [n for n in nodes if n.bl_idname == "ShaderNodeOutputMaterial"][0]
    mix = nodes.new("ShaderNodeMixShader")
    mix.inputs[0].default_value = 0.25
    diffuse = nodes.new("ShaderNodeBsdfDiffuse")
    diffuse.inputs["Color"].default_value = (0.2, 0.5, 0.3, 1.0)
    glossy = nodes.new("ShaderNodeBsdfGlossy")
    glossy.inputs["Roughness"].default_value = 0.5
    glossy.inputs["Color"].default_value = (1.0, 1.0, 1.0, 1.0)
    reroute = nodes.new("NodeReroute")
    links.new(diffuse.outputs[0], mix.inputs[1])
    links.new(glossy.outputs[0], mix.inputs[2])
    links.new(mix.outputs[0], reroute.inputs[0])
    links.new(reroute.outputs[0], output.inputs["Surface"])
    same("Mix Shader 0.25 (through a Reroute) -> mix(Lambert, conductor, 0.25)",
         cache.native_material(m),
         native.Material("mix", base=lam((0.2, 0.5, 0.3)), mix_weight=0.25,
                         second=native.Material("conductor", fresnel_schlick=1,
                                                color_rgb=(1, 1, 1), roughness=0.25,
                                                multiscatter=GLOSSY_MS)))

    # Mix of Emission and Diffuse: scattering (1 - w) Lambert, emission w E.
    emitter = nodes.new("ShaderNodeEmission")
    emitter.inputs["Color"].default_value = (1.0, 1.0, 1.0, 1.0)
    emitter.inputs["Strength"].default_value = 4.0
    links.new(emitter.outputs[0], mix.inputs[2])
    same("Mix Shader of Diffuse and Emission -> mix(Lambert, black, w), emission w E",
         cache.native_material(m),
         native.Material("mix", base=lam((0.2, 0.5, 0.3)), mix_weight=0.25,
                         second=native.Material("emission"),
                         emission_rgb=(1.0, 1.0, 1.0)))

    # An output for Cycles beside the (active) one for all engines: the
    # Cycles one is what Cycles renders, so Sunlit takes it.
    m, _ = node_material("Two outputs", "ShaderNodeBsdfDiffuse",
                         {"Color": (0.9, 0.1, 0.1, 1.0)})
    cycles_out = m.node_tree.nodes.new("ShaderNodeOutputMaterial")
    cycles_out.target = "CYCLES"
    blue = m.node_tree.nodes.new("ShaderNodeBsdfDiffuse")
    blue.inputs["Color"].default_value = (0.1, 0.1, 0.9, 1.0)
    m.node_tree.links.new(blue.outputs[0], cycles_out.inputs["Surface"])
    same("the Cycles-target Material Output wins over the ALL one",
         cache.native_material(m), lam((0.1, 0.1, 0.9)))

    m = new_material("No output")
    for node in list(m.node_tree.nodes):
        m.node_tree.nodes.remove(node)
    same("no Material Output -> black (as Cycles)", cache.native_material(m),
         native.Material("emission"))

    same("an empty slot (None) -> grey Lambert 0.8", cache.native_material(None),
         lam((0.8, 0.8, 0.8)))

    a, _ = node_material("Index A", "ShaderNodeBsdfDiffuse")
    b, _ = node_material("Index B", "ShaderNodeBsdfDiffuse")
    # The scene numbers its materials in order, so a probe added before and
    # after tells how many the cache added.
    before = scene.add_material(lam((0.5, 0.5, 0.5)))
    ia, ib = cache.material_index(scene, a), cache.material_index(scene, b)
    again = (cache.material_index(scene, a), cache.material_index(scene, b))
    grey, grey_again = cache.material_index(scene, None), cache.material_index(scene, None)
    added = scene.add_material(lam((0.5, 0.5, 0.5))) - before - 1
    check("material_index: one index per material, added once",
          ia != ib and again == (ia, ib) and grey == grey_again and grey not in (ia, ib)
          and added == 3, "indices %s %s %s, %d added" % (ia, ib, grey, added))


class _Socket:
    def __init__(self, name, value):
        self.name, self.default_value = name, value
        self.is_linked, self.links = False, []
        self.type = "RGBA" if isinstance(value, tuple) else "VALUE"


class _Inputs(list):
    def get(self, name, default=None):
        return next((s for s in self if s.name == name), default)

    def __getitem__(self, key):
        if isinstance(key, str):
            return self.get(key)
        return list.__getitem__(self, key)


class _Node:
    bl_idname, mute = "ShaderNodeBsdfPrincipled", False

    def __init__(self, name, values):
        self.name = name
        self.inputs = _Inputs(_Socket(k, v) for k, v in values.items())


class _Stub:
    def __init__(self, name):
        self.name = name


def case_naming(cache):
    """The same Principled material written in 3.x and in 4.x/5.x terms."""
    base, ior = (0.6, 0.3, 0.2), 1.45
    f0 = ((ior - 1) / (ior + 1)) ** 2
    logical = dict(base_color=base, metallic=0.25, roughness=0.4, transmission=0.3,
                   ior=ior, coat_weight=0.5, coat_roughness=0.2,
                   emission_color=(1.0, 0.5, 0.25), emission_strength=2.0)
    v3, v4 = (3, 4, 1), (5, 0, 1)
    names3, names4 = compat.principled_socket_names(v3), compat.principled_socket_names(v4)
    # 3.x: F0 = 0.08 x Specular; 4.x: F0(IOR) x 2 x Specular IOR Level.
    stub3 = _Node("Principled BSDF", dict(
        {names3[k]: (v + (1.0,) if isinstance(v, tuple) else v) for k, v in logical.items()},
        **{names3["specular"]: f0 / 0.08, names3["transmission_roughness"]: 0.0}))
    stub4 = _Node("Principled BSDF", dict(
        {names4[k]: (v + (1.0,) if isinstance(v, tuple) else v) for k, v in logical.items()},
        **{names4["specular"]: 0.5, names4["coat_ior"]: 1.5,
           names4["coat_tint"]: (1.0, 1.0, 1.0, 1.0)}))
    check("3.x and 4.x socket names differ where Blender 4.0 renamed them",
          names3["coat_weight"] == "Clearcoat" and names4["coat_weight"] == "Coat Weight"
          and names3["emission_color"] == "Emission"
          and names4["emission_color"] == "Emission Color")

    # Expected, written out from the documented mappings: 4.0+ layered
    # (Principled v2), 3.x added (Cycles' Principled v1).
    alpha = 0.16
    glass_w = 0.75 * 0.3
    glass = native.Material("dielectric", ior=ior, roughness=alpha, tint_rgb=base)
    dielectric = native.Material("coat", base=lam(base), ior=export.ior_from_f0(f0),
                                 roughness=alpha, coat_layering=1)
    metal = native.Material("conductor", fresnel_schlick=1, color_rgb=base, roughness=alpha)
    opaque = native.Material("mix", base=dielectric, second=metal,
                             mix_weight=0.25 / (1 - glass_w))
    coated = native.Material("mix", base=opaque, mix_weight=0.5,
                             second=native.Material("coat", base=opaque, ior=1.5,
                                                    roughness=0.04, coat_layering=1))
    expected4 = native.Material("mix", base=coated, mix_weight=glass_w,
                                emission_rgb=(2.0, 1.0, 0.5), second=glass)
    diffuse3 = native.Material("disney-diffuse", color_rgb=tuple(0.75 * 0.7 * c for c in base),
                               roughness=alpha)
    specular3 = specular_3x(tuple(0.75 * f0 + 0.25 * c for c in base), alpha, ior)
    clearcoat3 = specular_3x((0.04,) * 3, 0.04)
    expected3 = native.Material(
        "add", base=native.Material("add", base=native.Material(
            "add", base=diffuse3, second=specular3, mix_weight=0.7),
            second=clearcoat3, mix_weight=0.125),
        second=glass, mix_weight=glass_w, emission_rgb=(2.0, 1.0, 0.5))

    built = {}
    for label, node, version, expected in (("3.x names", stub3, v3, expected3),
                                           ("4.x names", stub4, v4, expected4)):
        builder = export._Builder(_Stub("Naming " + label), version)
        spec, emission = builder.principled(node)
        built[label] = export.build_material(spec, emission)
        same("Principled in %s -> the documented material" % label, built[label], expected)
    d = difference(built["3.x names"], built["4.x names"])
    check("Principled in 3.x and 4.x naming give Cycles' two models (v1 added, v2 layered)",
          d > 100 * TOLERANCE, "difference %.2g" % d)
    expected = expected4 if _layered() else expected3

    # Subsurface: 3.x blends the diffuse colour towards Subsurface Color
    # (Cycles 3.x); 4.0+ keeps Base Color. Both render diffuse, with a note.
    sss = {"Base Color": (0.8, 0.6, 0.4, 1.0), "Roughness": 0.5}
    stub3 = _Node("Principled BSDF", dict(sss, **{"Subsurface": 0.5, "Specular": 0.5,
                                                  "Subsurface Color": (0.2, 0.4, 0.8, 1.0)}))
    stub4 = _Node("Principled BSDF", dict(sss, **{"Subsurface Weight": 0.5, "IOR": 1.5,
                                                  "Specular IOR Level": 0.5}))
    for label, node, version, colour in (("3.x", stub3, v3, (0.5, 0.5, 0.6)),
                                         ("4.x", stub4, v4, (0.8, 0.6, 0.4))):
        builder = export._Builder(_Stub("SSS " + label), version)
        spec, emission = builder.principled(node)
        same("Principled subsurface 0.5 in %s -> diffuse of %s" % (label, colour),
             export.build_material(spec, emission), plastic(colour, 0.25, version=version))

    values = {P[k]: v for k, v in logical.items()}
    values[P["specular"]] = 0.5 if bpy.app.version >= (4, 0, 0) else f0 / 0.08
    m, _ = principled("Naming real", **{k: v for k, v in logical.items()})
    m.node_tree.nodes["Principled BSDF"].inputs[P["specular"]].default_value = \
        values[P["specular"]]
    m.node_tree.nodes["Principled BSDF"].distribution = "GGX"  # as the stubs (no attribute)
    same("the real Principled node of Blender %d.%d -> the same material"
         % bpy.app.version[:2], cache.native_material(m), expected)


def _lambert_colour_register(spec):
    """The register a Lambert's colour reads, anywhere in a spec tree."""
    kind, fields, base, second = spec
    if kind == "lambert" and "color_input" in fields:
        return fields["color_input"]
    for child in (base, second):
        if child is not None:
            found = _lambert_colour_register(child)
            if found is not None:
                return found
    return None


def case_textures(cache, folder):
    """An input driven by an image reads the image at the hit's UV (the
    material's program, compile.py), texel by texel: a float image as
    stored, an sRGB byte image decoded, a Non-Color one as stored; no
    warning. Node graphs in depth: test_node_graphs.py."""
    size = (4, 2)
    rng = np.random.default_rng(7)
    rgba = np.concatenate([rng.random((8, 3)), np.ones((8, 1))], axis=1).astype(np.float32)
    linear = bpy.data.images.new("linear-test", *size, float_buffer=True)
    linear.pixels.foreach_set(rgba.ravel())
    srgb = bpy.data.images.new("srgb-test", *size, float_buffer=False)
    srgb.pixels.foreach_set(np.full(32, 0.5, dtype=np.float32))
    data = bpy.data.images.new("data-test", *size, float_buffer=False)
    data.colorspace_settings.name = "Non-Color"
    data.pixels.foreach_set(np.full(32, 0.5, dtype=np.float32))
    texel = (2, 1)  # column, row from the bottom
    uv = ((texel[0] + 0.5) / size[0], (texel[1] + 0.5) / size[1])

    for image, expected, what in (
            (linear, tuple(rgba[texel[1] * size[0] + texel[0], :3]), "a float image: its texel"),
            (srgb, (((128 / 255 + 0.055) / 1.055) ** 2.4,) * 3,
             "an sRGB byte image: its texel decoded (linear)"),
            (data, (128 / 255,) * 3, "a Non-Color byte image: its stored value")):
        m, diffuse = node_material("Textured " + image.name, "ShaderNodeBsdfDiffuse")
        texture = m.node_tree.nodes.new("ShaderNodeTexImage")
        texture.image = image
        texture.interpolation = "Closest"
        m.node_tree.links.new(texture.outputs["Color"], diffuse.inputs["Color"])
        local = export.MaterialCache()
        local.native_material(m)
        build = export.compile_material(m)
        register = _lambert_colour_register(build.spec)
        shader = build.spec[1].get("shader")
        value = (shader.evaluate(uv=uv)[register][:3] if shader is not None
                 and register is not None else (0.0, 0.0, 0.0))
        d = float(np.max(np.abs(np.asarray(value) - expected)))
        check("a Color driven by %s (%.4f)" % (what, expected[0]), d < 1e-5,
              "got %s, difference %.2g" % (tuple(value), d))
        check("... without a warning", not local.warnings, "; ".join(local.warnings))


def case_warnings(folder):
    m, node = principled("Warned", base_color=(0.5, 0.5, 0.5), roughness=0.5)
    node.name = "Skin shader"
    node.inputs[P["subsurface"]].default_value = 0.3
    # 4.0+'s sheen is not rendered (warned); 3.x's is (test_principled_versions).
    layered = bpy.app.version >= (4, 0, 0)
    if layered:
        node.inputs[P["sheen"]].default_value = 0.5
    # A node the compiler does not evaluate (Wireframe needs the
    # triangle's edges) feeding Roughness: its own warning, and the input
    # takes its own value.
    wires = m.node_tree.nodes.new("ShaderNodeWireframe")
    wires.name = "Checks"
    m.node_tree.links.new(wires.outputs["Fac"], node.inputs[P["roughness"]])
    cache, scene = export.MaterialCache(), native.Scene()
    for _ in range(3):
        cache.material_index(scene, m)
    cache.material_index(native.Scene(), m)
    text = next((w for w in cache.warnings if "'Skin shader'" in w), "")
    check("approximated nodes: ONE warning per node, however often the material is used",
          len(cache.warnings) == 2, "%d: %s" % (len(cache.warnings), cache.warnings))
    check("... naming the material, the node and what is approximated",
          all(word in text for word in ("'Warned'", P["subsurface"])
              + ((P["sheen"],) if layered else ())), text)
    check("... and the node not evaluated", any(
        "'Checks'" in w and "'Warned'" in w and "not evaluated" in w for w in cache.warnings),
        "; ".join(cache.warnings))
    # 3.x: diffuse colour 0.7 x 0.5 + 0.3 x Subsurface Color's default 0.8.
    grey = 0.59 if bpy.app.version < (4, 0, 0) else 0.5
    same("... and rendering the nearest material (the linked roughness's own 0.5)",
         cache.native_material(m), plastic((grey, grey, grey), 0.25))
    second = export.MaterialCache()
    second.material_index(native.Scene(), m)
    check("a new render (cache) warns again, once per node", len(second.warnings) == 2)

    m, node = node_material("Translucent", "ShaderNodeBsdfTranslucent",
                            {"Color": (0.2, 0.4, 0.6, 1.0)})
    cache = export.MaterialCache()
    built = cache.native_material(m)
    same("an unsupported node -> a Lambert of its colour", built, lam((0.2, 0.4, 0.6)))
    check("... with one warning naming material and node", len(cache.warnings) == 1
          and "'Translucent'" in cache.warnings[0] and node.name in cache.warnings[0],
          "; ".join(cache.warnings))

    warned = {}
    for distribution, roughness in (("MULTI_GGX", 0.7), ("GGX", 0.7), ("MULTI_GGX", 0.2)):
        m, node = node_material("Glossy %s %.1f" % (distribution, roughness),
                                "ShaderNodeBsdfGlossy", {"Roughness": roughness})
        node.distribution = distribution
        cache = export.MaterialCache()
        cache.native_material(m)
        warned[(distribution, roughness)] = [t for t in cache.warnings if "Multiscatter" in t]
    check("Multiscatter GGX is rendered (the library's energy compensation): no warning",
          not any(warned.values()), str(warned))

    # Ten Mix Shaders nested, Diffuse leaves: deeper than the library's 8
    # levels, so the deepest are cut to their heavier side, with a warning.
    m = new_material("Deep")
    nodes, links = m.node_tree.nodes, m.node_tree.links
    output = [n for n in nodes if n.bl_idname == "ShaderNodeOutputMaterial"][0]
    socket = output.inputs["Surface"]
    for level in range(10):
        mix = nodes.new("ShaderNodeMixShader")
        mix.inputs[0].default_value = 0.3
        leaf = nodes.new("ShaderNodeBsdfDiffuse")
        leaf.inputs["Color"].default_value = (0.1 * level, 0.5, 0.5, 1.0)
        links.new(mix.outputs[0], socket)
        links.new(leaf.outputs[0], mix.inputs[2])
        socket = mix.inputs[1]
    last = nodes.new("ShaderNodeBsdfDiffuse")
    links.new(last.outputs[0], socket)
    cache = export.MaterialCache()
    built = cache.native_material(m)
    spec, _, _ = export.spec_from_material(m)
    check("a tree deeper than the library's 8 levels builds, cut to 8, with one warning",
          built is not None and export._depth(spec) == 8 and len(cache.warnings) == 1
          and "nests deeper" in cache.warnings[0], "; ".join(cache.warnings))

    m, _ = node_material("Plain diffuse", "ShaderNodeBsdfDiffuse")
    cache = export.MaterialCache()
    cache.native_material(m)
    check("an exactly mapped material gives no warning", cache.warnings == [],
          "; ".join(cache.warnings))


def _write_merl(path, pi_fr_red, sizes=(4, 4, 8)):
    """A MERL file of a constant BRDF: raw values whose channel scales
    (1, 1.15, 1.66)/1500 give pi f_r = pi_fr_red x (1, 1.15, 1.66)."""
    count = sizes[0] * sizes[1] * sizes[2]
    raw = pi_fr_red / math.pi * 1500.0
    with open(path, "wb") as f:
        f.write(np.array(sizes, dtype="<i4").tobytes())
        f.write(np.full(3 * count, raw, dtype="<f8").tobytes())


def case_tables(folder):
    stats = export.table_cache_stats

    # TABULAR, DDR written by the library.
    path = os.path.join(folder, "gold.ddr")
    native.Brdf.bake("ggx-conductor", 8, roughness=0.3).save_ddr(path)
    m = new_material("Measured")
    m.sunlit.kind = "TABULAR"
    m.sunlit.brdf_path = path
    loads = stats()["loads"]
    first = export.MaterialCache()
    built = first.native_material(m)
    same("TABULAR (DDR from Brdf.save_ddr) -> the table material", built,
         native.Material("table", table=native.Brdf.load_ddr(path)))
    export.MaterialCache().material_index(native.Scene(), m)
    first.material_index(native.Scene(), m)
    check("the file is loaded once across renders", stats()["loads"] - loads == 1,
          "%d loads" % (stats()["loads"] - loads))

    native.Brdf.bake("ggx-conductor", 8, roughness=0.6).save_ddr(path)
    st = os.stat(path)
    os.utime(path, ns=(st.st_atime_ns, st.st_mtime_ns + 2_000_000_000))
    rebuilt = export.MaterialCache().native_material(m)
    check("a changed file (new mtime) is loaded again", stats()["loads"] - loads == 2,
          "%d loads" % (stats()["loads"] - loads))
    same("... and renders its new content", rebuilt,
         native.Material("table", table=native.Brdf.load_ddr(path)))

    # TABULAR, MERL (resampled at the material's resolution).
    merl = os.path.join(folder, "constant.binary")
    _write_merl(merl, 0.5)
    m = new_material("MERL")
    m.sunlit.kind = "TABULAR"
    m.sunlit.brdf_path = merl
    m.sunlit.resolution = 8
    built = export.MaterialCache().native_material(m)
    same("TABULAR (MERL, resolution 8) -> the table material", built,
         native.Material("table", table=native.Brdf.load_merl(merl, 8)))
    wo, wi = PAIRS[1]
    value = built.evaluate(wo, wi)
    analytic = 0.5 * np.array([1.0, 1.15, 1.66]) / math.pi * wi[2]
    check("... whose value is MERL's f_r x cos (constant file)",
          np.allclose(value, analytic, rtol=1e-5), "%s against %s" % (value, analytic))

    # CAR_PAINT, baked once per parameter set.
    m = new_material("Paint")
    m.sunlit.kind = "CAR_PAINT"
    m.sunlit.albedo = (0.5, 0.03, 0.05)
    m.sunlit.pearlescent = True
    m.sunlit.resolution = 8
    bakes = stats()["bakes"]
    built = export.MaterialCache().native_material(m)
    direct = native.Brdf.bake("car-paint", 8, albedo_rgb=(0.5, 0.03, 0.05), pearlescent=1)
    same("CAR_PAINT -> the baked car-paint table", built,
         native.Material("table", table=direct))
    export.MaterialCache().native_material(m)
    check("the car paint is baked once for the same parameters",
          stats()["bakes"] - bakes == 1, "%d bakes" % (stats()["bakes"] - bakes))
    m.sunlit.flake_weight = 0.6
    export.MaterialCache().native_material(m)
    check("... and again when a parameter changes", stats()["bakes"] - bakes == 2,
          "%d bakes" % (stats()["bakes"] - bakes))
    defaults = bpy.data.materials.new("Paint defaults").sunlit
    cli = native.brdf_model_params("car-paint")
    check("the car-paint fields default to `sunlit brdf bake car-paint`'s",
          tuple(defaults.albedo) == tuple(np.float32(cli.albedo_rgb[:]))
          and abs(defaults.coat_ior - cli.coat_ior) < 1e-6
          and abs(defaults.coat_roughness - cli.coat_roughness) < 1e-6
          and abs(defaults.flake_roughness - cli.flake_roughness) < 1e-6
          and abs(defaults.flake_weight - cli.flake_weight) < 1e-6
          and np.allclose(defaults.flake_rgb, cli.flake_rgb[:])
          and np.allclose(defaults.flake_rgb_far, cli.flake_rgb_far[:])
          and defaults.pearlescent == bool(cli.pearlescent))

    # Renders on several threads (final, viewport, previews) share the
    # cache: a table asked for at once by four threads is made once.
    made = []

    def make():
        made.append(1)
        time.sleep(0.05)
        return object()

    threads = [threading.Thread(target=export._cached_table, args=(("lock test",), make))
               for _ in range(4)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    check("four threads asking for one table at once make it once", len(made) == 1,
          "%d made" % len(made))

    # Failures: clear errors naming the material and the file.
    def error_of(material):
        try:
            export.MaterialCache().material_index(native.Scene(), material)
        except export.MaterialError as error:
            return str(error)
        return None

    m = new_material("Lost table")
    m.sunlit.kind = "TABULAR"
    m.sunlit.brdf_path = os.path.join(folder, "missing.ddr")
    text = error_of(m) or ""
    check("a missing BRDF file: MaterialError naming the material and the file",
          "'Lost table'" in text and "missing.ddr" in text, text)
    corrupt = os.path.join(folder, "corrupt.ddr")
    with open(corrupt, "w") as f:
        f.write("TypeSym PlaneSymmetrical\nsigma 3\n 0 45\n")
    m.sunlit.brdf_path = corrupt
    text = error_of(m) or ""
    check("a corrupt BRDF file: MaterialError naming the material, the file and the line",
          "'Lost table'" in text and "corrupt.ddr" in text and "line" in text, text)
    m.sunlit.brdf_path = ""
    text = error_of(m) or ""
    check("TABULAR without a file: MaterialError naming the material",
          "'Lost table'" in text and "no BRDF file" in text, text)
    m = new_material("Coarse paint")
    m.sunlit.kind = "CAR_PAINT"
    m.sunlit.resolution = 1
    text = error_of(m) or ""
    check("a table resolution of 1: MaterialError naming the material",
          "'Coarse paint'" in text and "resolution" in text, text)
    ok, _ = node_material("After errors", "ShaderNodeBsdfDiffuse")
    check("the cache still works after the errors",
          export.MaterialCache().material_index(native.Scene(), ok) == 0)


class _Context:
    def __init__(self, engine, material):
        self.engine, self.material = engine, material


def case_saved(folder):
    """material.sunlit survives a save and a reload (enum by its number)."""
    m = new_material("Saved paint")
    m.use_fake_user = True  # a material nothing uses is not saved otherwise
    m.sunlit.kind = "CAR_PAINT"
    m.sunlit.flake_weight = 0.55
    m.sunlit.pearlescent = True
    m.sunlit.resolution = 8
    path = os.path.join(folder, "saved.blend")
    bpy.ops.wm.save_as_mainfile(filepath=path)
    bpy.ops.wm.open_mainfile(filepath=path)
    back = bpy.data.materials["Saved paint"].sunlit
    check("material.sunlit reloads from a saved .blend",
          back.kind == "CAR_PAINT" and abs(back.flake_weight - 0.55) < 1e-6
          and back.pearlescent and back.resolution == 8)


def case_registration():
    from sunlit.materials import panel, properties
    kinds = [(item[0], item[3]) for item in properties.KIND_ITEMS]
    check("kind items carry fixed numbers AUTO 0, TABULAR 1, CAR_PAINT 2",
          kinds == [("AUTO", 0), ("TABULAR", 1), ("CAR_PAINT", 2)], str(kinds))
    m = bpy.data.materials.new("Panel")
    check("the Material panel shows for Sunlit only",
          panel.SUNLIT_PT_material.poll(_Context("SUNLIT", m))
          and not panel.SUNLIT_PT_material.poll(_Context("CYCLES", m))
          and not panel.SUNLIT_PT_material.poll(_Context("SUNLIT", None)))
    class Layout:
        """Records what draw() asks for; every property must exist."""
        use_property_split, active = False, True

        def __init__(self, seen):
            self.seen = seen

        def prop(self, data, name, **_):
            self.seen.append((name, hasattr(data, name)))

        def row(self, **_):
            return self

        column = row

        def label(self, **_):
            pass

    drawn = {}
    for kind in ("AUTO", "TABULAR", "CAR_PAINT"):
        m.sunlit.kind = kind
        seen = []
        try:
            panel.SUNLIT_PT_material.draw(
                type("P", (), {"layout": Layout(seen)})(), _Context("SUNLIT", m))
        except Exception as error:  # a typo in draw() shows here
            seen.append((repr(error), False))
        drawn[kind] = seen
    check("the panel draws every kind with existing properties (car paint: all 9)",
          all(ok for seen in drawn.values() for _, ok in seen)
          and len(drawn["CAR_PAINT"]) == 10 and ("brdf_path", True) in drawn["TABULAR"],
          str(drawn))
    for _ in range(2):
        sunlit.unregister()
        gone = not hasattr(bpy.types.Material, "sunlit")
        sunlit.register()
    check("the add-on unregisters cleanly (material.sunlit gone) and registers again, twice",
          gone and hasattr(bpy.types.Material, "sunlit")
          and hasattr(bpy.types, "SUNLIT_PT_material"))


def main():
    sunlit.register()
    try:
        cache, scene = export.MaterialCache(), native.Scene()
        with tempfile.TemporaryDirectory() as folder:
            case_nodes(cache, scene)
            case_naming(cache)
            case_textures(cache, folder)
            case_warnings(folder)
            case_tables(folder)
            case_registration()
            case_saved(folder)
    finally:
        sunlit.unregister()


blender_probe.run(lambda checks: main(), "materials", CHECKS)
