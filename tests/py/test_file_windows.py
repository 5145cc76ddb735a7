"""How a file becomes a panorama: an OpenEXR's display window is the picture
whatever its data window holds, 8-bit and sRGB files are decoded to linear
and flagged, and a Radiance .hdr has one scale with or without EXPOSURE=1.
The files are written here with OpenImageIO's Python binding (Debian's
python3-openimageio), since oiiotool cannot set a data window."""

import json
import os
import subprocess
import sys

import numpy as np
import pytest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "addon"))
from sunlit import native  # noqa: E402

oiio = pytest.importorskip("OpenImageIO", reason="python3-openimageio is not installed")

WIDTH, HEIGHT = 256, 128
HALF = HEIGHT // 2


def write_exr(path, pixels, data_x, data_y, display=(0, 0, WIDTH, HEIGHT), tile=None,
              pixel_type="float"):
    """Write `pixels` (h x w x c) as the data window at (data_x, data_y) of
    an EXR whose display window is `display` (x, y, width, height)."""
    h, w, c = pixels.shape
    spec = oiio.ImageSpec(w, h, c, pixel_type)
    spec.x, spec.y = data_x, data_y
    spec.full_x, spec.full_y, spec.full_width, spec.full_height = display
    if tile:
        spec.tile_width = spec.tile_height = tile
    out = oiio.ImageOutput.create(str(path))
    assert out.open(str(path), spec), oiio.geterror()
    assert out.write_image(np.ascontiguousarray(pixels, np.float32)), out.geterror()
    out.close()


def sky_with_sun(height=HEIGHT, width=WIDTH):
    """A sky of 1 with a 2 x 2 sun of 1e5 at rows 20-21 (elevation ~ 60 deg)."""
    rgb = np.ones((height, width, 3), np.float32)
    rgb[20:22, 80:82] = 1e5
    return rgb


def test_upper_half_data_window_is_read_into_the_display_window(tmp_path):
    # Renderers and re-encoders write only the rows that hold data: here the
    # upper half (sky and sun) of a 256 x 128 panorama.
    full = sky_with_sun()
    path = tmp_path / "upper.exr"
    write_exr(path, full[:HALF], 0, 0)
    image = native.Image.load(path)
    assert (image.width, image.height) == (WIDTH, HEIGHT)
    pixels = image.to_array()
    np.testing.assert_array_equal(pixels[:HALF], full[:HALF])
    assert not pixels[HALF:].any()  # no data: black
    info = image.file_info
    assert info["partial_data_window"]
    assert info["uncovered_pixels"] == WIDTH * HALF
    assert info["dropped_pixels"] == 0
    assert (info["data_width"], info["data_height"]) == (WIDTH, HALF)
    # The sun keeps its elevation: read as a 256 x 64 map it would sit at
    # twice the zenith angle.
    report = native.analyze(image, native.detect(image))
    assert "partial_data_window" in report["warnings"]
    sources = native.detect(image).sources
    assert sources[0]["elevation_deg"] == pytest.approx(90 - 21 / HEIGHT * 180, abs=1.0)


def test_analyze_json_says_how_the_file_was_read(tmp_path):
    path = tmp_path / "upper.exr"
    write_exr(path, sky_with_sun()[:HALF], 0, 0)
    cli = os.environ.get("SUNLIT_CLI") or os.path.join(
        os.path.dirname(__file__), "..", "..", "build", "sunlit")
    run = subprocess.run([cli, "analyze", "--json", str(path)], capture_output=True,
                         text=True, timeout=60)
    assert run.returncode == 0, run.stderr
    report = json.loads(run.stdout)
    info = report["file_info"]
    assert info["display_window"] == [0, 0, WIDTH, HEIGHT]
    assert info["data_window"] == [0, 0, WIDTH, HALF]
    assert info["partial_data_window"] and info["uncovered_pixels"] == WIDTH * HALF
    assert not info["low_dynamic_range"] and "partial_data_window" in report["warnings"]


def test_offset_data_window_lands_where_it_belongs(tmp_path):
    full = sky_with_sun()
    path = tmp_path / "offset.exr"
    write_exr(path, full[4:12, 16:40], 16, 4)
    pixels = native.Image.load(path).to_array()
    assert pixels.shape == (HEIGHT, WIDTH, 3)
    np.testing.assert_array_equal(pixels[4:12, 16:40], full[4:12, 16:40])
    pixels[4:12, 16:40] = 0
    assert not pixels.any()


@pytest.mark.parametrize("tile", [None, 16])
def test_overscan_is_cropped_to_the_display_window(tmp_path, tile):
    # A data window larger than the display window (overscan), offset to
    # negative coordinates, four channels of half, scanlines or tiles.
    rng = np.random.default_rng(3)
    data = rng.random((HEIGHT + 6, WIDTH + 10, 4)).astype(np.float16).astype(np.float32)
    path = tmp_path / "overscan.exr"
    write_exr(path, data, -4, -2, tile=tile, pixel_type="half")
    image = native.Image.load(path)
    assert (image.width, image.height) == (WIDTH, HEIGHT)
    np.testing.assert_array_equal(image.to_array(), data[2:2 + HEIGHT, 4:4 + WIDTH, :3])
    info = image.file_info
    assert info["partial_data_window"] and info["uncovered_pixels"] == 0
    assert info["dropped_pixels"] == data.shape[0] * data.shape[1] - WIDTH * HEIGHT
    report = native.analyze(image, native.detect(image))
    assert "partial_data_window" in report["warnings"]


