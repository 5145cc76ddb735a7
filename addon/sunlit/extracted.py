"""What Extract Sun adds to a .blend file, and how Restore takes exactly that
away again.

Extract adds three kinds of data-blocks: the lamp objects, their light
data, and the residual image the world then shows. Each carries the custom
property TAG holding one token per extraction, so Restore (and a second
Extract, which starts from the original map) removes those and nothing
else: a user's own lamp, even one named "Sunlit Sun", has no tag. The
residual image also records the original map it replaced.

The residual file itself is written so that it never replaces a file: it
is written whole beside its final name, then linked to a name that does not
exist yet (or an existing file with exactly the same pixels is reused).
"""

import os
import tempfile
import uuid

import bpy
import numpy as np

from . import native, world_hdri

TAG = "sunlit_extraction"
ORIGINAL_PATH = "sunlit_original_path"
ORIGINAL_IMAGE = "sunlit_original_image"
ORIGINAL_COLORSPACE = "sunlit_original_colorspace"
SUFFIX = "-sunlit-residual"
# Enough names for any folder a person keeps; beyond that the folder is
# full of other residuals of the same map and Extract says so.
MAX_CANDIDATES = 1000


def new_token():
    return uuid.uuid4().hex


def record(image):
    """The extraction that made `image`, as a dict (token, original_path,
    original_image: the data-block or None, original_colorspace), or None
    for any other image."""
    if image is None or TAG not in image:
        return None
    original = image.get(ORIGINAL_IMAGE)
    return {
        "token": str(image[TAG]),
        "original_path": str(image.get(ORIGINAL_PATH, "")),
        "original_image": original if isinstance(original, bpy.types.Image) else None,
        "original_colorspace": str(image.get(ORIGINAL_COLORSPACE, "")),
    }


def shown(world):
    """The record of the extraction whose residual `world` shows, or None
    (no world, no Environment Texture, another image)."""
    try:
        return record(world_hdri.environment_node(world).image)
    except world_hdri.WorldHdriError:
        return None


def tag_image(image, token, original_path, original_image):
    """Tag a residual image. It holds the original image data-block by
    reference (an ID property counts as a user), so the original, with its
    settings, survives saving and reopening the file while the world shows
    the residual."""
    image[TAG] = token
    image[ORIGINAL_PATH] = original_path
    if original_image is not None:
        image[ORIGINAL_IMAGE] = original_image
        image[ORIGINAL_COLORSPACE] = original_image.colorspace_settings.name


def tag(block, token):
    block[TAG] = token


def lamps(token):
    """The lamp objects one extraction added (in any scene)."""
    return [obj for obj in bpy.data.objects if obj.get(TAG) == token]


def original_image(rec):
    """The original map's image data-block: the one the world showed
    before (the residual holds it, so it is there unless a script removed
    it), else a new one from the original file with the colour space it
    had."""
    image = rec["original_image"]
    if image is not None and TAG not in image:
        return image
    image = bpy.data.images.load(rec["original_path"], check_existing=True)
    if rec["original_colorspace"]:
        try:
            image.colorspace_settings.name = rec["original_colorspace"]
        except TypeError:  # a colour space this Blender does not know
            pass
    return image


def remove(token, residual):
    """Remove the lamps, light data and residual image of extraction
    `token`. `residual` must no longer be used by the world's node (the
    caller has put another image there); it is removed only when nothing
    else uses it. Returns the number of lamp objects removed."""
    removed = 0
    for obj in lamps(token):
        data = obj.data
        bpy.data.objects.remove(obj, do_unlink=True)
        removed += 1
        if data is not None and data.get(TAG) == token and data.users == 0:
            bpy.data.lights.remove(data)
    for data in [light for light in bpy.data.lights if light.get(TAG) == token]:
        if data.users == 0:
            bpy.data.lights.remove(data)
    if residual is not None and residual.get(TAG) == token and residual.users == 0:
        bpy.data.images.remove(residual)
    return removed


def _same_image(path, residual, pixels):
    """Whether the file at `path` holds exactly `residual`: its pixels and
    its nits per unit (written as whiteLuminance)."""
    try:
        with native.Image.load(path) as existing:
            return existing.nits_per_unit == residual.nits_per_unit and \
                bool(np.array_equal(existing.to_array(), pixels))
    except native.SunlitError:
        return False


def write_residual(residual, original_path, folder):
    """Write the residual Image into `folder` as <stem>-sunlit-residual.exr
    (`original_path` names the map: its file, or a packed image's name)
    (then -2, -3, ... when that name is taken) and return its path.

    A name already taken by a file with exactly the residual's pixels (the
    same map extracted again with the same settings) is reused as it is;
    any other file is left alone, the original map included. The file is
    written whole under a temporary name by the library (which itself
    writes atomically) and then hard-linked to its name, which fails rather
    than replaces when the name appeared meanwhile."""
    stem = os.path.splitext(os.path.basename(original_path))[0]
    pixels = residual.to_array()
    original = os.path.normpath(os.path.abspath(original_path))
    for n in range(1, MAX_CANDIDATES + 1):
        name = stem + SUFFIX + ("" if n == 1 else "-%d" % n) + ".exr"
        path = os.path.join(folder, name)
        if os.path.normpath(os.path.abspath(path)) == original:
            continue
        if os.path.lexists(path):
            # A packed map has no file: nothing there can be the original.
            is_original = (os.path.isfile(path) and os.path.exists(original)
                           and os.path.samefile(path, original))
            if os.path.isfile(path) and not is_original and \
                    _same_image(path, residual, pixels):
                return path
            continue
        if _write_new(residual, path, pixels):
            return path
    raise native.SunlitError("SUNLIT_ERROR_IO",
                             "%s: %d residual files of this map already exist; remove some"
                             % (folder, MAX_CANDIDATES))


def _write_new(residual, path, pixels):
    """Write `residual` to `path` only if `path` does not exist. False
    when the name was taken in the meantime.

    The temporary is read back before it gets its name: on a full disk
    the library's EXR writer can end without an error and leave an empty
    or cut file (OpenEXR does not report the failed write to it)."""
    folder = os.path.dirname(path)
    try:
        handle, temporary = tempfile.mkstemp(prefix=".sunlit-", suffix=".exr", dir=folder)
    except OSError as error:
        raise native.SunlitError("SUNLIT_ERROR_IO", "%s: cannot write the residual there (%s)"
                                 % (folder, error.strerror or error)) from error
    os.close(handle)
    try:
        residual.write_exr(temporary)
        if not _same_image(temporary, residual, pixels):
            raise native.SunlitError(
                "SUNLIT_ERROR_IO", "%s: the residual could not be written whole (%d bytes "
                "written; is the disk full?)" % (path, os.path.getsize(temporary)))
        try:
            os.link(temporary, path)
        except FileExistsError:
            return False
        except OSError:
            # A file system without hard links: a rename, after the check
            # above, is the closest it offers.
            if os.path.lexists(path):
                return False
            os.rename(temporary, path)
        return True
    finally:
        if os.path.lexists(temporary):
            os.unlink(temporary)
