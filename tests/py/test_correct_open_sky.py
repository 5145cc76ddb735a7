"""Correction on panoramas whose sky is partly hidden: street canyons and
forests (issue 7), and the physical bounds every correction checks.

Each map is a CIE clear sky (type 12) rendered in cd/m^2 with its IES sun,
so the truth is known: calibrated on open sky the measured sun is the IES
E_dn and nits_per_unit is 1. Over it the test paints

* walls: two facades of a north-south street canyon, east and west, up to
  60 deg elevation, dark (0.15-0.4 of the sky behind) with windows and
  joints (a textured band), brownish grey;
* foliage: dark green noisy blotches over most of the sky.

Neither is below the old 5 % luminance floor, so the old sky mask took
them for sky.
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

LATITUDE, LONGITUDE = 48.14, 11.58          # Munich
TIME = "2025-06-21T13:30:00+02:00"           # sun about 64 deg high, south
DAY_OF_YEAR = 172
WIDTH = 1024


def _directions(width):
    """Elevation and azimuth (degrees, image frame) of every pixel centre,
    Blender's equirect mapping (centre looks along +X, u grows towards -Y)."""
    height = width // 2
    v = (np.arange(height) + 0.5) / height
    u = (np.arange(width) + 0.5) / width
    elevation = 90.0 - 180.0 * v
    # Image azimuth from north (+Y) towards east (+X): the centre column
    # (u = 0.5) looks along +X (azimuth 90), u growing towards -Y.
    azimuth = (90.0 + 360.0 * (u - 0.5)) % 360.0
    return np.meshgrid(elevation, azimuth, indexing="ij")


def _uv(elevation_deg, azimuth_deg):
    """(u, v) of a direction given by elevation and azimuth (image frame)."""
    e, a = math.radians(elevation_deg), math.radians(azimuth_deg)
    return native.equirect_uv([math.cos(e) * math.sin(a),
                               math.cos(e) * math.cos(a), math.sin(e)])


@pytest.fixture(scope="module")
def sky():
    sun = native.sun_position(TIME, LATITUDE, LONGITUDE)
    image, info = native.render_sky(
        width=WIDTH, cie_type=12, sun_elevation_deg=sun["elevation_deg"],
        sun_azimuth_deg=sun["azimuth_deg"], day_of_year=DAY_OF_YEAR,
        include_sun=True, supersampling=2)
    return sun, info, image.to_array()


def _canyon_mask(elevation, azimuth):
    """Facades east and west of a north-south street, up to 60 deg."""
    across = np.abs(np.sin(np.radians(azimuth)))
    return (elevation > -1.0) & (elevation < 60.0) & (across > 0.45)


