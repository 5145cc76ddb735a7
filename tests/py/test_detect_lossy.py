"""Detection on the defects of lossy real maps (issue 7), on panoramas built
with numpy: a sun ringing as DWAB leaves it, a corrupted blue sun in the
lights file, an uncalibrated map calibrated from its own sun, both radii in
the reports, and maps with nothing valid or too narrow to be panoramas."""

import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "addon"))
sys.path.insert(0, os.path.dirname(__file__))
from sunlit import native  # noqa: E402
from disc_coverage import disc_coverage  # noqa: E402
from test_detect import pixel_directions, solid_angles  # noqa: E402

CLI = os.environ.get("SUNLIT_CLI") or os.path.join(
    os.path.dirname(__file__), "..", "..", "build", "sunlit")
WEIGHTS = np.array([0.2126, 0.7152, 0.0722])


def run(*args):
    return subprocess.run([CLI, *map(str, args)], capture_output=True, text=True,
                          timeout=120)


def direction(elevation_deg, azimuth_deg):
    e, a = math.radians(elevation_deg), math.radians(azimuth_deg)
    return np.array([math.cos(e) * math.sin(a), math.cos(e) * math.cos(a), math.sin(e)])


def disc(width, centre, radius_deg, radiance, n=8):
    """A disc of `radiance` with its exact coverage (n x n subsamples, each
    weighted by its solid angle), as a height x width array."""
    return radiance * disc_coverage(width, centre, radius_deg, n)


def lanczos3(scale):
    """A Lanczos-3 low-pass kernel `scale` pixels wide per lobe, summing to 1:
    its negative lobes ring around a sharp disc as a DCT codec's do."""
    x = np.arange(-3 * int(scale), 3 * int(scale) + 1)
    k = np.sinc(x / scale) * np.sinc(x / (3 * scale))
    return k / k.sum()


def ring(image, kernel):
    rows = np.apply_along_axis(lambda r: np.convolve(r, kernel, mode="same"), 1, image)
    return np.apply_along_axis(lambda c: np.convolve(c, kernel, mode="same"), 0, rows)


def grey(luminance):
    return np.repeat(luminance[..., None], 3, axis=-1).astype(np.float32)


def signed_energy(rgb, counted):
    """Energy per channel of the pixels that count: valid ones (finite and of
    non-negative luminance, negative channels clamped) and, where `counted`
    is set, pixels of negative luminance with their signed values."""
    w = solid_angles(rgb.shape[1], rgb.shape[0])[:, None, None]
    finite = np.isfinite(rgb).all(-1, keepdims=True)
    y = np.where(finite[..., 0], np.nan_to_num(rgb) @ WEIGHTS, -1)[..., None]
    valid = finite & (y >= 0)
    value = np.where(valid, np.clip(rgb, 0, None), 0) + np.where(
        counted[..., None] & finite & (y < 0), rgb, 0)
    return (value * w).sum(axis=(0, 1))


