"""A farm job: its description (DIR/job.json) and its task list.

A job renders one .blend into its output folder DIR only:
  - frames, no tiles: one task per frame, each writing DIR/<name>_<frame>.exr
    (<frame> as Blender's ####: 4 digits, more when needed);
  - a tiled still: one task per tile, each writing DIR/tiles/<name>_t<k>.exr
    (the full image size, black outside its border), merged into
    DIR/<name>.exr and DIR/<name>.png;
  - tiles of each frame: DIR/tiles/<name>_<frame>_t<k>.exr, merged into
    DIR/<name>_<frame>.exr (and .png).

Tiles are border rectangles that cover the image exactly: integer pixel
edges, no gap, no overlap. Blender's border is fractional
(render.border_min_x ...): its pixel rectangle is int(fraction x size),
truncated (render_init_from_main, in single precision; the engine's
export.border_rect the same in double). border_fraction() gives a
fraction that truncates to the wanted edge in both.

No bpy and no numpy here: the standard library only."""

import json
import math
import os
import struct

from . import files

JOB_FILE = "job.json"
VERSION = 1


class PlanError(ValueError):
    """A job that cannot be planned (too many tiles for the image, ...)."""


def grid(count):
    """(columns, rows) of `count` tiles: the factor pair nearest a square,
    columns >= rows (7 -> 7 x 1, 12 -> 4 x 3, 16 -> 4 x 4)."""
    if count < 1:
        raise PlanError("tiles: at least 1, got %d" % count)
    rows = max(r for r in range(1, int(math.isqrt(count)) + 1) if count % r == 0)
    return count // rows, rows


def edges(size, parts):
    """`parts` + 1 integer edges from 0 to size, as even as can be."""
    if parts > size:
        raise PlanError("%d tiles across %d pixels: at most one tile per pixel" % (parts, size))
    return [i * size // parts for i in range(parts + 1)]


def tiles(width, height, count):
    """The tiles of a width x height image as (x0, y0, x1, y1) in pixels,
    top-left origin (y grows down), x1 and y1 exclusive; row by row from the
    top. They cover the image exactly."""
    columns, rows = grid(count)
    if columns > width and rows <= width and columns <= height:
        columns, rows = rows, columns  # a tall image: strips the other way
    xs, ys = edges(width, columns), edges(height, rows)
    return [(xs[i], ys[j], xs[i + 1], ys[j + 1]) for j in range(rows) for i in range(columns)]


def single(value):
    """`value` rounded to IEEE 754 single precision (round to nearest,
    ties to even, as a C float conversion does), as a Python float."""
    return struct.unpack("<f", struct.pack("<f", value))[0]


def border_fraction(edge, size):
    """A fraction f (0..1) of `size` whose truncated product int(f x size)
    is `edge`, in single precision (Blender stores the border as float) and
    in double alike: the middle of the pixel after the edge, 0 and 1 at
    the ends."""
    if edge <= 0:
        return 0.0
    if edge >= size:
        return 1.0
    # Blender keeps a float: the value it will hold, as Python reads it back.
    return single((edge + 0.5) / size)


def blender_edge(fraction, size):
    """Blender's pixel edge of a border fraction (single precision, as
    render_init_from_main computes it)."""
    # The product of two singles is exact in double (24 + 24 significant
    # bits < 53), so rounding it once gives the single-precision product.
    return int(single(single(fraction) * single(size)))


def border(rect, width, height):
    """Blender's border (min_x, min_y, max_x, max_y), from the bottom-left
    corner, of a tile (x0, y0, x1, y1) in top-left pixels; None for the
    whole image (no border)."""
    x0, y0, x1, y1 = rect
    if (x0, y0, x1, y1) == (0, 0, width, height):
        return None
    return (border_fraction(x0, width), border_fraction(height - y1, height),
            border_fraction(x1, width), border_fraction(height - y0, height))


def frame_text(frame):
    """A frame number as Blender's ####."""
    return "%04d" % frame if frame >= 0 else "-%03d" % -frame


def describe(blend, out, width, height, frames=None, tiles_count=1, samples=None, name=None,
             frame_current=1, noise_threshold=0.0, time_limit_s=0.0):
    """The job's description (a dict, job.json's content). frames: (A, B)
    inclusive, or None for a still of frame_current. Tiles are refused
    with the scene's noise threshold or time limit on: a tile's adaptive
    floor comes from its own first pass, and a time limit stops each tile
    after its own number of passes, so the tiles would not merge into the
    single render (docs/rendering.md, "The noise threshold")."""
    if width < 1 or height < 1:
        raise PlanError("image size %d x %d" % (width, height))
    if tiles_count > 1 and (noise_threshold > 0 or time_limit_s > 0):
        raise PlanError("tiles need a render that depends on the pixel only: set the "
                        "scene's Noise Threshold and Time Limit to 0 (now %g and %g s), or "
                        "render without --tiles" % (noise_threshold, time_limit_s))
    name = name or os.path.splitext(os.path.basename(blend))[0]
    job = {"version": VERSION, "blend": os.path.abspath(blend), "out": os.path.abspath(out),
           "name": name, "width": int(width), "height": int(height),
           "frames": list(frames) if frames else None, "still_frame": int(frame_current),
           "tiles": int(tiles_count), "samples": samples,
           "analysis": "analysis.json"}
    tasks(job)  # refuses impossible tilings now
    return job


def _frames(job):
    if job["frames"]:
        first, last = job["frames"]
        return list(range(first, last + 1))
    return [job["still_frame"]]


def merged_path(job, frame):
    """The image a frame ends as (an EXR; a tiled one has a PNG beside)."""
    if job["frames"]:
        return os.path.join(job["out"], "%s_%s.exr" % (job["name"], frame_text(frame)))
    return os.path.join(job["out"], "%s.exr" % job["name"])


def tasks(job):
    """The job's tasks in order, each a dict: index, frame, tile (k or
    None), rect (x0, y0, x1, y1), border (Blender's fractions or None),
    output (the file it writes)."""
    width, height, count = job["width"], job["height"], job["tiles"]
    rects = tiles(width, height, count)
    result = []
    for frame in _frames(job):
        for k, rect in enumerate(rects):
            if count == 1:
                output = merged_path(job, frame)
            elif job["frames"]:
                output = os.path.join(job["out"], "tiles", "%s_%s_t%d.exr"
                                      % (job["name"], frame_text(frame), k))
            else:
                output = os.path.join(job["out"], "tiles", "%s_t%d.exr" % (job["name"], k))
            result.append({"index": len(result), "frame": frame,
                           "tile": None if count == 1 else k, "rect": list(rect),
                           "border": border(rect, width, height), "output": output})
    return result


def merges(job):
    """[(frame, [tile tasks], merged EXR path)] of a tiled job; [] otherwise."""
    if job["tiles"] == 1:
        return []
    by_frame = {}
    for task in tasks(job):
        by_frame.setdefault(task["frame"], []).append(task)
    return [(frame, items, merged_path(job, frame)) for frame, items in by_frame.items()]


def write(job):
    """DIR/job.json, written whole under a temporary name then renamed."""
    os.makedirs(job["out"], exist_ok=True)
    return files.write_json(os.path.join(job["out"], JOB_FILE), job)


def read(folder):
    with open(os.path.join(folder, JOB_FILE)) as f:
        return json.load(f)