def _paint_walls(rgb, mask, rng):
    out = rgb.copy()
    h, w, _ = rgb.shape
    sky_level = np.median(rgb[: h // 4, :, 1])
    rows, cols = np.nonzero(mask)
    # Windows and joints: a grid of darker and brighter cells, plus grain.
    cells = ((rows // 6) + (cols // 5)) % 3
    level = sky_level * np.choose(cells, [0.15, 0.28, 0.40])
    level = level * rng.lognormal(0.0, 0.25, size=level.shape)
    colour = np.array([1.05, 0.95, 0.80])
    out[rows, cols, :] = level[:, None] * colour[None, :]
    return out


def _foliage_mask(elevation, azimuth, rng, sun):
    """Blotches of random radii around random centres: most of the sky,
    leaving the sun's surroundings and a few gaps open."""
    mask = np.zeros(elevation.shape, bool)
    e, a = np.radians(elevation), np.radians(azimuth)
    d = np.stack([np.cos(e) * np.sin(a), np.cos(e) * np.cos(a), np.sin(e)], -1)
    for _ in range(70):
        ce = math.radians(rng.uniform(0.0, 55.0))
        ca = math.radians(rng.uniform(0.0, 360.0))
        c = np.array([math.cos(ce) * math.sin(ca), math.cos(ce) * math.cos(ca),
                      math.sin(ce)])
        mask |= d @ c > math.cos(math.radians(rng.uniform(8.0, 22.0)))
    se, sa = math.radians(sun["elevation_deg"]), math.radians(sun["azimuth_deg"])
    s = np.array([math.cos(se) * math.sin(sa), math.cos(se) * math.cos(sa),
                  math.sin(se)])
    # The sun shines through a gap in the canopy.
    mask &= d @ s < math.cos(math.radians(12.0))
    return mask & (elevation > -1.0)


def _paint_foliage(rgb, mask, rng):
    out = rgb.copy()
    h = rgb.shape[0]
    sky_level = np.median(rgb[: h // 4, :, 1])
    n = int(mask.sum())
    level = sky_level * rng.uniform(0.08, 0.45, size=n)
    colour = np.array([0.45, 1.0, 0.25])
    out[mask] = level[:, None] * colour[None, :]
    return out


def _open_at(mask, u, v):
    h, w = mask.shape
    return not mask[min(int(v * h), h - 1), min(int(u * w), w - 1)]


def _detect(rgb):
    image = native.Image.from_array(rgb.astype(np.float32), nits_per_unit=1.0)
    return image, native.detect(image)


@pytest.fixture(scope="module")
def canyon(sky):
    sun, info, rgb = sky
    elevation, azimuth = _directions(WIDTH)
    mask = _canyon_mask(elevation, azimuth)
    painted = _paint_walls(rgb, mask, np.random.default_rng(7))
    return (sun, info, mask) + _detect(painted)


@pytest.fixture(scope="module")
def forest(sky):
    sun, info, rgb = sky
    elevation, azimuth = _directions(WIDTH)
    rng = np.random.default_rng(11)
    mask = _foliage_mask(elevation, azimuth, rng, sun)
    painted = _paint_foliage(rgb, mask, rng)
    return (sun, info, mask) + _detect(painted)


def test_azimuth_convention_matches_library(sky):
    """The painted masks use the same directions as the library."""
    elevation, azimuth = _directions(WIDTH)
    for e, a in [(30.0, 10.0), (45.0, 100.0), (20.0, 250.0)]:
        u, v = _uv(e, a)
        h = WIDTH // 2
        row, col = min(int(v * h), h - 1), min(int(u * WIDTH), WIDTH - 1)
        assert elevation[row, col] == pytest.approx(e, abs=0.3)
        assert (azimuth[row, col] - a + 180.0) % 360.0 - 180.0 == pytest.approx(
            0.0, abs=0.5)


@pytest.mark.parametrize("scene_name", ["canyon", "forest"])
def test_auto_sky_pixels_are_open_sky(scene_name, request):
    sun, info, mask, image, extraction = request.getfixturevalue(scene_name)
    source = extraction.sources[0]
    assert source["elevation_deg"] == pytest.approx(sun["elevation_deg"], abs=1.0)
    fit = native.fit_sky_type(image, extraction, source["elevation_deg"],
                              source["azimuth_deg"])
    pixels = native.suggest_sky_pixels(image, extraction, fit["best_type"],
                                       source["elevation_deg"],
                                       source["azimuth_deg"], capacity=5)
    assert pixels
    for p in pixels:
        assert _open_at(mask, p["u"], p["v"]), p

    result = native.reconstruct(image, extraction, TIME, LATITUDE, LONGITUDE,
                                sky_pixel=None, cie_type=0)
    assert _open_at(mask, result["sky_u"], result["sky_v"])
    e_dn = info["daylight"]["e_direct_normal_lx"]
    # Calibrated on open sky the IES sun the map holds is measured as such:
    # not three times the solar constant.
    assert result["sun_flux_measured_lx"] == pytest.approx(e_dn, rel=0.15)
    assert result["sun_flux_measured_lx"] < result["daylight"][
        "e_extraterrestrial_lx"]
    assert 0.5 <= result["sun_flux_corrected_lx"] / result[
        "sun_flux_measured_lx"] <= 2.0
    assert "sun_above_extraterrestrial" not in result["warnings"]
    assert "sky_pixel_not_open" not in result["warnings"]
    # The sky is mostly hidden, and the result says so.
    truth = _open_fraction(mask)
    assert result["open_sky_fraction"] == pytest.approx(truth, abs=0.08)
    assert "sky_obstructed" in result["warnings"]


def _open_fraction(mask):
    """Solid-angle share of 5-88 deg elevation left unpainted."""
    elevation, _ = _directions(WIDTH)
    band = (elevation >= 5.0) & (elevation <= 88.0)
    weight = np.cos(np.radians(elevation))
    return float((weight * (band & ~mask)).sum() / (weight * band).sum())


def test_fit_mask_rejects_facades_and_foliage(canyon, forest):
    """The zenith value k is the open sky's: the painted pixels do not pull
    it down (the rendered sky has nits_per_unit 1, so k is the model's L_z
    in cd/m^2)."""
    for sun, info, mask, image, extraction in (canyon, forest):
        s = extraction.sources[0]
        fit = native.fit_sky_type(image, extraction, s["elevation_deg"],
                                  s["azimuth_deg"])
        assert fit["best_type"] == 12
        assert fit["rms_log_error"][11] < 0.1
        assert fit["zenith_map_value"][11] == pytest.approx(
            info["zenith_luminance_nits"], rel=0.05)


@pytest.fixture(scope="module")
def clipped_canyon():
    """The canyon under a sun drawn as a 1.5 deg disc (flat, so clipping it
    at 0.45 of its level keeps 45 % of its energy on a plateau, as a camera's
    ceiling does: less than half the IES sun, so detection still calls it
    clipped in absolute units) and clipped."""
    sun = native.sun_position(TIME, LATITUDE, LONGITUDE)
    image, info = native.render_sky(
        width=WIDTH, cie_type=12, sun_elevation_deg=sun["elevation_deg"],
        sun_azimuth_deg=sun["azimuth_deg"], day_of_year=DAY_OF_YEAR,
        include_sun=True, sun_angular_radius_deg=1.5, supersampling=2)
    rgb = image.to_array()
    ceiling = 0.45 * info["sun_luminance_nits"]
    elevation, azimuth = _directions(WIDTH)
    mask = _canyon_mask(elevation, azimuth)
    painted = _paint_walls(np.minimum(rgb, ceiling), mask,
                           np.random.default_rng(5))
    return (sun, info, mask) + _detect(painted)


def test_clipped_sun_is_never_scaled_down(clipped_canyon):
    sun, info, mask, image, extraction = clipped_canyon
    source = extraction.sources[0]
    assert source["clipped"]
    # A sky pixel on the east facade, 30 deg up: darker than the sky, so the
    # calibration makes the sun far too bright and asks to scale it down.
    u, v = _uv(30.0, 90.0)
    assert mask[int(v * (WIDTH // 2)), int(u * WIDTH)]
    bad = native.reconstruct(image, extraction, TIME, LATITUDE, LONGITUDE,
                             sky_pixel=(u, v), cie_type=12)
    assert bad["scale_model"] < 1.0
    assert bad["scale"] == 1.0
    assert bad["sun_flux_corrected_lx"] == bad["sun_flux_measured_lx"]
    for name in ("clipped_sun", "clipped_not_scaled_down", "sky_pixel_not_open"):
        assert name in bad["warnings"]
    lights = native.scaled_sources(extraction, bad["scale"])
    assert lights[0]["illuminance_normal"] >= source["illuminance_normal"]
    # With the automatic pixel the clipped sun is scaled up, never down.
    good = native.reconstruct(image, extraction, TIME, LATITUDE, LONGITUDE,
                              sky_pixel=None, cie_type=0)
    assert good["scale"] > 1.0
    assert "clipped_sun" in good["warnings"]

    comp = native.compensate(image, extraction, ratio="ies",
                             day_of_year=DAY_OF_YEAR)
    assert comp["sun_clipped"] and "clipped_sun" in comp["warnings"]
    assert comp["scale"] >= 1.0


def test_facade_calibration_is_physically_impossible(canyon):
    """A user's sky pixel on a dark facade: the measured sun exceeds the
    extraterrestrial illuminance, which is reported, not hidden."""
    sun, info, mask, image, extraction = canyon
    u, v = _uv(30.0, 90.0)
    bad = native.reconstruct(image, extraction, TIME, LATITUDE, LONGITUDE,
                             sky_pixel=(u, v), cie_type=12)
    assert bad["sun_flux_measured_lx"] > bad["daylight"]["e_extraterrestrial_lx"]
    assert "sun_above_extraterrestrial" in bad["warnings"]
    assert "sky_pixel_not_open" in bad["warnings"]
    assert native.correction_warning_text("sun_above_extraterrestrial")


def test_compensation_explains_an_unreliable_target(forest):
    """Under trees the sky's illuminance is low, so the sun 'already meets'
    the target; the result says why that is unreliable."""
    sun, info, mask, image, extraction = forest
    comp = native.compensate(image, extraction, ratio="ies",
                             day_of_year=DAY_OF_YEAR)
    assert comp["already_met"]
    assert comp["open_sky_fraction"] == pytest.approx(_open_fraction(mask),
                                                      abs=0.08)
    assert "sky_obstructed" in comp["warnings"]


def test_open_sky_reconstruction_stays_near_the_measured_sun(sky):
    """Issue 7: on open-sky maps with an unclipped sun, reconstruction with
    the automatic sky pixel lands within 0.5-2x of the measured sun."""
    sun, info, rgb = sky
    for factor in (1.0, 1.3, 0.8):
        image, extraction = _detect(rgb)
        # Scale the whole map: the calibration must undo it.
        image = native.Image.from_array((rgb * factor).astype(np.float32),
                                        nits_per_unit=1.0)
        extraction = native.detect(image)
        result = native.reconstruct(image, extraction, TIME, LATITUDE,
                                    LONGITUDE, sky_pixel=None, cie_type=0)
        ratio = result["sun_flux_corrected_lx"] / result["sun_flux_measured_lx"]
        assert 0.5 <= ratio <= 2.0
        assert ratio == pytest.approx(1.0, rel=0.1)
        assert result["open_sky_fraction"] > 0.9
        assert not result["warnings"]


def test_cli_reports_warnings_and_exits_0(canyon, tmp_path):
    cli = os.environ.get("SUNLIT_CLI")
    if not cli:
        pytest.skip("SUNLIT_CLI not set")
    sun, info, mask, image, extraction = canyon
    path = tmp_path / "canyon.exr"
    image.write_exr(path)
    u, v = _uv(30.0, 90.0)
    args = [cli, "correct", str(path), "--reconstruct", "--lat", str(LATITUDE),
            "--lon", str(LONGITUDE), "--time", TIME,
            "--sky-pixel", "%.5f,%.5f" % (u, v), "--sky-type", "12"]
    run = subprocess.run(args + ["--json"], capture_output=True, text=True,
                         timeout=60)
    assert run.returncode == 0, run.stderr
    report = json.loads(run.stdout.strip().splitlines()[-1])
    names = [w["name"] for w in report["warnings"]]
    assert "sun_above_extraterrestrial" in names
    assert all(w["text"] for w in report["warnings"])
    text = subprocess.run(args, capture_output=True, text=True, timeout=60)
    assert text.returncode == 0
    assert "warning: sun_above_extraterrestrial" in text.stdout
    comp = subprocess.run([cli, "correct", str(path), "--compensate", "--json"],
                          capture_output=True, text=True, timeout=60)
    assert comp.returncode == 0
    report = json.loads(comp.stdout.strip().splitlines()[-1])
    assert "sky_obstructed" in [w["name"] for w in report["warnings"]]


def test_poor_sky_fit_is_a_warning(sky):
    """A smooth, sky-coloured sky that no CIE type describes (its luminance
    varies by e^+-1.2 with azimuth): reconstruction reports the large log
    error instead of hiding it."""
    sun, info, rgb = sky
    elevation, azimuth = _directions(WIDTH)
    bumps = np.exp(1.2 * np.sin(np.radians(3.0 * azimuth))
                   * np.cos(np.radians(elevation)))
    image, extraction = _detect(rgb * bumps[:, :, None])
    result = native.reconstruct(image, extraction, TIME, LATITUDE, LONGITUDE,
                                sky_pixel=None, cie_type=0)
    assert result["cie_rms_log_error"] > 0.5
    assert "poor_sky_fit" in result["warnings"]
    # The clean sky fits, and says nothing.
    clean_image, clean = _detect(rgb)
    fine = native.reconstruct(clean_image, clean, TIME, LATITUDE, LONGITUDE,
                              sky_pixel=None, cie_type=0)
    assert fine["cie_rms_log_error"] < 0.1
    assert "poor_sky_fit" not in fine["warnings"]


def test_auto_uses_the_best_candidate_and_warns_when_none_qualifies(sky):
    """Open, smooth sky only below 10 deg and around the sun; above, a
    textured overcast (grey, so sky-coloured, but mottled by +-30 %): the
    type can be fitted, yet no candidate patch is smooth. Auto then takes
    the best one and says so; the suggestion call itself refuses."""
    sun, info, rgb = sky
    elevation, azimuth = _directions(WIDTH)
    rng = np.random.default_rng(3)
    e, a = np.radians(elevation), np.radians(azimuth)
    d = np.stack([np.cos(e) * np.sin(a), np.cos(e) * np.cos(a), np.sin(e)], -1)
    se, sa = math.radians(sun["elevation_deg"]), math.radians(sun["azimuth_deg"])
    s = np.array([math.cos(se) * math.sin(sa), math.cos(se) * math.cos(sa),
                  math.sin(se)])
    mottled = (elevation > 10.0) & (d @ s < math.cos(math.radians(20.0)))
    noise = rng.lognormal(0.0, 0.3, size=elevation.shape)
    painted = rgb.copy()
    painted[mottled] *= noise[mottled][:, None]
    image, extraction = _detect(painted)
    source = extraction.sources[0]
    fit = native.fit_sky_type(image, extraction, source["elevation_deg"],
                              source["azimuth_deg"])
    with pytest.raises(native.SunlitError) as error:
        native.suggest_sky_pixels(image, extraction, fit["best_type"],
                                  source["elevation_deg"],
                                  source["azimuth_deg"])
    assert error.value.status == "SUNLIT_ERROR_NO_SOLUTION"
    result = native.reconstruct(image, extraction, TIME, LATITUDE, LONGITUDE,
                                sky_pixel=None, cie_type=0)
    assert "sky_pixel_not_open" in result["warnings"]
    assert result["sky_pixel_texture"] > 0.08


def test_lights_take_daylight_white_for_an_implausible_colour(sky):
    """A blue "sun" (RGB 0.136, 0.113, 3.63 in shape, a corrupted file's):
    when detection marks its colour implausible, the corrected lights keep
    its luminance in daylight_rgb's colour; a plausible one keeps its own.
    Both the blue and the real sun are checked, so whichever way detection
    judges each, the lights must follow it."""
    sun, info, rgb = sky
    blue = rgb.copy()
    h = blue.shape[0]
    peak = np.unravel_index(np.argmax(blue[: h // 2, :, 1]), blue[:, :, 1].shape)
    cell = blue[peak[0] - 1:peak[0] + 2, peak[1] - 1:peak[1] + 2]
    y = 0.2126 * cell[..., 0] + 0.7152 * cell[..., 1] + 0.0722 * cell[..., 2]
    shape = np.array([0.136, 0.113, 3.63])
    shape /= 0.2126 * shape[0] + 0.7152 * shape[1] + 0.0722 * shape[2]
    blue[peak[0] - 1:peak[0] + 2, peak[1] - 1:peak[1] + 2] = y[..., None] * shape
    for painted in (rgb, blue):
        image, extraction = _detect(painted)
        sources = extraction.sources
        # Detection's verdict on each: the real sun is daylight, the blue one not.
        assert sources[0]["colour_plausible"] == (painted is rgb)
        lights = native.scaled_sources(extraction, 2.0)
        for source, light in zip(sources, lights):
            lum = lambda c: 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]
            assert lum(light["irradiance_rgb"]) == pytest.approx(
                2.0 * lum(source["irradiance_rgb"]), rel=1e-9)
            if source["colour_plausible"]:
                expected = [2.0 * c for c in source["irradiance_rgb"]]
            else:
                white = source["daylight_rgb"]
                expected = [2.0 * lum(source["irradiance_rgb"]) * c / lum(white)
                            for c in white]
            assert light["irradiance_rgb"] == pytest.approx(expected, rel=1e-9)


def test_sun_above_extraterrestrial_names_a_wrong_scale(sky):
    """Compensation reads no sky pixel: on open sky with a wrong absolute
    scale (nits_per_unit 1000 on a map in cd/m^2) the sun is impossible,
    and the warning's text names the scale as a cause."""
    sun, info, rgb = sky
    image = native.Image.from_array(rgb, nits_per_unit=1000.0)
    extraction = native.detect(image)
    comp = native.compensate(image, extraction, ratio="ies",
                             day_of_year=DAY_OF_YEAR)
    assert comp["sun_flux_measured_lx"] > 133e3
    assert "sun_above_extraterrestrial" in comp["warnings"]
    assert "sky_pixel_not_open" not in comp["warnings"]
    text = native.correction_warning_text("sun_above_extraterrestrial")
    assert "nits_per_unit" in text           # the cause here
    assert "sky pixel" in text               # the cause in a reconstruction


def test_sky_pixel_not_open_reads_true_for_a_given_pixel(canyon):
    """The user's pixel on a facade: the text speaks of a given pixel, not
    only of the automatic choice and not of a CLI option."""
    sun, info, mask, image, extraction = canyon
    u, v = _uv(30.0, 90.0)
    bad = native.reconstruct(image, extraction, TIME, LATITUDE, LONGITUDE,
                             sky_pixel=(u, v), cie_type=12)
    assert "sky_pixel_not_open" in bad["warnings"]
    text = native.correction_warning_text("sky_pixel_not_open")
    assert "--sky-pixel" not in text
    assert "given pixel" in text and "chosen automatically" in text


def test_cli_failures_do_not_name_library_functions(sky, tmp_path):
    """A sky pixel below the horizon fails in the library with
    "sunlit_correct_reconstruct: ..."; the CLI says what is wrong without
    the API's function name, the library's message keeps it."""
    cli = os.environ.get("SUNLIT_CLI")
    if not cli:
        pytest.skip("SUNLIT_CLI not set")
    sun, info, rgb = sky
    image = native.Image.from_array(rgb, nits_per_unit=1.0)
    path = tmp_path / "sky.exr"
    image.write_exr(path)
    u, v = _uv(-40.0, 90.0)
    with pytest.raises(native.SunlitError) as error:
        native.reconstruct(image, native.detect(image), TIME, LATITUDE,
                           LONGITUDE, sky_pixel=(u, v), cie_type=12)
    assert str(error.value).startswith("sunlit_correct_reconstruct: ")
    run = subprocess.run([cli, "correct", str(path), "--reconstruct", "--lat",
                          str(LATITUDE), "--lon", str(LONGITUDE), "--time", TIME,
                          "--sky-pixel", "%.5f,%.5f" % (u, v), "--sky-type", "12"],
                         capture_output=True, text=True, timeout=60)
    assert run.returncode == 1, run.stderr
    assert "below the" in run.stderr and str(path) in run.stderr
    assert "sunlit_" not in run.stderr, run.stderr


def _paint_smooth_walls(rgb, mask, factor=0.3):
    """Walls with no texture and the sky's own colour, at `factor` of the
    sky behind them: they pass the texture and colour tests, so only their
    luminance can set them apart."""
    out = rgb.copy()
    out[mask] = rgb[mask] * factor
    return out


def _smooth_canyon_mask(elevation, azimuth):
    """Facades east and west, up to 70 deg: about 70 % of the 5-88 deg
    band (the user's Rome street)."""
    across = np.abs(np.sin(np.radians(azimuth)))
    return (elevation > -1.0) & (elevation < 70.0) & (across > 0.4)


@pytest.fixture(scope="module")
def smooth_canyon(sky):
    sun, info, rgb = sky
    elevation, azimuth = _directions(WIDTH)
    mask = _smooth_canyon_mask(elevation, azimuth)
    return (sun, info, mask) + _detect(_paint_smooth_walls(rgb, mask))


def test_smooth_darker_walls_do_not_pull_the_fit_down(smooth_canyon, sky):
    """Issue 7: smooth, sky-coloured walls at 0.3x the sky over ~70 % of
    the band used to pull k down to the walls' level (open sky 73 % for 30 %,
    CIE type 2, a sun above the extraterrestrial illuminance scaled x0.40).
    The fit follows the open sky, the upper envelope."""
    sun, info, mask, image, extraction = smooth_canyon
    truth = _open_fraction(mask)
    assert 0.2 < truth < 0.4
    source = extraction.sources[0]
    assert not source["clipped"]
    fit = native.fit_sky_type(image, extraction, source["elevation_deg"],
                              source["azimuth_deg"])
    best = fit["best_type"]
    assert best == 12 or abs(math.log(fit["zenith_map_value"][best - 1]
                                      / fit["zenith_map_value"][11])) < 0.405
    assert fit["zenith_map_value"][11] == pytest.approx(
        info["zenith_luminance_nits"], rel=0.05)
    # pixels_used counts the open sky kept, not the walls: well under what
    # the same sky keeps with no walls at all.
    open_image, open_extraction = _detect(sky[2])
    s = open_extraction.sources[0]
    open_fit = native.fit_sky_type(open_image, open_extraction, s["elevation_deg"],
                                   s["azimuth_deg"])
    assert fit["pixels_used"] < 0.6 * open_fit["pixels_used"]
    for cie_type in {best, 12}:
        pixels = native.suggest_sky_pixels(image, extraction, cie_type,
                                           source["elevation_deg"],
                                           source["azimuth_deg"], capacity=5)
        assert pixels
        for p in pixels:
            assert _open_at(mask, p["u"], p["v"]), p
    for cie_type in (0, 12):
        result = native.reconstruct(image, extraction, TIME, LATITUDE, LONGITUDE,
                                    sky_pixel=None, cie_type=cie_type)
        assert _open_at(mask, result["sky_u"], result["sky_v"])
        assert result["open_sky_fraction"] == pytest.approx(truth, abs=0.1)
        assert "sky_obstructed" in result["warnings"]
        assert "sun_above_extraterrestrial" not in result["warnings"]
        ratio = result["sun_flux_corrected_lx"] / result["sun_flux_measured_lx"]
        assert 0.8 <= ratio <= 1.25, result


def test_bright_clouds_do_not_break_the_clear_fit(sky):
    """20 % of an open sky under smooth clouds 1.6x brighter than the clear
    sky: the fit keeps to the clear part and the unclipped sun is kept."""
    sun, info, rgb = sky
    elevation, azimuth = _directions(WIDTH)
    band = (elevation >= 5.0) & (elevation <= 88.0)
    weight = np.cos(np.radians(elevation))
    # A wedge of azimuths away from the sun (south), sized to 20 % of the band.
    away = np.abs(((azimuth - sun["azimuth_deg"]) + 180.0) % 360.0 - 180.0)
    clouds = band & (away > 180.0 - 0.2 * 180.0)
    share = float((weight * clouds).sum() / (weight * band).sum())
    assert share == pytest.approx(0.2, abs=0.02)
    painted = rgb.copy()
    painted[clouds] *= 1.6
    image, extraction = _detect(painted)
    source = extraction.sources[0]
    fit = native.fit_sky_type(image, extraction, source["elevation_deg"],
                              source["azimuth_deg"])
    assert fit["zenith_map_value"][11] == pytest.approx(
        info["zenith_luminance_nits"], rel=0.05)
    best = fit["best_type"]
    assert best == 12 or abs(math.log(fit["zenith_map_value"][best - 1]
                                      / fit["zenith_map_value"][11])) < 0.262
    result = native.reconstruct(image, extraction, TIME, LATITUDE, LONGITUDE,
                                sky_pixel=None, cie_type=0)
    ratio = result["sun_flux_corrected_lx"] / result["sun_flux_measured_lx"]
    assert 0.8 <= ratio <= 1.25, result
    assert result["open_sky_fraction"] > 0.9
