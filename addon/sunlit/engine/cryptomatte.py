"""Cryptomatte passes as Blender writes them (Friedman, Jones 2015, "Fully
Automatic ID Mattes with Support for Motion Blur and Transparency", and the
Cryptomatte specification 1.2.0 that the Psyop reference implementation and
Blender follow): View Layer > Passes > Cryptomatte > Object, Material,
Asset, with Levels (ViewLayer.pass_cryptomatte_depth).

For each type, ceil(levels / 2) RGBA passes "CryptoObject00", "01", ...
each holding two ranks: (id, coverage, id, coverage), the ranks by
coverage, the largest first. An id is the name's MurmurHash3_x86_32 (seed 0)
as a float32 whose bits are the hash, its exponent bits moved off 0 and 255
so that it is never a denormal, an infinity or a NaN (the specification's
"uint32_to_float32"). The names: the object's (an instance takes the
instanced object's), the material's, the asset's (the object's topmost
parent). The render result carries the manifest, which Blender writes into
the EXR's header and its Cryptomatte node reads:
    cryptomatte/<first 7 hex digits of the layer name's hash>/name       "<view layer>.CryptoObject"
                                                            /hash       "MurmurHash3_32"
                                                            /conversion "uint32_to_float32"
                                                            /manifest   {"<name>": "<8 hex digits>", ...}

The library keeps each pixel's coverage per instance and per material
(sunlit_render_read_cryptomatte); here the ids become names' hashes, the
instances of one object (and the objects of one asset) are merged, and the
ranks are sorted again.
"""

import json
import struct

import numpy as np

# (ViewLayer flag, pass prefix, the library's kind of id).
TYPES = (("use_pass_cryptomatte_object", "CryptoObject", "instance"),
         ("use_pass_cryptomatte_material", "CryptoMaterial", "material"),
         ("use_pass_cryptomatte_asset", "CryptoAsset", "instance"))

# The most levels the library keeps (SUNLIT_MAX_CRYPTOMATTE_RANKS) and
# Blender's default.
MAX_LEVELS = 16
DEFAULT_LEVELS = 6


def murmur3_32(data, seed=0):
    """MurmurHash3_x86_32 (Appleby, the reference MurmurHash3.cpp) of bytes."""
    c1, c2, mask = 0xCC9E2D51, 0x1B873593, 0xFFFFFFFF
    h = seed & mask
    blocks = len(data) // 4
    for (k,) in struct.iter_unpack("<I", data[:blocks * 4]):
        k = (k * c1) & mask
        k = ((k << 15) | (k >> 17)) & mask
        k = (k * c2) & mask
        h ^= k
        h = ((h << 13) | (h >> 19)) & mask
        h = (h * 5 + 0xE6546B64) & mask
    tail = data[blocks * 4:]
    k = 0
    for i, byte in enumerate(tail):
        k |= byte << (8 * i)
    if tail:
        k = (k * c1) & mask
        k = ((k << 15) | (k >> 17)) & mask
        k = (k * c2) & mask
        h ^= k
    h ^= len(data)
    h ^= h >> 16
    h = (h * 0x85EBCA6B) & mask
    h ^= h >> 13
    h = (h * 0xC2B2AE35) & mask
    h ^= h >> 16
    return h


def name_hash(name):
    """(the uint32 hash, its float32 id) of a name."""
    h = murmur3_32(name.encode("utf-8"))
    exponent = (h >> 23) & 0xFF
    bits = h ^ (1 << 23) if exponent in (0, 255) else h
    return h, struct.unpack("<f", struct.pack("<I", bits))[0]


def levels(view_layer):
    """The view layer's Levels, within what the library keeps."""
    depth = int(getattr(view_layer, "pass_cryptomatte_depth", DEFAULT_LEVELS) or DEFAULT_LEVELS)
    return max(1, min(depth, MAX_LEVELS))


def wanted(view_layer):
    """The TYPES entries the view layer asks for."""
    return [entry for entry in TYPES if getattr(view_layer, entry[0], False)]


def pass_specs(view_layer):
    """(name, channels, channel ids, type) of every Cryptomatte pass asked
    for, as Cycles registers them."""
    count = (levels(view_layer) + 1) // 2
    return [("%s%02d" % (prefix, i), 4, "rgba", "COLOR")
            for _, prefix, _ in wanted(view_layer) for i in range(count)]


def layer_key(layer_name):
    """The metadata prefix of a Cryptomatte layer: "cryptomatte/<7 hex>/"."""
    return "cryptomatte/%s/" % ("%08x" % murmur3_32(layer_name.encode("utf-8")))[:7]


def _merged_ranks(hashes, coverage):
    """Per pixel, the coverage of equal hashes summed into the first of
    them, then the ranks sorted by coverage (the largest first)."""
    hashes, coverage = hashes.copy(), coverage.copy()
    ranks = hashes.shape[-1]
    for k in range(1, ranks):
        for j in range(k):
            same = (hashes[..., j] == hashes[..., k]) & (coverage[..., k] > 0)
            coverage[..., j] += np.where(same, coverage[..., k], 0.0)
            coverage[..., k] = np.where(same, 0.0, coverage[..., k])
    order = np.argsort(-coverage, axis=-1, kind="stable")
    hashes = np.take_along_axis(hashes, order, axis=-1)
    coverage = np.take_along_axis(coverage, order, axis=-1)
    hashes[coverage <= 0.0] = 0.0
    return hashes, coverage


def layer_passes(render, view_layer, instance_names, material_names):
    """({pass name: H x W x 4 float32, bottom row first}, [(metadata key,
    value)]) of the Cryptomatte types the view layer asks for, from a
    finished native.Render with cryptomatte_ranks = levels(view_layer).
    instance_names: {instance id: (object name, asset name)};
    material_names: {material index: name} ("" : no id)."""
    out, metadata = {}, []
    depth = levels(view_layer)
    for _, prefix, kind in wanted(view_layer):
        ids, coverage = render.read_cryptomatte(kind, flip=True)
        if kind == "material":
            names = {index: name for index, name in material_names.items() if name}
        else:
            which = 1 if prefix == "CryptoAsset" else 0
            names = {index: pair[which] for index, pair in instance_names.items()}
        lookup = np.zeros(max(names, default=-1) + 2, np.float32)
        manifest = {}
        for index, name in names.items():
            h, value = name_hash(name)
            lookup[index + 1] = value  # -1 (no id) reads slot 0
            manifest[name] = "%08x" % h
        keys = np.clip(ids.astype(np.int64) + 1, 0, len(lookup) - 1)
        hashes = lookup[keys]
        coverage = np.where(hashes == 0.0, 0.0, coverage).astype(np.float32)
        hashes, coverage = _merged_ranks(hashes, coverage)
        height, width = hashes.shape[:2]
        for i in range((depth + 1) // 2):
            image = np.zeros((height, width, 4), np.float32)
            for slot in range(2):
                rank = 2 * i + slot
                if rank < hashes.shape[-1] and rank < depth:
                    image[..., 2 * slot] = hashes[..., rank]
                    image[..., 2 * slot + 1] = coverage[..., rank]
            out["%s%02d" % (prefix, i)] = image
        layer_name = "%s.%s" % (view_layer.name, prefix)
        key = layer_key(layer_name)
        metadata += [(key + "name", layer_name), (key + "hash", "MurmurHash3_32"),
                     (key + "conversion", "uint32_to_float32"),
                     (key + "manifest", json.dumps(manifest, separators=(",", ":"),
                                                   sort_keys=True))]
    return out, metadata
