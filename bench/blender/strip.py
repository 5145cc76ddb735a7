"""Labelled picture strips of linear renders, written as PNG from inside
Blender (the benchmarks' pictures, docs/img/). No matplotlib there: the
labels are drawn by the library (native.draw_text, OpenImageIO's FreeType)
and the PNG is saved through Blender's image API."""

import bpy
import numpy as np

from sunlit import native

LUMA = np.array([0.2126, 0.7152, 0.0722])


def srgb8(linear, scale=1.0):
    """IEC 61966-2-1 sRGB encoding of linear x scale, clipped to [0, 1], as
    an H x W x 3 uint8 array."""
    x = np.clip(np.asarray(linear, dtype=np.float64)[..., :3] * scale, 0.0, 1.0)
    encoded = np.where(x <= 0.0031308, 12.92 * x, 1.055 * np.power(x, 1 / 2.4) - 0.055)
    return np.ascontiguousarray((encoded * 255 + 0.5).astype(np.uint8))


def grey_card_scale(linear, fraction=0.5):
    """The exposure that puts the image's median luminance at 0.18 (mid
    grey), the photographer's metering, from the given image."""
    y = np.asarray(linear, dtype=np.float64)[..., :3] @ LUMA
    return 0.18 / max(1e-12, float(np.quantile(y, fraction)))


def label(srgb, x, y, text, height_px):
    """Draw text, or say once why not (no font found)."""
    try:
        native.draw_text(srgb, x, y, text, height_px)
        return True
    except native.SunlitError as error:
        print("strip: no label %r: %s" % (text, error))
        return False


def strip(panels, labels, caption=None, label_px=None):
    """Panels (H x W x 3 uint8, equal sizes) side by side, each labelled at
    its top left, and an optional caption along the bottom."""
    out = np.ascontiguousarray(np.concatenate(panels, axis=1))
    height, width = panels[0].shape[:2]
    size = label_px or max(11, height // 15)
    for index, text in enumerate(labels):
        label(out, index * width + 6, size + 4, text, size)
    if caption:
        label(out, 6, height - 7, caption, max(10, int(size * 0.8)))
    return out


def write_png(path, srgb):
    """An 8-bit sRGB PNG of an H x W x 3 uint8 array (top row first)."""
    height, width, _ = srgb.shape
    image = bpy.data.images.new("sunlit-strip", width, height, alpha=False)
    rgba = np.ones((height, width, 4), np.float32)
    rgba[..., :3] = srgb[::-1] / 255.0  # Blender's rows go bottom up
    image.pixels.foreach_set(rgba.ravel())  # a byte image keeps these values
    image.filepath_raw = path
    image.file_format = "PNG"
    image.save()
    bpy.data.images.remove(image)
