"""The sun analysis of a farm job, done once before its tasks and shared
by them (DIR/analysis.json).

prepare() (inside Blender, on the job's .blend) builds the world's
lighting once and saves what sun.lighting built the environment from:
for each panorama analysed, its cache key (the file, its size and time,
or the image's checksum; every world.sunlit parameter; the Mapping
rotation; the strength), the correction's scale, the summary and
warnings, the detected sources and each source's region (its pixel
indices as sorted runs: start, length, start, length, ...). The file is
lossless: every float is written as its exact hexadecimal (float.hex),
tuples stay tuples, indices are integers, so load() gives back values
equal to the saved ones bit for bit.

A task installs the file (shared()): for a matching key sun.lighting
detects nothing and computes no correction. It rebuilds the extraction
from the saved sources and regions (native.rebuild_extraction, the
library's sunlit_extraction_create: the same residual, sources and lights
as the detection, bit for bit; lighting.analysis_count() stays 0), takes
the saved correction (no analysis report, compensation, reconstruction or
sky fit: lighting.correction_count() stays 0) and builds the environment
with the saved scale. A key that does not match (another map, a changed
setting) is analysed in full as usual.

No bpy at import time (load/dump/encode/runs run anywhere)."""

import contextlib
import json
import math
import os

import numpy as np
from . import files

FILE = "analysis.json"
# Format 2 added the regions; a file of format 1 is refused (a rerun of the
# job prepares it again).
FORMAT = "sunlit-farm-analysis 2"


def runs(indices):
    """Pixel indices as sorted runs [start, length, start, length, ...]:
    a region is a few discs of pixels, so a few runs per row it crosses
    instead of one number per pixel. Lossless for the sorted indices (a
    repeated index is a run of its own)."""
    values = np.sort(np.asarray(indices, dtype=np.int64).ravel())
    if values.size == 0:
        return []
    breaks = np.flatnonzero(np.diff(values) != 1) + 1
    starts = values[np.concatenate(([0], breaks))]
    ends = values[np.concatenate((breaks - 1, [values.size - 1]))]
    return [int(v) for pair in zip(starts, ends - starts + 1) for v in pair]


def pixels(region_runs):
    """The sorted pixel indices of runs() (an int64 array). Raises
    ValueError for an odd count or a length below 1."""
    flat = np.asarray(region_runs, dtype=np.int64)
    if flat.size % 2:
        raise ValueError("region runs hold %d numbers, expected pairs of start and length"
                         % flat.size)
    starts, lengths = flat[0::2], flat[1::2]
    if (lengths < 1).any():
        raise ValueError("a region run has length %d, expected at least 1"
                         % int(lengths.min()))
    offsets = np.cumsum(lengths) - lengths
    return np.repeat(starts - offsets, lengths) + np.arange(int(lengths.sum()), dtype=np.int64)


def saved_record(record):
    """What the file holds for one of sun.lighting's recorded extractions
    (key, scale, summary, warnings, sources, regions as index arrays): the
    same with each region as runs()."""
    key, scale, summary, warnings, sources, regions = record
    return key, scale, summary, warnings, sources, [runs(region) for region in regions]


def encode(value):
    """JSON-ready, lossless: floats {"f": hex}, tuples {"t": [...]}, dicts
    with any keys {"d": [[key, value], ...]}; numpy scalars and arrays as
    their Python values."""
    if hasattr(value, "tolist") and not isinstance(value, (bool, int, float, str)):
        value = value.tolist()
    if isinstance(value, bool) or value is None or isinstance(value, str):
        return value
    if isinstance(value, int):
        return value
    if isinstance(value, float):
        return {"f": value.hex()}
    if isinstance(value, tuple):
        return {"t": [encode(v) for v in value]}
    if isinstance(value, list):
        return [encode(v) for v in value]
    if isinstance(value, dict):
        return {"d": [[encode(k), encode(v)] for k, v in value.items()]}
    raise TypeError("cannot save %r (%s) losslessly" % (value, type(value).__name__))


def decode(value):
    if isinstance(value, list):
        return [decode(v) for v in value]
    if isinstance(value, dict):
        if "f" in value:
            return float.fromhex(value["f"])
        if "t" in value:
            return tuple(decode(v) for v in value["t"])
        return {decode(k): decode(v) for k, v in value["d"]}
    return value


def dump(records, path):
    """Write records [(key, scale, summary, warnings, sources, region
    runs)] to `path`, whole under a temporary name then renamed."""
    data = {"format": FORMAT, "records": [encode(list(record)) for record in records]}
    return files.write_json(path, data, indent=None)


def load(path):
    """{key: (scale, summary, warnings, sources, region runs)} of a saved
    analysis."""
    with open(path) as f:
        data = json.load(f)
    if data.get("format") != FORMAT:
        raise ValueError("%s is not a Sunlit farm analysis of this version (%r, expected %r): "
                         "prepare the job again" % (path, data.get("format"), FORMAT))
    records = {}
    for record in data["records"]:
        key, scale, summary, warnings, sources, regions = decode(record)
        records[key] = (scale, summary, warnings, sources, regions)
    return records


def same(a, b):
    """Equal, floats bit for bit (NaN equals NaN)."""
    if isinstance(a, float) or isinstance(b, float):
        return isinstance(a, float) and isinstance(b, float) and (
            a.hex() == b.hex() or (math.isnan(a) and math.isnan(b)))
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(same(a[k], b[k]) for k in a)
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        return type(a) is type(b) and len(a) == len(b) and all(same(x, y)
                                                               for x, y in zip(a, b))
    return type(a) is type(b) and a == b


def path_of(folder):
    return os.path.join(folder, FILE)


def prepare(folder, scene=None):
    """Inside Blender: the world lighting of the scene's current frame,
    analysed once and saved to folder/analysis.json; returns its path, or
    None when the world analysed no panorama (nothing to share)."""
    import bpy

    from ..sun import lighting

    scene = scene or bpy.context.scene
    os.makedirs(folder, exist_ok=True)
    lighting.clear_cache()
    records = []
    lighting._recorder = records
    try:
        lighting.world_lighting(scene.world)
    finally:
        lighting._recorder = None
    if not records:
        return None
    return dump([saved_record(record) for record in records], path_of(folder))


def load_beside(job):
    """The job's shared analysis, or None when there is none."""
    path = os.path.join(job["out"], job.get("analysis") or FILE)
    return load(path) if os.path.isfile(path) else None


@contextlib.contextmanager
def shared(records):
    """Inside Blender: sun.lighting uses `records` (from load) while the
    block runs, each region's runs turned back into its pixel indices."""
    if not records:
        yield
        return
    from ..sun import lighting

    installed = {key: (scale, summary, warnings, sources, [pixels(r) for r in regions])
                 for key, (scale, summary, warnings, sources, regions) in records.items()}
    before = dict(lighting._shared)
    lighting._shared.update(installed)
    lighting.clear_cache()
    try:
        yield
    finally:
        lighting._shared.clear()
        lighting._shared.update(before)