def test_whole_data_window_is_not_flagged(tmp_path):
    full = sky_with_sun()
    path = tmp_path / "whole.exr"
    write_exr(path, full, 0, 0)
    image = native.Image.load(path)
    np.testing.assert_array_equal(image.to_array(), full)
    assert not image.file_info["partial_data_window"]
    report = native.analyze(image, native.detect(image))
    assert "partial_data_window" not in report["warnings"]
    assert "ldr_file" not in report["warnings"]


def srgb_encode(linear):
    """IEC 61966-2-1 inverse EOTF."""
    linear = np.asarray(linear, np.float64)
    return np.where(linear <= 0.0031308, linear * 12.92,
                    1.055 * np.power(linear, 1 / 2.4) - 0.055)


@pytest.mark.parametrize("name", ["map.png", "map.jpg", "map.tif"])
def test_eight_bit_files_are_decoded_to_linear_and_flagged(tmp_path, name):
    # A display picture: 8-bit sRGB codes of a grey ramp of linear values.
    linear = np.linspace(0.0, 1.0, WIDTH)
    codes = np.round(srgb_encode(linear) * 255).astype(np.uint8)
    rgb = np.repeat(np.repeat(codes[None, :, None], HEIGHT, 0), 3, 2)
    path = tmp_path / name
    out = oiio.ImageOutput.create(str(path))
    spec = oiio.ImageSpec(WIDTH, HEIGHT, 3, "uint8")
    if name.endswith(".jpg"):
        spec.attribute("Compression", "jpeg:100")
    assert out.open(str(path), spec)
    out.write_image(rgb)
    out.close()
    image = native.Image.load(path)
    row = image.to_array()[HEIGHT // 2, :, 1]
    # Decoded: within 8-bit quantisation (and JPEG's rounding) of linear,
    # not the codes / 255 read as linear values (0.5 linear is code 188).
    tolerance = 0.02 if name.endswith(".jpg") else 0.005
    np.testing.assert_allclose(row, linear, atol=tolerance)
    info = image.file_info
    assert info["low_dynamic_range"] and info["decoded_to_linear"]
    assert info["bits_per_channel"] == 8
    report = native.analyze(image, native.detect(image))
    assert "ldr_file" in report["warnings"]


def test_sixteen_bit_srgb_png_is_decoded(tmp_path):
    linear = np.linspace(0.0, 1.0, WIDTH)
    codes = np.round(srgb_encode(linear) * 65535).astype(np.uint16)
    rgb = np.repeat(np.repeat(codes[None, :, None], HEIGHT, 0), 3, 2)
    path = tmp_path / "deep.png"
    out = oiio.ImageOutput.create(str(path))
    assert out.open(str(path), oiio.ImageSpec(WIDTH, HEIGHT, 3, "uint16"))
    out.write_image(rgb)
    out.close()
    image = native.Image.load(path)
    np.testing.assert_allclose(image.to_array()[0, :, 0], linear, atol=1e-4)
    assert image.file_info["low_dynamic_range"]


def test_float_files_are_not_flagged_or_decoded(tmp_path):
    rgb = sky_with_sun()
    path = tmp_path / "float.tif"
    out = oiio.ImageOutput.create(str(path))
    assert out.open(str(path), oiio.ImageSpec(WIDTH, HEIGHT, 3, "float"))
    out.write_image(rgb)
    out.close()
    image = native.Image.load(path)
    np.testing.assert_array_equal(image.to_array(), rgb)
    info = image.file_info
    assert not info["low_dynamic_range"] and not info["decoded_to_linear"]
    assert info["bits_per_channel"] == 32


def radiance_file(path, header_lines):
    """A 4 x 2 flat (not run-length encoded) RGBE file of 1.0 everywhere:
    (128, 128, 128, 129) is 0.5 x 2^1 in each channel."""
    header = "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n" + "".join(
        line + "\n" for line in header_lines) + "\n-Y 2 +X 4\n"
    path.write_bytes(header.encode() + b"\x80\x80\x80\x81" * 8)
    return path


def test_radiance_without_exposure_is_the_same_picture_as_exposure_one(tmp_path):
    plain = native.Image.load(radiance_file(tmp_path / "plain.hdr", []))
    one = native.Image.load(radiance_file(tmp_path / "one.hdr", ["EXPOSURE=1.0"]))
    np.testing.assert_array_equal(plain.to_array(), one.to_array())
    assert plain.nits_per_unit == one.nits_per_unit == pytest.approx(179.0)
    assert plain.nits_source == one.nits_source == "file"
    # EXPOSURE scaled the pixels; the scale undoes it.
    two = native.Image.load(radiance_file(tmp_path / "two.hdr", ["EXPOSURE=2.0"]))
    assert two.nits_per_unit == pytest.approx(179.0 / 2.0)