def within(width, centre, degrees):
    dirs = pixel_directions(width, width // 2)
    return dirs @ centre >= math.cos(math.radians(degrees))


def test_ringing_sun_keeps_its_energy_and_leaves_no_lobes():
    # A 0.5 deg disc of 5000 over a sky of 1, and the same disc low-passed
    # with Lanczos-3 at 2 pixels a lobe: lobes down to -7% of the peak around
    # it, and the same pixel sum (the kernel sums to 1), so the true energy
    # of both is the clean disc's. Counting the lobes, E_n moves 0.02%;
    # leaving them out (the old rule) moved it 17%.
    width = 1024
    centre = direction(30.0, 100.0)
    sun = disc(width, centre, 0.5, 5000.0)
    ringing = ring(sun, lanczos3(2.0))
    assert ringing.min() < -0.05 * 5000
    clean_map, ringing_map = grey(1.0 + sun), grey(1.0 + ringing)
    w = solid_angles(width, width // 2)[:, None]
    assert (ringing * w).sum() == pytest.approx((sun * w).sum(), rel=1e-6)

    reports = []
    for rgb in (clean_map, ringing_map):
        image = native.Image.from_array(rgb)
        extraction = native.detect(image)
        assert len(extraction.sources) == 1
        reports.append((image, extraction, extraction.sources[0]))
    clean, ringed = reports[0][2], reports[1][2]
    assert ringed["illuminance_normal"] == pytest.approx(clean["illuminance_normal"],
                                                         rel=0.02)
    true_energy = float((sun * w).sum())
    assert ringed["illuminance_normal"] == pytest.approx(true_energy, rel=0.02)

    image, extraction, source = reports[1]
    residual = extraction.residual()
    near = within(width, centre, 2.0)
    y = residual @ WEIGHTS
    # No lobe, negative or positive, is left around the filled disc.
    assert y[near].min() >= 0.0
    assert y[near].max() <= 0.05 * source["peak_luminance"]
    # Residual + source = the map's energy, the lobes the region took
    # counted with their sign.
    taken = np.zeros(residual.shape[:2], bool)
    taken.flat[extraction.region(0)] = True
    total = signed_energy(residual, np.zeros_like(taken)) + np.array(source["irradiance_rgb"])
    np.testing.assert_allclose(total, signed_energy(ringing_map, taken), rtol=1e-5)
    report = native.analyze(image, extraction)
    assert report["negative_pixels"] > 0 and "negative_pixels" in report["warnings"]


@pytest.mark.parametrize("clamped", [1, 2])
def test_sun_pixels_with_a_tiny_negative_channel_are_kept(clamped):
    # DWAB and cube-map conversions leave -8e-7 beside 15008: a sun of one
    # such pixel was `no_source` (max_luminance 15.7 for a peak of 1083), and
    # of four pixels with two such, half stayed in the residual.
    rgb = np.ones((512, 1024, 3), np.float32)
    block = (slice(100, 100 + clamped), slice(300, 300 + clamped))
    rgb[block] = (0.0, 1000.0, 15008.0)
    rgb[100, 300, 0] = -8e-7
    if clamped == 2:
        rgb[101, 301, 0] = -8e-7
    image = native.Image.from_array(rgb)
    extraction = native.detect(image)
    report = native.analyze(image, extraction)
    assert report["source_count"] == 1
    assert report["max_luminance"] == pytest.approx(1000 * 0.7152 + 15008 * 0.0722,
                                                    rel=1e-6)
    assert report["clamped_pixels"] == clamped and report["negative_pixels"] == 0
    assert "clamped_channels" in report["warnings"]
    source = extraction.sources[0]
    near = within(1024, np.array(source["direction"]), 2.0)
    assert (extraction.residual() @ WEIGHTS)[near].max() <= 0.05 * source["peak_luminance"]


def test_uniform_sky_beside_a_huge_sun_through_the_binding():
    for value in (3e38, 1e20, 1e16):
        rgb = np.ones((256, 512, 3), np.float32)
        rgb[50, 200] = value
        image = native.Image.from_array(rgb)
        report = native.analyze(image, native.detect(image))
        assert report["sky_illuminance_h"] == pytest.approx(math.pi, rel=1e-6)


@pytest.fixture
def blue_sun_map(tmp_path):
    """A corrupted sun of RGB (0.136, 0.113, 3.63) x 1e4, 1 deg, over a
    grey sky of 0.5."""
    width = 512
    sun = disc(width, direction(35.0, 140.0), 1.0, 1e4)
    rgb = 0.5 + sun[..., None] * np.array([0.136, 0.113, 3.63])
    path = tmp_path / "blue-sun.exr"
    native.Image.from_array(rgb.astype(np.float32)).write_exr(path)
    return path


def test_lights_file_takes_a_daylight_white_for_an_implausible_colour(blue_sun_map,
                                                                      tmp_path):
    lights = tmp_path / "lights.json"
    result = run("extract", blue_sun_map, "--residual", tmp_path / "residual.exr",
                 "--lights", lights)
    assert result.returncode == 0, result.stderr
    report = json.loads(lights.read_text())
    assert "implausible_colour" in report["warnings"]
    source = report["sources"][0]
    assert source["colour_plausible"] is False
    assert source["is_sun"] is False
    assert "D65" in source["note"]
    assert source["daylight_rgb"] == pytest.approx([1.0, 1.0, 1.0])
    y = float(np.dot(source["irradiance_rgb"], WEIGHTS))
    assert source["lamp_rgb"] == pytest.approx([y, y, y], rel=1e-9)


@pytest.fixture
def uncalibrated_map(tmp_path):
    """An unclipped true-size sun 1e5 times its sky at 40 deg, over a ground
    of 0.02: no absolute scale in the file."""
    width = 2048
    rgb = 1.0 + disc(width, direction(40.0, 150.0), 0.2665, 1e5, n=16)
    rgb[width // 4:] = 0.02
    path = tmp_path / "uncalibrated.exr"
    native.Image.from_array(grey(rgb)).write_exr(path)
    return path


def test_uncalibrated_map_needs_calibration_and_offers_the_suns(uncalibrated_map):
    plain = json.loads(run("analyze", "--json", uncalibrated_map).stdout)
    assert plain["verdict"] == "needs_calibration"
    assert "low_dynamic_range" not in plain["warnings"]
    assert plain["nits_per_unit_source"] == "default" and plain["nits_per_unit"] == 1
    implied = plain["implied_nits_per_unit"]
    sun = plain["sources"][0]
    assert sun["elevation_deg"] == pytest.approx(40.0, abs=0.05)
    daylight = native.daylight(sun["elevation_deg"], 0, "clear")
    assert implied == pytest.approx(daylight["e_direct_normal_lx"] / sun["illuminance_normal"],
                                    rel=1e-9)

    result = run("analyze", "--json", "--calibrate-from-sun", uncalibrated_map)
    assert result.returncode == 0, result.stderr
    calibrated = json.loads(result.stdout)
    assert calibrated["nits_per_unit"] == pytest.approx(implied, rel=1e-12)
    assert calibrated["nits_per_unit_source"] == "sun"
    assert calibrated["verdict"] == "visible_sun"
    assert calibrated["sources"][0]["illuminance_normal"] == pytest.approx(
        daylight["e_direct_normal_lx"], rel=1e-9)

    text = run("analyze", "--calibrate-from-sun", uncalibrated_map).stdout
    assert "(sun)" in text and "visible_sun" in text
    text = run("analyze", uncalibrated_map).stdout
    assert "needs_calibration" in text and "implied_nits_per_unit=" in text


def test_extract_writes_lights_at_the_suns_calibration(uncalibrated_map, tmp_path):
    lights = tmp_path / "lights.json"
    result = run("extract", uncalibrated_map, "--calibrate-from-sun", "--residual",
                 tmp_path / "residual.exr", "--lights", lights)
    assert result.returncode == 0, result.stderr
    report = json.loads(lights.read_text())
    assert report["nits_per_unit_source"] == "sun"
    assert report["nits_per_unit"] == pytest.approx(report["implied_nits_per_unit"], rel=1e-12)
    sun = report["sources"][0]
    daylight = native.daylight(sun["elevation_deg"], 0, "clear")
    assert sun["illuminance_normal"] == pytest.approx(daylight["e_direct_normal_lx"], rel=1e-9)
    # A plausible sun's lamp keeps its own colour and its luminance.
    assert sun["colour_plausible"] is True and "note" not in sun
    np.testing.assert_allclose(sun["lamp_rgb"], sun["irradiance_rgb"], rtol=1e-9)


def test_calibrate_from_sun_without_a_sun_says_so(tmp_path):
    path = tmp_path / "overcast.exr"
    native.Image.from_array(np.ones((64, 128, 3), np.float32)).write_exr(path)
    result = run("analyze", "--json", "--calibrate-from-sun", path)
    assert result.returncode == 0
    assert "not applied" in result.stderr
    report = json.loads(result.stdout)
    assert report["implied_nits_per_unit"] == 0
    assert report["nits_per_unit_source"] == "default"


def test_reports_show_both_radii(uncalibrated_map):
    report = json.loads(run("analyze", "--json", uncalibrated_map).stdout)
    sun = report["sources"][0]
    assert sun["is_sun"] is True
    assert sun["disc_radius_deg"] == pytest.approx(0.2666)
    assert sun["region_radius_deg"] > sun["disc_radius_deg"]
    assert sun["angular_radius_deg"] == sun["region_radius_deg"]
    header, row = run("analyze", uncalibrated_map).stdout.splitlines()[:2]
    assert "r_disc" in header and "r_reg" in header
    assert "0.267" in row.split()


def test_all_nan_map_is_an_error(tmp_path):
    path = tmp_path / "nan.exr"
    native.Image.from_array(np.full((32, 64, 3), np.nan, np.float32)).write_exr(path)
    result = run("analyze", path)
    assert result.returncode == 1
    assert "no valid pixels" in result.stderr and str(path) in result.stderr


def test_narrow_map_is_called_too_narrow(tmp_path):
    path = tmp_path / "narrow.exr"
    native.Image.from_array(np.ones((20000, 2, 3), np.float32)).write_exr(path)
    result = run("analyze", path)
    assert result.returncode == 1
    assert "too narrow" in result.stderr
