"""Detection and analysis through the ctypes binding, on panoramas built
with numpy: the Lambertian identity, a sun across the seam, energy
conservation in both fill modes, and the binding's own behaviour."""

import math
import os
import sys

import numpy as np
import pytest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "addon"))
from disc_coverage import disc_coverage  # noqa: E402
from sunlit import native  # noqa: E402


def pixel_directions(width, height):
    """Centre directions of every pixel, Blender's convention (DESIGN.md)."""
    u = (np.arange(width) + 0.5) / width
    v = (np.arange(height) + 0.5) / height
    phi = 2 * np.pi * (0.5 - u)[None, :]
    elevation = np.pi * (0.5 - v)[:, None]
    return np.stack([np.cos(elevation) * np.cos(phi),
                     np.cos(elevation) * np.sin(phi),
                     np.sin(elevation) * np.ones_like(phi)], axis=-1)


def solid_angles(width, height):
    top = np.pi * (0.5 - np.arange(height) / height)
    bottom = np.pi * (0.5 - (np.arange(height) + 1) / height)
    return (2 * np.pi / width) * (np.sin(top) - np.sin(bottom))


def energy(rgb):
    w = solid_angles(rgb.shape[1], rgb.shape[0])[:, None, None]
    valid = np.isfinite(rgb).all(-1, keepdims=True) & (rgb >= 0).all(-1, keepdims=True)
    return (np.where(valid, rgb, 0) * w).sum(axis=(0, 1))


def test_library_version_matches_binding():
    major, minor = (int(x) for x in native.version().split(".")[:2])
    assert (major, minor) == native.EXPECTED_VERSION


def test_binding_directions_match_numpy_convention():
    dirs = pixel_directions(16, 8)
    for y in range(8):
        for x in range(16):
            d = native.equirect_direction((x + 0.5) / 16, (y + 0.5) / 8)
            np.testing.assert_allclose(d, dirs[y, x], atol=1e-12)
            u, v = native.equirect_uv(d)
            assert u == pytest.approx((x + 0.5) / 16, abs=1e-12)
            assert v == pytest.approx((y + 0.5) / 8, abs=1e-12)


@pytest.mark.parametrize("shape", [(512, 1024), (101, 200), (1, 2)])
def test_uniform_sky_gives_pi_l(shape):
    rgb = np.full(shape + (3,), 4.0, np.float32)
    image = native.Image.from_array(rgb, nits_per_unit=10.0)
    assert image.horizontal_illuminance() == pytest.approx(math.pi * 40.0, rel=1e-6)
    assert image.nits_source == "caller"


def sun_across_seam(width=1024, radius_deg=1.5, radiance=2e5, sky=1.0):
    """A disc centred on the seam (u = 0, world -X), drawn with 8 x 8
    subsamples per pixel."""
    height = width // 2
    rgb = np.full((height, width, 3), sky, np.float32)
    centre = np.array([-math.cos(math.radians(25)), 0.0, math.sin(math.radians(25))])
    rgb += (radiance * disc_coverage(width, centre, radius_deg))[..., None].astype(np.float32)
    return rgb, centre


@pytest.mark.parametrize("fill", ["surround", "zero"])
def test_sun_across_seam_is_one_source_and_energy_is_conserved(fill):
    rgb, centre = sun_across_seam()
    image = native.Image.from_array(rgb)
    extraction = native.detect(image, fill=fill)
    sources = extraction.sources
    assert len(sources) == 1
    sun = sources[0]
    angle = math.degrees(math.acos(min(1.0, float(np.dot(sun["direction"], centre)))))
    assert angle < 0.1
    assert sun["azimuth_deg"] == pytest.approx(270.0, abs=0.1)
    # The region holds pixels on both sides of the seam.
    columns = extraction.region(0) % 1024
    assert columns.min() < 10 and columns.max() > 1014
    residual = extraction.residual()
    total = energy(residual) + np.array(sun["irradiance_rgb"])
    np.testing.assert_allclose(total, energy(rgb), rtol=1e-5)
    if fill == "surround":
        np.testing.assert_allclose(residual, 1.0, atol=1e-4)
    else:
        taken = np.unravel_index(extraction.region(0), (512, 1024))
        assert (residual[taken] == 0).all()


@pytest.mark.parametrize("fill", ["surround", "zero"])
def test_rebuilt_extraction_equals_the_detection(fill):
    """rebuild_extraction from the saved sources and sorted regions gives
    the detection's sources, residual and analysis, bit for bit."""
    rgb, _ = sun_across_seam()
    image = native.Image.from_array(rgb)
    detected = native.detect(image, fill=fill)
    sources = detected.sources
    regions = [np.sort(detected.region(i)) for i in range(len(sources))]
    rebuilt = native.rebuild_extraction(image, sources, regions, fill=fill)
    assert rebuilt.sources == sources
    assert np.array_equal(rebuilt.residual().view(np.uint32),
                          detected.residual().view(np.uint32))
    assert [list(rebuilt.region(i)) for i in range(len(sources))] == \
        [list(region) for region in regions]
    assert native.analyze(image, rebuilt) == native.analyze(image, detected)


def test_rebuild_refuses_what_no_detection_saved():
    rgb, _ = sun_across_seam()
    image = native.Image.from_array(rgb)
    detected = native.detect(image)
    sources = detected.sources
    region = detected.region(0)
    with pytest.raises(native.SunlitError, match="outside the map"):
        native.rebuild_extraction(image, sources, [np.append(region[1:], 1024 * 512)])
    with pytest.raises(native.SunlitError, match="twice"):
        native.rebuild_extraction(image, sources, [np.append(region[1:], region[1])])
    with pytest.raises(native.SunlitError, match="is nan"):
        native.rebuild_extraction(image, [dict(sources[0], peak_luminance=math.nan)],
                                  [region])
    with pytest.raises(native.SunlitError, match="has pixels"):
        native.rebuild_extraction(image, sources, [region[1:]])
    with pytest.raises(ValueError, match="lacks 'colour_duv'"):
        native.rebuild_extraction(image, [{k: v for k, v in sources[0].items()
                                           if k != "colour_duv"}], [region])


def test_analysis_reports_through_binding():
    rgb, _ = sun_across_seam()
    rgb[0, 0, 0] = np.nan
    rgb[5, 5, 1] = -1.0
    image = native.Image.from_array(rgb)
    extraction = native.detect(image)
    report = native.analyze(image, extraction)
    assert report["nan_pixels"] == 1 and report["negative_pixels"] == 1
    assert "nonfinite_pixels" in report["warnings"]
    assert "nits_assumed" in report["warnings"]
    assert report["source_count"] == 1
    assert report["sun_sky_ratio"] == pytest.approx(
        report["sources_illuminance_h"] / report["sky_illuminance_h"])


def test_errors_raise_with_the_library_message(tmp_path):
    missing = tmp_path / "nothing-here.exr"
    with pytest.raises(native.SunlitError) as error:
        native.Image.load(missing)
    assert error.value.status == "SUNLIT_ERROR_IO"
    assert str(missing) in str(error.value)
    tiny = native.Image.from_array(np.ones((1, 2, 3), np.float32))
    with pytest.raises(native.SunlitError, match="too small"):
        native.detect(tiny)
    with pytest.raises(TypeError):
        native.detect_params(no_such_parameter=1)
    with pytest.raises(ValueError):
        native.Image.from_array(np.ones((4, 4), np.float32))
