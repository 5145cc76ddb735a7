"""The sun corrections (module correct) through the ctypes binding and the CLI.

Round trip: a CIE clear sky (type 12) with the sun of a known place and time
is rendered in cd/m^2, its sun divided by 8 (residual + sources / 8), and
compensation (IES ratio) and reconstruction (fitted from an hour off and a
shifted azimuth) must bring the sun's E_n back to the model's E_dn within
2 %, the time within 2 minutes and the HDRI azimuth within 0.2 degrees.
One `sunlit correct` run checks the JSON, the lights and the residual.
"""

import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "addon"))
from sunlit import native  # noqa: E402

LATITUDE, LONGITUDE = 35.6762, 139.6503  # Tokyo
TRUTH = "2025-04-02T15:10:00+09:00"      # afternoon: the elevation moves fast
DAY_OF_YEAR = 92                          # 2 April of a common year
THETA = -75.0                             # the panorama's rotation about Z


def _underestimated(image, factor):
    """residual + (map - residual) / factor as a new Image (nits 1)."""
    extraction = native.detect(image)
    full = image.to_array()
    residual = extraction.residual()
    return native.Image.from_array(residual + (full - residual) / factor,
                                   nits_per_unit=1.0)


@pytest.fixture(scope="module")
def scene():
    sun = native.sun_position(TRUTH, LATITUDE, LONGITUDE)
    image, info = native.render_sky(
        width=1024, cie_type=12, sun_elevation_deg=sun["elevation_deg"],
        sun_azimuth_deg=sun["azimuth_deg"], hdri_rotation_deg=THETA,
        day_of_year=DAY_OF_YEAR, supersampling=2)
    weak = _underestimated(image, 8.0)
    return sun, info, weak, native.detect(weak)


def test_compensation_round_trip(scene):
    sun, info, weak, extraction = scene
    e_dn = info["daylight"]["e_direct_normal_lx"]
    result = native.compensate(weak, extraction, ratio="ies",
                               day_of_year=DAY_OF_YEAR)
    assert result["sun_flux_measured_lx"] == pytest.approx(e_dn / 8, rel=0.02)
    assert result["sun_flux_corrected_lx"] == pytest.approx(e_dn, rel=0.02)
    assert result["ies_ratio"] == pytest.approx(info["daylight"]["ratio"],
                                                rel=0.01)
    assert not result["already_met"]
    fixed = native.compensate(weak, extraction, ratio=4)
    assert fixed["sources_illuminance_h_corrected_lx"] == pytest.approx(
        4 * fixed["sky_illuminance_h_lx"], rel=1e-12)
    lights = native.scaled_sources(extraction, result["scale"])
    original = extraction.sources
    assert len(lights) == len(original)
    assert lights[0]["illuminance_normal"] == pytest.approx(
        result["scale"] * original[0]["illuminance_normal"], rel=1e-12)


def test_reconstruction_round_trip(scene):
    sun, info, weak, extraction = scene
    e_dn = info["daylight"]["e_direct_normal_lx"]
    # An hour early, 6 degrees off; fitted.
    result = native.reconstruct(
        weak, extraction, "2025-04-02T14:10:00+09:00", LATITUDE, LONGITUDE,
        sky_pixel=None, hdri_azimuth_deg=THETA + 6.0, fit=True, cie_type=0)
    truth_jd = native.julian_day(TRUTH)
    assert abs(result["fit"]["julian_day"] - truth_jd) * 1440 < 2.0
    assert result["fit"]["hdri_azimuth_deg"] == pytest.approx(THETA, abs=0.2)
    assert result["fit"]["time_iso"].startswith("2025-04-02T15:")
    assert result["cie_type"] == 12
    assert result["nits_per_unit"] == pytest.approx(1.0, rel=0.02)
    assert result["sun_flux_corrected_lx"] == pytest.approx(e_dn, rel=0.02)
    assert result["sun_flux_measured_lx"] == pytest.approx(e_dn / 8, rel=0.02)
    assert result["day_of_year"] == DAY_OF_YEAR


def test_fit_sun_matches_numpy_geometry():
    """The fitted rotation is the azimuth difference; the residual without
    a fit is the great-circle angle computed here with numpy."""
    sun = native.sun_position(TRUTH, LATITUDE, LONGITUDE)
    e, a = math.radians(sun["elevation_deg"]), sun["azimuth_deg"]
    image_azimuth = math.radians(a - THETA)
    direction = [math.cos(e) * math.sin(image_azimuth),
                 math.cos(e) * math.cos(image_azimuth), math.sin(e)]
    fit = native.fit_sun(direction, TRUTH, LATITUDE, LONGITUDE,
                         hdri_azimuth_deg=0.0, fit=False)
    world = np.array([math.cos(e) * math.sin(math.radians(a)),
                      math.cos(e) * math.cos(math.radians(a)), math.sin(e)])
    expected = math.degrees(math.acos(np.clip(np.dot(world, direction), -1, 1)))
    assert fit["residual_deg"] == pytest.approx(expected, abs=1e-6)
    fitted = native.fit_sun(direction, TRUTH, LATITUDE, LONGITUDE, fit=True)
    assert fitted["hdri_azimuth_deg"] == pytest.approx(THETA, abs=1e-6)
    assert fitted["residual_deg"] < 1e-6


