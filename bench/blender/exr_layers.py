"""A reader of the uncompressed scanline OpenEXR files Blender writes for its
passes (File Output > OpenEXR MultiLayer, 32-bit float, codec None): bpy
cannot read a multilayer image's passes in background mode, and the
interpreter of the bpy module has no OpenImageIO. Used by the engine's tests
(tests/blender/engine_testing.py) and the benchmarks that read passes
(bench_shadow_catcher.py). Plain struct and numpy, no Blender."""

import struct

import numpy as np


def header_strings(path):
    """{name: text} of the string attributes of an OpenEXR file's first
    header (Blender writes a render's metadata there: its stamp and the
    Cryptomatte manifest)."""
    with open(path, "rb") as handle:
        data = handle.read()
    if data[:4] != b"\x76\x2f\x31\x01":
        raise ValueError("%s is not an OpenEXR file" % path)
    attributes, _ = _exr_header(data, 8)
    return {name: value.decode("utf-8", "replace")
            for name, (kind, value) in attributes.items() if kind == "string"}


def _exr_header(data, pos):
    """(attributes {name: (type, bytes)}, position after the header)."""
    attributes = {}
    while data[pos] != 0:
        end = data.index(b"\0", pos)
        name = data[pos:end].decode()
        pos = end + 1
        end = data.index(b"\0", pos)
        kind = data[pos:end].decode()
        pos = end + 1
        (size,) = struct.unpack_from("<i", data, pos)
        pos += 4
        attributes[name] = (kind, data[pos:pos + size])
        pos += size
    return attributes, pos + 1


def _exr_part(attributes, path):
    """(channel names in file order, width, height, y0) of one header."""
    if attributes["compression"][1][0] != 0:
        raise ValueError("%s is compressed" % path)
    channels, raw, at = [], attributes["channels"][1], 0
    while raw[at] != 0:
        end = raw.index(b"\0", at)
        if struct.unpack_from("<i", raw, end + 1)[0] != 2:
            raise ValueError("a channel of %s is not 32-bit float" % path)
        channels.append(raw[at:end].decode())
        at = end + 1 + 16
    x0, y0, x1, y1 = struct.unpack("<4i", attributes["dataWindow"][1])
    return channels, x1 - x0 + 1, y1 - y0 + 1, y0


def read_exr(path):
    """{channel name: H x W float32 (top row first)} of an uncompressed
    scanline OpenEXR file of 32-bit float channels, single-part (Blender
    3.4's multilayer files) or multi-part (5.0's: one part per pass).
    OpenEXR's file layout ("Technical Introduction to OpenEXR", "OpenEXR
    File Layout"): the version word (bit 12: multi-part), the headers (a
    multi-part file ends their list with an empty one), one line offset
    table per part, then chunks: [part number,] y, byte count and each
    channel's values for the line, channels in name order."""
    with open(path, "rb") as handle:
        data = handle.read()
    if data[:4] != b"\x76\x2f\x31\x01":
        raise ValueError("%s is not an OpenEXR file" % path)
    (version,) = struct.unpack_from("<i", data, 4)
    multipart = bool(version & 0x1000)
    pos, parts = 8, []
    while True:
        attributes, pos = _exr_header(data, pos)
        parts.append(_exr_part(attributes, path))
        if not multipart or data[pos] == 0:
            break
    if multipart:
        pos += 1
    pos += 8 * sum(height for _, _, height, _ in parts)  # the offset tables
    out = {}
    for channels, width, height, _ in parts:
        for name in channels:
            out[name] = np.empty((height, width), dtype=np.float32)
    for _ in range(sum(height for _, _, height, _ in parts)):
        part = 0
        if multipart:
            (part,) = struct.unpack_from("<i", data, pos)
            pos += 4
        channels, width, _, y0 = parts[part]
        y, size = struct.unpack_from("<ii", data, pos)
        pos += 8
        line = np.frombuffer(data, dtype="<f4", count=size // 4, offset=pos)
        pos += size
        for index, name in enumerate(channels):
            out[name][y - y0] = line[index * width:(index + 1) * width]
    return out


def passes(channels, layer, wanted):
    """{pass name: H x W x C float64} from read_exr's `channels` of view
    layer `layer`, for each (name, channel letters) of `wanted` whose
    channels are all in the file ("Combined", "RGBA" reads
    LAYER.Combined.R ... .A); a pass the file lacks is left out."""
    out = {}
    for name, letters in wanted:
        keys = ["%s.%s.%s" % (layer, name, c) for c in letters]
        if all(key in channels for key in keys):
            out[name] = np.stack([channels[key] for key in keys], axis=-1).astype(np.float64)
    return out
