"""Assemble a tiled frame: every tile's rectangle from its file (the full
image size, as a border render writes it) into one EXR of float pixels
and an sRGB PNG beside it, with OpenImageIO (Debian's python3-openimageio).
Each is written under a temporary name in the same folder, then renamed.

    python3 -m sunlit.farm.merge DIR        (every tiled frame of the job)

No bpy here."""

import os
import sys

import numpy as np

from . import plan


class MergeError(RuntimeError):
    """Tiles missing, unreadable or of the wrong size; the message names
    each."""


def _oiio():
    try:
        import OpenImageIO
    except ImportError as error:
        raise MergeError("the merge needs OpenImageIO's Python module (Debian: "
                         "python3-openimageio)") from error
    return OpenImageIO


def read(path):
    """(pixels H x W x C float32, channel names) of an image file; raises
    MergeError naming the file when it cannot be read whole."""
    oiio = _oiio()
    if not os.path.isfile(path):
        raise MergeError("%s: missing" % path)
    source = oiio.ImageInput.open(path)
    if source is None:
        raise MergeError("%s: cannot be opened (%s)" % (path, oiio.geterror()))
    try:
        spec = source.spec()
        pixels = source.read_image(0, 0, 0, spec.nchannels, "float")
        if pixels is None or source.has_error:
            raise MergeError("%s: cannot be read whole (%s)" % (path, source.geterror()
                                                               or "truncated?"))
        names = list(spec.channelnames)
    finally:
        source.close()
    return np.asarray(pixels, dtype=np.float32).reshape(spec.height, spec.width,
                                                        spec.nchannels), names


def problem(path, width, height):
    """Why a tile file is not usable ('' when it is)."""
    try:
        pixels, _ = read(path)
    except MergeError as error:
        return str(error)
    if pixels.shape[:2] != (height, width):
        return "%s: %d x %d, the job's image is %d x %d" % (
            path, pixels.shape[1], pixels.shape[0], width, height)
    return ""


def assemble(items, width, height):
    """The merged pixels of tile tasks [{"rect", "output"}, ...]; raises
    MergeError naming every missing or mis-sized tile."""
    problems, merged, names = [], None, None
    for task in items:
        x0, y0, x1, y1 = task["rect"]
        try:
            pixels, channels = read(task["output"])
        except MergeError as error:
            problems.append(str(error))
            continue
        if pixels.shape[:2] != (height, width):
            problems.append("%s: %d x %d, the job's image is %d x %d" % (
                task["output"], pixels.shape[1], pixels.shape[0], width, height))
            continue
        if merged is None:
            merged, names = np.zeros((height, width, pixels.shape[2]), np.float32), channels
        elif channels != names:
            problems.append("%s: channels %s, the first tile's are %s"
                            % (task["output"], channels, names))
            continue
        merged[y0:y1, x0:x1] = pixels[y0:y1, x0:x1]
    if problems:
        raise MergeError("cannot merge %d tile(s): %s" % (len(problems), "; ".join(problems)))
    return merged, names


def srgb8(pixels):
    """Linear RGB(A) float -> sRGB-encoded 8-bit (IEC 61966-2-1), alpha
    linear."""
    out = np.clip(np.nan_to_num(pixels, nan=0.0, posinf=1.0, neginf=0.0), 0.0, 1.0)
    rgb = out[..., :3]
    out[..., :3] = np.where(rgb <= 0.0031308, rgb * 12.92,
                            1.055 * np.power(rgb, 1.0 / 2.4) - 0.055)
    return np.round(out * 255.0).astype(np.uint8)


def _write(path, pixels, names, kind):
    oiio = _oiio()
    height, width, channels = pixels.shape
    folder, base = os.path.split(path)
    root, extension = os.path.splitext(base)
    partial = os.path.join(folder, ".%s.partial-%d%s" % (root, os.getpid(), extension))
    spec = oiio.ImageSpec(width, height, channels, kind)
    spec.channelnames = tuple(names)
    target = oiio.ImageOutput.create(partial)
    try:
        if target is None or not target.open(partial, spec):
            raise MergeError("%s: cannot be written (%s)" % (path, oiio.geterror()))
        ok = target.write_image(np.ascontiguousarray(pixels))
        ok = target.close() and ok
        if not ok:
            raise MergeError("%s: cannot be written (%s)" % (path, target.geterror()))
        os.replace(partial, path)
    finally:
        if os.path.lexists(partial):
            os.unlink(partial)


def write(path, pixels, names):
    """The merged EXR (float) at `path` and its sRGB PNG beside it."""
    _write(path, pixels, names, "float")
    png_names = [n for n in names if n in ("R", "G", "B", "A")] or names[:3]
    index = [names.index(n) for n in png_names]
    _write(os.path.splitext(path)[0] + ".png", srgb8(pixels[..., index]), png_names, "uint8")


def merge_frame(job, items, path):
    pixels, names = assemble(items, job["width"], job["height"])
    write(path, pixels, names)
    return path


def merge_job(job, out=sys.stdout):
    """Merge every tiled frame of the job; returns the paths written."""
    written = []
    for frame, items, path in plan.merges(job):
        written.append(merge_frame(job, items, path))
        print("sunlit.farm: merged %d tiles of frame %d -> %s" % (len(items), frame, path),
              file=out, flush=True)
    return written


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 1:
        print("usage: python3 -m sunlit.farm.merge DIR", file=sys.stderr)
        return 2
    try:
        merge_job(plan.read(argv[0]))
    except MergeError as error:
        print("sunlit.farm.merge: %s" % error, file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