def test_no_solution_is_an_error():
    direction = [0.0, math.cos(math.radians(70)), math.sin(math.radians(70))]
    with pytest.raises(native.SunlitError) as error:
        native.fit_sun(direction, "2024-12-21T12:00:00+01:00", 52.5, 13.4)
    assert error.value.status == "SUNLIT_ERROR_NO_SOLUTION"
    assert "highest" in str(error.value)


def test_sky_type_and_pixels(scene):
    sun, info, weak, extraction = scene
    source = extraction.sources[0]
    fit = native.fit_sky_type(weak, extraction, source["elevation_deg"],
                              source["azimuth_deg"])
    assert fit["best_type"] == 12
    assert all(math.isfinite(x) for x in fit["rms_log_error"])
    pixels = native.suggest_sky_pixels(weak, extraction, 12,
                                       source["elevation_deg"],
                                       source["azimuth_deg"], capacity=5)
    assert 1 <= len(pixels) <= 5
    for p in pixels:
        assert p["elevation_deg"] >= 10 and p["sun_distance_deg"] >= 30


def test_cli_reconstruct_json(scene, tmp_path):
    cli = os.environ.get("SUNLIT_CLI")
    if not cli:
        pytest.skip("SUNLIT_CLI not set")
    sun, info, weak, extraction = scene
    path = tmp_path / "weak.exr"
    weak.write_exr(path)
    lights, residual = tmp_path / "lights.json", tmp_path / "residual.exr"
    run = subprocess.run(
        [cli, "correct", str(path), "--reconstruct", "--lat", str(LATITUDE),
         "--lon", str(LONGITUDE), "--time", "2025-04-02T16:00+09:00",
         "--azimuth", "0", "--fit", "--sky-pixel", "auto", "--json",
         "--lights", str(lights), "--residual", str(residual)],
        capture_output=True, text=True, timeout=60)
    assert run.returncode == 0, run.stderr
    report = json.loads(run.stdout.strip().splitlines()[-1])
    e_dn = info["daylight"]["e_direct_normal_lx"]
    assert report["sun_flux_corrected_lx"] == pytest.approx(e_dn, rel=0.02)
    assert report["sun_flux_measured_lx"] == pytest.approx(e_dn / 8, rel=0.02)
    assert report["scale"] == pytest.approx(8.0, rel=0.03)
    assert report["hdri_azimuth_deg"] == pytest.approx(THETA, abs=0.2)
    assert report["fitted_time"].startswith("2025-04-02T15:1")
    assert report["fit_residual_deg"] < 0.1
    written = json.loads(lights.read_text())
    assert written["sources"][0]["illuminance_normal"] == pytest.approx(
        e_dn, rel=0.02)
    back = native.Image.load(residual)
    assert back.nits_per_unit == pytest.approx(report["nits_per_unit"],
                                               rel=1e-6)
    # A usage error and a computation error exit 2 and 1.
    bad = subprocess.run([cli, "correct", str(path), "--compensate",
                          "--reconstruct"], capture_output=True, text=True)
    assert bad.returncode == 2
    night = subprocess.run(
        [cli, "correct", str(path), "--reconstruct", "--lat", "80",
         "--lon", "0", "--time", "2024-12-21T12:00Z", "--fit",
         "--sky-pixel", "0.25,0.2"], capture_output=True, text=True)
    assert night.returncode == 1
    assert "polar night" in night.stderr


def test_corrections_take_the_sun_detection_marked_not_a_brighter_lamp():
    """A corrupted blue source brighter than the real sun: detection marks
    the real one is_sun, and both corrections take it as the sun (its
    elevation sets the IES ratio), not the brightest."""
    height, width = 256, 512
    rgb = np.full((height, width, 3), 1.0, np.float32)
    rgb[30:32, 100:102] = (0.136 * 4e5, 0.113 * 4e5, 3.63 * 4e5)  # blue, high in the sky
    rgb[90:92, 300:302] = 3e4                                    # the sun, white, lower
    image = native.Image.from_array(rgb)
    with native.detect(image) as found:
        sources = found.sources
        assert not sources[0]["is_sun"] and not sources[0]["colour_plausible"]
        sun = next(i for i, s in enumerate(sources) if s["is_sun"])
        assert sun > 0
        result = native.compensate(image, found, ratio="ies")
        assert result["sun_index"] == sun
        assert result["sun_elevation_deg"] == pytest.approx(sources[sun]["elevation_deg"])
        assert native.compensate(image, found, ratio="ies", sun_index=0)["sun_index"] == 0
