"""Panoramas in every format a user brings: OpenEXR, Radiance .hdr, float
TIFF, PFM, grey and four-channel images, read as linear float RGB with the
file's absolute scale where it has one (Radiance EXPOSURE is checked in
tests/c/test_image.c, since oiiotool does not write it)."""

import os
import shutil
import subprocess
import sys

import numpy as np
import pytest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "addon"))
from sunlit import native  # noqa: E402

OIIOTOOL = shutil.which("oiiotool")
pytestmark = pytest.mark.skipif(OIIOTOOL is None, reason="openimageio-tools is not installed")


@pytest.fixture
def reference(tmp_path):
    rng = np.random.default_rng(7)
    rgb = (rng.random((16, 32, 3)) * 100).astype(np.float32)
    rgb[3, 4] = 5e4  # a sun
    path = tmp_path / "reference.exr"
    native.Image.from_array(rgb).write_exr(path)
    return path, rgb


def convert(source, target, *options):
    subprocess.run([OIIOTOOL, str(source), *options, "-o", str(target)], check=True,
                   capture_output=True)


def test_float_tiff_is_exact(tmp_path, reference):
    source, rgb = reference
    target = tmp_path / "map.tif"
    convert(source, target, "-d", "float")
    np.testing.assert_array_equal(native.Image.load(target).to_array(), rgb)


def test_radiance_rgbe_within_its_precision(tmp_path, reference):
    source, rgb = reference
    target = tmp_path / "map.hdr"
    convert(source, target)
    back = native.Image.load(target).to_array()
    # RGBE shares one exponent per pixel: 8-bit mantissas of the largest
    # channel, so each channel is within 1/128 of that channel's scale.
    scale = rgb.max(axis=-1, keepdims=True)
    assert np.all(np.abs(back - rgb) <= scale / 128)


def test_pfm_bottom_up_little_endian(tmp_path, reference):
    _, rgb = reference
    # PFM (Netpbm float map): "PF", size, a negative scale for little-endian,
    # then float32 rows from the bottom of the image up.
    target = tmp_path / "map.pfm"
    with open(target, "wb") as f:
        f.write(b"PF\n%d %d\n-1.0\n" % (rgb.shape[1], rgb.shape[0]))
        f.write(np.ascontiguousarray(rgb[::-1]).astype("<f4").tobytes())
    np.testing.assert_array_equal(native.Image.load(target).to_array(), rgb)
    # Cut short: a clear error naming the file.
    cut = tmp_path / "cut.pfm"
    cut.write_bytes(target.read_bytes()[:200])
    with pytest.raises(native.SunlitError) as error:
        native.Image.load(cut)
    assert str(cut) in str(error.value)


def test_grey_is_replicated_and_alpha_dropped(tmp_path, reference):
    source, rgb = reference
    grey = tmp_path / "grey.exr"
    convert(source, grey, "--ch", "R")
    back = native.Image.load(grey).to_array()
    np.testing.assert_array_equal(back[..., 0], rgb[..., 0])
    np.testing.assert_array_equal(back[..., 1], rgb[..., 0])
    rgba = tmp_path / "rgba.exr"
    convert(source, rgba, "--ch", "R,G,B,A=1.0")
    np.testing.assert_array_equal(native.Image.load(rgba).to_array(), rgb)


def test_white_luminance_sets_the_scale(tmp_path, reference):
    source, _ = reference
    exr = tmp_path / "white.exr"
    convert(source, exr, "--attrib:type=float", "whiteLuminance", "250")
    image = native.Image.load(exr)
    assert image.nits_source == "file"
    assert image.nits_per_unit == pytest.approx(250.0)
