"""The analysis against physical bounds (issue 7): with a known absolute
scale, a sun or a sky brighter than the sun outside the atmosphere is a
warning; a sun over a black sky has no finite sun:sky ratio and is not
"underestimated"; a physically exact CIE clear sky with its IES sun is a
visible sun and not underestimated, at any elevation."""

import math
import os
import sys

import numpy as np
import pytest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "addon"))
from sunlit import native  # noqa: E402


def report(image):
    with native.detect(image) as found:
        return native.analyze(image, found)


@pytest.fixture(scope="module", params=[8.0, 10.0, 35.0, 60.0])
def clear_sky(request):
    """The CIE standard clear sky (type 12) in cd/m^2 with its IES sun."""
    image, _ = native.render_sky(width=1024, cie_type=12, sun_elevation_deg=request.param,
                                 sun_azimuth_deg=180.0, include_sun=True)
    return request.param, image


def test_exact_clear_sky_is_a_visible_sun_and_not_underestimated(clear_sky):
    elevation, image = clear_sky
    r = report(image)
    assert r["verdict"] == "visible_sun", (elevation, r["dynamic_range_floored"])
    assert "sun_underestimated" not in r["warnings"]
    assert "sun_above_extraterrestrial" not in r["warnings"]
    assert "sky_above_extraterrestrial" not in r["warnings"]


def test_the_same_sky_at_five_times_its_scale_is_impossible(clear_sky):
    elevation, image = clear_sky
    image.nits_per_unit = 5.0 * image.nits_per_unit
    r = report(image)
    # 5 x IES E_dn is above 132 klx for every elevation above ~3 degrees.
    assert "sun_above_extraterrestrial" in r["warnings"], elevation


def test_an_overbright_sky_is_impossible():
    rgb = np.full((128, 256, 3), 60000.0, np.float32)  # pi x 60 klx on a plane
    image = native.Image.from_array(rgb)
    image.nits_per_unit = 1.0
    r = report(image)
    assert r["sky_illuminance_h"] == pytest.approx(math.pi * 60000.0, rel=1e-3)
    assert "sky_above_extraterrestrial" in r["warnings"]
    # The same values in assumed units are not judged.
    assert "sky_above_extraterrestrial" not in report(native.Image.from_array(rgb))["warnings"]


def test_a_sun_over_a_black_sky_has_no_finite_ratio():
    rgb = np.zeros((128, 256, 3), np.float32)
    rgb[20:22, 60:62] = 1e5
    r = report(native.Image.from_array(rgb))
    assert r["source_count"] == 1 and r["sky_illuminance_h"] == 0.0
    assert math.isinf(r["sun_sky_ratio"])
    assert "sun_underestimated" not in r["warnings"]


def test_a_weak_sun_is_still_underestimated():
    image, _ = native.render_sky(width=1024, cie_type=12, sun_elevation_deg=35.0,
                                 sun_azimuth_deg=180.0, include_sun=True)
    rgb = image.to_array()
    sky, _ = native.render_sky(width=1024, cie_type=12, sun_elevation_deg=35.0,
                               sun_azimuth_deg=180.0, include_sun=False)
    weak = sky.to_array() + (rgb - sky.to_array()) / 8.0  # the sun divided by 8
    r = report(native.Image.from_array(weak.astype(np.float32)))
    assert "sun_underestimated" in r["warnings"]
