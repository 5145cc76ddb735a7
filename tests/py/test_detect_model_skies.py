"""Detection on physically correct panoramas: CIE skies with the IES sun of
true size, rendered by the sky module. The sun must be found where it is,
with the model's direct normal illuminance, and must not be taken for
clipped, at 1K (where the disc is smaller than a pixel) and 2K; the same
map clamped as a camera would clamp it must be flagged clipped, and its
sun then falls far short of the model's. This ties detection (paper
section 2) to the physics the corrections rely on (section 4)."""

import math
import os
import sys

import numpy as np
import pytest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "addon"))
from sunlit import native  # noqa: E402


def angle_deg(a, b):
    return math.degrees(math.acos(max(-1.0, min(1.0, float(np.dot(a, b))))))


def world_direction(elevation_deg, azimuth_deg):
    e, a = math.radians(elevation_deg), math.radians(azimuth_deg)
    return np.array([math.cos(e) * math.sin(a), math.cos(e) * math.cos(a), math.sin(e)])


@pytest.mark.parametrize("width", [1024, 2048])
@pytest.mark.parametrize("cie_type, elevation, azimuth", [
    (12, 35.0, 160.0),   # CIE standard clear sky
    (13, 12.0, 250.0),   # polluted clear sky, low sun
    (12, 70.0, 90.0),    # high sun
])
def test_model_sun_is_found_whole_and_not_clipped(width, cie_type, elevation, azimuth):
    image, info = native.render_sky(width=width, cie_type=cie_type,
                                    sun_elevation_deg=elevation, sun_azimuth_deg=azimuth,
                                    include_sun=True)
    levels = native.daylight(elevation)
    found = native.detect(image)
    sources = found.sources
    assert len(sources) >= 1
    sun = sources[0]
    assert angle_deg(sun["direction"], world_direction(elevation, azimuth)) < 0.1
    # The source holds the disc's energy; the circumsolar sky that the
    # region also covers is left in the residual by the surround fill, so
    # the figure stays within 1% of the model's direct normal illuminance.
    assert sun["illuminance_normal"] == pytest.approx(levels["e_direct_normal_lx"], rel=0.01)
    assert not sun["clipped"]
    report = native.analyze(image, found)
    assert report["nits_source"] == "caller"
    # The model's ground is a uniform albedo * E_global / pi, thousands of
    # cd/m^2 with no shadow, so its range is the sun pixel over that ground:
    # above the paper's partly-cloudy 1e5, short of the 1e6 a photograph's
    # shadows would give.
    assert report["verdict"] in ("partly_cloudy", "visible_sun")
    assert report["dynamic_range_floored"] > 1e5
    # The sun:sky ratio of a model sky is the IES ratio it was scaled with.
    assert report["sun_sky_ratio"] == pytest.approx(levels["ratio"], rel=0.02)


def test_clamped_model_sun_is_flagged_clipped():
    image, _ = native.render_sky(width=1024, cie_type=12, sun_elevation_deg=35.0,
                                 sun_azimuth_deg=160.0, include_sun=True)
    rgb = image.to_array()
    # A camera's ceiling: 40 times the brightest sky pixel away from the sun.
    sky_peak = np.percentile(rgb[:256], 99.5)
    clamped = native.Image.from_array(np.minimum(rgb, 40.0 * sky_peak), nits_per_unit=1.0)
    found = native.detect(clamped)
    sun = found.sources[0]
    assert sun["clipped"]
    assert "clipped_source" in native.analyze(clamped, found)["warnings"]
    assert sun["illuminance_normal"] < 0.2 * native.daylight(35.0)["e_direct_normal_lx"]


def test_a_sun_clamped_below_the_seed_floor_is_not_found():
    # docs/detection.md ("Clipping"): a seed must pass the hemisphere
    # floor (100 x the hemisphere's mean), so a ceiling below it leaves no
    # seed. On this map that is a ceiling of about 175 x the median sky:
    # at 170 x no source is found (its energy stays in the residual sky),
    # at 180 x the sun is found and flagged clipped.
    image, _ = native.render_sky(width=1024, cie_type=12, sun_elevation_deg=35.0,
                                 sun_azimuth_deg=160.0, include_sun=True)
    rgb = image.to_array()
    median_sky = float(np.median(rgb[:256]))
    found = {}
    for factor in (170.0, 180.0):
        clamped = native.Image.from_array(np.minimum(rgb, factor * median_sky),
                                          nits_per_unit=1.0)
        found[factor] = native.detect(clamped).sources
    assert found[170.0] == []
    assert len(found[180.0]) == 1 and found[180.0][0]["clipped"]
